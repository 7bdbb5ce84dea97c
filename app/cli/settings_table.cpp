// settings_table.cpp — the table of settings (one row per setting) and what is derived from it: the flags,
// the settings file's and the recipe's fields, the panel's values and the demo timeline's fields.
#include "app/cli/settings_table.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "renderer/core/strings.h"
#include "shading_params.h"

namespace diffenv {

using nlohmann::json;

// ---- numbers as text

namespace {

// The fewest significant digits (from 6) that read back as `v` by `back`.
template <class T, class Back>
std::string shortest(T v, int maxDigits, Back back) {
  char buf[40];
  for (int digits = 6; digits <= maxDigits; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, double(v));
    if (back(buf) == v) break;
  }
  return buf;
}

}  // namespace

double shortestFloat(float v) {
  if (!std::isfinite(v)) return double(v);
  return std::strtod(shortest(v, 9, [](const char* s) { return std::strtof(s, nullptr); }).c_str(), nullptr);
}

std::string numberText(double v) {
  std::string s = shortest(v, 17, [](const char* t) { return std::strtod(t, nullptr); });
  // 1e+06 -> 1e6, 1e-05 -> 1e-5: as people write them.
  const size_t e = s.find('e');
  if (e != std::string::npos) {
    std::string mant = s.substr(0, e), exp = s.substr(e + 1);
    const bool neg = !exp.empty() && exp[0] == '-';
    if (!exp.empty() && (exp[0] == '+' || exp[0] == '-')) exp.erase(0, 1);
    while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
    s = mant + "e" + (neg ? "-" : "") + exp;
  }
  return s;
}

// ---- the kinds of values

// A setting's type: what it accepts, how it is read, written and copied. The readers of files, of flags and
// of the timeline all call read(), so a bad value reads the same everywhere.
class SettingValue {
 public:
  virtual ~SettingValue() = default;
  virtual SettingKind kind() const = 0;
  virtual json write(const ViewerSettings& s) const = 0;
  virtual std::string read(const json& v, ViewerSettings& s) const = 0;  // "" or what is wrong
  virtual void copy(const ViewerSettings& from, ViewerSettings& to) const = 0;
  virtual std::string domain() const = 0;  // "a number in [0, 1]"
  // The flag's text as the JSON value read() takes ("0.3" -> 0.3); text of the wrong kind stays a string,
  // which read() refuses with its message.
  virtual json fromText(const std::string& text) const { return json(text); }
  virtual bool isSwitch() const { return false; }  // a flag without a value (--no-background)
  virtual bool switchValue() const { return true; }
  virtual double number(const ViewerSettings&) const { return 0.0; }
  virtual void setNumber(ViewerSettings&, double) const {}
  virtual std::span<const char* const> names() const { return {}; }
};

namespace {

template <class T>
using Field = SettingField<T>;

template <class T>
T& at(Field<T> f, const ViewerSettings& s) {
  return f(const_cast<ViewerSettings&>(s));  // read only
}

constexpr double kInf = std::numeric_limits<double>::infinity();

std::optional<double> parseNumber(const std::string& t) {
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (*end) return std::nullopt;
  return v;
}

std::optional<long long> parseWhole(const std::string& t) {
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (*end || errno) return std::nullopt;
  return v;
}

// A float field: any number in its interval, normalised after reading (an angle wrapped).
class NumberValue final : public SettingValue {
 public:
  NumberValue(Field<float> f, Interval r, double (*normalize)(double)) : f_(f), r_(r), normalize_(normalize) {}
  SettingKind kind() const override { return SettingKind::Number; }
  json write(const ViewerSettings& s) const override { return shortestFloat(at(f_, s)); }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (!v.is_number() || !r_.contains(v.get<double>())) return "must be " + domain();
    store(s, v.get<double>());
    return "";
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override { return "a number " + std::string(std::isinf(r_.hi) ? "" : "in ") + r_.text(); }
  json fromText(const std::string& t) const override {
    std::optional<double> v = parseNumber(t);
    return v ? json(*v) : json(t);
  }
  double number(const ViewerSettings& s) const override { return at(f_, s); }
  void setNumber(ViewerSettings& s, double v) const override { store(s, v); }
  const Interval& interval() const { return r_; }
  // A ramp's end as the timeline gives it, before normalising (0 -> 270 turns through 135, not -45).
  void storeRaw(ViewerSettings& s, double v) const { f_(s) = float(v); }
  // A value between the ends of a ramp: normalised, kept in the interval.
  double normalized(double v) const {
    if (normalize_) v = normalize_(v);
    return std::clamp(v, r_.lo, r_.hi);
  }

