// setting_types.cpp — what the table of settings is made of (the types of values: how each is checked, read,
// written and given as a flag; the widgets) and what is derived from it: the flags, the settings file's and
// the recipe's fields, the panel's values, the demo timeline's fields. The rows: app/cli/settings_table.cpp.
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
