// pyramid_build.cpp — the CPU build of a pyramid level: the quadrature's footprint per row, convolved along u by FFT.
//
// Node (j, i) of a level is prefilterNode's sum (kernel.glsl): fixed weights on level-0 bilinear lookups,
// i.e. fixed weights w_i(y, x) on the environment's texels (the footprint). Every node of row i sees the
// same footprint shifted by j * envW / W texels along u (nodeFrame rotates with u), so the row is
//   F_i[j] = sum_y sum_x w_i(y, x - j s) L(y, x),   s = envW / W,
// a circular cross-correlation along u per texel row y: conj(FFT(w_i,y)) * FFT(L_y), summed over y, one
// inverse FFT per row, folded to the W output columns (the decimation by s). Row H - i's footprint is
// row i's mirrored in v. The footprint of node (0, i) is symmetric about u = 0 (nodeFrame puts the
// meridian there), so its transform is a real DCT times a phase common to every row: half the work and
// half the memory traffic. Rows are built in blocks that share each environment row's transform as it
// streams through the cache (that traffic, not arithmetic, is what the build waits on). Double precision
// throughout: an FFT's rounding is relative to the whole row (a 3.4e4 sun in it), not to the texel, so
// float would not be exact enough next to a sun.
#include <fftw3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "renderer/core/parallel.h"
#include "renderer/cpu/fast_atan.h"
#include "renderer/cpu/pyramid.h"

namespace diffenv {

namespace sh = shading;

namespace {

// FFTW's planner is not thread-safe (its execute functions are); plans are made under this lock.
std::mutex& planLock() {
  static std::mutex m;
  return m;
}

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
template <class T>
std::unique_ptr<T[], FftwFree> fftwArray(size_t n) {
  void* p = fftw_malloc(sizeof(T) * std::max<size_t>(n, 1));
  if (!p) throw std::bad_alloc();
  return std::unique_ptr<T[], FftwFree>(static_cast<T*>(p));
}

struct Plan {
  fftw_plan p = nullptr;
  Plan() = default;
  explicit Plan(fftw_plan q) : p(q) {
    if (!p) throw std::runtime_error("FFTW could not make a plan");
  }
  Plan(Plan&& o) noexcept : p(o.p) { o.p = nullptr; }
  Plan& operator=(Plan&& o) noexcept {
    std::swap(p, o.p);
    return *this;
  }
  ~Plan() {
    if (p) {
      std::lock_guard<std::mutex> lock(planLock());
      fftw_destroy_plan(p);
    }
  }
};

Plan realToComplex(int n) {
  auto in = fftwArray<double>(n);
  auto out = fftwArray<fftw_complex>(n / 2 + 1);
  std::lock_guard<std::mutex> lock(planLock());
  return Plan(fftw_plan_dft_r2c_1d(n, in.get(), out.get(), FFTW_ESTIMATE));
}

// DCT-II (FFTW's REDFT10): the transform of a sequence symmetric about -1/2 from its n samples.
Plan dct2(int n) {
  auto in = fftwArray<double>(n);
  auto out = fftwArray<double>(n);
  std::lock_guard<std::mutex> lock(planLock());
  return Plan(fftw_plan_r2r_1d(n, in.get(), out.get(), FFTW_REDFT10, FFTW_ESTIMATE));
}

Plan complexToReal(int n) {
  auto in = fftwArray<fftw_complex>(n / 2 + 1);
  auto out = fftwArray<double>(n);
  std::lock_guard<std::mutex> lock(planLock());
  return Plan(fftw_plan_dft_c2r_1d(n, in.get(), out.get(), FFTW_ESTIMATE));
}

}  // namespace

// ---- the environment's rows along u --------------------------------------------------------------------

// Row y's transform, planar: for channel c the real parts of bins 0 .. K - 1, then the imaginary parts.
class PyramidSpectra {
 public:
  explicit PyramidSpectra(const Environment& env) : env_(&env) {
    const EnvLevel& top = env.levels.at(0);
    w_ = top.width;
    h_ = top.height;
    k_ = w_ / 2 + 1;
    spectra_ = fftwArray<double>(size_t(h_) * k_ * 6);
    r2c_ = realToComplex(w_);
    if (w_ % 2 == 0) dct_ = dct2(w_ / 2);
    auto row = fftwArray<double>(w_);
    auto out = fftwArray<fftw_complex>(k_);
    for (int y = 0; y < h_; ++y)
      for (int c = 0; c < 3; ++c) {
        for (int x = 0; x < w_; ++x) row[x] = top.rgba[(size_t(y) * w_ + x) * 4 + c];
        fftw_execute_dft_r2c(r2c_.p, row.get(), out.get());
        double* re = plane(y, c);
        double* im = re + k_;
        for (int k = 0; k < k_; ++k) re[k] = out[k][0], im[k] = out[k][1];
      }
  }
  const Environment& env() const { return *env_; }
  int width() const { return w_; }
  int height() const { return h_; }
  int bins() const { return k_; }
  const double* row(int y) const { return spectra_.get() + size_t(y) * k_ * 6; }  // 3 x (re K, im K)
  const Plan& r2c() const { return r2c_; }
  const Plan& dct() const { return dct_; }  // empty for an odd width