 private:
  void store(ViewerSettings& s, double v) const { f_(s) = float(normalize_ ? normalize_(v) : v); }
  Field<float> f_;
  Interval r_;
  double (*normalize_)(double);
};

}  // namespace

bool Interval::contains(double v) const { return std::isfinite(v) && (loOpen ? v > lo : v >= lo) && v <= hi; }

std::string Interval::text() const {
  if (std::isinf(hi)) return (loOpen ? "> " : ">= ") + numberText(lo);
  return (loOpen ? "(" : "[") + numberText(lo) + ", " + numberText(hi) + "]";
}

namespace {

// A whole-number field (int or uint32_t) in [lo, hi].
template <class T>
class WholeValue final : public SettingValue {
 public:
  WholeValue(Field<T> f, long long lo, long long hi) : f_(f), lo_(lo), hi_(hi) {}
  SettingKind kind() const override { return SettingKind::Whole; }
  json write(const ViewerSettings& s) const override { return at(f_, s); }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (!accepts(v)) return "must be " + domain();
    f_(s) = T(v.get<long long>());
    return "";
  }
  bool accepts(const json& v) const {
    const bool whole = v.is_number_integer() && !(v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(hi_));
    return whole && v.get<long long>() >= lo_ && v.get<long long>() <= hi_;
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override {
    return "a whole number in " + std::to_string(lo_) + " .. " + std::to_string(hi_);
  }
  json fromText(const std::string& t) const override {
    std::optional<long long> v = parseWhole(t);
    return v ? json(*v) : json(t);
  }
  double number(const ViewerSettings& s) const override { return double(at(f_, s)); }
  void setNumber(ViewerSettings& s, double v) const override {
    f_(s) = T(std::clamp<long long>(std::llround(v), lo_, hi_));
  }

 private:
  Field<T> f_;
  long long lo_, hi_;
};

// true or false. As a flag, a switch that sets `flagSets` (--no-background: false).
class BoolValue final : public SettingValue {
 public:
  BoolValue(Field<bool> f, bool flagSets) : f_(f), flagSets_(flagSets) {}
  SettingKind kind() const override { return SettingKind::Bool; }
  json write(const ViewerSettings& s) const override { return at(f_, s); }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (!v.is_boolean()) return "must be " + domain();
    f_(s) = v.get<bool>();
    return "";
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override { return "true or false"; }
  bool isSwitch() const override { return true; }
  bool switchValue() const override { return flagSets_; }
  double number(const ViewerSettings& s) const override { return at(f_, s) ? 1.0 : 0.0; }
  void setNumber(ViewerSettings& s, double v) const override { f_(s) = v != 0.0; }

 private:
  Field<bool> f_;
  bool flagSets_;
};

// One of a list of names, in any case (and aliases: the tone curve "none" is clamp); stored as the index
// (T: uint32_t or an enum of it) and written as the name.
template <class T>
class ChoiceValue final : public SettingValue {
 public:
  using Alias = ChoiceAlias;
  ChoiceValue(Field<T> f, std::span<const char* const> names, std::vector<Alias> aliases = {})
      : f_(f), names_(names), aliases_(std::move(aliases)) {}
  SettingKind kind() const override { return SettingKind::Choice; }
  json write(const ViewerSettings& s) const override {
    const uint32_t i = uint32_t(at(f_, s));
    return names_[i < names_.size() ? i : 0];
  }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (!v.is_string()) return "must be " + domain();
    const std::string name = asciiLower(v.get<std::string>());
    for (size_t i = 0; i < names_.size(); ++i)
      if (name == names_[i]) return f_(s) = T(i), "";
    for (const Alias& a : aliases_)
      if (name == a.name) return f_(s) = T(a.index), "";
    return "'" + v.get<std::string>() + "' is not " + domain();
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override {
    std::string list;
    for (const char* n : names_) list += (list.empty() ? "" : ", ") + std::string(n);
    return "one of " + list;
  }
  double number(const ViewerSettings& s) const override { return double(uint32_t(at(f_, s))); }
  void setNumber(ViewerSettings& s, double v) const override {
    f_(s) = T(uint32_t(std::clamp<long long>(std::llround(v), 0, (long long)names_.size() - 1)));
  }
  std::span<const char* const> names() const override { return names_; }

 private:
  Field<T> f_;
  std::span<const char* const> names_;
  std::vector<Alias> aliases_;
};

// A string: a path or a name.
class TextValue final : public SettingValue {
 public:
  TextValue(Field<std::string> f, bool nonEmpty) : f_(f), nonEmpty_(nonEmpty) {}
  SettingKind kind() const override { return SettingKind::Text; }
  json write(const ViewerSettings& s) const override { return at(f_, s); }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (!v.is_string() || (nonEmpty_ && v.get<std::string>().empty())) return "must be " + domain();
    f_(s) = v.get<std::string>();
    return "";
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override { return nonEmpty_ ? "a non-empty string" : "a string"; }

