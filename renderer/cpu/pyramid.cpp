// pyramid.cpp — the pyramid's plan (levels a scene needs, their grids, the atlas) and the CPU mirror of its lookups.
#include "renderer/cpu/pyramid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "renderer/core/parallel.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace sh = shading;

// ---- quality --------------------------------------------------------------------------------------------

PyramidQuality parsePyramidQuality(const std::string& spec) {
  PyramidQuality q;
  auto fail = [&](const std::string& why) {
    throw InputError{"--pyramid: " + why + " (use nodes=N,density=D,tolerance=E,build=auto|cpu|gpu)"};
  };
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    size_t eq = item.find('=');
    if (eq == std::string::npos) fail("'" + item + "' is not KEY=VALUE");
    std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "build") {
      if (value == "auto") q.builder = PyramidBuilder::Auto;
      else if (value == "cpu") q.builder = PyramidBuilder::Cpu;
      else if (value == "gpu") q.builder = PyramidBuilder::Gpu;
      else fail("build must be auto, cpu or gpu, not '" + value + "'");
      continue;
    }
    double x = 0.0;
    size_t used = 0;
    try {
      x = std::stod(value, &used);
    } catch (...) { used = 0; }
    if (used == 0 || used != value.size() || !std::isfinite(x)) fail(key + ": '" + value + "' is not a number");
    if (key == "nodes") {
      if (!(x >= 2.0 && x <= 256.0)) fail("nodes must be in 2 .. 256");
      q.nodesPerCone = x;
    } else if (key == "density") {
      if (!(x >= 0.25 && x <= 16.0)) fail("density must be in 0.25 .. 16");
      q.density = x;
    } else if (key == "tolerance") {
      if (!(x >= 1e-5 && x <= 0.5)) fail("tolerance must be in 1e-5 .. 0.5");
      q.tolerance = x;
    } else {
      fail("unknown key '" + key + "'");
    }
  }
  return q;
}

std::string describePyramidQuality(const PyramidQuality& q) {
  char buf[128];
  const char* b = q.builder == PyramidBuilder::Cpu ? "cpu" : q.builder == PyramidBuilder::Gpu ? "gpu" : "auto";
  std::snprintf(buf, sizeof buf, "nodes=%g,density=%g,tolerance=%g,build=%s", q.nodesPerCone, q.density, q.tolerance,
                b);
  return buf;
}

// ---- grids ----------------------------------------------------------------------------------------------

PyramidGrid pyramidGridFor(double t, int envW, int envH, const PyramidQuality& q) {
  (void)envH;
  const int n = std::max(envW, 2);
  const double alpha = sh::coneHalfAngle(std::clamp(t, 1e-6, 1.0));
  const double want = DE_TWO_PI * q.nodesPerCone / alpha;
  int width = n;
  for (int s = n; s >= 1; --s)  // the coarsest whole-number divisor that is fine enough
    if (n % s == 0 && n / s >= want && n / s >= 8) {
      width = n / s;
      break;
    }
  PyramidGrid g;
  g.width = uint32_t(width);
  g.height = uint32_t(std::max(2, (width + 1) / 2));
  return g;
}

// ---- what a scene needs ---------------------------------------------------------------------------------

RoughnessSummary summarizeRoughness(const Scene& scene) {
  RoughnessSummary s;
  std::vector<bool> seen(scene.materials.size() + 1, false);
  std::vector<std::pair<double, double>> counts;  // (t, texels)
  double texels = 0.0;
  for (const Primitive& p : scene.primitives) {
    if (p.indices.empty()) continue;
    const bool valid = p.material >= 0 && p.material < int(scene.materials.size());
    const size_t slot = valid ? size_t(p.material) : scene.materials.size();
    if (seen[slot]) continue;
    seen[slot] = true;
    const Material m = valid ? scene.materials[p.material] : Material{};
    const float factor = m.roughnessFactor;
    if (m.roughnessTexture >= 0 && m.roughnessTexture < int(scene.textures.size()) &&
        !scene.textures[m.roughnessTexture].texels.empty()) {
      const auto& tx = scene.textures[m.roughnessTexture].texels;
      double histogram[256] = {};
      for (uint8_t v : tx) histogram[v] += 1.0;
      for (int v = 0; v < 256; ++v)
        if (histogram[v] > 0.0) {
          // As shade.frag: float factor x (texel / 255), clamped by surfaceRoughness.
          counts.push_back({std::clamp(double(factor * float(v / 255.0)), 0.0, 1.0), histogram[v]});
          texels += histogram[v];
        }
    } else {
      s.values.push_back(std::clamp(double(factor), 0.0, 1.0));
    }
  }
  std::sort(counts.begin(), counts.end());
  RoughnessDistribution& d = s.textured;
  for (const auto& c : counts) {
    if (!d.values.empty() && d.values.back().first == c.first) d.values.back().second += c.second / texels;
    else d.values.push_back({c.first, c.second / texels});
  }
  if (!d.values.empty()) {
    d.lo = d.values.front().first;
    d.hi = d.values.back().first;
    if (d.values.size() == 1) {  // one value: a level of its own
      s.values.push_back(d.lo);
      d = RoughnessDistribution{};
    }
  }
  return s;
}

