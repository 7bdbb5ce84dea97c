// timeline.h — the presentation demo's timeline: a JSON file of segments, evaluated as a pure function of time.
//
// The file (default: assets/demo/timeline.json; --timeline FILE for another; the fields: README, "Demo"):
//
//   {"version": 1, "seed": 1, "checker_scale": 8,
//    "segments": [
//      {"duration_s": 6, "caption": "A mirror: t = 0", "env": "main", "method": "paper", "samples": 16,
//       "roughness": [0, 0], "checker": null, "checker_mix": [0, 1], "orbit_deg_per_s": 12, "ease": "smooth"},
//      ...]}
//
// Per segment only duration_s is required; a missing field keeps the previous segment's value (a ramp: its end
// value), so a segment names only what changes. "checker" is not inherited: null or absent means no checker.
// Numbers given as [from, to] are interpolated over the segment ("ease": "smooth" (default) or "linear"); a
// single number holds. The fields that are settings (roughness, samples, method, checker_scale, the seed, the
// environment's turn) are the rows of the table of settings with a timeline field (app/cli/settings_table.cpp):
// they are read and checked as every reader of settings does. "env": "builtin", "courtyard" (shipped), "main"
// (the --env environment, or courtyard without one), "next" (the next of the environments the demo knows, in
// turn), an installed name, or a file (relative paths from the timeline's folder first). Captions may use {t},
// {method}, {samples} and {env}. The demo loops: time past the end starts it again, the orbit carrying on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/settings.h"
#include "renderer/core/settings.h"

namespace diffenv {

struct DemoSegment {
  double duration = 1.0;  // seconds
  std::string caption;
  std::string env;           // "main", "next", "builtin", "courtyard", or a spec for loadEnvironmentOption
  bool nextRepeats = false;  // env inherited from a "next" segment: keep the environment it chose
  // The fields that are settings, at the segment's start and its end (the same but for a ramp [from, to]),
  // as their rows in the table store them; `from` also holds the checker's two values (checkerA, checkerB).
  ViewerSettings from, to;
  bool checker = false;
  float checkerMix[2] = {1.0f, 1.0f};  // 0: uniform at the roughness, 1: the checker's two values
  double orbitDegPerS = 10.0;
  bool smooth = true;
};

struct DemoTimeline {
  std::string source;  // the file it came from, for messages
  std::vector<DemoSegment> segments;
  ViewerSettings defaults;      // the top-level fields (seed, checker_scale): where the first segment starts
  double duration() const;      // one loop, seconds
  double orbitPerLoop() const;  // degrees of yaw one loop adds
};

// Default timeline shipped with the product: demo/timeline.json in the data folders (renderer/io/data_dirs.h).
std::string defaultTimelinePath();
// Throws InputError "FILE: FIELD: cause" (one line) for an unreadable file, bad JSON, or a bad field.
DemoTimeline loadTimeline(const std::string& path);
DemoTimeline parseTimeline(const nlohmann::json& j, const std::string& source);

// An environment the demo can show: its short name (captions) and what loadEnvironmentOption takes.
struct KnownEnv {
  std::string name, spec;
};
// builtin, the --env one (userEnv, if any), the shipped courtyard, then every installed HDRI; no name twice
// (the first of a name wins, so --env /some/courtyard.hdr is the "courtyard" the timeline shows).
std::vector<KnownEnv> knownEnvironments(const std::string& userEnv);

// What the demo shows at one instant.
struct DemoFrame {
  double time = 0.0;  // since the start, loops included
  int segment = 0;
  int loop = 0;
  std::string caption;  // placeholders filled in
  KnownEnv env;
  ShadingSettings shading;  // the timeline's fields; roughness source uniform or checker, and its values
  double yawDeg = 0.0;      // orbit since the start, added to the camera's yaw
};
// `envs`: knownEnvironments(); `userEnv`: the --env value ("" if none). Pure: the same inputs, the same frame.
DemoFrame evaluateTimeline(const DemoTimeline& tl, const std::vector<KnownEnv>& envs, const std::string& userEnv,
                           double time);

// The two caption lines: the segment's caption, and what is shown (roughness, estimator, samples, fps, environment).
struct DemoCaption {
  std::string title, stats;
};
// `fps` <= 0 leaves it out; `accumulate` > 1 shows the frames averaged per output frame.
DemoCaption demoCaption(const DemoFrame& f, double fps, uint32_t accumulate = 1);

}  // namespace diffenv
