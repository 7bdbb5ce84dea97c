// pyramid_reads.cpp — the levels an estimator on screen reads and the restart decision for a changed level table.
#include "renderer/cpu/pyramid_reads.h"

#include <algorithm>

#include "shading_params.h"

namespace diffenv {

namespace {

// The shader compares floats (GpuPyramidLevel::t, PyramidParams): so does this. Level 0 (t = 0) is always there.
std::vector<float> table(const std::vector<double>& ts) {
  std::vector<float> out = {0.0f};
  for (double t : ts)
    if (t > 0.0) out.push_back(float(t));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// The levels a lookup of t reads: its own level, or the last one below and the next one above (none: the
// pair's upper level is the last one, an extrapolation the shader clamps).
std::vector<float> bracket(const std::vector<float>& levels, float t) {
  auto above = std::upper_bound(levels.begin(), levels.end(), t);
  const float lo = *(above - 1);
  if (lo == t) return {lo};
  return {lo, above == levels.end() ? -1.0f : *above};
}

// Every level over [lo, hi]: from the last at or below lo to the first at or above hi.
std::vector<float> span(const std::vector<float>& levels, float lo, float hi) {
  auto first = std::upper_bound(levels.begin(), levels.end(), lo) - 1;
  auto last = std::lower_bound(levels.begin(), levels.end(), hi);
  std::vector<float> out(first, last == levels.end() ? last : last + 1);
  if (last == levels.end()) out.push_back(-1.0f);
  return out;
}

}  // namespace

bool pyramidReadBy(uint32_t view, uint32_t method) {
  return view == DE_VIEW_SHADED && (method == DE_METHOD_PREFILTERED || method == DE_METHOD_PREFILTERED_CORRECTED);
}

bool pyramidReadBy(const PyramidReaders& shown) {
  return pyramidReadBy(shown.view, shown.method) || (shown.split && pyramidReadBy(shown.view, shown.splitMethod));
}

PyramidNeeds pyramidReads(const PyramidReaders& shown) { return pyramidReadBy(shown) ? shown.needs : PyramidNeeds{}; }

bool pyramidChangeAltersReads(const std::vector<double>& before, const std::vector<double>& after,
                              const PyramidNeeds& reads) {
  const std::vector<float> a = table(before), b = table(after);
  if (a == b) return false;  // the same levels (perhaps moved in the atlas): the same values
  for (double t : reads.values)
    if (t > 0.0 && bracket(a, float(t)) != bracket(b, float(t))) return true;
  if (!reads.textured.empty()) {
    const float lo = float(reads.textured.lo), hi = float(reads.textured.hi);
    if (span(a, lo, hi) != span(b, lo, hi)) return true;
  }
  return false;
}

bool pyramidChangeRestartsMean(const PyramidReaders& shown, const std::vector<double>& before,
                               const std::vector<double>& after) {
  return pyramidChangeAltersReads(before, after, pyramidReads(shown));
}

}  // namespace diffenv