PyramidNeeds pyramidNeeds(const RoughnessSummary& scene, const ShadingSettings& shading) {
  PyramidNeeds n;
  auto unit = [](double t) { return std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0; };
  switch (shading.roughnessMode) {
    case RoughnessMode::Uniform: n.values.push_back(unit(shading.uniformRoughness)); break;
    case RoughnessMode::Checker:
      n.values.push_back(unit(shading.checkerA));
      n.values.push_back(unit(shading.checkerB));
      break;
    case RoughnessMode::Material:
      n.values = scene.values;
      n.textured = scene.textured;
      break;
  }
  // The blurred background is the kernel at its roughness too (kernel.glsl shadeBackground).
  if (shading.background) n.values.push_back(unit(shading.backgroundRoughness));
  n.values.erase(std::remove_if(n.values.begin(), n.values.end(), [](double t) { return !(t > 0.0); }), n.values.end());
  std::sort(n.values.begin(), n.values.end());
  n.values.erase(std::unique(n.values.begin(), n.values.end()), n.values.end());
  if (!(n.textured.hi > 0.0)) n.textured = RoughnessDistribution{};  // all texels 0: the mirror
  return n;
}

namespace {

// Display value of a radiance as the bench measures error (ACES, sRGB, exposure 0).
glm::dvec3 display(glm::dvec3 c) { return sh::displayColor(c, 1.0, DE_TONEMAP_ACES); }

// Spherical Fibonacci points: `n` well-spread axes.
std::vector<glm::dvec3> probeAxes(int n) {
  std::vector<glm::dvec3> axes;
  const double golden = DE_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(std::max(0.0, 1.0 - y * y));
    axes.push_back(glm::dvec3(r * std::cos(golden * i), y, r * std::sin(golden * i)));
  }
  return axes;
}

}  // namespace

