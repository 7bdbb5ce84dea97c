// fuzz_common.h — shared by the fuzz targets: a private folder for the input file, invariant checks that abort.
#pragma once
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace diffenv::fuzz {

// A folder of our own under $TMPDIR (or /tmp), removed at exit.
inline const std::string& privateDir() {
  static const std::string* dir = [] {  // never destroyed: the atexit handler still needs it
    const char* t = std::getenv("TMPDIR");
    auto* tmpl = new std::string(std::string(t && *t ? t : "/tmp") + "/diffenv-fuzz-XXXXXX");
    if (!mkdtemp(tmpl->data())) std::abort();
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(privateDir(), ec);
    });
    return tmpl;
  }();
  return *dir;
}

inline void writeFile(const std::string& path, const void* data, size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), std::streamsize(size));
  if (!f) std::abort();
}

// An invariant of the loaders' contract broke: report and abort (libFuzzer saves the input).
[[noreturn]] inline void broken(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "diffenv fuzz: invariant broken: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

// Errors are one line that starts with the path of the file.
inline void checkError(const std::string& error, const std::string& path) {
  if (error.find('\n') != std::string::npos || error.find('\r') != std::string::npos) broken("multi-line error", error);
  if (error.rfind(path + ": ", 0) != 0) broken("error does not name the file", error);
  if (error.size() < path.size() + 4) broken("error without a cause", error);
}

}  // namespace diffenv::fuzz
