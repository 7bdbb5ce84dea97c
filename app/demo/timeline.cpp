// timeline.cpp — reading and checking the timeline file, and evaluating it at a time.
#include "app/demo/timeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/json_file.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"
#include "renderer/core/settings.h"
#include "renderer/core/strings.h"
#include "renderer/io/data_dirs.h"
#include "renderer/io/environment.h"
#include "shading_params.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kMaxSegmentSeconds = 3600.0;
constexpr size_t kMaxSegments = 1000;

[[noreturn]] void bad(const std::string& source, const std::string& field, const std::string& cause) {
  throw InputError{source + ": " + field + ": " + cause};
}

double number(const std::string& src, const std::string& field, const json& v, double lo, double hi,
              const char* range) {
  if (!v.is_number()) bad(src, field, std::string("must be a number in ") + range);
  double d = v.get<double>();
  if (!(std::isfinite(d) && d >= lo && d <= hi)) bad(src, field, std::string("must be a number in ") + range);
  return d;
}

void checkKeys(const std::string& src, const std::string& where, const json& obj,
               const std::vector<std::string>& known) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    if (!k.empty() && k[0] == '_') continue;  // "_comment" and the like: JSON has no comments
    if (std::find(known.begin(), known.end(), k) == known.end()) {
      std::string list;
      for (const std::string& n : known) list += (list.empty() ? "" : ", ") + n;
      bad(src, where.empty() ? k : where + "." + k, "unknown field (known: " + list + ")");
    }
  }
}

// The spec an "env" string names, or an error: specials stay as they are, files resolve against the timeline's folder.
std::string resolveEnv(const std::string& src, const std::string& field, const std::string& env) {
  if (env == "main" || env == "next" || env == "builtin" || env == "courtyard") return env;
  if (env.empty()) bad(src, field, "must not be empty");
  std::error_code ec;
  fs::path p(env);
  if (p.is_relative()) {
    fs::path near = fs::path(src).parent_path() / p;
    if (fs::is_regular_file(near, ec)) return near.lexically_normal().string();
  }
  if (fs::is_regular_file(p, ec)) return env;
  if (p.extension().empty() && !findInstalledEnvironment(env).empty()) return env;
  bad(src, field, "'" + env + "' is not a file, an installed environment, builtin, courtyard, main or next");
}

std::string stemOf(const std::string& spec) {
  if (spec.empty() || spec == "builtin") return "builtin";
  return fs::path(spec).stem().string();
}

std::string fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string roughnessText(const ShadingSettings& s) {
  if (s.roughnessMode == RoughnessMode::Checker) return fixed(s.checkerA, 2) + " / " + fixed(s.checkerB, 2);
  return fixed(s.uniformRoughness, 2);
}

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  for (size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
}

}  // namespace

double DemoTimeline::duration() const {
  double d = 0.0;
  for (const DemoSegment& s : segments) d += s.duration;
  return d;
}

double DemoTimeline::orbitPerLoop() const {
  double d = 0.0;
  for (const DemoSegment& s : segments) d += s.duration * s.orbitDegPerS;
  return d;
}

std::string defaultTimelinePath() {
  std::string p = findData("demo/timeline.json");
  return p.empty() ? "demo/timeline.json" : p;  // not installed: loading it names the missing file
}

DemoTimeline loadTimeline(const std::string& path) {
  return parseTimeline(readJsonFile(path, 16u << 20, "timeline"), path);
}

