#include "render/ColorMap.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "math/Rng.h"

namespace vicinity {
namespace {

constexpr ColorMapKind kAllKinds[] = {ColorMapKind::Viridis, ColorMapKind::Magma,    ColorMapKind::Inferno,
                                      ColorMapKind::Plasma,  ColorMapKind::Cividis,  ColorMapKind::Coolwarm,
                                      ColorMapKind::Grey};
constexpr ColorMapKind kPerceptualKinds[] = {ColorMapKind::Viridis, ColorMapKind::Magma, ColorMapKind::Inferno,
                                             ColorMapKind::Plasma, ColorMapKind::Cividis};
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kMax = std::numeric_limits<float>::max();
constexpr float kDenormMin = std::numeric_limits<float>::denorm_min();

void expect_near(const Vec3f& a, const Vec3f& b, float tol, const std::string& what = "") {
  EXPECT_NEAR(a.x, b.x, tol) << what << ": " << a << " vs " << b;
  EXPECT_NEAR(a.y, b.y, tol) << what << ": " << a << " vs " << b;
  EXPECT_NEAR(a.z, b.z, tol) << what << ": " << a << " vs " << b;
}

bool finite_unit(const Vec3f& c) {
  return is_finite(c) && c.x >= 0.f && c.x <= 1.f && c.y >= 0.f && c.y <= 1.f && c.z >= 0.f && c.z <= 1.f;
}

// Relative luminance (Rec. 709 / sRGB primaries) of an sRGB colour.
double luminance(const Vec3f& srgb) {
  const Vec3f l = srgb_to_linear(srgb);
  return 0.2126 * l.x + 0.7152 * l.y + 0.0722 * l.z;
}

// The linear colour of a map at t, as ColorMapping should produce it inside its range.
Vec3f map_linear(ColorMapKind kind, float t) { return srgb_to_linear(colormap_srgb(kind, t)); }

TEST(ColorMap, NamesRoundTripCaseInsensitively) {
  for (ColorMapKind kind : kAllKinds) {
    const std::string_view name = colormap_name(kind);
    EXPECT_EQ(colormap_from_name(name), kind) << name;
    EXPECT_NE(kColorMapNames.find(name), std::string_view::npos) << name;
    std::string upper(name);
    for (char& c : upper) c = static_cast<char>(c - 'a' + 'A');
    EXPECT_EQ(colormap_from_name(upper), kind) << upper;
  }
  EXPECT_EQ(colormap_from_name("Gray"), ColorMapKind::Grey);
  EXPECT_EQ(colormap_from_name("CoolWarm"), ColorMapKind::Coolwarm);
  EXPECT_FALSE(colormap_from_name(""));
  EXPECT_FALSE(colormap_from_name("jet"));
  EXPECT_FALSE(colormap_from_name("viridis "));
  EXPECT_FALSE(colormap_from_name("viridi"));
}

TEST(ColorMap, TablesHave256EntriesInUnitRange) {
  for (ColorMapKind kind : kAllKinds) {
    const auto table = colormap_table(kind);
    if (kind == ColorMapKind::Grey) {
      EXPECT_TRUE(table.empty());
      continue;
    }
    ASSERT_EQ(table.size(), 256u) << colormap_name(kind);
    for (const Vec3f& c : table) EXPECT_TRUE(finite_unit(c)) << colormap_name(kind) << " " << c;
  }
}

TEST(ColorMap, ViridisEndpointsAreThePublishedEntries) {
  // First and last rows of matplotlib's _viridis_data, bit for bit (std::lerp is exact there).
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, 0.f), Vec3f(0.267004f, 0.004874f, 0.329415f));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, 1.f), Vec3f(0.993248f, 0.906157f, 0.143936f));
  // t is clamped, NaN reads as 0.
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, -3.f), colormap_srgb(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, kNan), colormap_srgb(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, -kInf), colormap_srgb(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, 7.f), colormap_srgb(ColorMapKind::Viridis, 1.f));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Viridis, kInf), colormap_srgb(ColorMapKind::Viridis, 1.f));
}

