// settings_table.h — the table of settings: one row per setting (app/cli/settings_table.cpp, where the comment
// at the table says how to add one). From the rows come the command-line flags of every command, the viewer's
// settings file and the screenshot recipe (reader and writer), --print-settings, the panel's widgets
// (app/viewer/ui.cpp) and the demo timeline's fields (app/demo/timeline.cpp), by app/cli/setting_types.cpp.
// Every reader checks a value with the same function, so a bad value reads the same everywhere:
// "FILE: FIELD: what is wrong".
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/settings.h"

namespace CLI {
class App;
}

namespace diffenv {

// The commands that take a setting's flag (the viewer's command line also runs --demo).
enum SettingCommand : unsigned {
  kRender = 1u,
  kReference = 2u,
  kBench = 4u,
  kViewer = 8u,
  kCompare = 16u,
};
inline constexpr unsigned kSceneCommands = kRender | kReference | kViewer;

// The panel's control for a setting (app/viewer/ui.cpp draws it).
struct SettingWidget {
  enum Kind { None, Slider, Checkbox, Combo } kind = None;
  const char* label = nullptr;
  double lo = 0.0, hi = 0.0;         // a slider's range (it may be narrower than what the setting accepts)
  const char* format = nullptr;      // a slider's printf format
  bool logarithmic = false;          // a slider's scale
  const char* zeroFormat = nullptr;  // a slider's text while the value is 0 (errorScale: "auto")
  std::vector<const char*> labels;   // a combo's entries (default: the setting's names)
  const char* tooltip = nullptr;
  bool (*shown)(const ViewerSettings&) = nullptr;  // drawn only when this says so (nullptr: always)
  // The panel's section it is drawn in, in the table's order (app/viewer/ui.cpp: settingWidgets); nullptr:
  // only where the panel asks for it by its key.
  const char* section = nullptr;
};

// A field of the demo timeline (app/demo/timeline.h) that is this setting.
struct TimelineField {
  const char* key = nullptr;                          // its name in the timeline file
  enum Where { Segment, Top, Both } where = Segment;  // in a segment, at the top (the default), or both
  bool ramp = false;  // a number (held) or [from, to] (eased over the segment); a segment without it holds where
                      // the last one ended
  bool adds = false;  // the demo adds it to the viewer's (or the command line's) value instead of replacing it
};

// What kind of value a setting holds.
enum class SettingKind { Number, Whole, Bool, Choice, Text, Pair, Custom };

class SettingValue;  // the type of a setting: what it accepts, how it is read and written (settings_table.cpp)
using SettingValuePtr = std::shared_ptr<const SettingValue>;

// The member of ViewerSettings a row lives in: DIFFENV_FIELD(shading.uniformRoughness).
#define DIFFENV_FIELD(path) +[](ViewerSettings& s) -> decltype(auto) { return (s.path); }
template <class T>
using SettingField = T& (*)(ViewerSettings&);

// The types of settings (the table's comment says how to use them).
struct Interval {  // [lo, hi], (lo, hi] with loOpen; hi = infinity: no upper bound
  double lo, hi;
  bool loOpen = false;
  bool contains(double v) const;
  std::string text() const;  // "[0, 1]", "(0, 1e6]", ">= 0"
};
SettingValuePtr number(SettingField<float> f, Interval range, double (*normalize)(double) = nullptr);
SettingValuePtr whole(SettingField<int> f, long long lo, long long hi);
SettingValuePtr whole(SettingField<uint32_t> f, long long lo, long long hi);
SettingValuePtr boolean(SettingField<bool> f, bool flagSets = true);  // flagSets false: a --no-X flag
struct ChoiceAlias {
  const char* name;  // another name for...
  uint32_t index;    // ...this one
};
SettingValuePtr choice(SettingField<uint32_t> f, std::span<const char* const> names,
                       std::vector<ChoiceAlias> aliases = {});
SettingValuePtr choice(SettingField<RoughnessMode> f, std::span<const char* const> names);
SettingValuePtr text(SettingField<std::string> f, bool nonEmpty = false);
// A whole number or none (JSON null; the flag's text "none"): a setting that may be unset.
SettingValuePtr optionalWhole(SettingField<std::optional<int>> f, long long lo, long long hi);
// Any JSON shape (a map of bookmarks per model, say): the row's reader, writer and copy written out.
struct SettingCodec {
  nlohmann::json (*write)(const ViewerSettings&);
  std::string (*read)(const nlohmann::json& v, ViewerSettings& s);  // "" or what is wrong; s unchanged then
  void (*copy)(const ViewerSettings& from, ViewerSettings& to);
  const char* domain;  // what it accepts, for messages: "an object of model -> [bookmark, ...]"
};
SettingValuePtr custom(SettingCodec codec);
// Two values as one flag ("A,B" split at `separators`, `form` in messages) and [a, b] in a file.
SettingValuePtr pair(SettingValuePtr a, SettingValuePtr b, const char* separators, const char* form);

struct Setting {
  const char* key = nullptr;      // in the viewer's settings file and the recipe's "settings"; nullptr: a flag only
  const char* flag = nullptr;     // "--roughness", "--no-background"; "scene": the positional SCENE; nullptr: none
  const char* flagArg = nullptr;  // the flag's argument in --help ("T", "A,B")
  const char* help = nullptr;     // the flag's --help text
  unsigned commands = 0;          // SettingCommand bits: where the flag is taken
  SettingValuePtr value;
  SettingWidget widget;
  TimelineField timeline;
  // What else a flag or the panel changes when they set it (--roughness: the uniform roughness source); the
  // readers of files do not.
  void (*onSet)(ViewerSettings&) = nullptr;
  const char* excludes = nullptr;  // a flag that cannot be given with this one