namespace {

// The keys of the table's timeline fields at `where` (a segment, or the top of the file), after `own`.
std::vector<std::string> timelineKeys(std::vector<std::string> own, TimelineField::Where where) {
  for (const Setting* row : timelineSettings())
    if (row->timeline.where == where || row->timeline.where == TimelineField::Both) own.push_back(row->timeline.key);
  return own;
}

// The table's timeline fields present in `o` (at `where`), read into `from` and `to`.
void readSettingFields(const std::string& src, const std::string& at, const json& o, TimelineField::Where where,
                       ViewerSettings& from, ViewerSettings& to) {
  for (const Setting* row : timelineSettings()) {
    if (row->timeline.where != where && row->timeline.where != TimelineField::Both) continue;
    auto it = o.find(row->timeline.key);
    if (it == o.end()) continue;
    const std::string field = at.empty() ? row->timeline.key : at + "." + row->timeline.key;
    if (std::string what = readTimelineField(*row, *it, from, to); !what.empty()) bad(src, field, what);
  }
}

// "checker": [a, b] (the values of --checker's row) or null; not inherited.
void readChecker(const std::string& src, const std::string& at, const json& o, DemoSegment& s) {
  s.checker = false;
  if (!o.contains("checker") || o["checker"].is_null()) return;
  const Setting& row = *findSettingFlag("--checker");
  if (std::string what = row.read(o["checker"], s.from); !what.empty()) bad(src, at + ".checker", what + " or null");
  s.checker = true;
}

// "checker_mix": a number (held) or [from, to], each in [0, 1].
void readCheckerMix(const std::string& src, const std::string& at, const json& o, DemoSegment& s) {
  s.checkerMix[0] = s.checkerMix[1] = 1.0f;
  if (!o.contains("checker_mix")) return;
  const json& v = o["checker_mix"];
  const std::string field = at + ".checker_mix", why = "must be a number or [from, to], each in [0, 1]";
  auto one = [&](const json& x) {
    if (!x.is_number() || !(x.get<double>() >= 0.0 && x.get<double>() <= 1.0)) bad(src, field, why);
    return float(x.get<double>());
  };
  if (v.is_array() && v.size() != 2) bad(src, field, why);
  s.checkerMix[0] = one(v.is_array() ? v[0] : v);
  s.checkerMix[1] = one(v.is_array() ? v[1] : v);
}

void readCaption(const std::string& src, const std::string& at, const json& o, DemoSegment& s) {
  s.caption = "";
  if (!o.contains("caption")) return;
  if (!o["caption"].is_string()) bad(src, at + ".caption", "must be a string");
  s.caption = o["caption"].get<std::string>();
  if (s.caption.find('\n') != std::string::npos) bad(src, at + ".caption", "must be one line");
}

void readEnv(const std::string& src, const std::string& at, const json& o, DemoSegment& s) {
  if (o.contains("env")) {
    if (!o["env"].is_string())
      bad(src, at + ".env", "must be a string (builtin, courtyard, main, next, a name or a file)");
    s.env = resolveEnv(src, at + ".env", o["env"].get<std::string>());
  }
  s.nextRepeats = !o.contains("env") && s.env == "next";  // stays on the environment the last "next" chose
}

// Segment `at`: what it says over what `prev` left.
DemoSegment parseSegment(const std::string& src, const std::string& at, const json& o, const DemoSegment& prev) {
  if (!o.is_object()) bad(src, at, "must be an object");
  static const std::vector<std::string> known = timelineKeys(
      {"duration_s", "caption", "env", "checker", "checker_mix", "orbit_deg_per_s", "ease"}, TimelineField::Segment);
  checkKeys(src, at, o, known);
  DemoSegment s = prev;
  s.from = s.to = prev.to;  // hold where the last one ended
  if (!o.contains("duration_s")) bad(src, at + ".duration_s", "missing (seconds, > 0)");
  s.duration = number(src, at + ".duration_s", o["duration_s"], 0.0, kMaxSegmentSeconds, "(0, 3600]");
  if (!(s.duration > 0.0)) bad(src, at + ".duration_s", "must be a number in (0, 3600]");
  readCaption(src, at, o, s);
  readEnv(src, at, o, s);
  readSettingFields(src, at, o, TimelineField::Segment, s.from, s.to);
  readChecker(src, at, o, s);
  readCheckerMix(src, at, o, s);
  if (o.contains("orbit_deg_per_s"))
    s.orbitDegPerS = number(src, at + ".orbit_deg_per_s", o["orbit_deg_per_s"], -360.0, 360.0, "[-360, 360]");
  s.smooth = true;
  if (o.contains("ease")) {
    std::string e = o["ease"].is_string() ? asciiLower(o["ease"].get<std::string>()) : "";
    if (e != "smooth" && e != "linear") bad(src, at + ".ease", "must be \"smooth\" or \"linear\"");
    s.smooth = e == "smooth";
  }
  return s;
}

}  // namespace