 private:
  Field<std::string> f_;
  bool nonEmpty_;
};

// Two values of two fields given together: [a, b] in a file, "A,B" or "WxH" as a flag (--checker, --size).
class PairValue final : public SettingValue {
 public:
  PairValue(std::shared_ptr<const SettingValue> a, std::shared_ptr<const SettingValue> b, const char* separators,
            const char* form)
      : a_(std::move(a)), b_(std::move(b)), separators_(separators), form_(form) {}
  SettingKind kind() const override { return SettingKind::Pair; }
  json write(const ViewerSettings& s) const override { return json::array({a_->write(s), b_->write(s)}); }
  std::string read(const json& v, ViewerSettings& s) const override {
    ViewerSettings t = s;
    if (!v.is_array() || v.size() != 2 || !a_->read(v[0], t).empty() || !b_->read(v[1], t).empty())
      return "must be " + domain();
    a_->copy(t, s);
    b_->copy(t, s);
    return "";
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override {
    a_->copy(from, to);
    b_->copy(from, to);
  }
  std::string domain() const override {
    std::string each = a_->domain();  // "a number in [0, 1]" -> "two numbers in [0, 1]"
    each.replace(0, 2, "two ");
    const size_t word = each.find("number");
    if (word != std::string::npos) each.insert(word + 6, "s");
    return std::string(form_) + ", " + each;
  }
  json fromText(const std::string& t) const override {
    const size_t cut = t.find_first_of(separators_);
    if (cut == std::string::npos || t.find_first_of(separators_, cut + 1) != std::string::npos) return json(t);
    return json::array({a_->fromText(t.substr(0, cut)), b_->fromText(t.substr(cut + 1))});
  }

 private:
  std::shared_ptr<const SettingValue> a_, b_;
  const char* separators_;
  const char* form_;
};

// A whole number or none.
class OptionalWholeValue final : public SettingValue {
 public:
  OptionalWholeValue(Field<std::optional<int>> f, long long lo, long long hi) : f_(f), whole_(nullptr, lo, hi) {}
  SettingKind kind() const override { return SettingKind::Whole; }
  json write(const ViewerSettings& s) const override {
    const std::optional<int>& v = at(f_, s);
    return v ? json(*v) : json(nullptr);
  }
  std::string read(const json& v, ViewerSettings& s) const override {
    if (v.is_null()) return f_(s).reset(), "";
    if (!whole_.accepts(v)) return "must be " + domain();
    f_(s) = int(v.get<long long>());
    return "";
  }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { f_(to) = at(f_, from); }
  std::string domain() const override { return whole_.domain() + ", or null (none)"; }
  json fromText(const std::string& t) const override { return t == "none" ? json(nullptr) : whole_.fromText(t); }
  double number(const ViewerSettings& s) const override {
    const std::optional<int>& v = at(f_, s);
    return v ? double(*v) : -1.0;
  }
  void setNumber(ViewerSettings& s, double v) const override {
    if (v < 0.0) f_(s).reset();
    else f_(s) = int(std::llround(v));
  }

 private:
  Field<std::optional<int>> f_;
  WholeValue<int> whole_;  // the checks
};

// Any JSON shape: the codec's own reader and writer.
class CustomValue final : public SettingValue {
 public:
  explicit CustomValue(SettingCodec c) : c_(c) {}
  SettingKind kind() const override { return SettingKind::Custom; }
  json write(const ViewerSettings& s) const override { return c_.write(s); }
  std::string read(const json& v, ViewerSettings& s) const override { return c_.read(v, s); }
  void copy(const ViewerSettings& from, ViewerSettings& to) const override { c_.copy(from, to); }
  std::string domain() const override { return c_.domain; }
  json fromText(const std::string& t) const override {  // a flag's text is the JSON itself
    json v = json::parse(t, nullptr, false);
    return v.is_discarded() ? json(t) : v;
  }