TEST(ColorMap, EntriesMatchThePublishedTables) {
  // Rows of matplotlib's lib/matplotlib/_cm_listed.py, index counted from 0.
  struct Row {
    ColorMapKind kind;
    int index;
    Vec3f srgb;
  };
  const Row rows[] = {
      {ColorMapKind::Viridis, 128, {0.127568f, 0.566949f, 0.550556f}},
      {ColorMapKind::Magma, 0, {0.001462f, 0.000466f, 0.013866f}},
      {ColorMapKind::Magma, 64, {0.316654f, 0.071690f, 0.485380f}},
      {ColorMapKind::Magma, 128, {0.716387f, 0.214982f, 0.475290f}},
      {ColorMapKind::Magma, 192, {0.986700f, 0.535582f, 0.382210f}},
      {ColorMapKind::Magma, 255, {0.987053f, 0.991438f, 0.749504f}},
      {ColorMapKind::Inferno, 64, {0.341500f, 0.062325f, 0.429425f}},
      {ColorMapKind::Inferno, 128, {0.735683f, 0.215906f, 0.330245f}},
      {ColorMapKind::Inferno, 192, {0.978422f, 0.557937f, 0.034931f}},
      {ColorMapKind::Inferno, 255, {0.988362f, 0.998364f, 0.644924f}},
      {ColorMapKind::Plasma, 0, {0.050383f, 0.029803f, 0.527975f}},
      {ColorMapKind::Plasma, 64, {0.494877f, 0.011990f, 0.657865f}},
      {ColorMapKind::Plasma, 128, {0.798216f, 0.280197f, 0.469538f}},
      {ColorMapKind::Plasma, 192, {0.973416f, 0.585761f, 0.251540f}},
      {ColorMapKind::Plasma, 255, {0.940015f, 0.975158f, 0.131326f}},
      {ColorMapKind::Cividis, 0, {0.000000f, 0.135112f, 0.304751f}},
      {ColorMapKind::Cividis, 64, {0.263738f, 0.307831f, 0.422789f}},
      {ColorMapKind::Cividis, 128, {0.488697f, 0.485318f, 0.471008f}},
      {ColorMapKind::Cividis, 192, {0.736488f, 0.680629f, 0.424028f}},
      {ColorMapKind::Cividis, 255, {0.995737f, 0.909344f, 0.217772f}},
  };
  for (const Row& r : rows) {
    const std::string what = std::string(colormap_name(r.kind)) + "[" + std::to_string(r.index) + "]";
    EXPECT_EQ(colormap_table(r.kind)[static_cast<std::size_t>(r.index)], r.srgb) << what;
    // Entry i sits at t = i / 255 (to within the rounding of i / 255.f).
    expect_near(colormap_srgb(r.kind, static_cast<float>(r.index) / 255.f), r.srgb, 1e-6f, what);
  }
  // Between two entries the map interpolates linearly.
  const auto magma = colormap_table(ColorMapKind::Magma);
  expect_near(colormap_srgb(ColorMapKind::Magma, 128.5f / 255.f), (magma[128] + magma[129]) * 0.5f, 1e-6f,
              "magma 128.5");
}

TEST(ColorMap, PerceptualMapsIncreaseInLuminance) {
  for (ColorMapKind kind : kPerceptualKinds) {
    const auto table = colormap_table(kind);
    for (std::size_t i = 1; i < table.size(); ++i)
      EXPECT_GT(luminance(table[i]), luminance(table[i - 1])) << colormap_name(kind) << " at " << i;
  }
}

TEST(ColorMap, CoolwarmRunsBlueToRedThroughGrey) {
  const Vec3f cool = colormap_srgb(ColorMapKind::Coolwarm, 0.f);
  const Vec3f warm = colormap_srgb(ColorMapKind::Coolwarm, 1.f);
  const Vec3f mid = colormap_srgb(ColorMapKind::Coolwarm, 0.5f);
  // Moreland's end points: (59, 76, 192) and (180, 4, 38) in 8-bit sRGB.
  expect_near(cool, {0.2298057f, 0.298717966f, 0.753683153f}, 1e-7f, "coolwarm start");
  expect_near(warm, {0.705673158f, 0.01555616f, 0.150232812f}, 1e-7f, "coolwarm end");
  EXPECT_GT(cool.z, cool.x + 0.4f);
  EXPECT_GT(cool.z, cool.y + 0.4f);
  EXPECT_GT(warm.x, warm.y + 0.5f);
  EXPECT_GT(warm.x, warm.z + 0.5f);
  // The middle is a light neutral grey (control point 0.5: 0.865395, 0.865410, 0.865396).
  EXPECT_GT(mid.x, 0.8f);
  EXPECT_LT(max_component(mid) - std::min(mid.x, std::min(mid.y, mid.z)), 0.01f) << mid;
}