DemoTimeline parseTimeline(const json& j, const std::string& src) {
  if (!j.is_object()) throw InputError{src + ": the timeline must be a JSON object with a \"segments\" list"};
  checkKeys(src, "", j, timelineKeys({"version", "segments"}, TimelineField::Top));
  DemoTimeline tl;
  tl.source = src;
  if (j.contains("version") && !(j["version"].is_number_integer() && j["version"].get<long long>() == 1))
    bad(src, "version", "must be 1");
  ViewerSettings ignored;
  readSettingFields(src, "", j, TimelineField::Top, tl.defaults, ignored);
  if (!j.contains("segments")) bad(src, "segments", "missing (a list of segments)");
  const json& list = j["segments"];
  if (!list.is_array() || list.empty()) bad(src, "segments", "must be a non-empty list of segments");
  if (list.size() > kMaxSegments) bad(src, "segments", "more than " + std::to_string(kMaxSegments) + " segments");
  DemoSegment prev;
  prev.env = "main";
  prev.to = tl.defaults;
  for (size_t i = 0; i < list.size(); ++i) {
    tl.segments.push_back(parseSegment(src, "segments[" + std::to_string(i) + "]", list[i], prev));
    prev = tl.segments.back();
  }
  if (tl.duration() > 86400.0) bad(src, "segments", "longer than 24 hours in all");
  return tl;
}

std::vector<KnownEnv> knownEnvironments(const std::string& userEnv) {
  std::vector<KnownEnv> out{{"builtin", "builtin"}};
  auto add = [&](const std::string& name, const std::string& spec) {
    for (const KnownEnv& k : out)
      if (k.name == name || k.spec == spec) return;
    out.push_back({name, spec});
  };
  if (!userEnv.empty() && userEnv != "builtin") {  // first: it wins over a shipped or installed one of its name
    std::string spec = userEnv;
    if (!fs::exists(userEnv) && fs::path(userEnv).extension().empty())
      if (std::string p = findInstalledEnvironment(userEnv); !p.empty()) spec = p;
    add(stemOf(userEnv), spec);
  }
  if (std::string c = findInstalledEnvironment("courtyard"); !c.empty()) add("courtyard", c);
  for (const std::string& file : listInstalledEnvironments()) add(stemOf(file), file);
  return out;
}

