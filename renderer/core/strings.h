// strings.h — the text helpers every layer needs: ASCII lower case, a path's lower-case extension.
#pragma once
#include <filesystem>
#include <string>

namespace diffenv {

// "Paper" -> "paper": ASCII only (names of methods, tone curves, file types), independent of the locale.
inline std::string asciiLower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

// ".exr" for "a/B.EXR": the extension, lower case, with its dot ("" when none).
inline std::string lowerExtension(const std::string& path) {
  return asciiLower(std::filesystem::path(path).extension().string());
}

}  // namespace diffenv