 private:
  double* plane(int y, int c) { return spectra_.get() + (size_t(y) * 3 + c) * 2 * k_; }
  const Environment* env_;
  int w_ = 0, h_ = 0, k_ = 0;
  std::unique_ptr<double[], FftwFree> spectra_;
  Plan r2c_, dct_;
};

std::shared_ptr<const PyramidSpectra> makePyramidSpectra(const Environment& env) {
  if (env.levels.empty() || env.levels[0].width < 2 || env.levels[0].height < 1)
    throw std::invalid_argument("makePyramidSpectra: empty environment");
  return std::make_shared<PyramidSpectra>(env);
}

// ---- one level -------------------------------------------------------------------------------------------

namespace {

// Rows off the nodes where the build also computes the exact values, to estimate its interpolation error:
// kProbeRows in the northern hemisphere (each with its mirror), spread in v and at other offsets within
// a cell in u and v (fractions of the golden ratio), so their mean is that of a point anywhere in a cell.
constexpr int kProbeRows = 4;
struct ProbeRow {
  double u0, v;
};
ProbeRow probeRow(int m, PyramidGrid g) {
  const double golden = 0.6180339887498949;
  const double fu = std::fmod(0.5 + golden * (m + 1), 1.0), fv = std::fmod(0.5 + golden * golden * (m + 1), 1.0);
  const int i = int(std::floor((m + 0.5) / (2.0 * kProbeRows) * g.height));  // rows of the north
  return {fu / g.width, (i + fv) / g.height};
}

// dirToLatLong (kernel.glsl) with fastAtan2.
inline void latLong(double dx, double dy, double dz, double& u, double& v) {
  const double rxz = std::sqrt(dx * dx + dz * dz);
  u = rxz > 0.0 ? fastAtan2(dx, -dz) * DE_INV_TWO_PI + 0.5 : 0.5;
  v = fastAtan2(rxz, dy) * DE_INV_PI;
}

// Splats weight `w` of a lookup at (u, v) onto the texels a bilinear lookup reads (sampleLevel: u
// repeats, v clamps), into footprint rows [y0, ...) of width n.
inline void splat(double* fp, int n, int h, int y0, uint8_t* touched, double u, double v, double w) {
  const double x = u * n - 0.5, y = v * h - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  long ix = long(fx);
  while (ix < 0) ix += n;  // u in [-1, 1]: at most two turns, no division
  while (ix >= n) ix -= n;
  int xa = int(ix), xb = xa + 1 == n ? 0 : xa + 1;
  int ya = int(std::clamp<long>(long(fy), 0, h - 1)) - y0, yb = int(std::clamp<long>(long(fy) + 1, 0, h - 1)) - y0;
  double* ra = fp + size_t(ya) * n;
  double* rb = fp + size_t(yb) * n;
  ra[xa] += w * (1.0 - ax) * (1.0 - ay);
  ra[xb] += w * ax * (1.0 - ay);
  rb[xa] += w * (1.0 - ax) * ay;
  rb[xb] += w * ax * ay;
  touched[ya] = touched[yb] = 1;
}

// acc += a * L for the 3 channels' real and imaginary planes (a real: a symmetric footprint row's DCT).
inline __attribute__((always_inline)) void macRealBody(double* __restrict acc, const double* __restrict a,
                                                       const double* __restrict L, int k) {
  for (int p = 0; p < 6; ++p) {
    double* ap = acc + size_t(p) * k;
    const double* lp = L + size_t(p) * k;
    for (int i = 0; i < k; ++i) ap[i] += a[i] * lp[i];
  }
}

// acc += conj(w) * L, w = (re K, im K) (a footprint row without symmetry: the probe rows, odd widths).
inline __attribute__((always_inline)) void macComplexBody(double* __restrict acc, const double* __restrict w,
                                                          const double* __restrict L, int k) {
  const double* wr = w;
  const double* wi = w + k;
  for (int c = 0; c < 3; ++c) {
    double* ar = acc + size_t(2 * c) * k;
    double* ai = ar + k;
    const double* lr = L + size_t(2 * c) * k;
    const double* li = lr + k;
    for (int i = 0; i < k; ++i) {
      ar[i] += wr[i] * lr[i] + wi[i] * li[i];
      ai[i] += wr[i] * li[i] - wi[i] * lr[i];
    }
  }
}

// Each kernel twice, for the baseline and for AVX2, and the one to use picked on first use through a
// pointer (__builtin_cpu_supports). Not target_clones: its ifunc resolvers run before the sanitizers'
// runtimes are up (ThreadSanitizer crashes there). AVX2 without FMA: no contraction of a * b + c, so both
// versions round alike and give the same bits (PyramidSimd.BothPathsAgree).
void macRealBase(double* acc, const double* a, const double* L, int k) { macRealBody(acc, a, L, k); }
void macComplexBase(double* acc, const double* w, const double* L, int k) { macComplexBody(acc, w, L, k); }
#if defined(__x86_64__) || defined(__i386__)
__attribute__((target("avx2"))) void macRealAvx2(double* acc, const double* a, const double* L, int k) {
  macRealBody(acc, a, L, k);
}
__attribute__((target("avx2"))) void macComplexAvx2(double* acc, const double* w, const double* L, int k) {
  macComplexBody(acc, w, L, k);
}
#endif

using MacFn = void (*)(double*, const double*, const double*, int);
struct MacKernels {
  MacFn real, complex;
};
MacKernels macKernels(bool avx2) {
#if defined(__x86_64__) || defined(__i386__)
  if (avx2) return {macRealAvx2, macComplexAvx2};
#endif
  (void)avx2;
  return {macRealBase, macComplexBase};
}
const MacKernels& chosenKernels() {
  static const MacKernels k = macKernels(pyramid_simd::avx2Available());  // thread-safe static initialisation
  return k;
}

}  // namespace

namespace pyramid_simd {
bool avx2Available() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}
bool avx2Used() { return chosenKernels().real != macRealBase; }
void macReal(bool avx2, double* acc, const double* a, const double* L, int k) { macKernels(avx2).real(acc, a, L, k); }
void macComplex(bool avx2, double* acc, const double* w, const double* L, int k) {
  macKernels(avx2).complex(acc, w, L, k);
}
}  // namespace pyramid_simd

