// The canonical params and crop text: round trips, distinct keys for distinct settings, and
// rejection of malformed text naming the field.
#include "jobs/JobParams.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "base/InputError.h"
#include "jobs/JobStore.h"
#include "scene/SceneHash.h"

namespace vicinity {
namespace {

BakeSettings unusual() {
  BakeSettings s;
  s.resolution = 8;
  s.samples = 30;
  s.seed = 18446744073709551615ull;
  s.background.sky = true;
  s.background.up = {0.1, -0.7, 0.3000000000000001};
  s.background.top = 0.9f;
  s.background.bottom = 0.123456789f;
  s.gamma = 2.2f;
  s.max_distance = 3.5f;
  s.adaptive_tolerance = 0.01f;
  s.adaptive_min = 12;
  s.hidden_probe = 4;
  s.light = BakedLight{{1, 2, 3}, 0.75f};
  return s;
}

TEST(JobParams, DefaultsHaveTheDocumentedText) {
  EXPECT_EQ(canonical_params(BakeSettings{}),
            "resolution=16 samples=49 seed=0 background=uniform:1 gamma=2 max_distance=none adaptive=off probe=0 "
            "inside=exact light=none");
}

TEST(JobParams, RoundTripIsExact) {
  for (const BakeSettings& s : {BakeSettings{}, unusual()}) {
    const std::string text = canonical_params(s);
    const BakeSettings back = parse_params(text);
    EXPECT_EQ(canonical_params(back), text);
    EXPECT_EQ(back.resolution, s.resolution);
    EXPECT_EQ(back.samples, s.samples);
    EXPECT_EQ(back.seed, s.seed);
    EXPECT_EQ(back.background.sky, s.background.sky);
    EXPECT_EQ(back.background.up.x, s.background.up.x);
    EXPECT_EQ(back.background.up.z, s.background.up.z);
    EXPECT_EQ(back.background.bottom, s.background.bottom);
    EXPECT_EQ(back.gamma, s.gamma);
    EXPECT_EQ(back.max_distance, s.max_distance);
    EXPECT_EQ(back.adaptive_tolerance, s.adaptive_tolerance);
    EXPECT_EQ(back.adaptive_min, s.adaptive_min);
    EXPECT_EQ(back.hidden_probe, s.hidden_probe);
    EXPECT_EQ(back.light.has_value(), s.light.has_value());
    if (s.light) {
      EXPECT_EQ(back.light->direction.y, s.light->direction.y);
      EXPECT_EQ(back.light->intensity, s.light->intensity);
    }
  }
  BakeSettings b;
  b.inside_test = InsideTest::back_faces;
  b.back_face_fraction = 0.3f;
  EXPECT_EQ(parse_params(canonical_params(b)).back_face_fraction, 0.3f);
  EXPECT_EQ(parse_params(canonical_params(b)).inside_test, InsideTest::back_faces);
  b.inside_test = InsideTest::off;
  EXPECT_EQ(parse_params(canonical_params(b)).inside_test, InsideTest::off);
}

TEST(JobParams, EveryParameterChangesTheKey) {
  std::vector<BakeSettings> variants(11);
  variants[1].resolution = 8;
  variants[2].samples = 50;
  variants[3].seed = 1;
  variants[4].background.uniform = 0.5f;
  variants[5].gamma = 2.2f;
  variants[6].max_distance = 4.f;
  variants[7].adaptive_tolerance = 0.02f;
  variants[8].hidden_probe = 2;
  variants[9].inside_test = InsideTest::off;
  variants[10].light = BakedLight{};
  std::set<std::string> keys;
  for (const BakeSettings& s : variants) keys.insert(job_key(1, "all", canonical_params(s)));
  EXPECT_EQ(keys.size(), variants.size());
  // And the scene and the crop are part of it.
  EXPECT_NE(job_key(1, "all", canonical_params({})), job_key(2, "all", canonical_params({})));
  EXPECT_NE(job_key(1, "all", canonical_params({})), job_key(1, "box 0,0,0..1,1,1", canonical_params({})));
  // Speed-only knobs are not.
  BakeSettings fast;
  fast.neighbour_reach = 3.f;
  EXPECT_EQ(canonical_params(fast), canonical_params({}));
}

TEST(JobParams, MalformedTextIsRejectedNamingTheField) {
  const std::string good = canonical_params({});
  const auto message = [](const std::string& text) {
    try {
      parse_params(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(good + " colour=red").find("'colour'"), std::string::npos);
  EXPECT_NE(message(good + " seed=1").find("'seed': given twice"), std::string::npos);
  EXPECT_NE(message("resolution=16").find("missing"), std::string::npos);
  std::string zero = good;
  zero.replace(zero.find("samples=49"), 10, "samples=0");
  EXPECT_NE(message(zero).find("samples must be 1..65536"), std::string::npos);
  std::string nan = good;
  nan.replace(nan.find("gamma=2"), 7, "gamma=nan");
  EXPECT_NE(message(nan).find("gamma must be a positive number"), std::string::npos);
  std::string junk = good;
  junk.replace(junk.find("seed=0"), 6, "seed=0x");
  EXPECT_NE(message(junk).find("'seed': expected an integer"), std::string::npos);
}

TEST(JobParams, CropDescriptionsRoundTrip) {
  Crop box;
  box.box = Bounds3d{{-1, -0.1, 1e-9}, {1, 2.5, 3.0000000000000004}};
  Crop attr;
  attr.attribute = AttributeRange{"temperature in K", 0.1f, 1e7f};
  Crop both = box;
  both.attribute = attr.attribute;
  Crop labels = box;
  labels.attribute = AttributeRange{"element", 0, 0, {"C", "N", "O"}};
  EXPECT_EQ(describe(labels).substr(describe(labels).find("; ")), "; attribute element in {C,N,O}");
  for (const Crop& c : {Crop{}, box, attr, both, labels}) {
    const Crop back = parse_crop(describe(c));
    EXPECT_TRUE(back == c) << describe(c);
  }
  EXPECT_THROW(parse_crop("box 1,2..3"), InputError);
  EXPECT_THROW(parse_crop("everything"), InputError);
  EXPECT_THROW(parse_crop("attribute x in [1, 2"), InputError);
}

}  // namespace
}  // namespace vicinity
