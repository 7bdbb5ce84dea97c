// stats.cpp — the bench's pure helpers: CSV fields, order statistics, Pareto front, lists, names, curves.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "app/bench/bench.h"
#include "app/cli/scene_options.h"
#include "renderer/core/result.h"
#include "renderer/core/settings.h"
#include "shading_params.h"

namespace diffenv {

std::string csvEscape(const std::string& field) {
  bool quote = field.find_first_of(",\"\r\n") != std::string::npos ||
               (!field.empty() && (field.front() == ' ' || field.back() == ' '));
  if (!quote) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::vector<std::string> csvSplit(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool inQuotes = false;
  for (size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (inQuotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        inQuotes = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      inQuotes = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double medianOf(std::vector<double> v) { return percentileOf(std::move(v), 50.0); }

double percentileOf(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  double pos = std::clamp(p, 0.0, 100.0) / 100.0 * double(v.size() - 1);
  size_t lo = size_t(std::floor(pos));
  size_t hi = std::min(lo + 1, v.size() - 1);
  double f = pos - double(lo);
  return v[lo] + (v[hi] - v[lo]) * f;
}

std::vector<size_t> paretoFront(const std::vector<std::pair<double, double>>& pts) {
  std::vector<size_t> front;
  for (size_t i = 0; i < pts.size(); ++i) {
    bool dominated = false;
    for (size_t j = 0; j < pts.size() && !dominated; ++j) {
      if (j == i) continue;
      bool le = pts[j].first <= pts[i].first && pts[j].second <= pts[i].second;
      bool lt = pts[j].first < pts[i].first || pts[j].second < pts[i].second;
      dominated = le && lt;
    }
    if (!dominated) front.push_back(i);
  }
  return front;
}

std::vector<uint32_t> methodIds(const std::vector<std::string>& names) {
  std::set<uint32_t> ids;
  for (const std::string& n : names)
    if (std::optional<uint32_t> m = methodFromName(n)) ids.insert(*m);
  return {ids.begin(), ids.end()};
}

std::vector<uint32_t> sortedUnique(std::vector<uint32_t> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

std::vector<std::string> firstOccurrences(const std::vector<std::string>& v) {
  std::vector<std::string> out;
  for (const std::string& s : v)
    if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
  return out;
}

std::string envShortName(const std::string& path) {
  if (path.empty() || path == "builtin") return "builtin";
  size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  std::string out;
  for (char c : base) {
    char l = char(std::tolower((unsigned char)c));
    out += (std::isalnum((unsigned char)l) || l == '-' || l == '_') ? l : '-';
  }
  return out.empty() ? "env" : out;
}

std::vector<std::string> uniqueNames(std::vector<std::string> names) {
  std::set<std::string> used;
  for (std::string& n : names) {
    std::string candidate = n;
    for (int k = 2; used.count(candidate); ++k) candidate = n + "-" + std::to_string(k);
    used.insert(candidate);
    n = candidate;
  }
  return names;
}

uint32_t framesWithin(double budgetMs, double frameMs, uint32_t cap) {
  if (!(frameMs > 0.0) || !std::isfinite(frameMs)) return std::max(1u, cap);
  double n = std::floor(budgetMs / frameMs);
  if (!(n >= 1.0)) return 1;
  return uint32_t(std::min(n, double(std::max(1u, cap))));
}

double psnrOverCoverage(double psnr, double coverage) {
  if (!std::isfinite(psnr)) return psnr;
  return psnr + 10.0 * std::log10(std::clamp(coverage, 1e-9, 1.0));
}

double rmseOverCoverage(double rmse, double coverage) { return rmse / std::sqrt(std::clamp(coverage, 1e-9, 1.0)); }

double timeToReach(const std::vector<AccumPoint>& curve, double psnr) {
  const double inf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < curve.size(); ++i) {
    if (!(curve[i].psnr >= psnr)) continue;
    if (i == 0) return curve[0].timeMs;
    const AccumPoint& a = curve[i - 1];
    const AccumPoint& b = curve[i];
    double f = (psnr - a.psnr) / (b.psnr - a.psnr);
    if (!std::isfinite(f)) return b.timeMs;  // b is inf dB
    f = std::clamp(f, 0.0, 1.0);
    if (a.timeMs > 0.0 && b.timeMs > 0.0)
      return std::exp(std::log(a.timeMs) + f * (std::log(b.timeMs) - std::log(a.timeMs)));
    return a.timeMs + f * (b.timeMs - a.timeMs);
  }
  return inf;
}

}  // namespace diffenv