 private:
  SettingCodec c_;
};

}  // namespace

// ---- the types and widgets the rows are made of

SettingValuePtr number(Field<float> f, Interval r, double (*normalize)(double)) {
  return std::make_shared<NumberValue>(f, r, normalize);
}
SettingValuePtr whole(Field<int> f, long long lo, long long hi) { return std::make_shared<WholeValue<int>>(f, lo, hi); }
SettingValuePtr whole(Field<uint32_t> f, long long lo, long long hi) {
  return std::make_shared<WholeValue<uint32_t>>(f, lo, hi);
}
SettingValuePtr boolean(Field<bool> f, bool flagSets) { return std::make_shared<BoolValue>(f, flagSets); }
SettingValuePtr choice(Field<uint32_t> f, std::span<const char* const> names, std::vector<ChoiceAlias> aliases) {
  return std::make_shared<ChoiceValue<uint32_t>>(f, names, std::move(aliases));
}
SettingValuePtr choice(Field<RoughnessMode> f, std::span<const char* const> names) {
  return std::make_shared<ChoiceValue<RoughnessMode>>(f, names);
}
SettingValuePtr text(Field<std::string> f, bool nonEmpty) { return std::make_shared<TextValue>(f, nonEmpty); }
SettingValuePtr optionalWhole(Field<std::optional<int>> f, long long lo, long long hi) {
  return std::make_shared<OptionalWholeValue>(f, lo, hi);
}
SettingValuePtr custom(SettingCodec codec) { return std::make_shared<CustomValue>(codec); }
SettingValuePtr pair(SettingValuePtr a, SettingValuePtr b, const char* separators, const char* form) {
  return std::make_shared<PairValue>(std::move(a), std::move(b), separators, form);
}

SettingWidget slider(const char* label, double lo, double hi, const char* format, const char* tooltip) {
  SettingWidget w;
  w.kind = SettingWidget::Slider;
  w.label = label;
  w.lo = lo, w.hi = hi;
  w.format = format;
  w.tooltip = tooltip;
  return w;
}
SettingWidget logSlider(const char* label, double lo, double hi, const char* format) {
  SettingWidget w = slider(label, lo, hi, format);
  w.logarithmic = true;
  return w;
}
SettingWidget checkbox(const char* label, const char* tooltip) {
  SettingWidget w;
  w.kind = SettingWidget::Checkbox;
  w.label = label;
  w.tooltip = tooltip;
  return w;
}
SettingWidget combo(const char* label, std::vector<const char*> labels, const char* tooltip) {
  SettingWidget w;
  w.kind = SettingWidget::Combo;
  w.label = label;
  w.labels = std::move(labels);
  w.tooltip = tooltip;
  return w;
}
SettingWidget shownIf(SettingWidget w, bool (*shown)(const ViewerSettings&)) {
  w.shown = shown;
  return w;
}
SettingWidget panel(const char* section, SettingWidget w) {
  w.section = section;
  return w;
}

namespace {

bool checkerShown(const ViewerSettings& s) { return s.shading.roughnessMode == RoughnessMode::Checker; }
bool splitShown(const ViewerSettings& s) { return s.views.splitView; }
bool errorShown(const ViewerSettings& s) { return s.views.errorView; }
void selectUniform(ViewerSettings& s) { s.shading.roughnessMode = RoughnessMode::Uniform; }
void selectChecker(ViewerSettings& s) { s.shading.roughnessMode = RoughnessMode::Checker; }

constexpr unsigned kScene = kSceneCommands;
#define FIELD DIFFENV_FIELD

// ================================================================================================================
// THE TABLE. One row per setting, in the order messages and --help list them (in sections: the scene, the
// roughness, the rest of the shading, the display, the viewer, the kernel views).
//
// How to add a setting: give it a member in the struct it belongs to (ShadingSettings or DisplaySettings in
// renderer/core/settings.h, what the renderer reads; ViewerSettings, ViewSettings or FrameBudget in
// app/cli/settings.h), with its default as the member's initial value; then add ONE row to a section below:
//
//   {.key = "backgroundRoughness",                // in the viewer's settings file and recipes' "settings"
//    .flag = "--background-roughness",            // its flag ("--no-x" for a boolean that the flag turns off)
//    .flagArg = "T",                              // the flag's argument in --help
//    .help = "blur the background as a surface of roughness T (default 0)",
//    .commands = kRender | kViewer,               // the commands that take the flag (kSceneCommands: render,
//                                                 // reference and the viewer; kBench, kCompare)
//    .value = number(FIELD(shading.backgroundRoughness), {0, 1}),        // its type, range, member
//    .widget = panel("display", slider("background roughness", 0, 1, "%.3f"))},  // its control, if any
//
// That is all the flag, the settings file, the recipe, --print-settings and the panel need: the flag is parsed
// and checked by the row, the file and the recipe read and write the key, the flags given override a file, the
// panel draws the widget in its section. Then use the value in the renderer or the shader, add a README line,
// and a test of what it does (app/cli/settings_table_test.cpp already checks every row's reading, writing and
// flag). The types:
//   number(FIELD(m), {lo, hi})        a float; {0, 1e6, true}: open below; {0, kInf}: no top; a third argument
//                                     normalises what is read (wrapDegrees: an angle in (-180, 180])
//   whole(FIELD(m), lo, hi)           an int or uint32_t
//   optionalWhole(FIELD(m), lo, hi)   a std::optional<int>: JSON null and the flag's "none" unset it
//   boolean(FIELD(m))                 a flag without a value that sets true; boolean(FIELD(m), false): --no-x
//   choice(FIELD(m), kNames)          one of the names (an enum, stored as the index; read in any case)
//   text(FIELD(m))                    a path or a name; text(FIELD(m), true): not empty
//   pair(a, b, ",", "A,B")            two of the above as one flag ("--checker A,B"; [a, b] in a timeline)
//   custom({write, read, copy, domain})  any JSON shape (a map of bookmarks per model): the functions say how
// A row without .key is a flag only (--checker, --size: they set keyed rows); one without .flag a file field
// only. Widgets: slider, logSlider, checkbox, combo; panel("section", w) draws it with its section (ui.cpp
// draws the others where it names their key); shownIf(w, predicate) only sometimes. .timeline makes it a field
// of the demo timeline (TimelineField: its key there, a ramp [from, to], added to the viewer's value); .onSet is
// what a flag or the panel also changes when they set it (--roughness: the uniform source).
// ================================================================================================================
std::vector<Setting> sceneRows() {
  return {
      {.key = "model",
       .flag = "scene",
       .flagArg = "SCENE",
       .help = "a .gltf/.glb model, or 'sphere' (default)",
       .commands = kScene,
       .value = text(FIELD(model), true)},
      {.key = "environment",
       .flag = "--env",
       .flagArg = "FILE|NAME",
       .help = "environment: Radiance .hdr or OpenEXR lat-long file, or an installed name (e.g. courtyard); default: "
               "the built-in one",
       .commands = kScene,
       .value = text(FIELD(env))},
      {.flag = "--size",
       .flagArg = "WxH",
       .help = "image size WxH (default 800x600)",
       .commands = kScene,
       .value = pair(whole(FIELD(windowWidth), 1, 16384), whole(FIELD(windowHeight), 1, 16384), "xX", "WxH")},
  };
}

std::vector<Setting> roughnessRows() {
  return {
      {.key = "roughnessSource",
       .value = choice(FIELD(shading.roughnessMode), kRoughnessSourceNames),
       .widget = panel("shading", combo("roughness source"))},
      {.key = "roughness",
       .flag = "--roughness",
       .flagArg = "T",
       .help = "uniform roughness t in [0, 1] everywhere",
       .commands = kScene,
       .value = number(FIELD(shading.uniformRoughness), {0, 1}),
       .widget = panel("shading", slider("roughness", 0, 1, "%.3f")),
       .timeline = {.key = "roughness", .ramp = true},
       .onSet = selectUniform},
      {.flag = "--checker",
       .flagArg = "A,B",
       .help = "checker of two roughness values A,B over the UVs (the paper's fig 5)",
       .commands = kScene,
       .value = pair(number(FIELD(shading.checkerA), {0, 1}), number(FIELD(shading.checkerB), {0, 1}), ",", "A,B"),
       .onSet = selectChecker,
       .excludes = "--roughness"},
      {.key = "checkerA",
       .value = number(FIELD(shading.checkerA), {0, 1}),
       .widget = panel("shading", shownIf(slider("checker A", 0, 1, "%.3f"), checkerShown))},
      {.key = "checkerB",
       .value = number(FIELD(shading.checkerB), {0, 1}),
       .widget = panel("shading", shownIf(slider("checker B", 0, 1, "%.3f"), checkerShown))},
      {.key = "checkerScale",
       .flag = "--checker-scale",
       .flagArg = "S",
       .help = "checker squares per UV unit (default 8)",
       .commands = kScene,
       .value = number(FIELD(shading.checkerScale), {0, 1e6, true}),
       .widget = panel("shading", shownIf(logSlider("checker scale", 0.5, 64, "%.1f"), checkerShown)),
       .timeline = {.key = "checker_scale", .where = TimelineField::Both}},
  };
}

std::vector<Setting> shadingRows() {
  return {
      {.key = "method",
       .flag = "--method",
       .flagArg = "NAME",
       .help = "estimator: paper (default), stratified, filtered, prefiltered",
       .commands = kScene,
       .value = choice(FIELD(shading.method), kMethodNames),
       .widget = panel("shading", combo("estimator")),
       .timeline = {.key = "method"}},
      {.key = "samples",
       .flag = "--samples",
       .flagArg = "N",
       .help = "cone samples per pixel per frame (default 16)",
       .commands = kScene,
       .value = whole(FIELD(shading.samples), 1, 65536),
       .widget = panel("shading", logSlider("samples / pixel", 1, 1024, "%d")),
       .timeline = {.key = "samples"}},
      {.key = "seed",
       .flag = "--seed",
       .flagArg = "S",
       .help = "seed of the sample sequence (default 1)",
       .commands = kScene,
       .value = whole(FIELD(shading.seed), 0, 4294967295ll),
       .timeline = {.key = "seed", .where = TimelineField::Top}},
      {.key = "luminanceClamp",
       .flag = "--luminance-clamp",
       .flagArg = "L",
       .help = "cap each sample's luminance (0: off, the default)",
       .commands = kScene,
       .value = number(FIELD(shading.luminanceClamp), {0, kInf})},
      {.key = "normalMaps",
       .flag = "--no-normal-maps",
       .help = "ignore the materials' normal maps (they are not even opened), to compare with and without",
       .commands = kScene,
       .value = boolean(FIELD(shading.normalMaps), false),
       .widget =
           panel("shading", checkbox("normal maps", "the materials' normal maps (off: the interpolated normals)"))},
      {.key = "tint",
       .flag = "--tint",
       .flagArg = "NAME",
       .help = "none (default: the paper's model, the reflection alone) or basecolor (the reflection times the "
               "material's base colour, factor x texture)",
       .commands = kScene,
       .value = choice(FIELD(shading.tint), kTintNames),
       .widget = panel(
           "shading",
           combo("tint", {"none", "base colour"},
                 "none: the paper's model, the reflection alone; base colour: times the material's base colour"))},
  };
}

std::vector<Setting> displayRows() {
  return {
      {.key = "exposure",
       .flag = "--exposure",
       .flagArg = "EV",
       .help = "exposure in EV for tone-mapped output (default 0)",
       .commands = kScene | kCompare,
       .value = number(FIELD(display.exposureEv), {-40, 40}),
       .widget = panel("display", slider("exposure (EV)", -10, 10, "%.2f"))},
      {.key = "tonemap",
       .flag = "--tonemap",
       .flagArg = "NAME",
       .help = "tone curve: aces, reinhard, clamp, neutral, agx (default aces)",
       .commands = kScene | kBench | kCompare,
       .value = choice(FIELD(display.tonemap), kTonemapNames, {{"none", DE_TONEMAP_CLAMP}}),
       .widget = panel("display", combo("tone mapper"))},
      {.key = "background",
       .flag = "--no-background",
       .help = "black background (alpha 0) instead of the environment",
       .commands = kScene,
       .value = boolean(FIELD(shading.background), false),
       .widget = panel("display", checkbox("background"))},
      {.key = "envRotation",
       .flag = "--env-rotation",
       .flagArg = "DEG",
       .help = "turn the environment about +Y by DEG degrees (the lookup for direction d reads the map at R_y(-DEG) "
               "d; default 0)",
       .commands = kScene | kBench,
       .value = number(FIELD(shading.envRotationDeg), {-1e6, 1e6}, wrapDegrees),
       .widget = panel("display", slider("environment rotation", -180, 180, "%.1f deg",
                                         "about +Y; Shift + left drag in the view turns it too")),
       .timeline = {.key = "env_rotation_deg", .ramp = true, .adds = true}},
  };
}

std::vector<Setting> viewerRows() {
  return {
      {.key = "accumulate", .value = boolean(FIELD(accumulate)), .widget = checkbox("accumulate")},
      {.key = "previewScale",
       .value = number(FIELD(previewScale), {0.1, 1}),
       .widget = slider("preview scale", 0.25, 1, "%.2f", "internal resolution while dragging (1 = off)")},
      {.key = "frameBudget",
       .flag = "--no-frame-budget",
       .help = "viewer: no frame budget (the preview scale while dragging, the chosen estimator always)",
       .commands = kViewer,
       .value = boolean(FIELD(budget.enabled), false),
       .widget = panel("frame budget",
                       checkbox("frame budget",
                                "while the view moves, pick size, samples and estimator to hold the target interval"))},
      // Its flag is the viewer's --frame-target MS|mirror (ViewerOptions: `mirror` is the benchmark's).
      {.key = "frameTargetMs",
       .value = number(FIELD(budget.targetMs), {kMinTargetMs, kMaxTargetMs}),
       .widget = panel("frame budget", logSlider("target (ms)", kMinTargetMs, 200, "%.0f"))},
      {.key = "pinEstimator",
       .flag = "--pin-estimator",
       .help = "viewer: the frame budget keeps the chosen estimator while moving (--method pins it too)",
       .commands = kViewer,
       .value = boolean(FIELD(budget.pinEstimator)),
       .widget = panel("frame budget",
                       checkbox("pin estimator", "keep the chosen estimator while moving (--method pins it too)"))},
      {.key = "showPanel",
       .flag = "--hide-panel",
       .help = "viewer: start with the panel hidden (H toggles it)",
       .commands = kViewer,
       .value = boolean(FIELD(showPanel), false)},
      {.key = "windowWidth", .value = whole(FIELD(windowWidth), 64, 16384)},
      {.key = "windowHeight", .value = whole(FIELD(windowHeight), 64, 16384)},
  };
}

// The kernel views (app/viewer/kernel_views.cpp).
std::vector<Setting> viewRows() {
  return {
      {.key = "splitView",
       .value = boolean(FIELD(views.splitView)),
       .widget =
           panel("split view",
                 checkbox("split view",
                          "left: the estimator above; right: this one; same camera, same samples; drag the divider"))},
      {.key = "splitMethod",
       .value = choice(FIELD(views.splitMethod), kMethodNames),
       .widget = panel("split view", shownIf(combo("right estimator"), splitShown))},
      {.key = "splitPosition",
       .value = number(FIELD(views.splitPosition), {0.05, 0.95}),
       .widget = panel("split view", shownIf(slider("divider", 0.05, 0.95, "%.2f"), splitShown))},
      {.key = "coneView",
       .value = boolean(FIELD(views.coneView)),
       .widget = panel("cone view", checkbox("cone view (click a pixel)"))},
      {.key = "errorView",
       .value = boolean(FIELD(views.errorView)),
       .widget =
           panel("error view",
                 checkbox("error view",
                          "heat map of the display error against the exact expectation (CPU reference, background)"))},
      {.key = "errorReduction",
       .value = whole(FIELD(views.errorReduction), 2, 16),
       .widget = panel("error view", shownIf(slider("reference 1/k", 2, 16, "1/%d",
                                                    "the reference is computed at 1/k of the window per side"),
                                             errorShown))},
      {.key = "errorOpacity",
       .value = number(FIELD(views.errorOpacity), {0, 1}),
       .widget = panel("error view", shownIf(slider("heat map opacity", 0, 1, "%.2f"), errorShown))},
      {.key = "errorScale",
       .value = number(FIELD(views.errorScale), {0, 1}),
       .widget =
           [] {
             SettingWidget w = panel("error view", shownIf(logSlider("error scale", 0, 1, "%.3f"), errorShown));
             w.zeroFormat = "auto";
             return w;
           }()},
  };
}

std::vector<Setting> makeTable() {
  std::vector<Setting> table;
  for (auto rows : {sceneRows, roughnessRows, shadingRows, displayRows, viewerRows, viewRows})
    for (Setting& row : rows()) table.push_back(std::move(row));
  return table;
}

}  // namespace

// ---- rows

json Setting::write(const ViewerSettings& s) const { return value->write(s); }
std::string Setting::read(const json& v, ViewerSettings& s) const { return value->read(v, s); }
void Setting::copy(const ViewerSettings& from, ViewerSettings& to) const { value->copy(from, to); }
std::string Setting::domain() const { return value->domain(); }
std::string Setting::readFlagText(const std::string& text, ViewerSettings& s) const {
  return value->read(value->fromText(text), s);
}
SettingKind Setting::kind() const { return value->kind(); }
bool Setting::isSwitch() const { return value->isSwitch(); }
bool Setting::switchSets() const { return value->switchValue(); }

std::span<const Setting> settingTable() {
  static const std::vector<Setting> table = makeTable();
  return table;
}

const Setting* findSettingKey(const std::string& key, std::span<const Setting> table) {
  for (const Setting& row : table)
    if (row.key && key == row.key) return &row;
  return nullptr;
}

const Setting* findSettingFlag(const std::string& flag, std::span<const Setting> table) {
  for (const Setting& row : table)
    if (row.flag && flag == row.flag) return &row;
  return nullptr;
}

const Setting& setting(const std::string& key) {
  if (const Setting* row = findSettingKey(key)) return *row;
  throw std::logic_error("no setting '" + key + "' in the table");
}

// ---- the settings file and the recipe

json writeSettings(const ViewerSettings& s, std::span<const Setting> table) {
  json j = json::object();
  for (const Setting& row : table)
    if (row.key) j[row.key] = row.write(s);
  return j;
}

std::vector<SettingProblem> readSettings(const json& j, ViewerSettings& s, std::span<const Setting> table) {
  std::vector<SettingProblem> problems;
  for (const Setting& row : table) {
    if (!row.key) continue;
    auto it = j.find(row.key);
    if (it == j.end()) continue;
    if (std::string what = row.read(*it, s); !what.empty()) problems.push_back({row.key, what});
  }
  return problems;
}

// ---- the command line

void addSettingFlags(CLI::App& app, ViewerSettings& values, unsigned command, const std::string& group,
                     std::span<const Setting> table) {
  for (const Setting& row : table) {
    if (!row.flag || !(row.commands & command)) continue;
    const Setting* r = &row;
    CLI::Option* opt = nullptr;
    if (row.value->isSwitch()) {
      opt = app.add_flag_callback(
          row.flag,
          [r, &values] {
            r->value->setNumber(values, r->value->switchValue() ? 1.0 : 0.0);
            if (r->onSet) r->onSet(values);
          },
          row.help);
    } else {
      opt = app.add_option_function<std::string>(
          row.flag,
          [r, &values](const std::string& text) {
            r->readFlagText(text, values);  // checked by the validator below
            if (r->onSet) r->onSet(values);
          },
          row.help);
      opt->check(CLI::Validator(
          [r](std::string& text) {
            ViewerSettings scratch;
            return r->readFlagText(text, scratch);
          },
          ""));
      if (!settingNames(row).empty()) {
        std::string names;
        for (const char* n : settingNames(row)) names += (names.empty() ? "" : "|") + std::string(n);
        opt->type_name(names);
      } else {
        opt->type_name(row.flagArg ? row.flagArg : "VALUE");
      }
    }
    // The flags that only the viewer takes stay with its own options in --help.
    if (!group.empty() && (row.commands & kSceneCommands)) opt->group(group);
    if (row.excludes)
      if (CLI::Option* other = app.get_option_no_throw(row.excludes)) opt->excludes(other);
  }
}

void applyGivenFlags(const ViewerSettings& flags, const std::set<std::string>& given, ViewerSettings& to,
                     std::span<const Setting> table) {
  for (const Setting& row : table) {
    if (!row.flag || !given.count(row.flag)) continue;
    row.copy(flags, to);
    if (row.onSet) row.onSet(to);
  }
}

// ---- the panel and the timeline

double settingNumber(const Setting& row, const ViewerSettings& s) { return row.value->number(s); }

void setSettingNumber(const Setting& row, ViewerSettings& s, double v) {
  row.value->setNumber(s, v);
  if (row.onSet) row.onSet(s);
}

std::span<const char* const> settingNames(const Setting& row) { return row.value->names(); }

std::vector<const Setting*> timelineSettings(std::span<const Setting> table) {
  std::vector<const Setting*> out;
  for (const Setting& row : table)
    if (row.timeline.key) out.push_back(&row);
  return out;
}

std::string readTimelineField(const Setting& row, const json& v, ViewerSettings& from, ViewerSettings& to) {
  const auto* n = dynamic_cast<const NumberValue*>(row.value.get());
  if (!row.timeline.ramp || !n) {
    if (std::string what = row.read(v, from); !what.empty()) return what;
    row.copy(from, to);
    return "";
  }
  const json& a = v.is_array() && v.size() == 2 ? v[0] : v;
  const json& b = v.is_array() && v.size() == 2 ? v[1] : v;
  ViewerSettings scratch;
  if ((v.is_array() && v.size() != 2) || !row.read(a, scratch).empty() || !row.read(b, scratch).empty())
    return "must be a number or [from, to], each in " + n->interval().text();
  n->storeRaw(from, a.get<double>());
  n->storeRaw(to, b.get<double>());
  return "";
}

void blendTimelineFields(const ViewerSettings& from, const ViewerSettings& to, double e, ViewerSettings& out) {
  for (const Setting* row : timelineSettings()) {
    const auto* n = dynamic_cast<const NumberValue*>(row->value.get());
    if (!row->timeline.ramp || !n) {
      row->copy(from, out);
      continue;
    }
    const double a = n->number(from), b = n->number(to);
    n->setNumber(out, n->normalized(a + (b - a) * e));
  }
}

void applyTimelineFields(const ViewerSettings& timeline, ViewerSettings& base) {
  for (const Setting* row : timelineSettings()) {
    if (row->timeline.adds) row->value->setNumber(base, row->value->number(base) + row->value->number(timeline));
    else row->copy(timeline, base);
  }
}

void copyAddedFields(const ViewerSettings& from, ViewerSettings& to) {
  for (const Setting* row : timelineSettings())
    if (row->timeline.adds) row->copy(from, to);
}

void addedFieldsBase(const ViewerSettings& shown, const ViewerSettings& timeline, ViewerSettings& base) {
  for (const Setting* row : timelineSettings())
    if (row->timeline.adds) row->value->setNumber(base, row->value->number(shown) - row->value->number(timeline));
}

}  // namespace diffenv
