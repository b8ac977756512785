// Tests of scene series (scene/Series.h and its parts: StepScanner, SeriesFiles, SeriesIndex,
// SeriesGenerator): a generated series listed and loaded step by step, equal to each step's own
// file; the index kept, reused and invalidated; follow; and every bad-input rule.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <vector>

#include "base/InputError.h"
#include "scene/Generators.h"
#include "scene/Loader.h"
#include "scene/Series.h"
#include "scene/SeriesGenerator.h"
#include "scene/StepScanner.h"
#include "scene/TestFiles.h"

namespace vicinity {
namespace {

namespace fs = std::filesystem;
using testing::expect_input_error;

// A fresh directory of its own under the tests' temp directory.
fs::path fresh_dir(const std::string& name) {
  static int counter = 0;
  const fs::path dir = testing::temp_dir() / ("series-" + std::to_string(counter++) + "-" + name);
  fs::create_directories(dir);
  return dir;
}

Scene small_base() {
  GeneratorParams params;
  params.count = 400;
  return generate(GeneratorKind::Cylinder, params);
}

// Bit for bit: positions, radii, attributes.
void expect_same_scene(const Scene& a, const Scene& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.origin().x, b.origin().x);
  EXPECT_EQ(a.origin().y, b.origin().y);
  EXPECT_EQ(a.origin().z, b.origin().z);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x()[i], b.x()[i]) << i;
    ASSERT_EQ(a.y()[i], b.y()[i]) << i;
    ASSERT_EQ(a.z()[i], b.z()[i]) << i;
    ASSERT_EQ(a.radius(i), b.radius(i)) << i;
  }
  ASSERT_EQ(a.attributes().size(), b.attributes().size());
  for (std::size_t k = 0; k < a.attributes().size(); ++k) {
    EXPECT_EQ(a.attributes()[k].name, b.attributes()[k].name);
    EXPECT_EQ(a.attributes()[k].values, b.attributes()[k].values);
  }
}

SeriesOptions in_memory() {
  SeriesOptions o;
  o.keep_index = false;
  return o;
}

SeriesOptions kept_in(const fs::path& state) {
  SeriesOptions o;
  o.state_dir = state;
  return o;
}

std::string block(std::int64_t timestep, const std::string& columns, const std::vector<std::string>& rows) {
  std::string out = "ITEM: TIMESTEP\n" + std::to_string(timestep) + "\nITEM: NUMBER OF ATOMS\n" + std::to_string(rows.size()) +
                    "\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\nITEM: ATOMS " + columns + "\n";
  for (const std::string& r : rows) out += r + "\n";
  return out;
}

void write_file(const fs::path& path, const std::string& content, std::ios::openmode mode = std::ios::trunc) {
  std::ofstream(path, std::ios::binary | std::ios::out | mode) << content;
}