namespace {

// The kernel's ring means on probe axes: F at half-angle m * da of axis p is cum[p * stride + m], the mean
// of the first m ring means (m = 0: L(b) itself), and disp the same in display units.
struct RingMeans {
  int rings = 0, probes = 0, stride = 0;
  double da = 0.0;  // the step in half-angle between rings
  std::vector<glm::dvec3> cum, disp;
};

// The probes' environment: the mip level whose texels are about a sixth of the narrowest cone (the error
// of interpolating in t is a property of the cone's scale), 64 .. 256 rows.
const EnvLevel& probeLevel(const Environment& env, double lo) {
  size_t mip = 0;
  const double wantH = DE_PI / (std::max(sh::coneHalfAngle(lo), 1e-3) / 6.0);
  while (mip + 1 < env.levels.size() && env.levels[mip + 1].height >= std::min(256.0, std::max(64.0, wantH))) ++mip;
  return env.levels[mip];
}

RingMeans ringMeans(const Environment& env, double lo, double hi, int probes, int threads) {
  const EnvLevel& top = probeLevel(env, lo);
  const double envW = top.width, envH = top.height;
  RingMeans r;
  r.rings = int(sh::prefilterRings(hi, envH, 1.0));
  r.da = sh::coneHalfAngle(hi) / r.rings;
  const std::vector<glm::dvec3> axes = probeAxes(probes > 0 ? probes : 48);
  r.probes = int(axes.size());
  r.stride = r.rings + 1;
  const int rings = r.rings, stride = r.stride, nProbe = r.probes;
  const double da = r.da;
  std::vector<glm::dvec3>& cum = r.cum;
  cum.resize(size_t(nProbe) * stride);
  auto probe = [&](int p) {
    const sh::Frame f = sh::frameFromAxis(axes[p]);
    glm::dvec3 sum(0.0);
    cum[size_t(p) * stride] = sampleLevel(top, sh::dirToLatLong(axes[p]));
    for (int m = 0; m < rings; ++m) {
      const double a = (m + 0.5) * da, sa = std::sin(a), ca = std::cos(a);
      const uint32_t n = sh::prefilterRingNodes(f, sa, ca, envW, envH, 1.0);
      glm::dvec3 ring(0.0);
      for (uint32_t j = 0; j < n; ++j)
        ring += sampleLevel(top, sh::dirToLatLong(sh::frameToWorld(f, sa, ca, sh::prefilterNodeAngle(j, n))));
      sum += ring / double(n);
      cum[size_t(p) * stride + m + 1] = sum / double(m + 1);
    }
  };
  parallelFor(0, nProbe, threads, [&](int64_t p) { probe(int(p)); });
  r.disp.resize(cum.size());
  for (size_t i = 0; i < cum.size(); ++i) r.disp[i] = display(cum[i]);
  return r;
}

double stepT(const RingMeans& r, int m) { return m * r.da / (0.5 * DE_PI); }

// cost[a * (span + 1) + b]: the error mass of interpolating between steps mLo + a and mLo + b (the sum over
// the steps inside of the texels' share x the mean square over the probes), infinity where a step inside
// errs by more than 3 x tolerance.
std::vector<double> segmentCosts(const RingMeans& r, const RoughnessDistribution& dist, const PyramidQuality& q,
                                 int mLo) {
  std::vector<double> share(r.stride, 0.0);  // the texels' share at each grid step (nearest step)
  for (const auto& v : dist.values)
    share[std::clamp(int(std::lround(sh::coneHalfAngle(v.first) / r.da)), mLo, r.rings)] += v.second;
  const double cap2 = 9.0 * q.tolerance * q.tolerance;
  auto segment = [&](int m0, int m1) {
    double mass = 0.0;
    for (int m = m0 + 1; m < m1; ++m) {
      const double w = sh::pyramidWeight(stepT(r, m), stepT(r, m0), stepT(r, m1));
      double e2 = 0.0;
      for (int p = 0; p < r.probes; ++p) {
        const glm::dvec3* c = &r.cum[size_t(p) * r.stride];
        const glm::dvec3 d = display(c[m0] * (1.0 - w) + c[m1] * w) - r.disp[size_t(p) * r.stride + m];
        e2 += glm::dot(d, d) / 3.0;
      }
      e2 /= r.probes;
      if (e2 > cap2) return std::numeric_limits<double>::infinity();
      mass += share[m] * e2;
    }
    return mass;
  };
  const int span = r.rings - mLo;
  std::vector<double> cost(size_t(span + 1) * (span + 1), std::numeric_limits<double>::infinity());
  for (int a = 0; a <= span; ++a)
    for (int b = a + 1; b <= span; ++b) {
      const double c = segment(mLo + a, mLo + b);
      cost[size_t(a) * (span + 1) + b] = c;
      if (!std::isfinite(c)) break;  // longer segments from a only err more
    }
  return cost;
}

// The fewest segments from step 0 to `span` whose error mass is within `budget` (dynamic programming:
// best[k][b] = least mass of k segments ending at b); the segments' upper ends, from the top down.
std::vector<int> fewestSegments(const std::vector<double>& cost, int span, double budget) {
  std::vector<double> best(span + 1, std::numeric_limits<double>::infinity()), next(span + 1);
  std::vector<std::vector<int>> from;
  best[0] = 0.0;
  for (int k = 1; k <= span; ++k) {
    next.assign(span + 1, std::numeric_limits<double>::infinity());
    std::vector<int> arg(span + 1, -1);
    for (int b = 1; b <= span; ++b)
      for (int a = 0; a < b; ++a) {
        const double c = best[a] + cost[size_t(a) * (span + 1) + b];
        if (c < next[b]) next[b] = c, arg[b] = a;
      }
    from.push_back(arg);
    best.swap(next);
    if (best[span] <= budget) break;
  }
  std::vector<int> ends;
  for (int b = span, k = int(from.size()) - 1; k >= 0 && b > 0; --k) {
    ends.push_back(b);
    b = from[k][b];
  }
  return ends;
}

}  // namespace

