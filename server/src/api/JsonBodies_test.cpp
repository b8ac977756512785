#include "api/JsonBodies.h"

#include <gtest/gtest.h>

#include "jobs/JobParams.h"

namespace vicinity::api {
namespace {

BakeRequestBody parse(const std::string& text) { return parse_bake_request(Json::parse(text)); }

// The field an InputError names, or "(none)".
std::string field_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.where() ? e.where()->field : "(no location)";
  }
  return "(accepted)";
}

TEST(JsonBodies, DefaultsAreTheCliDefaults) {
  const BakeRequestBody r = parse(R"({"scene": "s"})");
  EXPECT_EQ(r.scene, "s");
  EXPECT_TRUE(r.crop.empty());
  EXPECT_EQ(canonical_params(r.settings), canonical_params(BakeSettings{}));
}

TEST(JsonBodies, EveryParamReadsBackFromItsOwnJson) {
  const BakeRequestBody r = parse(R"({"scene": "s",
    "crop": {"box": {"min": [-1, -2, -3], "max": [1, 2, 0.1]}, "attribute": {"name": "t", "min": 0.5, "max": 2}},
    "params": {"resolution": 8, "samples": 36, "seed": 9007199254740992, "gamma": 2.2,
               "background": {"kind": "sky", "up": [0, 0, 2], "top": 1.5, "bottom": 0.25},
               "max_distance": 3.5, "adaptive": {"tolerance": 0.02, "min_samples": 8}, "hidden_probe": 4,
               "inside": "exact", "light": {"direction": [1, 2, 3], "intensity": 0.75}}})");
  ASSERT_TRUE(r.crop.box);
  EXPECT_EQ(r.crop.box->hi.z, 0.1);
  ASSERT_TRUE(r.crop.attribute);
  EXPECT_EQ(r.crop.attribute->name, "t");
  EXPECT_EQ(r.settings.seed, 9007199254740992ull);
  EXPECT_EQ(r.settings.gamma, 2.2f);
  EXPECT_EQ(r.settings.background.up.z, 1.0);  // normalised, as the CLI does
  ASSERT_TRUE(r.settings.light);
  EXPECT_EQ(r.settings.light->direction.y, 2.0);  // a light is kept as given
  EXPECT_EQ(r.settings.adaptive_min, 8);
  // params_json prints what parse reads: the same canonical params, and 2.2 (not 2.2000000476837158).
  const Json printed = params_json(r.settings);
  EXPECT_EQ(printed["gamma"].dump(), "2.2");
  const BakeRequestBody again = parse_bake_request(Json{{"scene", "s"}, {"params", printed}});
  EXPECT_EQ(canonical_params(again.settings), canonical_params(r.settings));
}

TEST(JsonBodies, BadValuesNameTheirField) {
  EXPECT_EQ(field_of(R"({})"), "scene");
  EXPECT_EQ(field_of(R"({"scene": 3})"), "scene");
  EXPECT_EQ(field_of(R"([1])"), "body");
  EXPECT_EQ(field_of(R"({"scene": "s", "colour": 1})"), "colour");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"resolution": 0}})"), "params.resolution");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"resolution": 4096}})"), "params.resolution");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"resolution": 16.5}})"), "params.resolution");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"samples": 0}})"), "params.samples");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"samples": "49"}})"), "params.samples");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"gamma": -1}})"), "params.gamma");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"gamma": 1e300}})"), "params.gamma");  // beyond a float
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"seed": -1}})"), "params.seed");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"seed": 9007199254740993}})"), "params.seed");  // 2^53 + 1
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"resolution": null}})"), "params.resolution");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": null})"), "params");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": null})"), "crop");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"inside": "sometimes"}})"), "params.inside");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"background": {"kind": "sky", "up": [0, 0, 0]}}})"),
            "params.background.up");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"background": {"kind": "uniform", "up": [0, 0, 1]}}})"),
            "params.background.up");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"light": {"direction": [0, 0, 0]}}})"), "params.light.direction");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"light": {"direction": [0, 1]}}})"), "params.light.direction");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"adaptive": {"tolerance": 0.1}, "samples": 9}})"),
            "params.adaptive.min_samples");
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"adaptive": {"tolerance": 0.1}, "inside": "back-faces"}})"), "params");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"box": {"min": [1, 0, 0], "max": [0, 1, 1]}}})"), "crop.box");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"box": {"min": [0, 0, 0], "max": [1, 1, "x"]}}})"), "crop.box.max[2]");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "t", "min": 2, "max": 1}}})"), "crop.attribute");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": []}}})"), "crop.attribute.labels");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": ["C", 1]}}})"), "crop.attribute.labels[1]");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": ["C,N"]}}})"), "crop.attribute.labels[0]");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": ["C"], "min": 0}}})"), "crop.attribute");
  EXPECT_EQ(field_of(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": ["C", "N"]}}})"), "(accepted)");
  // null means "none" where there is a none.
  EXPECT_EQ(field_of(R"({"scene": "s", "params": {"max_distance": null, "adaptive": null, "light": null}})"), "(accepted)");
}

TEST(JsonBodies, JobsShowRatesAndTimes) {
  Job job;
  job.id = "00000000000000ab";
  job.scene = "s";
  job.crop = "all";
  job.params = canonical_params(BakeSettings{});
  job.state = JobState::running;
  job.progress = 0.25;
  job.rays = 4000000;
  job.created_ms = 1797201696123;  // 2026-12-13T22:41:36.123Z
  job.started_ms = job.created_ms;
  const Json j = job_json(job, job.created_ms + 2000);
  EXPECT_EQ(j["created"], "2026-12-13T22:41:36.123Z");
  EXPECT_DOUBLE_EQ(j["rays_per_second"].get<double>(), 2e6);
  EXPECT_DOUBLE_EQ(j["eta_s"].get<double>(), 6.0);  // 2 s for a quarter: 6 s left
  EXPECT_TRUE(j["finished"].is_null());
  EXPECT_FALSE(j.contains("result_url"));
  EXPECT_EQ(j["params"]["samples"], 49);
}

}  // namespace
}  // namespace vicinity::api

namespace vicinity::api {
namespace {

TEST(JsonBodies, CropByLabelsOfACategoricalAttribute) {
  const BakeRequestBody r = parse_bake_request(Json::parse(R"({"scene": "s", "crop": {"attribute": {"name": "element", "labels": ["C", "N"]}}})"));
  ASSERT_TRUE(r.crop.attribute.has_value());
  EXPECT_EQ(r.crop.attribute->name, "element");
  EXPECT_EQ(r.crop.attribute->labels, (std::vector<std::string>{"C", "N"}));
}

}  // namespace
}  // namespace vicinity::api