TEST(Series, GeneratedDumpListsItsStepsAndEachStepEqualsItsOwnFile) {
  const fs::path dir = fresh_dir("round-trip");
  const Scene base = small_base();
  write_series(base, 5, (dir / "run.lammpstrj").string());
  fs::create_directories(dir / "frames");
  const std::vector<std::string> numbered = write_series(base, 5, (dir / "frames" / "frame_*.lammpstrj").string());
  ASSERT_EQ(numbered.size(), 5u);
  EXPECT_EQ(fs::path(numbered[3]).filename(), "frame_300.lammpstrj");

  const SceneSeries dump((dir / "run.lammpstrj").string(), in_memory());
  ASSERT_EQ(dump.size(), 5u);
  EXPECT_TRUE(dump.has_many_steps_in_one_file());
  EXPECT_TRUE(dump.problems().empty());
  for (std::size_t k = 0; k < 5; ++k) {
    const StepInfo step = dump.step(k);
    EXPECT_EQ(step.timestep, static_cast<std::int64_t>(k) * 100);
    EXPECT_EQ(step.count, base.size());
  }
  EXPECT_EQ(dump.find_timestep(300), 3u);
  EXPECT_FALSE(dump.find_timestep(301));

  const SceneSeries pattern((dir / "frames" / "frame_*.lammpstrj").string(), in_memory());
  const SceneSeries directory((dir / "frames").string(), in_memory());
  ASSERT_EQ(pattern.size(), 5u);
  ASSERT_EQ(directory.size(), 5u);
  EXPECT_FALSE(pattern.has_many_steps_in_one_file());
  for (std::size_t k = 0; k < 5; ++k) {
    const LoadedStep a = dump.load_step(k);
    const Scene single = load_scene(numbered[k]);
    expect_same_scene(a.scene, single);
    expect_same_scene(pattern.load_step(k).scene, single);
    expect_same_scene(directory.load_step(k).scene, single);
    EXPECT_EQ(pattern.step(k).timestep, static_cast<std::int64_t>(k) * 100);  // from the file's own ITEM: TIMESTEP
    // Ids are the dump's id column, 1-based.
    ASSERT_EQ(a.ids.size(), base.size());
    EXPECT_EQ(a.ids.front(), 1);
    EXPECT_EQ(a.ids.back(), static_cast<std::int64_t>(base.size()));
  }
  // The flow moves particles: step 4 is not step 0, and it is the generator's own step 4.
  const Scene s4 = dump.load_step(4).scene;
  const Scene expected = flow_step(base, 4);
  double moved = 0;
  for (std::size_t i = 0; i < s4.size(); ++i) {
    moved += length(s4.position(i) - base.position(i));
    EXPECT_NEAR(s4.position(i).x, expected.position(i).x, 1e-6);
    EXPECT_NEAR(s4.position(i).z, expected.position(i).z, 1e-6);
  }
  EXPECT_GT(moved / static_cast<double>(s4.size()), 0.01);  // cylinder of unit size: ~5 degrees of swirl
}

TEST(Series, NumberedPlyFilesSortNaturallyAndTakeTheTimestepFromTheName) {
  const fs::path dir = fresh_dir("ply");
  const Scene base = small_base();
  // %d without padding: frame_0, frame_100, ..., frame_1100 only sort right numerically.
  const auto names = write_series(base, 12, (dir / "frame_%d.ply").string());
  const SceneSeries series((dir / "frame_*.ply").string(), in_memory());
  ASSERT_EQ(series.size(), 12u);
  for (std::size_t k = 0; k < 12; ++k) {
    EXPECT_EQ(series.file_of(series.step(k)), names[k]);
    EXPECT_EQ(series.step(k).timestep, static_cast<std::int64_t>(k) * 100);
    EXPECT_EQ(series.step(k).count, base.size());  // from the PLY header
  }
  expect_same_scene(series.load_step(11).scene, load_scene(names[11]));
  EXPECT_TRUE(series.load_step(0).ids.empty());  // a PLY without an id column: row order
}

TEST(Series, NaturalOrderAndNumbersInNames) {
  EXPECT_TRUE(natural_less("frame_9.ply", "frame_10.ply"));
  EXPECT_FALSE(natural_less("frame_10.ply", "frame_9.ply"));
  EXPECT_TRUE(natural_less("frame_009.ply", "frame_10.ply"));
  EXPECT_TRUE(natural_less("a2b3", "a2b10"));
  EXPECT_EQ(number_in_name("run/frame_0012.ply"), 12);
  EXPECT_EQ(number_in_name("dump.1000"), 1000);
  EXPECT_FALSE(number_in_name("frames.ply"));
}

TEST(Series, SingleStepFileIsASeriesOfOneAndKeepsNoIndex) {
  const fs::path dir = fresh_dir("single");
  write_file(dir / "one.lammpstrj", block(7, "id x y z", {"1 1 1 1", "2 2 2 2"}));
  const SceneSeries series((dir / "one.lammpstrj").string(), kept_in(dir / "state"));
  ASSERT_EQ(series.size(), 1u);
  EXPECT_EQ(series.step(0).timestep, 7);
  EXPECT_TRUE(series.open_report().index_path.empty());
  EXPECT_FALSE(fs::exists(dir / "state"));
}