namespace {

// Where time `time` falls: the loop, the segment and how far into it, and the orbit and "next"s so far.
struct TimelinePlace {
  int loop = 0;
  size_t segment = 0;
  double into = 0.0;  // seconds into the segment
  double yaw = 0.0;   // degrees of orbit since the start
  int nextsBefore = 0, nextsPerLoop = 0;
};

TimelinePlace locate(const DemoTimeline& tl, double time) {
  TimelinePlace p;
  const double total = tl.duration();
  double loops = std::floor(time / total);
  double local = time - loops * total;
  if (local >= total) local = 0.0, loops += 1.0;  // rounding at the very end of a loop
  p.loop = int(std::min(loops, 1e9));
  p.yaw = loops * tl.orbitPerLoop();
  auto advances = [](const DemoSegment& s) { return s.env == "next" && !s.nextRepeats; };
  for (const DemoSegment& s : tl.segments) p.nextsPerLoop += advances(s);
  double start = 0.0;
  for (; p.segment + 1 < tl.segments.size() && local >= start + tl.segments[p.segment].duration; ++p.segment) {
    const DemoSegment& s = tl.segments[p.segment];
    start += s.duration;
    p.yaw += s.duration * s.orbitDegPerS;
    p.nextsBefore += advances(s);
  }
  const DemoSegment& s = tl.segments[p.segment];
  p.into = std::clamp(local - start, 0.0, s.duration);
  p.yaw += p.into * s.orbitDegPerS;
  return p;
}

// The shading at eased progress `e`: the table's fields blended, then the checker faded in by its mix.
ShadingSettings segmentShading(const DemoSegment& s, double e) {
  ViewerSettings out;
  blendTimelineFields(s.from, s.to, e, out);
  ShadingSettings sh = out.shading;
  auto lerp = [e](float a, float b) { return float(double(a) + (double(b) - double(a)) * e); };
  const float r = sh.uniformRoughness;
  const float mix = std::clamp(lerp(s.checkerMix[0], s.checkerMix[1]), 0.0f, 1.0f);
  if (s.checker && mix > 0.0f) {
    sh.roughnessMode = RoughnessMode::Checker;
    sh.checkerA = std::clamp(r + (s.from.shading.checkerA - r) * mix, 0.0f, 1.0f);
    sh.checkerB = std::clamp(r + (s.from.shading.checkerB - r) * mix, 0.0f, 1.0f);
  } else {
    sh.roughnessMode = RoughnessMode::Uniform;
  }
  return sh;
}

// The environment segment `s` shows at place `p`.
KnownEnv segmentEnv(const DemoSegment& s, const TimelinePlace& p, const std::vector<KnownEnv>& envs,
                    const std::string& userEnv) {
  auto byName = [&](const std::string& name) -> const KnownEnv* {
    for (const KnownEnv& k : envs)
      if (k.name == name) return &k;
    return nullptr;
  };
  if (s.env == "next" && !envs.empty()) {
    long long j = (long long)p.loop * p.nextsPerLoop + p.nextsBefore - (s.nextRepeats ? 1 : 0);
    return envs[size_t(std::max(j, 0ll) % (long long)envs.size())];
  }
  if (s.env == "main" || s.env == "next") {
    if (!userEnv.empty()) {
      KnownEnv user{stemOf(userEnv), userEnv};
      for (const KnownEnv& k : envs)
        if (k.name == stemOf(userEnv)) user = k;
      return user;
    }
    if (const KnownEnv* c = byName("courtyard")) return *c;
    return {"builtin", "builtin"};
  }
  if (s.env == "builtin") return {"builtin", "builtin"};
  if (const KnownEnv* k = s.env == "courtyard" ? byName("courtyard") : nullptr) return *k;
  return {stemOf(s.env), s.env};
}

}  // namespace

DemoFrame evaluateTimeline(const DemoTimeline& tl, const std::vector<KnownEnv>& envs, const std::string& userEnv,
                           double time) {
  DemoFrame f;
  if (tl.segments.empty()) return f;
  if (!std::isfinite(time) || time < 0.0) time = 0.0;
  f.time = time;
  const TimelinePlace p = locate(tl, time);
  const DemoSegment& s = tl.segments[p.segment];
  const double u = p.into / s.duration;
  f.segment = int(p.segment);
  f.loop = p.loop;
  f.yawDeg = std::fmod(p.yaw, 360.0);
  f.shading = segmentShading(s, s.smooth ? u * u * (3.0 - 2.0 * u) : u);
  f.env = segmentEnv(s, p, envs, userEnv);
  f.caption = s.caption;
  replaceAll(f.caption, "{t}", roughnessText(f.shading));
  replaceAll(f.caption, "{method}", methodName(f.shading.method));
  replaceAll(f.caption, "{samples}", std::to_string(f.shading.samples));
  replaceAll(f.caption, "{env}", f.env.name);
  return f;
}

DemoCaption demoCaption(const DemoFrame& f, double fps, uint32_t accumulate) {
  DemoCaption c;
  c.title = f.caption;
  const ShadingSettings& s = f.shading;
  c.stats = "t = " + roughnessText(s) + (s.roughnessMode == RoughnessMode::Checker ? " (checker)" : "");
  c.stats += "  |  " + std::string(methodName(s.method));
  c.stats += "  |  " + std::to_string(s.samples) + " spp" + (accumulate > 1 ? " x " + std::to_string(accumulate) : "");
  if (fps > 0.0) c.stats += "  |  " + fixed(fps, fps < 10.0 ? 1 : 0) + " fps";
  c.stats += "  |  " + f.env.name;
  return c;
}

}  // namespace diffenv
