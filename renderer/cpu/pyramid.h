// pyramid.h — the roughness pyramid on the CPU: which levels a scene needs, their grids, the atlas they
// share, the exact CPU build (pyramid_build.cpp) and a mirror of the GPU's lookups (lookups.glsl).
//
// A level of roughness t holds F_t(b) = E[L(d)] of the paper's kernel at the nodes of a lat-long grid,
// node (j, i) at (u, v) = (j / W, i / H), i = 0 .. H (kernel.glsl, "the roughness pyramid"). Level 0 is
// the environment itself. Levels exist only for the roughness values the scene shows: one for a uniform
// t, two for a checker, a few spaced by their interpolation error for a roughness texture.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/core/shading.h"
#include "renderer/io/environment.h"

namespace diffenv {

// Who builds a level: the CPU by convolution (FFTW, exact per node, fast on CPU devices such as
// lavapipe) or the GPU by the same quadrature per node (prefilter.comp: fast on real GPUs).
enum class PyramidBuilder : uint8_t { Auto, Cpu, Gpu };

// The pyramid's quality knobs (`--pyramid`, docs/performance.md has the measurements behind the defaults).
struct PyramidQuality {
  double nodesPerCone = 12.0;  // grid nodes per cone half-angle: W >= 2 pi * nodesPerCone / alpha
  double density = 1.0;        // quadrature nodes per level-0 texel along each direction (as `reference --density`)
  double tolerance = 2.5e-3;   // roughness ranges: display-space RMS error allowed between two levels
  PyramidBuilder builder = PyramidBuilder::Auto;
};

// Parses "KEY=VALUE,..." (nodes, density, tolerance, build=auto|cpu|gpu); throws InputError naming --pyramid.
PyramidQuality parsePyramidQuality(const std::string& spec);
std::string describePyramidQuality(const PyramidQuality& q);

// The node grid of a level: W columns (u wraps: column W is column 0) and H + 1 rows (both poles).
struct PyramidGrid {
  uint32_t width = 0, height = 0;
  uint64_t nodes() const { return uint64_t(width) * (height + 1); }
};

// W follows the cone's width: the smallest W = envW / s (s a whole number, W even) with
// 2 pi / W <= alpha / nodesPerCone; H = W / 2. W divides envW so that a row shift of one node is a
// whole number of environment texels (what the CPU build's convolution along u needs).
PyramidGrid pyramidGridFor(double t, int envW, int envH, const PyramidQuality& q);

// ---- which levels a scene needs ------------------------------------------------------------------------

// The roughness values a scene's materials can show (roughnessFactor x texture, kernel.glsl's clamp):
// untextured materials give values, textured ones a distribution (every texel's t, with its share).
struct RoughnessDistribution {
  double lo = 0.0, hi = 0.0;                      // the smallest and largest t
  std::vector<std::pair<double, double>> values;  // (t, share of the texels), ascending t, shares sum to 1
  bool empty() const { return values.empty(); }
  bool operator==(const RoughnessDistribution& o) const = default;
};
struct RoughnessSummary {
  std::vector<double> values;      // untextured materials (and the default material, t = 1)
  RoughnessDistribution textured;  // every textured material's texels together
};
RoughnessSummary summarizeRoughness(const Scene& scene);

// What a shading shows: exact values (one level each: the model's and a blurred background's roughness) and a
// distribution (levels spaced by the error they cause). t = 0 needs no level: it is the environment itself.
struct PyramidNeeds {
  std::vector<double> values;  // ascending, unique, in (0, 1]
  RoughnessDistribution textured;
  bool operator==(const PyramidNeeds& o) const = default;
};
PyramidNeeds pyramidNeeds(const RoughnessSummary& scene, const ShadingSettings& shading);

// Levels for a distribution of t: the fewest levels, on a grid of cone angles, such that interpolating
// between neighbours (kernel.glsl: pyramidWeight) errs by at most q.tolerance in display RMS over the
// texels' t and probe axes of `env`, and nowhere by more than 3x that. The errors come from the kernel's
// ring means on the probe axes (a level at half-angle A is the mean of the ring means over [0, A], so every
// candidate spacing is measured without building it). The largest t is a level, the smallest too unless
// it is 0 (level 0). `probes` axes (0: the default, 48).
std::vector<double> levelsForDistribution(const Environment& env, const RoughnessDistribution& d,
                                          const PyramidQuality& q, int probes = 0, int threads = 0);
// Every t the panel can reach, in [0, 1], evenly (256 values of equal share): levelsForDistribution of it
// is the set of levels from which prefiltered frames draw any t within the tolerance.
RoughnessDistribution everyRoughness();

// ---- the atlas -------------------------------------------------------------------------------------------

// One level's place in the atlas: its rect, margins included (shading_params.h, PyramidParams).
struct AtlasRect {
  uint32_t x = 0, y = 0, width = 0, height = 0;
};
// Rect sizes: the environment W x H texels + 2 (texel-centred, a margin all round); a level (W + 1) x
// (H + 1) nodes + 2.
AtlasRect environmentRectSize(int envW, int envH);
AtlasRect levelRectSize(PyramidGrid g);
// Shelf packing, tallest first; rects[i] keeps the order of `sizes`. Width: from the widest rect up to 4x it,
// whichever gives the squarest atlas that fits maxDim x maxDim (0: no limit).
struct AtlasLayout {
  uint32_t width = 0, height = 0;
  std::vector<AtlasRect> rects;
};
AtlasLayout packAtlas(const std::vector<AtlasRect>& sizes, uint32_t maxDim = 0);

// ---- a level built on the CPU, and the CPU mirror of lookups.glsl ------------------------------------------

struct PyramidLevelData {
  double t = 0.0;
  PyramidGrid grid;
  std::vector<float> rgb;  // (H + 1) rows of W nodes, 3 floats each
  double buildMs = 0.0;    // wall time of the build
  // Estimated by the build (display units, ACES and sRGB, mean over the sphere): the mean square error of
  // a lookup between nodes, and the variance of one sample of the corrected estimator. Their ratio is how
  // many such samples the pyramid's first frame is worth (Renderer::pyramidFrameWeight). 0: not estimated.
  double interpolationMse = 0.0;
  double correctionVariance = 0.0;
  glm::dvec3 node(int j, int i) const;  // j wraps
};

// The texels of a rect as the atlas stores them (RGBA float, margins filled).
std::vector<float> levelTexels(const PyramidLevelData& level);
std::vector<float> environmentTexels(const EnvLevel& env);

// The environment and a set of levels, read exactly as lookups.glsl reads the atlas (bilinear with the
// margins: u wraps, v clamps), for the C++ build of kernel.glsl (pyramidLookup, the corrected estimator).
class CpuPyramid : public shading::PyramidAccess {
 public:
  CpuPyramid(const Environment& env, std::vector<PyramidLevelData> levels);  // levels in any order
  uint32_t levels() const override;
  double levelT(uint32_t k) const override;
  glm::dvec4 grid(uint32_t k) const override;
  glm::dvec3 sample(glm::dvec2 uv, uint32_t k) const override;
  glm::dvec3 node(uint32_t k, int j, int i) const override;
  const PyramidLevelData& level(uint32_t k) const { return levels_.at(k - 1); }