TEST(Series, IndexIsKeptReusedAndInvalidatedWhenTheFileChanges) {
  const fs::path dir = fresh_dir("index");
  const fs::path dump = dir / "run.lammpstrj";
  write_series(small_base(), 3, dump.string());
  {
    const SceneSeries first(dump.string());  // the CLI's place: beside the file
    EXPECT_FALSE(first.open_report().from_index);
    EXPECT_EQ(first.open_report().index_path, (dir / ".run.lammpstrj.vicinity-index").string());
  }
  ASSERT_TRUE(fs::exists(dir / ".run.lammpstrj.vicinity-index"));
  {
    const SceneSeries second(dump.string());
    EXPECT_TRUE(second.open_report().from_index);
    EXPECT_EQ(second.size(), 3u);
    EXPECT_EQ(second.step(2).timestep, 200);
  }
  // A rewrite with other steps: the stale index must not be believed.
  write_file(dump, block(5, "id x y z", {"1 1 1 1"}) + block(6, "id x y z", {"1 2 2 2"}));
  const SceneSeries third(dump.string());
  EXPECT_FALSE(third.open_report().from_index);
  EXPECT_NE(third.open_report().note.find("stale"), std::string::npos) << third.open_report().note;
  ASSERT_EQ(third.size(), 2u);
  EXPECT_EQ(third.step(1).timestep, 6);
  EXPECT_NEAR(third.load_step(1).scene.position(0).x, 2.0, 1e-6);
}

TEST(Series, IndexGoesToTheStateDirectoryWhenGivenOne) {
  const fs::path dir = fresh_dir("state");
  write_series(small_base(), 2, (dir / "run.lammpstrj").string());
  const SceneSeries series((dir / "run.lammpstrj").string(), kept_in(dir / "state"));
  EXPECT_EQ(fs::path(series.open_report().index_path).parent_path(), dir / "state" / "series-index");
  EXPECT_FALSE(fs::exists(dir / ".run.lammpstrj.vicinity-index"));
  EXPECT_TRUE(SceneSeries((dir / "run.lammpstrj").string(), kept_in(dir / "state")).open_report().from_index);
}

TEST(Series, IndexLocationsBesideThenInTheCacheOrInTheStateDirectory) {
  const fs::path dir = fresh_dir("locations");
  const char* saved = std::getenv("XDG_CACHE_HOME");
  const std::string restore = saved ? saved : "";
  ::setenv("XDG_CACHE_HOME", (dir / "cache").c_str(), 1);
  const auto beside = index_locations((dir / "run.lammpstrj").string(), {});
  const auto pattern = index_locations((dir / "frame_*.ply").string(), {});
  const auto directory = index_locations(dir.string(), {});
  const auto state = index_locations((dir / "run.lammpstrj").string(), dir / "state");
  if (saved) ::setenv("XDG_CACHE_HOME", restore.c_str(), 1);
  else ::unsetenv("XDG_CACHE_HOME");
  ASSERT_EQ(beside.size(), 2u);
  EXPECT_EQ(beside[0], dir / ".run.lammpstrj.vicinity-index");
  // Where the source's directory is not writable: the user's cache, named by the absolute path's hash.
  EXPECT_EQ(beside[1].parent_path(), dir / "cache" / "vicinity");
  EXPECT_TRUE(beside[1].filename().string().ends_with("-run.lammpstrj.vicinity-index")) << beside[1];
  EXPECT_EQ(pattern[0], dir / ".frame_@.ply.vicinity-index");
  EXPECT_EQ(directory[0], dir / ".vicinity-index");
  ASSERT_EQ(state.size(), 1u);
  EXPECT_EQ(state[0].parent_path(), dir / "state" / "series-index");
  EXPECT_EQ(state[0].filename(), beside[1].filename());
}

