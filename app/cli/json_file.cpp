// json_file.cpp — reading JSON files with one-line errors; the atomic write (temporary file, then rename).
#include "app/cli/json_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;

nlohmann::json readJsonFile(const std::string& path, uint64_t maxBytes, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError{path + ": no such " + what + " file"};
  if (!fs::is_regular_file(path, ec)) throw InputError{path + ": not a file"};
  if (fs::file_size(path, ec) > maxBytes)
    throw InputError{path + ": larger than " + std::to_string(maxBytes >> 20) + " MiB, not a " + what + " file"};
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  if (!f && !f.eof()) throw InputError{path + ": cannot read the " + what + " file"};
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError{path + ": not valid JSON (at byte " + std::to_string(e.byte) + ")"};
  }
}

std::string writeFileAtomically(const std::string& path, const std::string& text, const std::string& what) {
  const fs::path dest(path);
  std::error_code ec;
  if (!dest.parent_path().empty()) fs::create_directories(dest.parent_path(), ec);
  const fs::path temp = dest.parent_path() / ("." + dest.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      fs::remove(temp, ec);
      return path + ": cannot write the " + what;
    }
  }
  fs::rename(temp, dest, ec);
  if (ec) {
    fs::remove(temp, ec);
    return path + ": cannot replace the " + what + " (" + ec.message() + ")";
  }
  return {};
}

}  // namespace diffenv
