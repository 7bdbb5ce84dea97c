// timeline.cpp — reading and checking the timeline file, and evaluating it at a time.
#include "app/demo/timeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/scene_options.h"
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

// A number (held) or [from, to] (interpolated), each in [lo, hi].
void range2(const std::string& src, const std::string& field, const json& v, double lo, double hi, const char* range,
            float out[2]) {
  const std::string why = std::string("must be a number or [from, to], each in ") + range;
  auto one = [&](const json& x) {
    if (!x.is_number()) bad(src, field, why);
    double d = x.get<double>();
    if (!(std::isfinite(d) && d >= lo && d <= hi)) bad(src, field, why);
    return float(d);
  };
  if (v.is_array()) {
    if (v.size() != 2) bad(src, field, why);
    out[0] = one(v[0]);
    out[1] = one(v[1]);
    return;
  }
  out[0] = out[1] = one(v);
}

void checkKeys(const std::string& src, const std::string& where, const json& obj,
               std::initializer_list<const char*> known) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    if (!k.empty() && k[0] == '_') continue;  // "_comment" and the like: JSON has no comments
    bool ok = false;
    for (const char* n : known) ok = ok || k == n;
    if (!ok) {
      std::string list;
      for (const char* n : known) list += (list.empty() ? "" : ", ") + std::string(n);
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
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError{path + ": no such timeline file"};
  if (!fs::is_regular_file(path, ec)) throw InputError{path + ": not a file"};
  if (fs::file_size(path, ec) > (16u << 20)) throw InputError{path + ": timeline file larger than 16 MB"};
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  if (!f && !f.eof()) throw InputError{path + ": cannot read the timeline file"};
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw InputError{path + ": not valid JSON (at byte " + std::to_string(e.byte) + ")"};
  }
  return parseTimeline(j, path);
}

DemoTimeline parseTimeline(const json& j, const std::string& src) {
  if (!j.is_object()) throw InputError{src + ": the timeline must be a JSON object with a \"segments\" list"};
  checkKeys(src, "", j, {"version", "seed", "checker_scale", "segments"});
  DemoTimeline tl;
  tl.source = src;
  if (j.contains("version") && !(j["version"].is_number_integer() && j["version"].get<long long>() == 1))
    bad(src, "version", "must be 1");
  if (j.contains("seed")) tl.seed = uint32_t(number(src, "seed", j["seed"], 0, 4294967295.0, "0 .. 4294967295"));
  float checkerScale = 8.0f;
  if (j.contains("checker_scale"))
    checkerScale = float(number(src, "checker_scale", j["checker_scale"], 0.01, 1e6, "(0, 1e6]"));
  if (!j.contains("segments")) bad(src, "segments", "missing (a list of segments)");
  const json& list = j["segments"];
  if (!list.is_array() || list.empty()) bad(src, "segments", "must be a non-empty list of segments");
  if (list.size() > kMaxSegments) bad(src, "segments", "more than " + std::to_string(kMaxSegments) + " segments");

  DemoSegment prev;
  prev.env = "main";
  prev.method = DE_METHOD_PAPER;
  prev.checkerScale = checkerScale;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = "segments[" + std::to_string(i) + "]";
    const json& o = list[i];
    if (!o.is_object()) bad(src, at, "must be an object");
    checkKeys(src, at, o,
              {"duration_s", "caption", "env", "method", "samples", "roughness", "checker", "checker_mix",
               "checker_scale", "orbit_deg_per_s", "ease", "env_rotation_deg"});
    DemoSegment s = prev;
    s.roughness[0] = s.roughness[1] = prev.roughness[1];  // hold where the last one ended
    s.envRotation[0] = s.envRotation[1] = prev.envRotation[1];
    s.checker = false;
    s.checkerMix[0] = s.checkerMix[1] = 1.0f;
    s.smooth = true;
    if (!o.contains("duration_s")) bad(src, at + ".duration_s", "missing (seconds, > 0)");
    s.duration = number(src, at + ".duration_s", o["duration_s"], 0.0, kMaxSegmentSeconds, "(0, 3600]");
    if (!(s.duration > 0.0)) bad(src, at + ".duration_s", "must be a number in (0, 3600]");
    s.caption = "";
    if (o.contains("caption")) {
      if (!o["caption"].is_string()) bad(src, at + ".caption", "must be a string");
      s.caption = o["caption"].get<std::string>();
      if (s.caption.find('\n') != std::string::npos) bad(src, at + ".caption", "must be one line");
    }
    if (o.contains("env")) {
      if (!o["env"].is_string())
        bad(src, at + ".env", "must be a string (builtin, courtyard, main, next, a name or a file)");
      s.env = resolveEnv(src, at + ".env", o["env"].get<std::string>());
    }
    s.nextRepeats = !o.contains("env") && s.env == "next";  // stays on the environment the last "next" chose
    if (o.contains("method")) {
      if (!o["method"].is_string()) bad(src, at + ".method", "must be one of " + joinNames(kMethodNames));
      std::optional<uint32_t> method = methodFromName(o["method"].get<std::string>());
      if (!method)
        bad(src, at + ".method", "'" + o["method"].get<std::string>() + "' is not one of " + joinNames(kMethodNames));
      s.method = *method;
    }
    if (o.contains("samples")) {
      const json& v = o["samples"];
      if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 4096)
        bad(src, at + ".samples", "must be a whole number in 1 .. 4096");
      s.samples = uint32_t(v.get<long long>());
    }
    if (o.contains("roughness")) range2(src, at + ".roughness", o["roughness"], 0.0, 1.0, "[0, 1]", s.roughness);
    if (o.contains("checker") && !o["checker"].is_null()) {
      const json& v = o["checker"];
      if (!v.is_array() || v.size() != 2)
        bad(src, at + ".checker", "must be [a, b] (two roughness values in [0, 1]) or null");
      s.checker = true;
      s.checkerAB[0] = float(number(src, at + ".checker", v[0], 0.0, 1.0, "[0, 1]"));
      s.checkerAB[1] = float(number(src, at + ".checker", v[1], 0.0, 1.0, "[0, 1]"));
    }
    if (o.contains("checker_mix")) range2(src, at + ".checker_mix", o["checker_mix"], 0.0, 1.0, "[0, 1]", s.checkerMix);
    if (o.contains("checker_scale"))
      s.checkerScale = float(number(src, at + ".checker_scale", o["checker_scale"], 0.01, 1e6, "(0, 1e6]"));
    if (o.contains("orbit_deg_per_s"))
      s.orbitDegPerS = number(src, at + ".orbit_deg_per_s", o["orbit_deg_per_s"], -360.0, 360.0, "[-360, 360]");
    if (o.contains("env_rotation_deg")) {
      float rot[2];
      range2(src, at + ".env_rotation_deg", o["env_rotation_deg"], -36000.0, 36000.0, "[-36000, 36000]", rot);
      s.envRotation[0] = rot[0];
      s.envRotation[1] = rot[1];
    }
    if (o.contains("ease")) {
      std::string e = o["ease"].is_string() ? asciiLower(o["ease"].get<std::string>()) : "";
      if (e != "smooth" && e != "linear") bad(src, at + ".ease", "must be \"smooth\" or \"linear\"");
      s.smooth = e == "smooth";
    }
    tl.segments.push_back(s);
    prev = s;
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