struct CpuLevelBuild::Impl {
  std::shared_ptr<const PyramidSpectra> spectra;
  double t = 0.0, density = 1.0;
  PyramidGrid grid;
  int pairs = 0;   // rows 0 .. H / 2, each with its mirror H - i
  int block = 1;   // row pairs per work item
  int blocks = 0;  // items 0 .. blocks - 1; then kProbeRows probe rows (each with its mirror)
  int items = 0;
  int next = 0;  // the first item not built (items are built in order, by parallelFor)
  std::atomic<int> finished{0};
  std::vector<double> probe;  // kProbeRows x 2 rows x W x 3: the exact values off the nodes
  Plan c2r;
  std::vector<double> phase;  // 2 x n: cos, sin of pi k (n - 1) / n (a symmetric footprint's phase)
  PyramidLevelData out;
  double wallMs = 0.0;
  bool estimated = false;

  // One footprint being convolved: node (u0, v), its rows [y0, y1] of texels, their transforms.
  struct Job {
    double u0 = 0.0, v = 0.0;
    bool mirror = false;     // also row 1 - v (the footprint mirrored in v)
    bool symmetric = false;  // u0 = 0 and an even width: real DCTs
    int y0 = 0, y1 = -1;
    double* row0 = nullptr;  // W x 3 results for v and 1 - v
    double* row1 = nullptr;
  };
  // What one worker needs.
  struct Scratch {
    std::unique_ptr<double[], FftwFree> footprint, rowIn, dctIn, dctOut, result;
    std::unique_ptr<fftw_complex[], FftwFree> rowOut, folded;
    std::vector<uint8_t> touched;
    std::vector<std::unique_ptr<double[], FftwFree>> spec;  // per job: (y1 - y0 + 1) rows of 1 or 2 x K
    std::vector<std::unique_ptr<double[], FftwFree>> acc;   // per job and output row: 6 x K
    std::vector<std::vector<uint8_t>> used;                 // per job: rows with a footprint
  };

