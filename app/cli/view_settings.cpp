// view_settings.cpp — ViewSettings <-> the flat keys of viewer.json.
#include "app/cli/view_settings.h"

#include <cmath>
#include <optional>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "renderer/core/settings.h"

namespace diffenv {

using nlohmann::json;

namespace {

template <class T, class Ok>
void read(const json& j, const char* key, T& out, std::string* problems, Ok ok) {
  auto it = j.find(key);
  if (it == j.end()) return;
  // Booleans only from booleans, numbers only from numbers: nlohmann would turn true into 1.
  bool typeOk = it->is_number();
  if constexpr (std::is_same_v<T, bool>) typeOk = it->is_boolean();
  if constexpr (std::is_same_v<T, int>) typeOk = it->is_number_integer();
  if (typeOk) {
    const T v = it->get<T>();
    if (ok(v)) {
      out = v;
      return;
    }
  }
  if (problems) *problems += (problems->empty() ? "" : ", ") + std::string(key);
}

}  // namespace

void viewSettingsToJson(const ViewSettings& v, json& j) {
  j["splitView"] = v.splitView;
  j["splitMethod"] = methodName(v.splitMethod);
  j["splitPosition"] = std::round(double(v.splitPosition) * 1e4) / 1e4;
  j["coneView"] = v.coneView;
  j["errorView"] = v.errorView;
  j["errorOpacity"] = std::round(double(v.errorOpacity) * 1e4) / 1e4;
  j["errorScale"] = std::round(double(v.errorScale) * 1e6) / 1e6;
  j["errorReduction"] = v.errorReduction;
}

void viewSettingsFromJson(const json& j, ViewSettings& v, std::string* problems) {
  auto any = [](bool) { return true; };
  read(j, "splitView", v.splitView, problems, any);
  if (auto it = j.find("splitMethod"); it != j.end()) {
    std::optional<uint32_t> m = it->is_string() ? methodFromName(it->get<std::string>()) : std::nullopt;
    if (m) v.splitMethod = *m;
    else if (problems) *problems += (problems->empty() ? "" : ", ") + std::string("splitMethod");
  }
  read(j, "splitPosition", v.splitPosition, problems,
       [](float x) { return std::isfinite(x) && x >= 0.05f && x <= 0.95f; });
  read(j, "coneView", v.coneView, problems, any);
  read(j, "errorView", v.errorView, problems, any);
  read(j, "errorOpacity", v.errorOpacity, problems, [](float x) { return std::isfinite(x) && x >= 0.0f && x <= 1.0f; });
  read(j, "errorScale", v.errorScale, problems, [](float x) { return std::isfinite(x) && x >= 0.0f && x <= 1.0f; });
  read(j, "errorReduction", v.errorReduction, problems, [](int k) { return k >= 2 && k <= 16; });
}

}  // namespace diffenv