DemoFrame evaluateTimeline(const DemoTimeline& tl, const std::vector<KnownEnv>& envs, const std::string& userEnv,
                           double time) {
  DemoFrame f;
  if (tl.segments.empty()) return f;
  if (!std::isfinite(time) || time < 0.0) time = 0.0;
  const double total = tl.duration();
  f.time = time;
  double loops = std::floor(time / total);
  double local = time - loops * total;
  if (local >= total) local = 0.0, loops += 1.0;  // rounding at the very end of a loop
  f.loop = int(std::min(loops, 1e9));
  double yaw = loops * tl.orbitPerLoop();

  size_t i = 0;
  double start = 0.0;
  int nextsBefore = 0, nextsPerLoop = 0;
  auto advances = [](const DemoSegment& s) { return s.env == "next" && !s.nextRepeats; };
  for (const DemoSegment& s : tl.segments) nextsPerLoop += advances(s);
  for (; i + 1 < tl.segments.size() && local >= start + tl.segments[i].duration; ++i) {
    start += tl.segments[i].duration;
    yaw += tl.segments[i].duration * tl.segments[i].orbitDegPerS;
    nextsBefore += advances(tl.segments[i]);
  }
  const DemoSegment& s = tl.segments[i];
  const double into = std::clamp(local - start, 0.0, s.duration);
  yaw += into * s.orbitDegPerS;
  double u = into / s.duration;
  double e = s.smooth ? u * u * (3.0 - 2.0 * u) : u;
  f.segment = int(i);
  f.yawDeg = std::fmod(yaw, 360.0);

  auto lerp = [e](float a, float b) { return float(double(a) + (double(b) - double(a)) * e); };
  ShadingSettings& sh = f.shading;
  sh.method = s.method;
  sh.samples = s.samples;
  sh.seed = tl.seed;
  sh.checkerScale = s.checkerScale;
  sh.envRotationDeg = float(wrapDegrees(s.envRotation[0] + (s.envRotation[1] - s.envRotation[0]) * e));
  const float r = std::clamp(lerp(s.roughness[0], s.roughness[1]), 0.0f, 1.0f);
  const float mix = std::clamp(lerp(s.checkerMix[0], s.checkerMix[1]), 0.0f, 1.0f);
  sh.uniformRoughness = r;
  if (s.checker && mix > 0.0f) {
    sh.roughnessMode = RoughnessMode::Checker;
    sh.checkerA = std::clamp(r + (s.checkerAB[0] - r) * mix, 0.0f, 1.0f);
    sh.checkerB = std::clamp(r + (s.checkerAB[1] - r) * mix, 0.0f, 1.0f);
  } else {
    sh.roughnessMode = RoughnessMode::Uniform;
  }

  auto byName = [&](const std::string& name) -> const KnownEnv* {
    for (const KnownEnv& k : envs)
      if (k.name == name) return &k;
    return nullptr;
  };
  if (s.env == "next" && !envs.empty()) {
    long long j = (long long)f.loop * nextsPerLoop + nextsBefore - (s.nextRepeats ? 1 : 0);
    if (j < 0) j = 0;
    f.env = envs[size_t(j % (long long)envs.size())];
  } else if (s.env == "main" || s.env == "next") {
    if (!userEnv.empty()) {
      f.env = {stemOf(userEnv), userEnv};
      for (const KnownEnv& k : envs)
        if (k.name == stemOf(userEnv)) f.env = k;
    } else if (const KnownEnv* c = byName("courtyard")) {
      f.env = *c;
    } else {
      f.env = {"builtin", "builtin"};
    }
  } else if (s.env == "builtin") {
    f.env = {"builtin", "builtin"};
  } else if (const KnownEnv* k = s.env == "courtyard" ? byName("courtyard") : nullptr) {
    f.env = *k;
  } else {
    f.env = {stemOf(s.env), s.env};
  }

  f.caption = s.caption;
  replaceAll(f.caption, "{t}", roughnessText(sh));
  replaceAll(f.caption, "{method}", methodName(sh.method));
  replaceAll(f.caption, "{samples}", std::to_string(sh.samples));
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