  void footprint(Job& j, int slot, Scratch& s);
  void convolve(std::vector<Job>& jobs, Scratch& s);
  void buildItem(int item, Scratch& s);
  std::unique_ptr<Scratch> makeScratch() const;
  void estimateErrors();
};

// Splats the footprint of job j, transforms its rows into s.spec[slot].
void CpuLevelBuild::Impl::footprint(Job& j, int slot, Scratch& s) {
  const PyramidSpectra& sp = *spectra;
  const int n = sp.width(), h = sp.height(), bins = sp.bins();
  // The rows of texels the cone reaches (bilinear: one more on each side).
  const double alpha = sh::coneHalfAngle(t), polar = j.v * DE_PI;
  const double pMin = std::max(0.0, polar - alpha), pMax = std::min(DE_PI, polar + alpha);
  j.y0 = std::clamp(int(std::floor(pMin / DE_PI * h - 0.5)) - 1, 0, h - 1);
  j.y1 = std::clamp(int(std::floor(pMax / DE_PI * h - 0.5)) + 2, 0, h - 1);
  const int rows = j.y1 - j.y0 + 1;
  std::fill_n(s.footprint.get(), size_t(rows) * n, 0.0);
  std::fill_n(s.touched.data(), rows, uint8_t(0));
  // prefilterNode's nodes, each of the mirror pairs (theta, 2 pi - theta) splatted at u and 2 u0 - u (the
  // node's meridian is the mirror).
  const sh::Frame f = sh::nodeFrame(sh::vec2(j.u0, j.v));
  const uint32_t nRings = sh::prefilterRings(t, h, density);
  for (uint32_t r = 0; r < nRings; ++r) {
    const double a = sh::prefilterRingAngle(t, r, nRings);
    const double sa = std::sin(a), ca = std::cos(a);
    const uint32_t nodes = sh::prefilterRingNodes(f, sa, ca, n, h, density);
    const double w = 1.0 / (double(nRings) * nodes);
    // Node k at theta_k = prefilterNodeAngle(k, nodes): cos and sin by rotation, restarted every 64 nodes.
    const double dth = DE_TWO_PI / nodes, cd = std::cos(dth), sd = std::sin(dth);
    const sh::vec3 e1 = sa * f.t1, e2 = sa * f.t2, e3 = ca * f.b;
    double ct = 0.0, st = 0.0;
    for (uint32_t k = 0; k < nodes / 2; ++k) {
      if (k % 64 == 0) {
        const double th = sh::prefilterNodeAngle(k, nodes);
        ct = std::cos(th), st = std::sin(th);
      }
      double u, v;
      latLong(ct * e1.x + st * e2.x + e3.x, ct * e1.y + st * e2.y + e3.y, ct * e1.z + st * e2.z + e3.z, u, v);
      splat(s.footprint.get(), n, h, j.y0, s.touched.data(), u, v, w);
      splat(s.footprint.get(), n, h, j.y0, s.touched.data(), 2.0 * j.u0 - u, v, w);
      const double c2 = ct * cd - st * sd;
      st = st * cd + ct * sd;
      ct = c2;
    }
  }
  const size_t stride = size_t(j.symmetric ? 1 : 2) * bins;
  s.spec[slot] = fftwArray<double>(size_t(rows) * stride);
  s.used[slot].assign(s.touched.begin(), s.touched.begin() + rows);
  for (int yr = 0; yr < rows; ++yr) {
    if (!s.touched[yr]) continue;
    const double* fp = s.footprint.get() + size_t(yr) * n;
    double* dst = s.spec[slot].get() + size_t(yr) * stride;
    if (j.symmetric) {
      // w[x] = w[n - 1 - x]: FFT(w)[k] = exp(-i pi k (n - 1) / n) * DCT-II(w[n/2 ..])[k], and 0 at k = n / 2.
      std::memcpy(s.dctIn.get(), fp + n / 2, sizeof(double) * (n / 2));
      fftw_execute_r2r(sp.dct().p, s.dctIn.get(), s.dctOut.get());
      std::memcpy(dst, s.dctOut.get(), sizeof(double) * (n / 2));
      dst[n / 2] = 0.0;
    } else {
      std::memcpy(s.rowIn.get(), fp, sizeof(double) * n);
      fftw_execute_dft_r2c(sp.r2c().p, s.rowIn.get(), s.rowOut.get());
      for (int k = 0; k < bins; ++k) dst[k] = s.rowOut[k][0], dst[bins + k] = s.rowOut[k][1];
    }
  }
}