TEST(Series, IndexRoundTripsThroughItsText) {
  SeriesIndex index;
  index.kind = SeriesIndex::Kind::Files;
  index.format = Format::Xyz;
  index.source = "run/frame *.xyz";
  index.files = {{"run/frame 1.xyz", {10, 123456789012345, 7}}, {"run/frame 2.xyz", {11, 2, 8}}};
  index.columns = "species:S:1:pos:R:3";
  index.steps = {{0, 0, 1, 5, 100, 0.5}, {1, 0, 1, std::nullopt, std::nullopt, std::nullopt}};
  index.problems = {"run/frame 3.xyz:4: broken\twith a tab"};
  const std::optional<SeriesIndex> back = parse_index(serialize_index(index));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->source, index.source);
  ASSERT_EQ(back->files.size(), 2u);
  EXPECT_EQ(back->files[0].stamp, index.files[0].stamp);
  EXPECT_EQ(back->files[1].path, "run/frame 2.xyz");
  ASSERT_EQ(back->steps.size(), 2u);
  EXPECT_EQ(back->steps[0].time, 0.5);
  EXPECT_EQ(back->steps[0].count, 5u);
  EXPECT_FALSE(back->steps[1].count);
  EXPECT_EQ(back->problems.front(), "run/frame 3.xyz:4: broken with a tab");
  const std::string text = serialize_index(index);
  EXPECT_FALSE(parse_index(text.substr(0, text.size() - 5)));  // cut short: not an index
  EXPECT_FALSE(parse_index("vicinity-series-index\t0\n"));     // another version
}

TEST(Series, FollowPicksUpAppendedStepsAndWaitsForAHalfWrittenOne) {
  const fs::path dir = fresh_dir("follow");
  const fs::path dump = dir / "growing.lammpstrj";
  const Scene base = small_base();
  write_series(base, 2, dump.string());
  SceneSeries series(dump.string(), kept_in(dir / "state"));
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series.refresh().added, 0u);  // nothing changed

  std::string third;
  append_dump_block(flow_step(base, 2), 200, third);
  write_file(dump, third.substr(0, third.size() / 2), std::ios::app);  // the simulation is writing step 2
  RefreshResult r = series.refresh();
  EXPECT_EQ(r.added, 0u);
  EXPECT_FALSE(r.reindexed);
  EXPECT_EQ(series.size(), 2u);
  ASSERT_EQ(series.problems().size(), 1u);
  EXPECT_NE(series.problems()[0].find("the file ends inside the step that begins at line"), std::string::npos) << series.problems()[0];

  write_file(dump, third.substr(third.size() / 2), std::ios::app);
  r = series.refresh();
  EXPECT_EQ(r.added, 1u);
  EXPECT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(series.size(), 3u);
  EXPECT_TRUE(series.problems().empty());
  EXPECT_EQ(series.step(2).timestep, 200);
  expect_same_scene(series.load_step(2).scene, SceneSeries(dump.string(), in_memory()).load_step(2).scene);
  // The index on disk followed too.
  EXPECT_TRUE(SceneSeries(dump.string(), kept_in(dir / "state")).open_report().from_index);
}

TEST(Series, FollowReportsAShrunkOrReplacedFileAndIndexesItAgain) {
  const fs::path dir = fresh_dir("shrink");
  const fs::path dump = dir / "run.lammpstrj";
  write_series(small_base(), 3, dump.string());
  SceneSeries series(dump.string(), in_memory());
  ASSERT_EQ(series.size(), 3u);
  fs::resize_file(dump, fs::file_size(dump) / 2);
  RefreshResult r = series.refresh();
  EXPECT_TRUE(r.reindexed);
  EXPECT_NE(r.error.find("run.lammpstrj: the file shrank from"), std::string::npos) << r.error;
  EXPECT_EQ(series.size(), 1u);  // 1.5 steps left: the complete one

  // Replaced: a new file renamed over the old name.
  write_file(dir / "new.lammpstrj", block(9, "id x y z radius height radial", {"1 0 0 0 0.1 0 0"}) +
                                        block(10, "id x y z radius height radial", {"1 0 0 0 0.1 0 0"}));
  fs::rename(dir / "new.lammpstrj", dump);
  r = series.refresh();
  EXPECT_TRUE(r.reindexed);
  EXPECT_NE(r.error.find("replaced"), std::string::npos) << r.error;
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series.step(0).timestep, 9);
}

