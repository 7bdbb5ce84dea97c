// bookmarks.cpp — reading and writing the bookmarks map of the settings file, each camera checked as a recipe's.
#include "app/cli/bookmarks.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace diffenv {

using nlohmann::json;

namespace {

std::string numberField(const json& j, const char* key, double lo, double hi, double* out) {
  auto it = j.find(key);
  if (it == j.end()) return std::string(key) + ": missing";
  if (!it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < lo || it->get<double>() > hi)
    return std::string(key) + ": must be a number in " + numberText(lo) + " .. " + numberText(hi);
  *out = it->get<double>();
  return "";
}

json writeBookmarks(const ViewerSettings& s) {
  json j = json::object();
  for (const auto& [model, slots] : s.bookmarks) {
    json m = json::object();
    for (const auto& [slot, cam] : slots) m[std::to_string(slot)] = cameraToJson(cam);
    if (!m.empty()) j[model] = m;
  }
  return j;
}

std::string readBookmarks(const json& v, ViewerSettings& s) {
  const std::string shape = "must be an object of model -> {\"1\" .. \"9\": camera}";
  if (!v.is_object()) return shape;
  decltype(ViewerSettings::bookmarks) read;
  for (auto m = v.begin(); m != v.end(); ++m) {
    if (!m->is_object()) return shape;
    for (auto b = m->begin(); b != m->end(); ++b) {
      const std::string& k = b.key();
      if (k.size() != 1 || k[0] < '1' || k[0] > '0' + kBookmarkSlots) return shape;
      OrbitCamera cam;
      std::string why = cameraFromJson(*b, &cam);
      if (!why.empty()) return m.key() + ": " + k + ": " + why;
      read[m.key()][k[0] - '0'] = cam;
    }
  }
  s.bookmarks = std::move(read);
  return "";
}

}  // namespace

json cameraToJson(const OrbitCamera& c) {
  return json{{"yawDeg", c.yawDeg},     {"pitchDeg", c.pitchDeg},
              {"distance", c.distance}, {"target", {c.target.x, c.target.y, c.target.z}},
              {"radius", c.radius},     {"fovYDeg", c.fovYDeg}};
}

std::string cameraFromJson(const json& j, OrbitCamera* out) {
  if (!j.is_object()) return "must be a camera object";
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "yawDeg" && it.key() != "pitchDeg" && it.key() != "distance" && it.key() != "target" &&
        it.key() != "radius" && it.key() != "fovYDeg")
      return it.key() + ": unknown field";
  OrbitCamera c;
  std::string why;
  if (why.empty()) why = numberField(j, "yawDeg", -1e6, 1e6, &c.yawDeg);
  if (why.empty()) why = numberField(j, "pitchDeg", -90.0, 90.0, &c.pitchDeg);
  if (why.empty()) why = numberField(j, "distance", 1e-3, 1e6, &c.distance);
  if (why.empty()) why = numberField(j, "radius", 1e-30, 1e30, &c.radius);
  if (why.empty()) why = numberField(j, "fovYDeg", 1.0, 179.0, &c.fovYDeg);
  if (!why.empty()) return why;
  auto t = j.find("target");
  if (t == j.end()) return "target: missing";
  if (!t->is_array() || t->size() != 3) return "target: must be [x, y, z]";
  for (int i = 0; i < 3; ++i) {
    if (!(*t)[i].is_number() || !std::isfinite((*t)[i].get<double>()) || std::abs((*t)[i].get<double>()) > 1e30)
      return "target: must be [x, y, z] of numbers in -1e30 .. 1e30";
    c.target[i] = (*t)[i].get<double>();
  }
  *out = c;
  return "";
}

SettingCodec bookmarksCodec() {
  return {writeBookmarks, readBookmarks,
          [](const ViewerSettings& from, ViewerSettings& to) { to.bookmarks = from.bookmarks; },
          "an object of model -> {\"1\" .. \"9\": camera}"};
}

}  // namespace diffenv
