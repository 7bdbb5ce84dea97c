// bench_test.cpp — the bench's pure parts: CSV fields, statistics, Pareto front, flag lists, names, curves, targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "app/bench/bench.h"
#include "app/bench/refs.h"
#include "app/bench/report.h"
#include "renderer/core/result.h"
#include "shading_params.h"

namespace diffenv {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

TEST(Bench, CsvEscapeQuotesOnlyWhenNeeded) {
  const std::pair<std::string, std::string> cases[] = {
      {"plain", "plain"},
      {"", ""},
      {"llvmpipe (LLVM 15.0.6, 256 bits)", "\"llvmpipe (LLVM 15.0.6, 256 bits)\""},
      {"say \"hi\"", "\"say \"\"hi\"\"\""},
      {"two\nlines", "\"two\nlines\""},
      {" padded", "\" padded\""}};
  for (const auto& [in, out] : cases) EXPECT_EQ(csvEscape(in), out) << in;
}

TEST(Bench, CsvSplitUndoesEscape) {
  std::vector<std::string> fields = {"a", "b,c", "say \"hi\"", "", " x ", "multi\nline"};
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i) line += ',';
    line += csvEscape(fields[i]);
  }
  EXPECT_EQ(csvSplit(line), fields);
}

TEST(Bench, MedianAndPercentiles) {
  EXPECT_EQ(medianOf({}), 0.0);
  EXPECT_EQ(medianOf({5.0}), 5.0);
  EXPECT_EQ(medianOf({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(medianOf({4.0, 1.0, 3.0, 2.0}), 2.5);
  std::vector<double> v = {10, 20, 30, 40, 50};
  EXPECT_DOUBLE_EQ(percentileOf(v, 0), 10);
  EXPECT_DOUBLE_EQ(percentileOf(v, 100), 50);
  EXPECT_DOUBLE_EQ(percentileOf(v, 10), 14);
  EXPECT_DOUBLE_EQ(percentileOf(v, 90), 46);
  EXPECT_DOUBLE_EQ(percentileOf(v, 250), 50);  // clamped
}

TEST(Bench, ParetoFrontKeepsUndominatedPoints) {
  // (time, error): lower is better in both.
  std::vector<std::pair<double, double>> pts = {{1, 10}, {2, 5}, {3, 6}, {4, 1}, {2, 5}, {5, 1}};
  std::vector<size_t> front = paretoFront(pts);
  EXPECT_EQ(front, (std::vector<size_t>{0, 1, 3, 4}));  // 2 is beaten by 1; 5 by 3; equal points both stay
  EXPECT_TRUE(paretoFront({}).empty());
}

// Parses `bench ARGS` with the bench's own flags; "" on success, else CLI11's message.
std::string parseBench(BenchOptions& o, std::vector<std::string> args) {
  CLI::App app;
  addBenchCommand(app, o);
  args.insert(args.begin(), {"diffenv", "bench", "-o", "out"});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) { return e.what(); }
  return {};
}

TEST(Bench, SppListIsSplitAndChecked) {
  BenchOptions o;
  EXPECT_EQ(parseBench(o, {"--spp", "16,1,4,4"}), "");
  EXPECT_EQ(sortedUnique(o.spp), (std::vector<uint32_t>{1, 4, 16}));
  for (const char* bad : {"", "0", "x", "-4", "2.5", "65537", "99999999999"}) {
    BenchOptions b;
    std::string error = parseBench(b, {"--spp", bad});
    EXPECT_EQ(error.rfind("--spp: ", 0), 0u) << "'" << bad << "': " << error;
  }
}

TEST(Bench, MethodAndSceneListsAreChecked) {
  BenchOptions o;
  EXPECT_EQ(parseBench(o, {"--methods", "prefiltered,Paper", "--scenes", "fig6,sphere-checker,fig6"}), "");
  EXPECT_EQ(methodIds(o.methods), (std::vector<uint32_t>{DE_METHOD_PAPER, DE_METHOD_PREFILTERED}));
  EXPECT_EQ(firstOccurrences(o.scenes), (std::vector<std::string>{"fig6", "sphere-checker"}));
  BenchOptions b;
  EXPECT_EQ(parseBench(b, {"--methods", "paper,fast"}).rfind("--methods: ", 0), 0u);
  EXPECT_EQ(parseBench(b, {"--scenes", "teapot"}).rfind("--scenes: ", 0), 0u);
  EXPECT_EQ(parseBench(b, {"--frames", "10001"}).rfind("--frames: ", 0), 0u);
}

TEST(Bench, EnvironmentNames) {
  EXPECT_EQ(envShortName("builtin"), "builtin");
  EXPECT_EQ(envShortName(""), "builtin");
  EXPECT_EQ(envShortName("/data/hdri/courtyard.hdr"), "courtyard");
  EXPECT_EQ(envShortName("/x/My Sky,2.EXR"), "my-sky-2");
  EXPECT_EQ(envShortName("/x/.hdr"), "-hdr");
  EXPECT_EQ(uniqueNames({"builtin", "courtyard", "courtyard", "studio", "courtyard"}),
            (std::vector<std::string>{"builtin", "courtyard", "courtyard-2", "studio", "courtyard-3"}));
}

TEST(Bench, FramesWithinBudget) {
  EXPECT_EQ(framesWithin(1000, 30, 4096), 33u);
  EXPECT_EQ(framesWithin(1000, 2000, 4096), 1u);  // always at least one frame
  EXPECT_EQ(framesWithin(8000, 0.1, 4096), 4096u);
  EXPECT_EQ(framesWithin(1000, 0, 64), 64u);
}

TEST(Bench, ErrorOverCoverage) {
  // Half the pixels are background (exactly equal): the model's MSE is twice the frame's, 3.01 dB worse.
  EXPECT_NEAR(psnrOverCoverage(40.0, 0.5), 40.0 - 10.0 * std::log10(2.0), 1e-12);
  EXPECT_NEAR(rmseOverCoverage(0.1, 0.25), 0.2, 1e-12);
  EXPECT_EQ(psnrOverCoverage(kInf, 0.3), kInf);
  EXPECT_DOUBLE_EQ(psnrOverCoverage(30.0, 1.0), 30.0);
}

TEST(Bench, TimeToReachInterpolatesInLogTime) {
  std::vector<AccumPoint> c = {{10, 20}, {1000, 30}, {2000, 33}};
  EXPECT_DOUBLE_EQ(timeToReach(c, 15), 10);    // already there after one frame
  EXPECT_NEAR(timeToReach(c, 25), 100, 1e-9);  // halfway in dB = geometric mean of times
  EXPECT_NEAR(timeToReach(c, 33), 2000, 1e-9);
  EXPECT_EQ(timeToReach(c, 40), kInf);
  EXPECT_EQ(timeToReach({}, 10), kInf);
  // Not monotone: the first crossing counts.
  EXPECT_NEAR(timeToReach({{10, 20}, {100, 31}, {1000, 29}, {2000, 35}}, 30), 10.0 * std::pow(10.0, 10.0 / 11.0), 1e-9);
}

BenchRow row(const std::string& method, uint32_t spp, double ms, std::vector<double> psnr, uint32_t w = 1280,
             uint32_t h = 720) {
  BenchRow r;
  r.scene = "sphere-checker";
  r.env = "builtin";
  r.method = method;
  r.spp = spp;
  r.width = w;
  r.height = h;
  r.medianMs = ms;
  r.frames[0] = 1;
  for (int k = 1; k < kCheckpoints; ++k) r.frames[k] = framesWithin(kCheckpointMs[k], ms, 4096);
  for (int k = 0; k < kCheckpoints; ++k) r.psnr[k] = psnr[k];
  return r;
}

BenchInfo info() {
  BenchInfo i;
  i.scenes = {{"sphere-checker", ""}};
  i.envs = {{"builtin", "", 1024, 512}};
  return i;
}

TEST(Bench, TargetsFromRows) {
  std::vector<BenchRow> rows = {
      row("paper", 1, 40, {10, 20, 23, 26, 29}),  // 25 frames per second
      row("paper", 16, 100, {22, 30, 33, 36, 39}),
      row("stratified", 4, 25, {20, 35, 41, 46, 50}),  // 40 fps, 41 dB after 2 s
      row("stratified", 64, 200, {30, 40, 44, 48, 52}),
      row("prefiltered", 1, 10, {46, 46, 46, 46, 46}),
      row("paper", 1, 10, {10, 20, 23, 26, 29}, 640, 360),  // other size: ignored
  };
  rows[4].buildMs = 800;
  TargetReport t = evaluateTargets(rows, info(), {30, 40, 60});
  EXPECT_TRUE(t.havePrefiltered);
  EXPECT_DOUBLE_EQ(t.preFps, 100);
  EXPECT_DOUBLE_EQ(t.prePsnr, 46);
  EXPECT_DOUBLE_EQ(t.preBuildMs, 800);
  EXPECT_EQ(t.otfMethod, "stratified");
  EXPECT_EQ(t.otfSpp, 4u);
  EXPECT_DOUBLE_EQ(t.otfFps, 40);
  EXPECT_DOUBLE_EQ(t.otfPsnr2s, 41);
  ASSERT_EQ(t.equalError.size(), 3u);
  // 30 dB: paper 16 spp after 1 s (10 frames x 100 ms); stratified 64 spp with its first frame (200 ms), sooner
  // than stratified 4 spp (between 25 ms at 20 dB and 1000 ms at 35 dB: 25 x 40^(2/3) = 292 ms).
  EXPECT_NEAR(timeToReachPsnr(rows, "sphere-checker", "builtin", "stratified", 1280, 720, 30), 200, 1e-9);
  rows[3].psnr[0] = 20;  // without that first frame, 4 spp wins
  EXPECT_NEAR(timeToReachPsnr(rows, "sphere-checker", "builtin", "stratified", 1280, 720, 30),
              25.0 * std::pow(40.0, 2.0 / 3.0), 1e-6);
  rows[3].psnr[0] = 30;
  const EqualErrorLevel& e30 = t.equalError[0];
  EXPECT_EQ(e30.best, "stratified");
  EXPECT_NEAR(e30.paperMs, 1000, 1e-9);
  EXPECT_NEAR(e30.bestMs, 200, 1e-9);
  EXPECT_NEAR(e30.ratio, 5.0, 1e-12);
  // 40 dB: paper never, stratified 64 spp at 1 s (5 frames x 200 ms), 4 spp at 2 s - 1 s interpolated.
  EXPECT_EQ(t.equalError[1].paperMs, kInf);
  EXPECT_EQ(t.equalError[1].ratio, kInf);
  // 60 dB: nobody.
  EXPECT_TRUE(t.equalError[2].best.empty());
  EXPECT_EQ(t.equalError[2].ratio, 0.0);
}

TEST(Bench, CsvRowsHaveEveryColumn) {
  BenchInfo i = info();
  i.machine = "host / CPU, with comma";
  i.device = "llvmpipe (LLVM 15.0.6, 256 bits)";
  i.driver = "llvmpipe";
  i.version = "diffenv 0.1.0";
  i.mode = "quick";
  i.threads = 2;
  BenchRow r = row("paper", 4, 12.5, {20, 25, 27, 29, kInf});
  r.timestamp = "2024-01-01T00:00:00Z";
  size_t columns = csvSplit(csvHeader()).size();
  std::vector<std::string> f = csvSplit(csvLine(r, i));
  ASSERT_EQ(f.size(), columns);
  for (size_t k = 0; k < f.size(); ++k) EXPECT_FALSE(f[k].empty()) << "column " << k;
  EXPECT_EQ(f[1], i.machine);
  EXPECT_EQ(f[2], i.device);
  EXPECT_EQ(f.back(), "inf");
  std::vector<std::string> header = csvSplit(csvHeader());
  for (const char* need :
       {"timestamp", "machine",  "device",    "driver",       "threads",   "scene",  "env",     "method",
        "spp",       "width",    "height",    "frames_timed", "median_ms", "p10_ms", "p90_ms",  "fps",
        "memory_mb", "build_ms", "ref_width", "ref_height",   "rmse",      "psnr",   "psnr_1s", "psnr_2s"})
    EXPECT_NE(std::find(header.begin(), header.end(), need), header.end()) << need;
}

TEST(Bench, ReportAndSummaryMentionTheTargets) {
  std::vector<BenchRow> rows = {row("paper", 1, 40, {10, 20, 23, 26, 29}),
                                row("prefiltered", 1, 10, {46, 46, 46, 46, 46})};
  std::string md = reportMarkdown(rows, info());
  EXPECT_NE(md.find("prefiltered >= 60 fps"), std::string::npos);
  EXPECT_NE(md.find("### sphere-checker / builtin"), std::string::npos);
  EXPECT_NE(summaryText(rows, info()).find("prefiltered: 100.0 fps"), std::string::npos);
}

TEST(Bench, ScenesAreWhatTheReportSays) {
  BenchScene c = makeCheckerSphereScene();
  EXPECT_EQ(c.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_EQ(c.shading.checkerA, 0.0f);
  EXPECT_EQ(c.shading.checkerB, 0.5f);
  BenchScene f = makeFig6Scene();
  ASSERT_EQ(f.scene.primitives.size(), 5u);
  ASSERT_EQ(f.scene.materials.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(f.scene.materials[i].roughnessFactor, 0.2f * i);
    EXPECT_EQ(f.scene.primitives[i].material, i);
  }
  EXPECT_LT(f.scene.primitives[0].bounds.center().x, f.scene.primitives[4].bounds.center().x);
  EXPECT_EQ(f.shading.roughnessMode, RoughnessMode::Material);
  EXPECT_THROW(makeTexturedScene("/nonexistent/model.gltf"), InputError);
}

TEST(Bench, ReferenceKeyChangesWithWhatTheReferenceDependsOn) {
  BenchScene s = makeCheckerSphereScene();
  ShadingSettings sh = s.shading;
  std::string k = referenceKey(s, "builtin 1024", sh, 160, 90, 0.5, "v");
  EXPECT_EQ(k, referenceKey(s, "builtin 1024", sh, 160, 90, 0.5, "v"));
  EXPECT_NE(k, referenceKey(s, "builtin 2048", sh, 160, 90, 0.5, "v"));
  EXPECT_NE(k, referenceKey(s, "builtin 1024", sh, 320, 180, 0.5, "v"));
  EXPECT_NE(k, referenceKey(s, "builtin 1024", sh, 160, 90, 1.0, "v"));
  sh.checkerB = 0.6f;
  EXPECT_NE(k, referenceKey(s, "builtin 1024", sh, 160, 90, 0.5, "v"));
}

}  // namespace
}  // namespace diffenv
