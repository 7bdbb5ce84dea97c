// data_dirs.cpp — the data roots: beside the executable, XDG data directories, DIFFENV_ASSET_DIR, the source tree.
#include "renderer/io/data_dirs.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace diffenv {

namespace fs = std::filesystem;

namespace {

void addList(std::vector<fs::path>& out, const char* list, const char* fallback, const char* sub) {
  std::string s = list && *list ? list : fallback;
  for (size_t start = 0; start <= s.size();) {
    size_t end = std::min(s.find(':', start), s.size());
    // The XDG spec says relative entries are invalid and must be ignored.
    if (end > start && s[start] == '/') out.push_back(fs::path(s.substr(start, end - start)) / sub);
    start = end + 1;
  }
}

// PREFIX/share/diffenv for PREFIX/bin/diffenv ("" when the executable's folder is unknown).
fs::path besideExecutable() {
  std::string exe = executableDir();
  return exe.empty() ? fs::path() : fs::path(exe).parent_path() / "share" / "diffenv";
}

// Where the binary stands: still in its build folder (the source tree comes first), installed (the source
// tree is never read, even while it exists), or neither (a copied binary: the source tree comes last).
enum class Where { BuildTree, Installed, Elsewhere };

Where where() {
  std::error_code ec;
#ifdef DIFFENV_BUILD_DIR
  std::string exe = executableDir();
  if (!exe.empty() && fs::equivalent(exe, DIFFENV_BUILD_DIR, ec)) return Where::BuildTree;
#endif
  fs::path beside = besideExecutable();
  return !beside.empty() && fs::is_directory(beside, ec) ? Where::Installed : Where::Elsewhere;
}

// The source tree's copy of something ("" when there is no source tree or the binary is installed).
std::string inSourceTree(Where w, const std::string& relative) {
#ifdef DIFFENV_SOURCE_DIR
  std::error_code ec;
  fs::path p = fs::path(DIFFENV_SOURCE_DIR) / relative;
  if (w != Where::Installed && fs::exists(p, ec)) return p.string();
#endif
  (void)w, (void)relative;
  return {};
}

std::string installedOrSource(const std::string& installed, const std::string& inSource) {
  const Where w = where();
  if (w == Where::BuildTree)
    if (std::string s = inSourceTree(w, inSource); !s.empty()) return s;
  if (std::string p = findData(installed); !p.empty()) return p;
  return inSourceTree(w, inSource);
}

}  // namespace

std::string executableDir() {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::vector<std::string> dataRoots() {
  const Where w = where();
  const std::string source = inSourceTree(w, "assets");
  std::vector<fs::path> candidates;
  if (w == Where::BuildTree && !source.empty()) candidates.emplace_back(source);
  if (fs::path beside = besideExecutable(); !beside.empty()) candidates.push_back(beside);
  if (const char* home = std::getenv("XDG_DATA_HOME"); home && home[0] == '/')
    candidates.push_back(fs::path(home) / "diffenv");
  else if (const char* h = std::getenv("HOME"); h && h[0] == '/')
    candidates.push_back(fs::path(h) / ".local" / "share" / "diffenv");
  addList(candidates, std::getenv("XDG_DATA_DIRS"), "/usr/local/share:/usr/share", "diffenv");
  if (const char* dir = std::getenv("DIFFENV_ASSET_DIR"); dir && *dir) candidates.emplace_back(dir);
  if (w == Where::Elsewhere && !source.empty()) candidates.emplace_back(source);
  std::vector<std::string> roots;
  std::error_code ec;
  for (const fs::path& c : candidates) {
    if (!fs::is_directory(c, ec)) continue;
    std::string p = fs::absolute(c, ec).lexically_normal().string();
    if (std::find(roots.begin(), roots.end(), p) == roots.end()) roots.push_back(p);
  }
  return roots;
}

std::string findData(const std::string& relative) {
  std::error_code ec;
  for (const std::string& root : dataRoots()) {
    fs::path p = fs::path(root) / relative;
    if (fs::exists(p, ec)) return p.string();
  }
  return {};
}

std::string shaderSourceDir() { return installedOrSource("shaders", "shaders"); }

std::string benchPlotScript() { return installedOrSource("bench/plot.py", "app/bench/plot.py"); }

}  // namespace diffenv