TEST(ColorMap, GreyIsTheIdentityRamp) {
  for (float t : {0.f, 0.25f, 0.5f, 1.f}) EXPECT_EQ(colormap_srgb(ColorMapKind::Grey, t), Vec3f(t, t, t));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Grey, 2.f), Vec3f(1, 1, 1));
  EXPECT_EQ(colormap_srgb(ColorMapKind::Grey, kNan), Vec3f(0, 0, 0));
}

TEST(ColorMap, SrgbTransferFunctionKnownPointsAndRoundTrip) {
  EXPECT_EQ(srgb_to_linear(0.f), 0.f);
  EXPECT_EQ(srgb_to_linear(1.f), 1.f);
  EXPECT_EQ(linear_to_srgb(0.f), 0.f);
  EXPECT_NEAR(linear_to_srgb(1.f), 1.f, 1e-7f);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.214041f, 1e-6f);
  EXPECT_NEAR(linear_to_srgb(0.214041f), 0.5f, 1e-6f);
  // Linear segment near black: slope 12.92 up to 0.04045 sRGB.
  EXPECT_NEAR(srgb_to_linear(0.02f), 0.02f / 12.92f, 1e-9f);
  EXPECT_NEAR(linear_to_srgb(0.001f), 0.01292f, 1e-8f);
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.0031308f, 1e-7f);
  // 128/255 is 0.2158605 in every sRGB table.
  EXPECT_NEAR(srgb_to_linear(128.f / 255.f), 0.2158605f, 1e-6f);
  for (int i = 0; i <= 10000; ++i) {
    const float c = static_cast<float>(i) / 10000.f;
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(c)), c, 1e-6f) << c;
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(c)), c, 1e-6f) << c;
  }
  // Monotonic through the join of the two pieces.
  float prev = -1.f;
  for (int i = 0; i <= 2000; ++i) {
    const float c = 0.03f + static_cast<float>(i) * 1e-5f;
    const float l = srgb_to_linear(c);
    EXPECT_GE(l, prev) << c;
    prev = l;
  }
  EXPECT_EQ(srgb_to_linear(Vec3f(0.f, 0.5f, 1.f)), Vec3f(0.f, srgb_to_linear(0.5f), 1.f));
  EXPECT_EQ(linear_to_srgb(Vec3f(0.f, 0.5f, 1.f)), Vec3f(0.f, linear_to_srgb(0.5f), linear_to_srgb(1.f)));
}

TEST(ColorMap, MappingNanGetsTheNanColourInLinear) {
  ColorMapping m;
  EXPECT_EQ(m.linear_rgb(kNan), Vec3f(1.f, 0.f, 1.f));  // magenta is the same in linear
  EXPECT_EQ(m.linear_rgb(-kNan), Vec3f(1.f, 0.f, 1.f));
  m.nan_srgb = {0.5f, 0.5f, 0.5f};
  expect_near(m.linear_rgb(kNan), {0.214041f, 0.214041f, 0.214041f}, 1e-6f);
  m.nan_srgb = {kNan, 2.f, -1.f};  // nonsense from a user: clamped, NaN channel as 0
  EXPECT_EQ(m.linear_rgb(kNan), Vec3f(0.f, 1.f, 0.f));
}