  // The field itself: checked, normalised (an angle wrapped to (-180, 180]), stored.
  nlohmann::json write(const ViewerSettings& s) const;                 // as the settings file writes it
  std::string read(const nlohmann::json& v, ViewerSettings& s) const;  // "" or what is wrong (s unchanged then)
  // The flag's text, read as the JSON value it stands for ("0.3" as 0.3, "0,0.6" as [0, 0.6]).
  std::string readFlagText(const std::string& text, ViewerSettings& s) const;
  SettingKind kind() const;
  bool isSwitch() const;    // a flag without a value (--no-background, --pin-estimator)
  bool switchSets() const;  // what such a flag sets the field to (false for a --no-X flag)
  void copy(const ViewerSettings& from, ViewerSettings& to) const;  // this setting's field(s) only
  std::string domain() const;  // what it accepts, as messages say it: "a number in [0, 1]", "one of a, b"
};

// The table: every setting diffenv has, in the order the panel and the messages list them.
std::span<const Setting> settingTable();
// The row of a settings-file key or of a flag ("--roughness"); nullptr if none. setting() throws
// std::logic_error for a key that is not in the table (a typo in the code, not the user's input).
const Setting* findSettingKey(const std::string& key, std::span<const Setting> table = settingTable());
const Setting* findSettingFlag(const std::string& flag, std::span<const Setting> table = settingTable());
const Setting& setting(const std::string& key);

// ---- the settings file and the recipe

// Every keyed setting of `table`, as the settings file holds them (floats as their shortest decimal).
nlohmann::json writeSettings(const ViewerSettings& s, std::span<const Setting> table = settingTable());
// Reads the keys of `j` that are in `table` into `s`; a bad one keeps its value and is listed (in the
// table's order). Keys not in the table are left to the caller.
struct SettingProblem {
  std::string field, what;  // the key, and what is wrong with its value
};
std::vector<SettingProblem> readSettings(const nlohmann::json& j, ViewerSettings& s,
                                         std::span<const Setting> table = settingTable());

// ---- the command line

// Adds the flag of every row of `table` that `command` takes to `app`, in the help group `group` (the viewer's
// own ones, which no other command takes, in the default group). Each stores into `values` as it is parsed,
// checked by the row's reader (the same message as a bad value in a file) and with its onSet.
void addSettingFlags(CLI::App& app, ViewerSettings& values, unsigned command, const std::string& group,
                     std::span<const Setting> table = settingTable());
// `to` with the settings of the flags in `given` (flag names, "scene" for SCENE) taken from `flags`, each with
// its onSet: the command line over a settings file or a recipe.
void applyGivenFlags(const ViewerSettings& flags, const std::set<std::string>& given, ViewerSettings& to,
                     std::span<const Setting> table = settingTable());

// ---- the panel and the timeline: a setting's value as a number (whole numbers, booleans as 0 and 1,
// choices as their index); set with the row's normalisation, then its onSet.
double settingNumber(const Setting& row, const ViewerSettings& s);
void setSettingNumber(const Setting& row, ViewerSettings& s, double v);
// A choice's names (empty for the other kinds).
std::span<const char* const> settingNames(const Setting& row);

// The rows that are fields of the demo timeline.
std::vector<const Setting*> timelineSettings(std::span<const Setting> table = settingTable());
// A ramp field: `v` is a number or [from, to], each checked by the row; the values go to `from` and `to`.
// Other fields: `v` read into both. "" or what is wrong.
std::string readTimelineField(const Setting& row, const nlohmann::json& v, ViewerSettings& from, ViewerSettings& to);
// Every timeline field of `out` from a segment's `from` and `to` at eased progress `e` in [0, 1]: ramps
// interpolated (then normalised and kept in range), the others as `from` holds them.
void blendTimelineFields(const ViewerSettings& from, const ViewerSettings& to, double e, ViewerSettings& out);
// `base` with the timeline fields of `timeline`: replaced, or added where the field says so.
void applyTimelineFields(const ViewerSettings& timeline, ViewerSettings& base);
// The added fields (TimelineField::adds) only: copied from `from`; and the `base` they add to for which
// applyTimelineFields(timeline, base) gives `shown` (the demo resuming from where the user left them).
void copyAddedFields(const ViewerSettings& from, ViewerSettings& to);
void addedFieldsBase(const ViewerSettings& shown, const ViewerSettings& timeline, ViewerSettings& base);

// Builds the rows' widgets.
SettingWidget slider(const char* label, double lo, double hi, const char* format, const char* tooltip = nullptr);
SettingWidget logSlider(const char* label, double lo, double hi, const char* format);
SettingWidget checkbox(const char* label, const char* tooltip = nullptr);
SettingWidget combo(const char* label, std::vector<const char*> labels = {}, const char* tooltip = nullptr);
SettingWidget shownIf(SettingWidget w, bool (*shown)(const ViewerSettings&));
SettingWidget panel(const char* section, SettingWidget w);  // drawn in that section of the panel

// The shortest decimal that reads back as the same float (0.6, not 0.6000000238418579) or double: for the
// settings file, flag strings and messages.
double shortestFloat(float v);
std::string numberText(double v);

}  // namespace diffenv