// The footprints of `jobs` against every environment row they reach, each row's transform read once for
// all of them; then the phase, the fold to W columns and the inverse transform.
void CpuLevelBuild::Impl::convolve(std::vector<Job>& jobs, Scratch& s) {
  const PyramidSpectra& sp = *spectra;
  const int n = sp.width(), h = sp.height(), bins = sp.bins();
  const int W = int(grid.width), step = n / W;
  int lo = h, hi = -1;
  for (size_t k = 0; k < jobs.size(); ++k) {
    footprint(jobs[k], int(k), s);
    lo = std::min(lo, jobs[k].y0);
    hi = std::max(hi, jobs[k].y1);
    for (int o = 0; o < 2; ++o) std::fill_n(s.acc[2 * k + o].get(), size_t(6) * bins, 0.0);
  }
  for (int y = lo; y <= hi; ++y) {
    const double* L = sp.row(y);
    const double* Lm = sp.row(h - 1 - y);
    for (size_t k = 0; k < jobs.size(); ++k) {
      const Job& j = jobs[k];
      if (y < j.y0 || y > j.y1 || !s.used[k][y - j.y0]) continue;
      const size_t stride = size_t(j.symmetric ? 1 : 2) * bins;
      const double* a = s.spec[k].get() + size_t(y - j.y0) * stride;
      const MacFn mac = j.symmetric ? chosenKernels().real : chosenKernels().complex;
      mac(s.acc[2 * k].get(), a, L, bins);
      if (j.mirror) mac(s.acc[2 * k + 1].get(), a, Lm, bins);
    }
  }
  const int outBins = W / 2 + 1;
  for (size_t k = 0; k < jobs.size(); ++k) {
    const Job& j = jobs[k];
    for (int o = 0; o < (j.mirror ? 2 : 1); ++o) {
      const double* acc = s.acc[2 * k + o].get();
      double* dst = o == 0 ? j.row0 : j.row1;
      for (int c = 0; c < 3; ++c) {
        const double* re = acc + size_t(2 * c) * bins;
        const double* im = re + bins;
        auto bin = [&](int idx, double& r, double& i) {  // the full spectrum at idx in 0 .. n - 1
          const bool upper = idx >= bins;
          const int q = upper ? n - idx : idx;
          r = re[q], i = upper ? -im[q] : im[q];
          // Above n / 2: conj of the bin below, and for a symmetric footprint also its sign (the DCT is odd
          // about n / 2: A[n - k] = -A[k]; the phase below makes the product Hermitian again).
          if (upper && j.symmetric) r = -r, i = -i;
          if (j.symmetric) {  // the common phase exp(+i pi idx (n - 1) / n) of conj(FFT(w))
            const double cr = phase[2 * size_t(idx)], ci = phase[2 * size_t(idx) + 1];
            const double tr = r * cr - i * ci;
            i = r * ci + i * cr;
            r = tr;
          }
        };
        for (int kk = 0; kk < outBins; ++kk) {
          double sr = 0.0, si = 0.0;
          for (int m = 0; m < step; ++m) {
            double r, i;
            bin(kk + m * W, r, i);
            sr += r, si += i;
          }
          s.folded[kk][0] = sr;
          s.folded[kk][1] = si;
        }
        fftw_execute_dft_c2r(c2r.p, s.folded.get(), s.result.get());
        for (int x = 0; x < W; ++x) dst[3 * x + c] = s.result[x] / n;
      }
    }
  }
}