std::vector<double> levelsForDistribution(const Environment& env, const RoughnessDistribution& dist,
                                          const PyramidQuality& q, int probes, int threads) {
  if (dist.empty() || !(dist.hi > 0.0)) return {};
  const double lo = std::clamp(dist.lo, 0.0, 1.0), hi = std::clamp(dist.hi, 0.0, 1.0);
  if (!(hi > lo)) return {hi};
  const RingMeans r = ringMeans(env, lo, hi, probes, threads);
  const int mLo = std::clamp(int(std::lround(sh::coneHalfAngle(lo) / r.da)), 0, r.rings);
  const int span = r.rings - mLo;
  std::vector<double> levels;
  for (int b : fewestSegments(segmentCosts(r, dist, q, mLo), span, q.tolerance * q.tolerance))
    levels.push_back(stepT(r, mLo + b));
  if (mLo > 0) levels.push_back(lo);  // the bottom step is lo itself (its grid step only measured it)
  if (!levels.empty()) levels.front() = hi;
  for (double& t : levels) t = double(float(t));  // as the shader compares them
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  levels.erase(std::remove_if(levels.begin(), levels.end(), [](double t) { return !(t > 0.0); }), levels.end());
  return levels;
}

RoughnessDistribution everyRoughness() {
  RoughnessDistribution all;
  all.lo = 0.0;
  all.hi = 1.0;
  for (int i = 0; i <= 255; ++i) all.values.push_back({i / 255.0, 1.0 / 256.0});
  return all;
}

// ---- the atlas ------------------------------------------------------------------------------------------

AtlasRect environmentRectSize(int envW, int envH) {
  AtlasRect r;
  r.width = uint32_t(envW) + 2;
  r.height = uint32_t(envH) + 2;
  return r;
}

AtlasRect levelRectSize(PyramidGrid g) {
  AtlasRect r;
  r.width = g.width + 3;
  r.height = g.height + 3;
  return r;
}

namespace {

// Shelf packing at a given width, tallest first.
AtlasLayout packShelves(const std::vector<AtlasRect>& sizes, const std::vector<size_t>& order, uint32_t width) {
  AtlasLayout a;
  a.rects = sizes;
  a.width = width;
  uint32_t x = 0, y = 0, shelf = 0, used = 0;
  for (size_t i : order) {
    AtlasRect& r = a.rects[i];
    if (x + r.width > a.width) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    r.x = x;
    r.y = y;
    x += r.width;
    used = std::max(used, x);
    shelf = std::max(shelf, r.height);
  }
  a.width = used;
  a.height = y + shelf;
  return a;
}

}  // namespace

AtlasLayout packAtlas(const std::vector<AtlasRect>& sizes, uint32_t maxDim) {
  AtlasLayout a;
  a.rects = sizes;
  if (sizes.empty()) return a;
  std::vector<size_t> order(sizes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return sizes[x].height != sizes[y].height ? sizes[x].height > sizes[y].height : sizes[x].width > sizes[y].width;
  });
  uint32_t widest = 0;
  for (const AtlasRect& r : sizes) widest = std::max(widest, r.width);
  // Widths from the widest rect up to 4x it: the squarest layout that fits maxDim (else the squarest).
  auto worse = [&](const AtlasLayout& x, const AtlasLayout& y) {  // x is worse than y
    const bool fitsX = !maxDim || (x.width <= maxDim && x.height <= maxDim);
    const bool fitsY = !maxDim || (y.width <= maxDim && y.height <= maxDim);
    if (fitsX != fitsY) return fitsY;
    const uint32_t sx = std::max(x.width, x.height), sy = std::max(y.width, y.height);
    return sx != sy ? sx > sy : uint64_t(x.width) * x.height > uint64_t(y.width) * y.height;
  };
  AtlasLayout best = packShelves(sizes, order, widest);
  for (uint32_t k = 3; k <= 8; ++k) {
    AtlasLayout c = packShelves(sizes, order, widest * k / 2);
    if (worse(best, c)) best = std::move(c);
  }
  return best;
}

// ---- levels on the CPU ----------------------------------------------------------------------------------

glm::dvec3 PyramidLevelData::node(int j, int i) const {
  const int w = int(grid.width);
  const int x = ((j % w) + w) % w, y = std::clamp(i, 0, int(grid.height));
  const float* p = &rgb[(size_t(y) * w + x) * 3];
  return glm::dvec3(p[0], p[1], p[2]);
}

std::vector<float> levelTexels(const PyramidLevelData& level) {
  const AtlasRect r = levelRectSize(level.grid);
  std::vector<float> out(size_t(r.width) * r.height * 4);
  for (uint32_t y = 0; y < r.height; ++y)
    for (uint32_t x = 0; x < r.width; ++x) {
      const glm::dvec3 c = level.node(int(x) - 1, int(y) - 1);
      float* q = &out[(size_t(y) * r.width + x) * 4];
      q[0] = float(c.x), q[1] = float(c.y), q[2] = float(c.z), q[3] = 1.0f;
    }
  return out;
}