TEST(Series, FollowPicksUpNewFilesOfANumberedSeries) {
  const fs::path dir = fresh_dir("follow-files");
  const Scene base = small_base();
  const auto names = write_series(base, 4, (dir / "frame_%d.lammpstrj").string());
  fs::rename(names[3], dir / "later");
  SceneSeries series((dir / "frame_*.lammpstrj").string(), in_memory());
  ASSERT_EQ(series.size(), 3u);
  fs::rename(dir / "later", names[3]);
  const RefreshResult r = series.refresh();
  EXPECT_EQ(r.added, 1u);
  EXPECT_FALSE(r.reindexed);
  EXPECT_EQ(series.step(3).timestep, 300);
  fs::remove(names[0]);
  EXPECT_TRUE(series.refresh().reindexed);
  EXPECT_EQ(series.size(), 3u);
}

TEST(Series, TruncatedLastStepLeavesTheCompleteStepsAndNamesItsLine) {
  const fs::path dir = fresh_dir("truncated");
  const std::string cols = "id x y z";
  // Two complete blocks of 9 + 2 lines each, then one (from line 23) that declares 3 atoms and
  // has 1, on line 32.
  std::string text = block(0, cols, {"1 0 0 0", "2 1 1 1"}) + block(1, cols, {"1 0 0 1", "2 1 1 2"});
  text += block(2, cols, {"1 0 0 2", "2 1 1 3", "3 2 2 2"});
  text = text.substr(0, text.rfind("2 1 1 3"));
  write_file(dir / "cut.lammpstrj", text);
  const SceneSeries series((dir / "cut.lammpstrj").string(), in_memory());
  ASSERT_EQ(series.size(), 2u);
  ASSERT_EQ(series.problems().size(), 1u);
  EXPECT_EQ(series.problems()[0], (dir / "cut.lammpstrj").string() +
                                      ":32: the file ends inside the step that begins at line 23 (timestep 2): 1 of its 3 atoms; "
                                      "the steps before it are complete");
  EXPECT_NEAR(series.load_step(1).scene.position(1).z, 2.0, 1e-6);
}

TEST(Series, StepsWithOtherColumnsAreLeftOutAndNamed) {
  const fs::path dir = fresh_dir("columns");
  write_file(dir / "cols.lammpstrj", block(0, "id x y z", {"1 0 0 0"}) + block(1, "id x y z vx", {"1 0 0 0 5"}) +
                                         block(2, "id x y z", {"1 1 1 1"}));
  const SceneSeries series((dir / "cols.lammpstrj").string(), in_memory());
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series.step(1).timestep, 2);
  ASSERT_EQ(series.problems().size(), 1u);
  EXPECT_EQ(series.problems()[0], (dir / "cols.lammpstrj").string() +
                                      ":11: the step of timestep 1 has the columns 'id x y z vx' but the series' first step has "
                                      "'id x y z': left out of the series");
}

TEST(Series, TimestepsOutOfOrderAreAWarningAndKeepFileOrder) {
  const fs::path dir = fresh_dir("order");
  write_file(dir / "order.lammpstrj", block(0, "id x y z", {"1 0 0 0"}) + block(200, "id x y z", {"1 0 0 0"}) +
                                          block(100, "id x y z", {"1 0 0 0"}));
  const SceneSeries series((dir / "order.lammpstrj").string(), in_memory());
  ASSERT_EQ(series.size(), 3u);
  EXPECT_EQ(series.step(2).timestep, 100);
  ASSERT_EQ(series.problems().size(), 1u);
  EXPECT_NE(series.problems()[0].find("order.lammpstrj:21: warning: timestep 100 follows 200"), std::string::npos)
      << series.problems()[0];
}