void CpuLevelBuild::Impl::buildItem(int item, Scratch& s) {
  const int W = int(grid.width), H = int(grid.height);
  const bool even = spectra->width() % 2 == 0;
  std::vector<Job> jobs;
  std::vector<double> rows;
  if (item < blocks) {
    const int first = item * block, last = std::min(pairs, first + block);
    rows.assign(size_t(last - first) * W * 6, 0.0);
    for (int i = first; i < last; ++i) {
      Job j;
      j.v = double(i) / H;
      j.mirror = H - i != i;  // the equator row is its own mirror
      j.symmetric = even;
      j.row0 = rows.data() + size_t(i - first) * W * 6;
      j.row1 = j.row0 + size_t(W) * 3;
      jobs.push_back(j);
    }
    convolve(jobs, s);
    for (int i = first; i < last; ++i)
      for (int o = 0; o < (H - i != i ? 2 : 1); ++o) {
        float* dst = out.rgb.data() + size_t(o == 0 ? i : H - i) * W * 3;
        const double* src = rows.data() + (size_t(i - first) * 2 + o) * W * 3;
        for (int k = 0; k < W * 3; ++k) dst[k] = float(src[k]);
      }
    return;
  }
  const int m = item - blocks;
  const ProbeRow pr = probeRow(m, grid);
  Job j;
  j.u0 = pr.u0;
  j.v = pr.v;
  j.mirror = true;
  j.row0 = probe.data() + size_t(m) * W * 6;
  j.row1 = j.row0 + size_t(W) * 3;
  jobs.push_back(j);
  convolve(jobs, s);
}

std::unique_ptr<CpuLevelBuild::Impl::Scratch> CpuLevelBuild::Impl::makeScratch() const {
  const PyramidSpectra& sp = *spectra;
  auto s = std::make_unique<Scratch>();
  const int n = sp.width(), h = sp.height(), bins = sp.bins();
  s->footprint = fftwArray<double>(size_t(n) * h);
  s->touched.resize(h);
  s->rowIn = fftwArray<double>(n);
  s->rowOut = fftwArray<fftw_complex>(bins);
  s->dctIn = fftwArray<double>(std::max(1, n / 2));
  s->dctOut = fftwArray<double>(std::max(1, n / 2));
  s->spec.resize(block);
  s->used.resize(block);
  s->acc.resize(2 * size_t(block));
  for (auto& a : s->acc) a = fftwArray<double>(size_t(6) * bins);
  s->folded = fftwArray<fftw_complex>(grid.width / 2 + 1);
  s->result = fftwArray<double>(grid.width);
  return s;
}