std::vector<float> environmentTexels(const EnvLevel& env) {
  const AtlasRect r = environmentRectSize(env.width, env.height);
  std::vector<float> out(size_t(r.width) * r.height * 4);
  for (uint32_t y = 0; y < r.height; ++y) {
    const int sy = std::clamp(int(y) - 1, 0, env.height - 1);
    for (uint32_t x = 0; x < r.width; ++x) {
      const int sx = ((int(x) - 1) % env.width + env.width) % env.width;
      const float* p = &env.rgba[(size_t(sy) * env.width + sx) * 4];
      float* q = &out[(size_t(y) * r.width + x) * 4];
      q[0] = p[0], q[1] = p[1], q[2] = p[2], q[3] = 1.0f;
    }
  }
  return out;
}

namespace {

// Bilinear lookup of a rect's texels at local texel coordinate (x, y) (texel centres at +0.5), clamped to
// the rect as the atlas's neighbours would never be reached (the margins).
glm::dvec3 bilinear(const std::vector<float>& texels, uint32_t w, uint32_t h, double x, double y) {
  x -= 0.5, y -= 0.5;
  if (!(std::abs(x) < 1e15 && std::abs(y) < 1e15)) return glm::dvec3(0.0);
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  auto at = [&](long tx, long ty) {
    tx = std::clamp<long>(tx, 0, long(w) - 1);
    ty = std::clamp<long>(ty, 0, long(h) - 1);
    const float* p = &texels[(size_t(ty) * w + size_t(tx)) * 4];
    return glm::dvec3(p[0], p[1], p[2]);
  };
  const long ix = long(fx), iy = long(fy);
  const glm::dvec3 top = at(ix, iy) * (1.0 - ax) + at(ix + 1, iy) * ax;
  const glm::dvec3 bottom = at(ix, iy + 1) * (1.0 - ax) + at(ix + 1, iy + 1) * ax;
  return top * (1.0 - ay) + bottom * ay;
}

}  // namespace

CpuPyramid::CpuPyramid(const Environment& env, std::vector<PyramidLevelData> levels)
    : env_(&env), levels_(std::move(levels)) {
  std::stable_sort(levels_.begin(), levels_.end(),
                   [](const PyramidLevelData& a, const PyramidLevelData& b) { return a.t < b.t; });
  if (levels_.size() + 1 > DE_PYRAMID_MAX_LEVELS) throw std::invalid_argument("CpuPyramid: too many levels");
  texels_.push_back(environmentTexels(env.levels.at(0)));
  for (const PyramidLevelData& l : levels_) texels_.push_back(levelTexels(l));
}

uint32_t CpuPyramid::levels() const { return uint32_t(levels_.size() + 1); }

double CpuPyramid::levelT(uint32_t k) const { return k == 0 ? 0.0 : double(float(levels_.at(k - 1).t)); }

glm::dvec4 CpuPyramid::grid(uint32_t k) const {
  if (k == 0) return glm::dvec4(env_->levels[0].width, env_->levels[0].height, 0.0, 0.0);
  const PyramidGrid& g = levels_.at(k - 1).grid;
  return glm::dvec4(g.width, g.height, 0.0, 0.0);
}

glm::dvec3 CpuPyramid::sample(glm::dvec2 uv, uint32_t k) const {
  if (k == 0) {
    const EnvLevel& e = env_->levels[0];
    const AtlasRect r = environmentRectSize(e.width, e.height);
    return bilinear(texels_[0], r.width, r.height, 1.0 + uv.x * e.width, 1.0 + uv.y * e.height);
  }
  const PyramidGrid& g = levels_.at(k - 1).grid;
  const AtlasRect r = levelRectSize(g);
  return bilinear(texels_[k], r.width, r.height, 1.5 + uv.x * g.width, 1.5 + uv.y * g.height);
}

glm::dvec3 CpuPyramid::node(uint32_t k, int j, int i) const { return levels_.at(k - 1).node(j, i); }

shading::LookupContext cpuLookupContext(const Environment& env, const shading::PyramidAccess* pyramid) {
  shading::LookupContext lc;
  lc.env = [](const void* user, sh::vec3 dir, double lod) {
    return sampleEnvironment(*static_cast<const Environment*>(user), sh::dirToLatLong(dir), lod);
  };
  lc.user = &env;
  lc.pyramid = pyramid;
  return lc;
}

}  // namespace diffenv
