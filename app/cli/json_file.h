// json_file.h — the JSON files diffenv reads and writes (the viewer's settings file, recipes, timelines):
// read with a size limit and one-line errors, written atomically.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace diffenv {

// The JSON in `path`; throws InputError "PATH: what is wrong" (no such file, not a file, larger than
// `maxBytes`, unreadable, not valid JSON (at byte N)). `what` names the kind of file in messages ("timeline").
nlohmann::json readJsonFile(const std::string& path, uint64_t maxBytes, const std::string& what);

// Writes `text` to `path` atomically: a temporary file beside it, then rename, so a reader sees the old file
// or the new one, never half of one; creates the folder. "" on success, else a one-line error naming `what`.
std::string writeFileAtomically(const std::string& path, const std::string& text, const std::string& what);

}  // namespace diffenv