CpuLevelBuild::CpuLevelBuild(std::shared_ptr<const PyramidSpectra> spectra, double t, PyramidGrid grid, double density)
    : impl_(std::make_unique<Impl>()) {
  if (!spectra) throw std::invalid_argument("CpuLevelBuild: no spectra");
  const int n = spectra->width();
  if (!(t > 0.0 && t <= 1.0) || grid.width < 2 || n % int(grid.width) != 0 || grid.height < 1)
    throw std::invalid_argument("CpuLevelBuild: t " + std::to_string(t) + ", grid " + std::to_string(grid.width) + "x" +
                                std::to_string(grid.height) + " for an environment " + std::to_string(n) + " wide");
  Impl& m = *impl_;
  m.spectra = std::move(spectra);
  m.t = t;
  m.density = density;
  m.grid = grid;
  m.pairs = int(grid.height / 2) + 1;
  // Blocks of row pairs: each environment row's transform then serves the whole block from the cache;
  // enough blocks for two threads to share, and their transforms within ~48 MB.
  const double rowsPerFootprint =
      std::min<double>(m.spectra->height(), 2.0 * sh::coneHalfAngle(t) / DE_PI * m.spectra->height() + 4.0);
  const double bytesPerJob = rowsPerFootprint * m.spectra->bins() * 8.0;
  m.block = std::clamp(int(48.0 * 1048576.0 / std::max(bytesPerJob, 1.0)), 1, 8);
  m.block = std::clamp(std::min(m.block, m.pairs / 4), 1, 8);
  m.blocks = (m.pairs + m.block - 1) / m.block;
  m.items = m.blocks + kProbeRows;
  m.probe.assign(size_t(kProbeRows) * grid.width * 6, 0.0);
  m.c2r = complexToReal(int(grid.width));
  m.phase.resize(2 * size_t(n));
  for (int k = 0; k < n; ++k) {
    const double ph = DE_PI * double(k) * (n - 1) / n;
    m.phase[2 * size_t(k)] = std::cos(ph), m.phase[2 * size_t(k) + 1] = std::sin(ph);
  }
  m.out.t = t;
  m.out.grid = grid;
  m.out.rgb.assign(size_t(grid.nodes()) * 3, 0.0f);
}

CpuLevelBuild::~CpuLevelBuild() = default;

bool CpuLevelBuild::step(double budgetMs, int threads) {
  Impl& m = *impl_;
  if (done()) return true;
  const auto start = std::chrono::steady_clock::now();
  const bool bounded = budgetMs >= 0.0;
  const auto deadline = start + std::chrono::microseconds(int64_t(std::max(0.0, budgetMs) * 1000.0));
  // Items from m.next on, until the budget is spent (asked before each item): each worker its own scratch.
  const int nThreads = std::max(1, std::min(resolveThreads(threads), m.items - m.next));
  std::vector<std::unique_ptr<Impl::Scratch>> scratch(static_cast<size_t>(nThreads));
  ParallelOptions po;
  po.threads = nThreads;
  if (bounded) po.stop = [deadline] { return std::chrono::steady_clock::now() >= deadline; };
  m.next = int(parallelFor(m.next, m.items, po, [&](int64_t item, int worker) {
    std::unique_ptr<Impl::Scratch>& s = scratch[size_t(worker)];
    if (!s) s = m.makeScratch();
    m.buildItem(int(item), *s);
    m.finished.fetch_add(1);
  }));
  if (done() && !m.estimated) {
    m.estimateErrors();
    m.estimated = true;
  }
  m.wallMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return done();
}

bool CpuLevelBuild::done() const { return impl_->finished.load() >= impl_->items; }

double CpuLevelBuild::progress() const { return double(impl_->finished.load()) / std::max(1, impl_->items); }

PyramidLevelData CpuLevelBuild::take() {
  if (!done() || !impl_->estimated) throw std::logic_error("CpuLevelBuild::take before the build is done");
  impl_->out.buildMs = impl_->wallMs;
  return std::move(impl_->out);
}