TEST(ColorMap, MappingInsideTheRangeFollowsTheMap) {
  ColorMapping m;
  m.kind = ColorMapKind::Plasma;
  m.lo = -2.f;
  m.hi = 6.f;
  expect_near(m.linear_rgb(-2.f), map_linear(ColorMapKind::Plasma, 0.f), 1e-7f, "lo");
  expect_near(m.linear_rgb(6.f), map_linear(ColorMapKind::Plasma, 1.f), 1e-7f, "hi");
  expect_near(m.linear_rgb(0.f), map_linear(ColorMapKind::Plasma, 0.25f), 1e-7f, "0");
  expect_near(m.linear_rgb(2.f), map_linear(ColorMapKind::Plasma, 0.5f), 1e-7f, "2");
}

TEST(ColorMap, MappingBelowAndAboveColours) {
  ColorMapping m;
  m.below_srgb = Vec3f(0.f, 0.f, 1.f);
  m.above_srgb = Vec3f(1.f, 0.5f, 0.f);
  EXPECT_EQ(m.linear_rgb(-0.5f), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(m.linear_rgb(-kMax), Vec3f(0.f, 0.f, 1.f));
  expect_near(m.linear_rgb(1.5f), {1.f, 0.214041f, 0.f}, 1e-6f);
  // The ends themselves are inside.
  EXPECT_EQ(m.linear_rgb(0.f), map_linear(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(m.linear_rgb(-0.f), map_linear(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(m.linear_rgb(1.f), map_linear(ColorMapKind::Viridis, 1.f));
  // Just outside is outside.
  EXPECT_EQ(m.linear_rgb(std::nextafter(0.f, -1.f)), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(m.linear_rgb(std::nextafter(1.f, 2.f)), srgb_to_linear(Vec3f(1.f, 0.5f, 0.f)));
}

TEST(ColorMap, MappingClampsWithoutOutOfRangeColours) {
  ColorMapping m;
  m.kind = ColorMapKind::Magma;
  m.lo = 10.f;
  m.hi = 20.f;
  EXPECT_EQ(m.linear_rgb(-5.f), map_linear(ColorMapKind::Magma, 0.f));
  EXPECT_EQ(m.linear_rgb(25.f), map_linear(ColorMapKind::Magma, 1.f));
  EXPECT_EQ(m.linear_rgb(kMax), map_linear(ColorMapKind::Magma, 1.f));
}

TEST(ColorMap, MappingLogScale) {
  ColorMapping m;
  m.kind = ColorMapKind::Inferno;
  m.log_scale = true;
  m.lo = 1.f;
  m.hi = 100.f;
  expect_near(m.linear_rgb(10.f), map_linear(ColorMapKind::Inferno, 0.5f), 1e-6f, "10 in [1, 100]");
  expect_near(m.linear_rgb(1.f), map_linear(ColorMapKind::Inferno, 0.f), 1e-7f, "1");
  EXPECT_EQ(m.linear_rgb(100.f), map_linear(ColorMapKind::Inferno, 1.f));
  expect_near(m.linear_rgb(std::pow(10.f, 0.25f)), map_linear(ColorMapKind::Inferno, 0.125f), 1e-6f, "10^0.25");
  // Values <= 0 have no logarithm: below.
  EXPECT_EQ(m.linear_rgb(0.f), map_linear(ColorMapKind::Inferno, 0.f));
  EXPECT_EQ(m.linear_rgb(-3.f), map_linear(ColorMapKind::Inferno, 0.f));
  m.below_srgb = Vec3f(0.f, 1.f, 0.f);
  m.above_srgb = Vec3f(0.f, 0.f, 1.f);
  EXPECT_EQ(m.linear_rgb(0.f), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(m.linear_rgb(-0.f), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(m.linear_rgb(-kInf), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(m.linear_rgb(0.5f), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(m.linear_rgb(kDenormMin), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(m.linear_rgb(1000.f), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(m.linear_rgb(kInf), Vec3f(0.f, 0.f, 1.f));
}

TEST(ColorMap, MappingLogScaleWithNonPositiveBounds) {
  ColorMapping m;
  m.log_scale = true;
  m.lo = 0.f;  // no logarithm: the map covers kLogFallbackDecades (6) decades below hi
  m.hi = 100.f;
  expect_near(m.linear_rgb(100.f), map_linear(ColorMapKind::Viridis, 1.f), 1e-7f, "hi");
  expect_near(m.linear_rgb(1e-4f), map_linear(ColorMapKind::Viridis, 0.f), 1e-6f, "1e-4");
  expect_near(m.linear_rgb(1.f), map_linear(ColorMapKind::Viridis, 2.f / 3.f), 1e-6f, "1");
  EXPECT_EQ(m.linear_rgb(1e-5f), map_linear(ColorMapKind::Viridis, 0.f));  // below, clamped
  m.lo = -5.f;
  expect_near(m.linear_rgb(1.f), map_linear(ColorMapKind::Viridis, 2.f / 3.f), 1e-6f, "lo -5");
  // Both bounds <= 0: degenerate, every positive value in the middle, the rest below.
  m.lo = -1.f;
  m.hi = 0.f;
  EXPECT_EQ(m.linear_rgb(5.f), map_linear(ColorMapKind::Viridis, 0.5f));
  EXPECT_EQ(m.linear_rgb(kDenormMin), map_linear(ColorMapKind::Viridis, 0.5f));
  EXPECT_EQ(m.linear_rgb(-1.f), map_linear(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(m.linear_rgb(kInf), map_linear(ColorMapKind::Viridis, 1.f));
}

TEST(ColorMap, MappingConstantAttributeMapsToTheMiddle) {
  ColorMapping m;
  m.kind = ColorMapKind::Coolwarm;
  m.lo = m.hi = 3.f;
  const Vec3f middle = map_linear(ColorMapKind::Coolwarm, 0.5f);
  for (float v : {3.f, 0.f, -2.f, 1e6f, kMax, -kMax, kDenormMin}) EXPECT_EQ(m.linear_rgb(v), middle) << v;
  EXPECT_EQ(m.linear_rgb(kInf), map_linear(ColorMapKind::Coolwarm, 1.f));
  EXPECT_EQ(m.linear_rgb(-kInf), map_linear(ColorMapKind::Coolwarm, 0.f));
  m.below_srgb = Vec3f(0.f, 0.f, 0.f);
  m.above_srgb = Vec3f(1.f, 1.f, 1.f);
  EXPECT_EQ(m.linear_rgb(-2.f), middle);
  EXPECT_EQ(m.linear_rgb(kInf), Vec3f(1.f, 1.f, 1.f));
  EXPECT_EQ(m.linear_rgb(-kInf), Vec3f(0.f, 0.f, 0.f));
  // The same in log scale, and for 0 == -0.
  m.log_scale = true;
  EXPECT_EQ(m.linear_rgb(3.f), middle);
  m.log_scale = false;
  m.lo = -0.f;
  m.hi = 0.f;
  EXPECT_EQ(m.linear_rgb(0.f), middle);
  EXPECT_EQ(m.linear_rgb(42.f), middle);
}

TEST(ColorMap, MappingReversedRangeMapsReversed) {
  ColorMapping m;
  m.kind = ColorMapKind::Cividis;
  m.lo = 1.f;
  m.hi = 0.f;
  EXPECT_EQ(m.linear_rgb(1.f), map_linear(ColorMapKind::Cividis, 0.f));
  EXPECT_EQ(m.linear_rgb(0.f), map_linear(ColorMapKind::Cividis, 1.f));
  expect_near(m.linear_rgb(0.25f), map_linear(ColorMapKind::Cividis, 0.75f), 1e-7f, "0.25");
  // Beyond lo (here: greater) is below, beyond hi (smaller) is above.
  m.below_srgb = Vec3f(0.f, 0.f, 1.f);
  m.above_srgb = Vec3f(1.f, 0.f, 0.f);
  EXPECT_EQ(m.linear_rgb(2.f), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(m.linear_rgb(kInf), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(m.linear_rgb(-1.f), Vec3f(1.f, 0.f, 0.f));
  EXPECT_EQ(m.linear_rgb(-kInf), Vec3f(1.f, 0.f, 0.f));
  // Reversed log range.
  m.log_scale = true;
  m.lo = 1000.f;
  m.hi = 10.f;
  expect_near(m.linear_rgb(100.f), map_linear(ColorMapKind::Cividis, 0.5f), 1e-6f, "log 100");
  EXPECT_EQ(m.linear_rgb(0.f), Vec3f(1.f, 0.f, 0.f));  // -inf in log space: beyond hi
}

TEST(ColorMap, MappingInfinitiesAndNonFiniteBounds) {
  ColorMapping m;
  EXPECT_EQ(m.linear_rgb(kInf), map_linear(ColorMapKind::Viridis, 1.f));
  EXPECT_EQ(m.linear_rgb(-kInf), map_linear(ColorMapKind::Viridis, 0.f));
  // The widest float range: t stays finite (computed in double).
  m.lo = -kMax;
  m.hi = kMax;
  expect_near(m.linear_rgb(0.f), map_linear(ColorMapKind::Viridis, 0.5f), 1e-7f, "0 in [-max, max]");
  EXPECT_EQ(m.linear_rgb(kMax), map_linear(ColorMapKind::Viridis, 1.f));
  // The narrowest: two adjacent denormals.
  m.lo = kDenormMin;
  m.hi = 2 * kDenormMin;
  EXPECT_EQ(m.linear_rgb(kDenormMin), map_linear(ColorMapKind::Viridis, 0.f));
  EXPECT_EQ(m.linear_rgb(2 * kDenormMin), map_linear(ColorMapKind::Viridis, 1.f));
  // A bound that is not finite makes the range degenerate.
  const Vec3f middle = map_linear(ColorMapKind::Viridis, 0.5f);
  for (auto [lo, hi] : {std::pair{-kInf, 1.f}, std::pair{0.f, kInf}, std::pair{kNan, 1.f}, std::pair{0.f, kNan},
                        std::pair{kInf, kInf}}) {
    m.lo = lo;
    m.hi = hi;
    EXPECT_EQ(m.linear_rgb(0.5f), middle) << lo << " " << hi;
    EXPECT_EQ(m.linear_rgb(kInf), map_linear(ColorMapKind::Viridis, 1.f)) << lo << " " << hi;
    EXPECT_EQ(m.linear_rgb(kNan), Vec3f(1.f, 0.f, 1.f));
  }
}

// Mappings that exercise every path: ordinary, reversed, degenerate, extreme, non-finite, log.
std::vector<ColorMapping> sweep_mappings() {
  struct Range {
    float lo, hi;
  };
  const Range ranges[] = {{0.f, 1.f},     {-3.f, 5.f},   {1.f, 0.f},        {2.f, 2.f},     {-0.f, 0.f},
                          {1e-3f, 1e4f},  {1e4f, 1e-3f}, {0.f, 100.f},      {-1.f, -1e-30f}, {-kMax, kMax},
                          {kDenormMin, 3 * kDenormMin},  {1.f, std::nextafter(1.f, 2.f)},    {-kInf, 1.f},
                          {0.f, kInf},    {kNan, 1.f},   {kNan, kNan},      {1e30f, -1e30f}};
  std::vector<ColorMapping> out;
  for (ColorMapKind kind : kAllKinds)
    for (const Range& r : ranges)
      for (int variant = 0; variant < 4; ++variant) {
        ColorMapping m;
        m.kind = kind;
        m.lo = r.lo;
        m.hi = r.hi;
        m.log_scale = (variant & 1) != 0;
        if (variant & 2) {
          m.below_srgb = Vec3f(0.1f, 0.2f, 0.3f);
          m.above_srgb = Vec3f(0.9f, 0.8f, 0.7f);
          m.nan_srgb = Vec3f(0.5f, 0.5f, 0.5f);
        }
        out.push_back(m);
      }
  return out;
}

// Special floats and random ones: uniform bit patterns (every exponent, NaNs, denormals) and
// values near the common ranges.
std::vector<float> sweep_values(int random_count) {
  std::vector<float> v = {0.f,   -0.f,  1.f,        -1.f,        0.5f,        2.f,         kInf,
                          -kInf, kNan,  -kNan,      kMax,        -kMax,       kDenormMin,  -kDenormMin,
                          std::numeric_limits<float>::min(),     -std::numeric_limits<float>::min(),
                          1e-30f, 1e30f, 100.f,     1e4f,        1e-3f,       3.f,         -3.f,
                          5.f,   std::nextafter(1.f, 2.f),       std::nextafter(0.f, 1.f) * 2};
  Rng rng(12345);
  for (int i = 0; i < random_count; ++i) {
    v.push_back(std::bit_cast<float>(rng.next_u32()));
    v.push_back(-4.f + 10.f * rng.uniform_float());
    v.push_back(std::pow(10.f, -6.f + 12.f * rng.uniform_float()));
  }
  return v;
}

TEST(ColorMap, MappingAndLutOutputsAreAlwaysFinite) {
  const std::vector<float> values = sweep_values(2000);
  for (const ColorMapping& m : sweep_mappings()) {
    const ColorLut lut(m);
    for (float v : values) {
      const Vec3f c = m.linear_rgb(v);
      const Vec3f l = lut.lookup(v);
      ASSERT_TRUE(finite_unit(c)) << colormap_name(m.kind) << " [" << m.lo << ", " << m.hi << "] log "
                                  << m.log_scale << " value " << v << " -> " << c;
      ASSERT_TRUE(finite_unit(l)) << colormap_name(m.kind) << " [" << m.lo << ", " << m.hi << "] log "
                                  << m.log_scale << " value " << v << " -> lut " << l;
    }
  }
}

TEST(ColorMap, LutAgreesWithMappingWithinTheDocumentedTolerance) {
  const std::vector<float> values = sweep_values(3000);
  float worst = 0.f;
  for (const ColorMapping& m : sweep_mappings()) {
    const ColorLut lut(m);
    const auto check = [&](float v) {
      const Vec3f exact = m.linear_rgb(v);
      const Vec3f fast = lut.lookup(v);
      for (int k = 0; k < 3; ++k) {
        const float d = std::abs(exact[k] - fast[k]);
        worst = std::max(worst, d);
        ASSERT_LE(d, ColorLut::kTolerance) << colormap_name(m.kind) << " [" << m.lo << ", " << m.hi << "] log "
                                           << m.log_scale << " value " << v << ": " << exact << " vs " << fast;
      }
    };
    for (float v : values) check(v);
    // Dense through the range itself, where the quantisation shows.
    if (std::isfinite(m.lo) && std::isfinite(m.hi))
      for (int i = 0; i <= 4096; ++i) {
        const float f = static_cast<float>(i) / 4096.f;
        check(m.lo + f * (m.hi - m.lo));
        if (m.log_scale && m.lo > 0.f && m.hi > 0.f) check(m.lo * std::pow(m.hi / m.lo, f));
      }
  }
  EXPECT_GT(worst, 0.f);  // the sweep did reach the quantisation
}

TEST(ColorMap, LutIsExactAtBinCentresAndForSpecialValues) {
  ColorMapping m;
  m.kind = ColorMapKind::Magma;
  m.lo = 0.f;
  m.hi = 256.f;  // bin i covers [i, i + 1)
  m.below_srgb = Vec3f(0.f, 1.f, 0.f);
  m.above_srgb = Vec3f(0.f, 0.f, 1.f);
  const ColorLut lut(m);
  for (int i = 0; i < ColorLut::kBins; ++i) {
    const float centre = static_cast<float>(i) + 0.5f;
    EXPECT_EQ(lut.lookup(centre), m.linear_rgb(centre)) << i;
    EXPECT_EQ(lut.lookup(static_cast<float>(i)), lut.lookup(centre)) << i;  // the bin's lower edge
  }
  EXPECT_EQ(lut.lookup(256.f), lut.lookup(255.5f));  // hi is in the last bin, not above
  EXPECT_EQ(lut.lookup(kNan), m.linear_rgb(kNan));
  EXPECT_EQ(lut.lookup(-1.f), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(lut.lookup(std::nextafter(0.f, -1.f)), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(lut.lookup(-kInf), Vec3f(0.f, 1.f, 0.f));
  EXPECT_EQ(lut.lookup(std::nextafter(256.f, 300.f)), Vec3f(0.f, 0.f, 1.f));
  EXPECT_EQ(lut.lookup(kInf), Vec3f(0.f, 0.f, 1.f));
}

}  // namespace
}  // namespace vicinity