TEST(Series, DuplicateIdsWithinAStepNameTheIdAndTheStep) {
  const fs::path dir = fresh_dir("dup-ids");
  write_file(dir / "dup.lammpstrj", block(0, "id x y z", {"1 0 0 0", "2 1 1 1"}) +
                                        block(5, "id x y z", {"1 0 0 0", "7 1 1 1", "7 2 2 2"}));
  const SceneSeries series((dir / "dup.lammpstrj").string(), in_memory());
  EXPECT_EQ(series.load_step(0).ids, (std::vector<std::int64_t>{1, 2}));
  expect_input_error([&] { (void)series.load_step(1); },
                     {"dup.lammpstrj:12: step 1 (timestep 5): id 7 appears twice (particles 1 and 2"});
  // Sparse ids (a range far beyond the count) are checked by sorting: the same message.
  write_file(dir / "sparse.lammpstrj", block(0, "id x y z", {"5 0 0 0", "9000000 1 1 1", "5 2 2 2"}));
  expect_input_error([&] { (void)SceneSeries((dir / "sparse.lammpstrj").string(), in_memory()).load_step(0); },
                     {"sparse.lammpstrj:1: step 0 (timestep 0): id 5 appears twice (particles 0 and 2"});
  // Counts may change between steps, and ids match particles across them.
  EXPECT_EQ(series.step(0).count, 2u);
  EXPECT_EQ(series.step(1).count, 3u);
}

TEST(Series, FilesInMixedFormatsAreAnError) {
  const fs::path dir = fresh_dir("mixed");
  const Scene base = small_base();
  write_series(base, 1, (dir / "frame_%d.ply").string());
  write_series(base, 1, (dir / "step_%d.csv").string());
  expect_input_error([&] { SceneSeries((dir).string(), in_memory()); },
                     {"step_0.csv: csv, but ", "frame_0.ply (the series' first file) is ply: every file of a series must have the same format"});
}

TEST(Series, MultiFrameXyzWithTimesAndStepNumbers) {
  const fs::path dir = fresh_dir("xyz");
  write_file(dir / "traj.xyz",
             "2\nProperties=species:S:1:pos:R:3 Time=0.5 timestep=10\nC 0 0 0\nC 1 0 0\n"
             "3\nProperties=species:S:1:pos:R:3 Time=1.0 timestep=20\nC 0 0 1\nC 1 0 1\nO 2 0 1\n"
             "2\nProperties=species:S:1:pos:R:3 Time=1.5 timestep=30\nC 0 0 2\n");
  const SceneSeries series((dir / "traj.xyz").string(), in_memory());
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series.step(1).timestep, 20);
  EXPECT_EQ(series.step(1).time, 1.0);
  EXPECT_EQ(series.step(1).line, 5u);
  const LoadedStep second = series.load_step(1);
  ASSERT_EQ(second.scene.size(), 3u);
  EXPECT_NEAR(second.scene.position(2).x, 2.0, 1e-6);
  EXPECT_NEAR(second.scene.position(2).z, 1.0, 1e-6);
  ASSERT_EQ(series.problems().size(), 1u);
  EXPECT_NE(series.problems()[0].find("traj.xyz:12: the file ends inside the frame that begins at line 10: 1 of its 2 atoms"),
            std::string::npos)
      << series.problems()[0];
}

TEST(Series, StepsLoadConcurrently) {
  const fs::path dir = fresh_dir("threads");
  const Scene base = small_base();
  write_series(base, 6, (dir / "run.lammpstrj").string());
  const SceneSeries series((dir / "run.lammpstrj").string(), in_memory());
  std::vector<Scene> one_by_one;
  for (std::size_t k = 0; k < 6; ++k) one_by_one.push_back(series.load_step(k).scene);
  std::vector<std::future<LoadedStep>> loads;
  for (std::size_t k = 0; k < 6; ++k) loads.push_back(std::async(std::launch::async, [&, k] { return series.load_step(k); }));
  for (std::size_t k = 0; k < 6; ++k) {
    const LoadedStep step = loads[k].get();
    EXPECT_EQ(step.index, k);
    EXPECT_EQ(step.info.timestep, static_cast<std::int64_t>(k) * 100);
    expect_same_scene(step.scene, one_by_one[k]);
  }
}

}  // namespace
}  // namespace vicinity