// The level's error between nodes (its lookups against the exact values of the probe rows) and the
// variance of one sample of the corrected estimator (kernel.glsl: estimatePrefilteredCorrected) at some of
// those points, both in display units (ACES, sRGB): what the running mean needs to weigh its first frame.
void CpuLevelBuild::Impl::estimateErrors() {
  const int W = int(grid.width);
  const Environment& env = spectra->env();
  CpuPyramid pyramid(env, {out});
  sh::LookupContext lc = cpuLookupContext(env, &pyramid);
  sh::ScopedLookup scope(lc);
  auto disp = [](glm::dvec3 c) { return sh::displayColor(c, 1.0, DE_TONEMAP_ACES); };
  double e2 = 0.0, area = 0.0, var = 0.0, varArea = 0.0;
  const int kSamples = 48, kPointsPerRow = 16;
  for (int m = 0; m < kProbeRows; ++m) {
    const ProbeRow pr = probeRow(m, grid);
    for (int o = 0; o < 2; ++o) {
      const double v = o == 0 ? pr.v : 1.0 - pr.v, weight = std::sin(DE_PI * v);
      const double* exact = probe.data() + (size_t(m) * 2 + o) * W * 3;
      for (int j = 0; j < W; ++j) {
        const glm::dvec2 uv(pr.u0 + double(j) / W, v);
        const glm::dvec3 f(exact[3 * j], exact[3 * j + 1], exact[3 * j + 2]);
        const glm::dvec3 d = disp(pyramid.sample(uv, 1)) - disp(f);
        e2 += weight * glm::dot(d, d) / 3.0;
        area += weight;
        if (j % std::max(1, W / kPointsPerRow) != 0) continue;
        // One sample's variance, through the display curve's slope at F (per channel).
        const glm::dvec3 b = sh::latLongToDir(uv);
        glm::dvec3 sum(0.0), sum2(0.0);
        for (int k = 0; k < kSamples; ++k) {
          const glm::dvec3 x = sh::estimatePrefilteredCorrected(b, t, uint32_t(j * 7919 + m * 31 + o), uint32_t(k), 1u);
          sum += x;
          sum2 += x * x;
        }
        const glm::dvec3 mean = sum / double(kSamples),
                         varX = (sum2 / double(kSamples) - mean * mean) * (kSamples / (kSamples - 1.0));
        glm::dvec3 slope;
        for (int c = 0; c < 3; ++c) {
          const double eps = 1e-3 * std::max(std::abs(f[c]), 1e-3);
          glm::dvec3 lo = f, hi = f;
          lo[c] -= eps, hi[c] += eps;
          slope[c] = (disp(hi)[c] - disp(lo)[c]) / (2.0 * eps);
        }
        var += weight * glm::dot(slope * slope, glm::max(varX, glm::dvec3(0.0))) / 3.0;
        varArea += weight;
      }
    }
  }
  out.interpolationMse = area > 0.0 ? e2 / area : 0.0;
  out.correctionVariance = varArea > 0.0 ? var / varArea : 0.0;
}

PyramidLevelData buildLevelCpu(const Environment& env, double t, PyramidGrid grid, double density, int threads) {
  const auto start = std::chrono::steady_clock::now();
  CpuLevelBuild b(makePyramidSpectra(env), t, grid, density);
  b.step(-1.0, threads);
  PyramidLevelData d = b.take();
  d.buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return d;
}

glm::dvec3 prefilterNodeCpu(const Environment& env, glm::dvec2 uv, double t, double density) {
  sh::LookupContext lc;
  lc.env = [](const void* user, sh::vec3 dir, double) {
    return sampleLevel(static_cast<const Environment*>(user)->levels[0], sh::dirToLatLong(dir));
  };
  lc.user = &env;
  sh::ScopedLookup scope(lc);
  return sh::prefilterNode(uv, t, env.levels[0].width, env.levels[0].height, density);
}

}  // namespace diffenv