 private:
  const Environment* env_;
  std::vector<PyramidLevelData> levels_;  // ascending t
  std::vector<std::vector<float>> texels_;
};

// The lookup context for the C++ build of kernel.glsl: env at a mip level (sampleEnvironment) + `pyramid`.
shading::LookupContext cpuLookupContext(const Environment& env, const shading::PyramidAccess* pyramid);

// ---- the CPU build (pyramid_build.cpp) ------------------------------------------------------------------

// The environment's level-0 rows transformed along u (FFTW, double), shared by every level built from it.
class PyramidSpectra;
std::shared_ptr<const PyramidSpectra> makePyramidSpectra(const Environment& env);

// One level built by the CPU, in slices: each node is prefilterNode's quadrature (kernel.glsl), computed as
// the quadrature's footprint on the environment's texels once per row (mirror-symmetric, and both
// hemispheres' rows share it) convolved with every texel row along u by FFT. Exact per node, up to rounding.
class CpuLevelBuild {
 public:
  CpuLevelBuild(std::shared_ptr<const PyramidSpectra> spectra, double t, PyramidGrid grid, double density);
  ~CpuLevelBuild();
  CpuLevelBuild(const CpuLevelBuild&) = delete;
  CpuLevelBuild& operator=(const CpuLevelBuild&) = delete;
  // Works for about budgetMs on `threads` threads (0: all cores; budget < 0: to the end). True when done.
  bool step(double budgetMs, int threads = 0);
  bool done() const;
  double progress() const;  // fraction of rows done
  PyramidLevelData take();  // once done

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

PyramidLevelData buildLevelCpu(const Environment& env, double t, PyramidGrid grid, double density, int threads = 0);

// The build's inner loops (acc += a L for a symmetric footprint, acc += conj(w) L otherwise, K bins of 3
// channels' re and im planes), in the baseline and the AVX2 version; the build uses AVX2 where the CPU has it.
namespace pyramid_simd {
bool avx2Available();  // the CPU has AVX2
bool avx2Used();       // the build picked it
void macReal(bool avx2, double* acc, const double* a, const double* L, int k);
void macComplex(bool avx2, double* acc, const double* w, const double* L, int k);
}  // namespace pyramid_simd

// prefilterNode (kernel.glsl) in double on level-0 bilinear lookups: one node by direct summation (tests).
glm::dvec3 prefilterNodeCpu(const Environment& env, glm::dvec2 uv, double t, double density);

}  // namespace diffenv
