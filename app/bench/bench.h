// bench.h — `diffenv bench`: frame time, memory and error against the ground truth for every method x spp x scene x env.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli/settings.h"
#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"

namespace diffenv {

struct BenchOptions {
  std::string outDir;                // -o: results.csv, pareto.png, report.md, refs/ (the reference cache)
  std::vector<std::string> envs;     // --env, repeatable; "builtin" is always first
  std::string model;                 // --model: a glTF with a roughness texture (empty: that scene is skipped)
  bool quick = false;                // --quick: CI smoke run (< 5 min on 2 cores)
  std::vector<std::string> methods;  // --methods a,b: names from kMethodNames (default: all)
  std::vector<uint32_t> spp;         // --spp 1,2,4 (default: 1..256 in powers of two; quick 1,16)
  uint32_t frames = 0;               // --frames: timed frames per run, at least (0: the mode's default)
  std::string refSize;               // --ref-size WxH (default 320x180; quick 160x90)
  double refDensity = 0.0;           // --ref-density: reference quadrature density (0: 1, quick 0.5)
  std::vector<std::string> scenes;   // --scenes a,b: from kBenchScenes
  int device = -1;                   // --device
  std::string pyramid;               // --pyramid: the prefiltered estimator's quality (renderer/cpu/pyramid.h)
  bool force = false;                // --force: replace an existing DIR/results.csv
  ViewerSettings settings;  // the setting flags bench takes (app/cli/settings_table.cpp): the environments' turn, the
                            // tone curve the PSNR is measured through
  std::string commandLine;           // for the report
};

// The scenes of the matrix, in the order they run.
inline const std::vector<std::string> kBenchScenes = {"sphere-checker", "fig6", "textured"};

// Adds `bench` with its flags to `app`; the lists (--methods, --spp, --scenes) are split and checked by
// CLI11 as they are parsed.
CLI::App* addBenchCommand(CLI::App& app, BenchOptions& o);

int runBench(const BenchOptions& o);

// ---- the scenes (app/bench/scenes.cpp) ----------------------------------------------------------------

struct BenchScene {
  std::string name;         // sphere-checker, fig6, textured
  std::string description;  // for the report
  std::string signature;    // what the reference cache key needs to know about the geometry
  Scene scene;
  ShadingSettings shading;  // roughness source; method and samples are set per run
  OrbitCamera camera;
};

// The default sphere with a checker of t = 0 and 0.5 (8 squares per UV unit).
BenchScene makeCheckerSphereScene();
// Fig 6 of the paper: a row of five spheres with t = 0, 0.2, 0.4, 0.6, 0.8, seen from the front.
BenchScene makeFig6Scene();
// A glTF model with its metallicRoughness texture (throws InputError if it cannot be loaded).
BenchScene makeTexturedScene(const std::string& path);

// ---- pure helpers (app/bench/stats.cpp), tested in app/bench/bench_test.cpp --------------------------------------

// RFC 4180 field: quoted when it holds a comma, quote, CR/LF or leading/trailing space.
std::string csvEscape(const std::string& field);
// Splits one CSV line (RFC 4180 quoting) into fields.
std::vector<std::string> csvSplit(const std::string& line);
double medianOf(std::vector<double> v);
// Linear interpolation between order statistics, p in [0, 100]; 0 for an empty vector.
double percentileOf(std::vector<double> v, double p);
// Indices of the points (time, error) not dominated by another (less or equal time and error, one strictly less).
std::vector<size_t> paretoFront(const std::vector<std::pair<double, double>>& timeError);
// Method names (kMethodNames, any case) -> their ids in the order DE_METHOD_*, once each; unknown names
// are skipped (the parser has refused them already).
std::vector<uint32_t> methodIds(const std::vector<std::string>& names);
// Sorted, each value once.
std::vector<uint32_t> sortedUnique(std::vector<uint32_t> v);
// In first-seen order, each value once.
std::vector<std::string> firstOccurrences(const std::vector<std::string>& v);
// Short name for an environment file: its lowercase stem, characters outside [a-z0-9_-] as '-'.
std::string envShortName(const std::string& path);
// Makes names unique by appending -2, -3, ...
std::vector<std::string> uniqueNames(std::vector<std::string> names);
// Frames that fit in budgetMs at frameMs each: floor(budget / frame), in [1, cap].
uint32_t framesWithin(double budgetMs, double frameMs, uint32_t cap);
// PSNR / RMSE over the model's pixels from whole-frame values when every other pixel matches exactly
// (black background in both images): the MSE is divided by `coverage`, the fraction of model pixels.
double psnrOverCoverage(double psnrWholeFrame, double coverage);
double rmseOverCoverage(double rmseWholeFrame, double coverage);

// One point of an accumulation curve: time spent (ms) and the PSNR reached.
struct AccumPoint {
  double timeMs;
  double psnr;
};
// Time at which a curve (points in increasing time) first reaches `psnr`: the first point if it is
// already there, else log-linear interpolation in time on the first segment that crosses; +inf if never.
double timeToReach(const std::vector<AccumPoint>& curve, double psnr);

}  // namespace diffenv
