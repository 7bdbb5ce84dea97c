// gpu_mirror_test.cpp — the GPU (float: lavapipe, or a real GPU) against its CPU mirror in double with the
// very same samples. The estimator's noise cancels, so what is left is float-vs-double arithmetic and the
// rasteriser's sub-pixel snapping: the sharpest test of numerical stability (docs/numerics.md).
//
// The mirror: one ray per pixel centre through the camera's own matrices (renderer/cpu/bvh.h, as the CPU
// reference traces), the attributes interpolated with the hit's barycentrics, then shade.frag line for
// line with renderer/core/shading.h: shadeDiffused with pixelSeed(x, y, seed) and frame index k, textureLod as
// sampleEnvironment (trilinear, clamped to the chain), the K frames' plain mean in double. Misses see the
// environment at level 0 along the ray, as background.frag.
//
// Built and registered by tests/stability/stability.cmake (label stability), not in the unit label: it
// needs a Vulkan device (and fails without one: lavapipe is always there in the test command). The printed lines are the numbers docs/numerics.md quotes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/core/camera.h"
#include "renderer/core/shading.h"
#include "renderer/cpu/bvh.h"
#include "renderer/cpu/pyramid.h"
#include "renderer/cpu/reference.h"
#include "renderer/gpu/renderer.h"
#include "renderer/io/environment.h"
#include "renderer/io/test_environment.h"
#include "renderer/vk/context.h"
#include "renderer/vk/driver_quirks.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/test_context.h"

namespace diffenv {
namespace {

namespace sh = shading;

struct Case {
  const Scene* scene = nullptr;
  const Environment* env = nullptr;
  OrbitCamera cam;
  ShadingSettings s;
  int w = 64, h = 64;
  uint32_t frames = 1;
};

// ---- the GPU ----------------------------------------------------------------------------------------

struct Gpu {
  VulkanContext ctx;
  bool ok = false;
  std::string why;
};

Gpu& gpu() {
  static Gpu g = [] {
    Gpu x;
    try {
      x.ctx = createContext(testContextOptions());
      x.ok = true;
      std::printf("device: %s (%s); %s\n", x.ctx.properties.deviceName, x.ctx.driverName.c_str(),
                  driverQuirksSummary().c_str());
    } catch (const std::exception& e) { x.why = e.what(); }
    return x;
  }();
  return g;
}

ImageRGBA renderGpu(const Case& c, double* ms = nullptr) {
  Owned renderer{createRenderer(gpu().ctx, uint32_t(c.w), uint32_t(c.h)), destroyRenderer};
  Renderer& r = *renderer;
  setEnvironment(r, *c.env);
  setScene(r, *c.scene);
  FrameInputs in{cameraMatrices(c.cam, c.w, c.h), c.s};
  const auto t0 = std::chrono::steady_clock::now();
  renderFrames(r, in, c.frames);
  ImageRGBA img = readbackTarget(r);
  if (ms) *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return img;
}

// ---- the CPU mirror ------------------------------------------------------------------------------------

sh::vec3 mirrorEnvLookup(const void* user, sh::vec3 dir, double lod) {
  const Environment& env = *static_cast<const Environment*>(user);
  return sampleEnvironment(env, sh::dirToLatLong(dir), lod);
}

// What shade.frag gets at one pixel centre; n, v and the background's dir already in the environment map's
// frame (kernel.glsl envFromWorld, which shadeDiffused then applies as the identity).
struct GPixel {
  bool hit = false;
  bool ambiguous = false;    // a silhouette or checker edge within rounding of the centre: not compared
  bool eitherFrame = false;  // |b.z| < 1e-4: float and double may take either side of Duff's sign switch
  glm::dvec3 n{0.0}, v{0.0}, dir{0.0};
  double t = 0.0;
  glm::dvec3 tint{1.0};
};

std::vector<GPixel> gbuffer(const Case& c) {
  const Scene& scene = *c.scene;
  const CameraMatrices cm = cameraMatrices(c.cam, c.w, c.h);
  const glm::dmat4 inv(cm.invViewProj);
  const glm::dvec3 eye(cm.eye);
  const Bvh bvh(scene);
  const glm::dvec2 rot = envRotationCosSin(c.s.envRotationDeg);
  std::vector<GPixel> out(size_t(c.w) * c.h);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      GPixel& px = out[size_t(y) * c.w + x];
      const glm::dvec2 ndc((x + 0.5) / c.w * 2.0 - 1.0, (y + 0.5) / c.h * 2.0 - 1.0);
      const glm::dvec4 nearH = inv * glm::dvec4(ndc, 0.0, 1.0), farH = inv * glm::dvec4(ndc, 1.0, 1.0);
      const glm::dvec3 nearP = glm::dvec3(nearH) / nearH.w, farP = glm::dvec3(farH) / farH.w;
      px.dir = glm::normalize(farP - nearP);
      const RayQuery ray{eye, px.dir, glm::dot(nearP - eye, px.dir), glm::dot(farP - eye, px.dir), true};
      const BvhHit hit = bvh.closestHit(ray);
      // A centre within 1/64 pixel of a silhouette: the rasteriser, which snaps vertices to 1/256 pixel,
      // may decide the coverage either way (lavapipe: 8 sub-pixel bits). Not compared, but counted.
      for (double ox : {-1.0 / 64, 1.0 / 64})
        for (double oy : {-1.0 / 64, 1.0 / 64}) {
          const glm::dvec2 q = ndc + glm::dvec2(2.0 * ox / c.w, 2.0 * oy / c.h);
          const glm::dvec4 qn = inv * glm::dvec4(q, 0.0, 1.0), qf = inv * glm::dvec4(q, 1.0, 1.0);
          const glm::dvec3 qnP = glm::dvec3(qn) / qn.w, qfP = glm::dvec3(qf) / qf.w, qd = glm::normalize(qfP - qnP);
          const BvhHit h2 = bvh.closestHit(RayQuery{eye, qd, glm::dot(qnP - eye, qd), glm::dot(qfP - eye, qd), true});
          if (h2.primitive != hit.primitive) px.ambiguous = true;
        }
      if (!hit.hit()) {
        px.dir = sh::envFromWorld(px.dir, rot);
        continue;
      }
      const Primitive& prim = scene.primitives[hit.primitive];
      const SurfacePoint sp = interpolateHit(prim, uint32_t(hit.triangle), hit.b1, hit.b2);
      px.hit = true;
      px.v = glm::normalize(sp.position - eye);
      const ShadingPoint shading = shadingPoint(scene, prim, sp, hit.frontFace, px.v, c.s);  // shade.frag's inputs
      px.n = shading.n;
      px.t = shading.t;
      px.tint = shading.tint;
      const glm::dvec2 uv = shading.uv;
      for (double du : {-1e-4, 1e-4})
        for (double dv : {-1e-4, 1e-4})
          if (hitRoughness(scene, prim, uv + glm::dvec2(du, dv), c.s) != px.t) px.ambiguous = true;
      px.n = sh::envFromWorld(px.n, rot);
      px.v = sh::envFromWorld(px.v, rot);
      const glm::dvec3 ns = sh::faceViewer(px.n, px.v);
      px.eitherFrame = px.t > 0.0 && std::abs(sh::coneAxis(ns, sh::reflectRay(px.v, ns), px.t).z) < 1e-4;
    }
  return out;
}

// frameFromAxis with the sign of Duff et al.'s switch given: s = +1 and s = -1 are both orthonormal frames
// about b wherever s + b.z is away from 0; frameFromAxis takes s = sign(b.z), which float and double can
// decide differently when |b.z| is a rounding error away from 0 (then the pixel's samples are rotated).
sh::Frame frameWithSign(glm::dvec3 b, double s) {
  const double a = -1.0 / (s + b.z), c = b.x * b.y * a;
  sh::Frame f;
  f.t1 = glm::dvec3(1.0 + s * b.x * b.x * a, s * c, -s * b.x);
  f.t2 = glm::dvec3(c, s + b.y * b.y * a, -b.y);
  f.b = b;
  return f;
}

// shadeDiffused (kernel.glsl) with the frame's sign given (0: frameFromAxis's own choice).
glm::dvec3 shadeWithSign(const GPixel& p, uint32_t method, uint32_t pixel, uint32_t frame, uint32_t nRequested,
                         double maxLum, double envW, double envH, double sign) {
  if (sign == 0.0)
    return sh::shadeDiffused(p.n, p.v, p.t, method, pixel, frame, nRequested, maxLum, envW, envH, glm::dvec2(1.0, 0.0));
  const glm::dvec3 ns = sh::faceViewer(p.n, p.v), r = sh::reflectRay(p.v, ns);
  if (p.t <= 0.0) return sh::clampLuminance(sh::envLookup(r, 0.0), maxLum);
  const sh::Frame f = frameWithSign(sh::coneAxis(ns, r, p.t), sign);
  const uint32_t count = sh::samplesForRoughness(p.t, nRequested, envH);
  if (method == DE_METHOD_STRATIFIED) return sh::estimateStratified(f, p.t, pixel, frame, count, maxLum);
  if (method == DE_METHOD_FILTERED) return sh::estimateFiltered(f, p.t, pixel, frame, count, maxLum, envW, envH);
  return sh::estimatePaper(f, p.t, pixel, frame, count, maxLum);
}

// estimateFiltered as it would run if every sample took the LOD of the same sample of its 2x2 quad's first
// pixel (x & ~1, y & ~1): a model of a per-quad LOD. A leader without a cone (t = 0: kernelPdf 0) gives
// the coarsest level; a leader off the model (a helper invocation) is modelled by the pixel's own LOD.
glm::dvec3 filteredWithQuadLod(const GPixel& p, const GPixel& leader, uint32_t pixel, uint32_t leaderSeed,
                               uint32_t frame, uint32_t nRequested, double maxLum, double w, double h) {
  glm::dvec3 ns = sh::faceViewer(p.n, p.v), r = sh::reflectRay(p.v, ns);
  if (p.t <= 0.0) return sh::clampLuminance(sh::envLookup(r, 0.0), maxLum);
  const sh::Frame f = sh::frameFromAxis(sh::coneAxis(ns, r, p.t));
  const uint32_t n = sh::samplesForRoughness(p.t, nRequested, h);
  const GPixel& q = leader.hit ? leader : p;
  const uint32_t qSeed = leader.hit ? leaderSeed : pixel;
  sh::Frame fq = f;
  uint32_t nq = n;
  if (q.t > 0.0) {
    glm::dvec3 nsq = sh::faceViewer(q.n, q.v), rq = sh::reflectRay(q.v, nsq);
    fq = sh::frameFromAxis(sh::coneAxis(nsq, rq, q.t));
    nq = sh::samplesForRoughness(q.t, nRequested, h);
  }
  glm::dvec3 sum(0.0);
  const double total = double(n) * (frame + 1.0), half = sh::coneHalfAngle(p.t);
  for (uint32_t i = 0; i < n; ++i) {
    const glm::dvec2 u = sh::randStratified(pixel, frame * n + i);
    const double alpha = half * u.y;
    const glm::dvec3 d = sh::frameToWorld(f, std::sin(alpha), std::cos(alpha), DE_TWO_PI * u.x);
    double lod = std::numeric_limits<double>::infinity();
    if (q.t > 0.0) {
      const uint32_t iq = std::min(i, nq - 1);
      const glm::dvec2 uq = sh::randStratified(qSeed, frame * nq + iq);
      const double hq = sh::coneHalfAngle(q.t), totalq = double(nq) * (frame + 1.0), aq = hq * uq.y;
      const glm::dvec3 dq = sh::frameToWorld(fq, std::sin(aq), std::cos(aq), DE_TWO_PI * uq.x);
      lod = sh::filteredLod(sh::kernelPdf(q.t, std::max(aq, hq / (2.0 * totalq))), totalq, dq, w, h);
    }
    (void)total;
    sum += sh::clampLuminance(sh::envLookup(d, lod), maxLum);
  }
  return sum / double(n);
}

struct Mirror {
  std::vector<glm::dvec4> rgba;
  std::vector<glm::dvec4> other;  // with the other sign of the frame where eitherFrame, else = rgba
  std::vector<uint8_t> ambiguous;
  long eitherFrame = 0;
};

Mirror renderMirror(const Case& c, bool quadLod = false) {
  const Environment& env = *c.env;
  const ShadingSettings& s = c.s;
  const std::vector<GPixel> g = gbuffer(c);
  sh::LookupContext lc;
  lc.env = mirrorEnvLookup;
  lc.user = &env;
  sh::ScopedLookup scoped(lc);
  const double envW = env.levels[0].width, envH = env.levels[0].height;
  Mirror m;
  m.rgba.assign(g.size(), glm::dvec4(0.0));
  m.ambiguous.assign(g.size(), 0);
  m.other.assign(g.size(), glm::dvec4(0.0));
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      const size_t i = size_t(y) * c.w + x;
      const GPixel& px = g[i];
      m.ambiguous[i] = px.ambiguous;
      if (!px.hit) {
        m.rgba[i] = m.other[i] =
            s.background ? glm::dvec4(sampleEnvironment(env, sh::dirToLatLong(px.dir), 0.0), 1.0) : glm::dvec4(0.0);
        continue;
      }
      const uint32_t pixel = sh::pixelSeed(uint32_t(x), uint32_t(y), s.seed);
      const int lx = x & ~1, ly = y & ~1;
      const uint32_t leaderSeed = sh::pixelSeed(uint32_t(lx), uint32_t(ly), s.seed);
      const uint32_t n = std::max(1u, s.samples);
      glm::dvec3 sum(0.0), alt(0.0);
      for (uint32_t k = 0; k < c.frames; ++k) {
        if (quadLod && s.method == DE_METHOD_FILTERED) {
          sum +=
              filteredWithQuadLod(px, g[size_t(ly) * c.w + lx], pixel, leaderSeed, k, n, s.luminanceClamp, envW, envH);
        } else {
          sum += shadeWithSign(px, s.method, pixel, k, n, s.luminanceClamp, envW, envH, 0.0);
          if (px.eitherFrame) {
            const glm::dvec3 ns = sh::faceViewer(px.n, px.v);
            const double own = sh::coneAxis(ns, sh::reflectRay(px.v, ns), px.t).z >= 0.0 ? 1.0 : -1.0;
            alt += shadeWithSign(px, s.method, pixel, k, n, s.luminanceClamp, envW, envH, -own);
          }
        }
      }
      m.rgba[i] = glm::dvec4(px.tint * sum / double(c.frames), 1.0);
      m.other[i] = px.eitherFrame ? glm::dvec4(px.tint * alt / double(c.frames), 1.0) : m.rgba[i];
      m.eitherFrame += px.eitherFrame;
    }
  return m;
}

// ---- the comparison ------------------------------------------------------------------------------------

struct Diff {
  long pixels = 0, model = 0, compared = 0, coverage = 0, ambiguous = 0, nonFinite = 0, negative = 0;
  double rmsRel = 0.0, p999Rel = 0.0, maxRel = 0.0;  // per channel, relative to max(|cpu|, floor)
  int worstX = -1, worstY = -1;
  double maxValue = 0.0, maxLuminance = 0.0;  // of the GPU image
};

// Per channel |a - b| / max(|b|, floor), floor = 1e-3 x the mean channel value of b (so that near-black
// pixels are judged against the image's scale, not against their own).
Diff compare(const ImageRGBA& g, const Mirror& c) {
  Diff d;
  double mean = 0.0;
  for (const glm::dvec4& p : c.rgba) mean += (p.r + p.g + p.b) / 3.0;
  mean /= double(c.rgba.size());
  const double floor = std::max(1e-3 * mean, 1e-12);
  std::vector<double> rels;
  for (size_t i = 0; i < c.rgba.size(); ++i) {
    d.pixels++;
    const float* gp = &g.rgba[4 * i];
    bool finite = true;
    for (int k = 0; k < 4; ++k) {
      if (!std::isfinite(gp[k])) finite = false;
      if (gp[k] < 0.0f) d.negative++;
      if (k < 3 && std::isfinite(gp[k])) d.maxValue = std::max(d.maxValue, double(gp[k]));
    }
    if (finite) d.maxLuminance = std::max(d.maxLuminance, 0.2126 * gp[0] + 0.7152 * gp[1] + 0.0722 * gp[2]);
    if (c.rgba[i].a > 0.5) d.model++;
    if (!finite) {
      d.nonFinite++;
      continue;
    }
    if ((gp[3] > 0.5f) != (c.rgba[i].a > 0.5)) {
      d.coverage++;
      continue;
    }
    if (c.ambiguous[i]) {
      d.ambiguous++;
      continue;
    }
    d.compared++;
    // Where the frame's sign is a rounding decision, the nearer of the two mirrors.
    auto errors = [&](const glm::dvec4& ref, double* rel) {
      double worst = 0.0;
      for (int k = 0; k < 3; ++k) {
        rel[k] = std::abs(double(gp[k]) - ref[k]) / std::max(std::abs(ref[k]), floor);
        worst = std::max(worst, rel[k]);
      }
      return worst;
    };
    double rel[3], relOther[3];
    double worst = errors(c.rgba[i], rel);
    if (!c.other.empty() && c.other[i] != c.rgba[i]) {
      const double w2 = errors(c.other[i], relOther);
      if (w2 < worst) {
        worst = w2;
        std::copy(relOther, relOther + 3, rel);
      }
    }
    for (int k = 0; k < 3; ++k) d.rmsRel += rel[k] * rel[k];
    rels.push_back(worst);
    if (worst > d.maxRel) {
      d.maxRel = worst;
      d.worstX = int(i % g.width);
      d.worstY = int(i / g.width);
    }
  }
  if (d.compared) {
    d.rmsRel = std::sqrt(d.rmsRel / (3.0 * d.compared));
    std::sort(rels.begin(), rels.end());
    d.p999Rel = rels[std::min(rels.size() - 1, size_t(0.999 * rels.size()))];
  }
  return d;
}

ImageRGBA toImage(const Mirror& m, int w, int h) {
  ImageRGBA img;
  img.width = w;
  img.height = h;
  for (const glm::dvec4& p : m.rgba)
    for (int k = 0; k < 4; ++k) img.rgba.push_back(float(p[k]));
  return img;
}

void print(const std::string& name, const Diff& d) {
  std::printf("%-40s model %5ld px  edge %3ld  rms %.1e  p99.9 %.1e  max %.1e @(%d,%d)\n", name.c_str(), d.model,
              d.coverage + d.ambiguous, d.rmsRel, d.p999Rel, d.maxRel, d.worstX, d.worstY);
  std::fflush(stdout);
}

// The stated tolerance of the same-sample comparison (docs/numerics.md): RMS relative 2e-4, 99.9th
// percentile 3e-3; at most 1% of the pixels (5% at checker edges) differ in coverage or checker square.
constexpr double kRms = 2e-4, kP999 = 3e-3;

Diff check(const std::string& name, const Case& c, double maxRms = kRms, double maxP999 = kP999,
           double maxEdgeFraction = 0.01) {
  const ImageRGBA g = renderGpu(c);
  const Mirror m = renderMirror(c);
  const Diff d = compare(g, m);
  print(name + (m.eitherFrame ? " (" + std::to_string(m.eitherFrame) + " on the frame switch)" : ""), d);
  EXPECT_EQ(d.nonFinite, 0) << name;
  EXPECT_EQ(d.negative, 0) << name;
  EXPECT_LE(d.coverage + d.ambiguous, long(maxEdgeFraction * d.pixels) + 2) << name;
  EXPECT_LE(d.rmsRel, maxRms) << name;
  EXPECT_LE(d.p999Rel, maxP999) << name;
  return d;
}

// ---- scenes ------------------------------------------------------------------------------------------

// A square of half-size 1 about the origin facing `normal`, counter-clockwise seen from that side, on a
// grid of k x k cells; `storedNormal` is what the vertices carry.
Scene quad(glm::dvec3 normal, glm::dvec3 storedNormal, bool doubleSided, int k = 4) {
  normal = glm::normalize(normal);
  const glm::dvec3 a = std::abs(normal.y) > 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  const glm::dvec3 u = glm::normalize(glm::cross(a, normal)), w = glm::cross(normal, u);  // cross(u, w) = normal
  Scene s;
  s.name = "quad";
  Material m;
  m.doubleSided = doubleSided;
  s.materials.push_back(m);
  Primitive p;
  p.material = 0;
  p.hasUv = true;
  for (int j = 0; j <= k; ++j)
    for (int i = 0; i <= k; ++i) {
      const double x = 2.0 * i / k - 1.0, y = 2.0 * j / k - 1.0;
      Vertex v;
      v.position = glm::vec3(x * u + y * w);
      v.normal = glm::vec3(storedNormal);
      v.uv = glm::vec2(float(i) / k, float(j) / k);
      p.vertices.push_back(v);
    }
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      const uint32_t a0 = j * (k + 1) + i, a1 = a0 + 1, a2 = a0 + k + 1, a3 = a2 + 1;
      p.indices.insert(p.indices.end(), {a0, a1, a3, a0, a3, a2});
    }
  s.primitives.push_back(std::move(p));
  updateBounds(s);
  return s;
}

// The built-in sphere with every vertex normal turned by up to `maxDeg` degrees (a stand-in for a normal
// map): interpolated normals then face away from the viewer over much of the rim.
Scene bumpySphere(double maxDeg, bool invert) {
  Scene s = makeSphereScene(64, 32);
  uint32_t h = 12345u;
  for (Vertex& v : s.primitives[0].vertices) {
    auto rnd = [&h] { return sh::uintToUnit(h = sh::pcgHash(h)) * 2.0 - 1.0; };
    glm::dvec3 n(v.normal);
    glm::dvec3 axis = glm::normalize(glm::cross(n, glm::dvec3(rnd(), rnd(), rnd()) + 1e-3));
    const double ang = glm::radians(maxDeg) * std::abs(rnd());
    n = n * std::cos(ang) + glm::cross(axis, n) * std::sin(ang);  // Rodrigues, axis perpendicular to n
    v.normal = glm::vec3(invert ? -n : n);
  }
  return s;
}

class GpuMirror : public ::testing::Test {
 protected:
  void SetUp() override {
    // Not a skip: the test command installs lavapipe (mesa-vulkan-drivers), so no device is a failure.
    ASSERT_TRUE(gpu().ok) << "no Vulkan device: " << gpu().why;
  }
  static const Scene& sphere() {
    static const Scene s = makeSphereScene();
    return s;
  }
  static const Environment& builtin() {
    static const Environment e = makeBuiltinEnvironment(512);
    return e;
  }
  static Case base(const Scene& scene = sphere(), const Environment& env = builtin()) {
    Case c;
    c.scene = &scene;
    c.env = &env;
    c.cam = defaultCamera(scene);
    c.s.background = false;
    c.s.samples = 16;
    c.s.method = DE_METHOD_STRATIFIED;
    return c;
  }
  static Case uniform(Case c, double t, uint32_t method) {
    c.s.roughnessMode = RoughnessMode::Uniform;
    c.s.uniformRoughness = float(t);
    c.s.method = method;
    return c;
  }
};

// ---- the cases (docs/numerics.md has one section for each) ---------------------------------------------

// t = 0, the float-denormal edge, tiny, mid, just below 1 and 1: every estimator stays on its mirror.
TEST_F(GpuMirror, Roughness) {
  for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED})
    for (double t : {0.0, 1.2e-38, 1e-30, 1e-7, 1e-4, 0.01, 0.25, 0.5, 0.999, 1.0}) {
      char name[64];
      std::snprintf(name, sizeof name, "roughness %s t=%g", methodName(method), t);
      check(name, uniform(base(), t, method));
    }
}

// Continuity as t -> 0 on the GPU itself: t = 1e-7 and 1e-4 against the GPU's own mirror image (t = 0).
TEST_F(GpuMirror, TinyRoughnessConvergesToTheMirror) {
  for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_FILTERED}) {
    const ImageRGBA m0 = renderGpu(uniform(base(), 0.0, method));
    Mirror asMirror;
    for (size_t i = 0; i < m0.rgba.size(); i += 4)
      asMirror.rgba.push_back(glm::dvec4(m0.rgba[i], m0.rgba[i + 1], m0.rgba[i + 2], m0.rgba[i + 3]));
    asMirror.ambiguous.assign(asMirror.rgba.size(), 0);
    double previous = 1e300;
    for (double t : {1e-2, 1e-4, 1e-7}) {
      const Diff d = compare(renderGpu(uniform(base(), t, method)), asMirror);
      char name[64];
      std::snprintf(name, sizeof name, "gpu t=%g vs gpu t=0, %s", t, methodName(method));
      print(name, d);
      EXPECT_LE(d.rmsRel, previous) << name;         // shrinks with t ...
      EXPECT_LE(d.rmsRel, 50.0 * t + 1e-5) << name;  // ... in proportion (measured 15 t .. 42 t): continuous
      previous = d.rmsRel;
    }
  }
}

// The paper's checker (fig 5): t jumps 0 <-> 0.6 between neighbouring pixels of one 2x2 quad. The filtered
// estimator's explicit per-sample LODs must stay per pixel; a per-quad LOD would be far off the mirror.
TEST_F(GpuMirror, CheckerEdgesKeepPerPixelLod) {
  Case c = base();
  c.w = c.h = 128;
  c.s.roughnessMode = RoughnessMode::Checker;
  c.s.checkerA = 0.0f;
  c.s.checkerB = 0.6f;
  c.s.checkerScale = 8.0f;
  c.frames = 4;
  for (uint32_t method : {DE_METHOD_FILTERED, DE_METHOD_STRATIFIED}) {
    c.s.method = method;
    const Diff d = check(std::string("checker 0/0.6 ") + methodName(method), c, kRms, kP999, 0.05);
    if (method == DE_METHOD_FILTERED) {
      const Diff q = compare(toImage(renderMirror(c, true), c.w, c.h), renderMirror(c));
      print("  model: per-quad LOD vs per-pixel (cpu)", q);
      EXPECT_GT(q.rmsRel, 20.0 * d.rmsRel) << "the per-quad model should be far from the GPU's error";
    }
  }
}

// Silhouettes, normals facing away (a normal-map stand-in, inverted normals), double-sided faces seen
// from behind, grazing views of a plane.
TEST_F(GpuMirror, GrazingAndBackFacingNormals) {
  static const Scene bumpy = bumpySphere(60.0, false), inverted = bumpySphere(0.0, true);
  static const Scene plane2 = quad({0, 1, 0}, {0, 1, 0}, true), planeFlipped = quad({0, 1, 0}, {0, -1, 0}, false);
  for (double t : {0.0, 0.25, 0.5}) {
    char name[64];
    std::snprintf(name, sizeof name, "bumpy normals 60deg t=%g", t);
    // Normals that turn by ~1 rad per pixel: the rasteriser's 1/256-pixel vertex snapping moves the
    // interpolated normal by ~3e-3 rad, which one pixel near the sun turns into 6e-2 (rms 8e-4).
    check(name, uniform(base(bumpy), t, DE_METHOD_STRATIFIED), 2e-3);
    std::snprintf(name, sizeof name, "inverted normals t=%g", t);
    check(name, uniform(base(inverted), t, DE_METHOD_STRATIFIED));
    for (double pitch : {-30.0, 5.0, 1.0}) {  // -30: the double-sided plane from below (its back face)
      Case c = uniform(base(plane2), t, DE_METHOD_STRATIFIED);
      c.cam.pitchDeg = pitch;
      c.cam.distance = 2.0;
      std::snprintf(name, sizeof name, "two-sided plane pitch %g t=%g", pitch, t);
      check(name, c);
    }
    Case c = uniform(base(planeFlipped), t, DE_METHOD_STRATIFIED);
    c.cam.pitchDeg = 35.0;
    std::snprintf(name, sizeof name, "plane, normals flipped t=%g", t);
    check(name, c);
  }
}

// b along every coordinate axis (the centre pixel of an odd-sized image looks straight at a plane facing
// the camera, so r = n = b), at the poles of the lat-long map (b = +-Y) and across its u seam (+Z).
TEST_F(GpuMirror, AxesPolesAndSeam) {
  struct View {
    glm::dvec3 n;
    double yaw, pitch;
    const char* name;
  };
  const View views[] = {{{0, 1, 0}, 0, 90, "+Y (north pole)"},
                        {{0, -1, 0}, 0, -90, "-Y (south pole)"},
                        {{0, 0, 1}, 0, 0, "+Z (u seam)"},
                        {{0, 0, -1}, 180, 0, "-Z"},
                        {{1, 0, 0}, 90, 0, "+X"},
                        {{-1, 0, 0}, -90, 0, "-X"}};
  for (const View& vw : views) {
    // The eye sits at Ry(yaw) Rx(-pitch) (0, 0, dist) about the target: on the side the plane faces.
    const Scene plane = quad(vw.n, vw.n, false);
    for (double t : {0.0, 0.5}) {
      for (uint32_t method : {DE_METHOD_STRATIFIED, DE_METHOD_FILTERED}) {
        Case c = uniform(base(plane), t, method);
        c.w = c.h = 63;
        c.cam.yawDeg = vw.yaw;
        c.cam.pitchDeg = vw.pitch;
        c.cam.distance = 3.0;
        char name[64];
        std::snprintf(name, sizeof name, "axis %s t=%g %s", vw.name, t, methodName(method));
        check(name, c);
      }
    }
  }
  // The background itself across the seam and at both poles, wide open (fov 120 degrees).
  static const Scene empty = [] {
    Scene s;
    updateBounds(s);
    return s;
  }();
  for (double pitch : {0.0, 90.0, -90.0}) {
    Case c = base(empty);
    c.s.background = true;
    c.cam.yawDeg = 180.0;  // looking at +Z: u = 0 | 1 in the middle of the image
    c.cam.pitchDeg = pitch;
    c.cam.fovYDeg = 120.0;
    char name[64];
    std::snprintf(name, sizeof name, "background seam, pitch %g", pitch);
    check(name, c);
  }
}

// The environment rotated about +Y (--env-rotation): every estimator and the background turn the map by the
// same angle, on the GPU in float as on the CPU in double; 90 degrees with exact cosines, -123 without, the
// seam and the poles included (a city HDRI with a sun, so a wrong angle is far off).
TEST_F(GpuMirror, EnvironmentRotation) {
  static const Environment city = [] {
    Result<Environment> e = loadEnvironment(DIFFENV_ASSET_DIR "/hdri/city.exr");
    return e ? e.take() : makeBuiltinEnvironment(512);
  }();
  for (double deg : {90.0, -123.0})
    for (double t : {0.0, 0.4})
      for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED}) {
        Case c = uniform(base(sphere(), city), t, method);
        c.s.envRotationDeg = float(deg);
        c.s.background = true;
        c.cam.pitchDeg = 50.0;  // the pole in view, behind the sphere's rim
        char name[80];
        std::snprintf(name, sizeof name, "env rotation %g t=%g %s", deg, t, methodName(method));
        check(name, c);
      }
  // A wrong rotation is caught: the GPU at 37 degrees against the mirror at 38.
  Case c = uniform(base(sphere(), city), 0.0, DE_METHOD_STRATIFIED);
  c.s.envRotationDeg = 37.0f;
  const ImageRGBA g = renderGpu(c);
  c.s.envRotationDeg = 38.0f;
  const Diff d = compare(g, renderMirror(c));
  print("env rotation 37 (gpu) vs 38 (cpu)", d);
  EXPECT_GT(d.rmsRel, 100.0 * kRms);
}

// The map turned by hand: columns shifted so that texel x holds the source's x + shift (mod W), then its
// mips. With rotation rho the lookup reads the map at u + rho / 360, so this is the map turned by
// rho = 360 shift / W.
Environment turnedMap(const Environment& e, int shift) {
  Environment out;
  out.name = e.name + " turned";
  out.levels.push_back(e.levels[0]);
  const EnvLevel& src = e.levels[0];
  EnvLevel& dst = out.levels[0];
  for (int y = 0; y < src.height; ++y)
    for (int x = 0; x < src.width; ++x)
      for (int k = 0; k < 4; ++k)
        dst.rgba[(size_t(y) * src.width + x) * 4 + k] =
            src.rgba[(size_t(y) * src.width + (x + shift) % src.width) * 4 + k];
  buildMips(out);
  return out;
}

// RMS of the RGB difference over the RMS of b.
double relRms(const ImageRGBA& a, const ImageRGBA& b) {
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    num += (double(a.rgba[i]) - b.rgba[i]) * (double(a.rgba[i]) - b.rgba[i]);
    den += double(b.rgba[i]) * b.rgba[i];
  }
  return std::sqrt(num / std::max(den, 1e-30));
}

// The test: an image at --env-rotation 90 equals, within sampling noise, one of the map itself
// turned a quarter (its columns shifted by W/4), for every GPU estimator (the background with them) and
// for the CPU reference; -90 does not. The samples differ between the two (the sampling frame is built
// about a different axis), so "noise" is the same image with another seed.
TEST_F(GpuMirror, RotationEqualsTheMapTurned) {
  static const Environment env = makeBuiltinEnvironment(256);
  const Environment turned = turnedMap(env, env.levels[0].width / 4);
  const Scene scene = makeSphereScene();
  Case c = uniform(base(scene, env), 0.3, DE_METHOD_PAPER);
  c.w = c.h = 40;
  c.frames = 8;
  c.s.samples = 64;
  c.s.luminanceClamp = 20.0f;  // the sun's spikes capped (in both images alike): less noise to see through
  c.s.background = true;
  c.cam.pitchDeg = 20.0;
  Owned renderer{createRenderer(gpu().ctx, uint32_t(c.w), uint32_t(c.h)), destroyRenderer};
  Renderer& r = *renderer;
  setScene(r, scene);
  auto render = [&](uint32_t method, double deg, uint32_t seed) {  // on the environment set last
    ShadingSettings s = c.s;
    s.method = method;
    s.envRotationDeg = float(deg);
    s.seed = seed;
    if (method == DE_METHOD_PREFILTERED) {  // its level (t = 0.3) built for this map before the frames
      requestPyramid(r, pyramidNeedsFor(r, s));
      stepPyramid(r, -1.0);
    }
    renderFrames(r, FrameInputs{cameraMatrices(c.cam, c.w, c.h), s}, c.frames);
    return readbackTarget(r);
  };
  for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED, DE_METHOD_PREFILTERED}) {
    setEnvironment(r, turned);
    const ImageRGBA ref = render(method, 0.0, 1), other = render(method, 0.0, 2);
    setEnvironment(r, env);
    const ImageRGBA rotated = render(method, 90.0, 1), wrong = render(method, -90.0, 1);
    // The prefiltered pyramid is deterministic, but its levels are prefiltered on their own texel grids,
    // which a quarter turn of the source does not move by whole texels: 1e-2 of slack for it.
    const double floor = method == DE_METHOD_PREFILTERED ? 1e-2 : 2e-3;
    const double noise = std::max(relRms(other, ref), floor), err = relRms(rotated, ref), off = relRms(wrong, ref);
    std::printf("rotation 90 vs the map turned, %-12s rel rms %.2e (noise %.2e; -90: %.2e)\n", methodName(method), err,
                noise, off);
    EXPECT_LE(err, 1.5 * noise) << methodName(method);
    EXPECT_GT(off, 5.0 * noise) << methodName(method);
  }
  // The CPU reference, exact up to its quadrature.
  ReferenceOptions ro;
  ro.width = ro.height = 20;
  ro.samplesPerTexel = 1.0;
  const CameraMatrices cm = cameraMatrices(c.cam, ro.width, ro.height);
  ShadingSettings s = c.s;
  const ImageRGBA ref = renderReference(scene, turned, cm, s, ro);
  s.envRotationDeg = 90.0f;
  const ImageRGBA rotated = renderReference(scene, env, cm, s, ro);
  s.envRotationDeg = -90.0f;
  const ImageRGBA wrong = renderReference(scene, env, cm, s, ro);
  std::printf("reference: rotation 90 vs the map turned rel rms %.2e (-90: %.2e)\n", relRms(rotated, ref),
              relRms(wrong, ref));
  EXPECT_LE(relRms(rotated, ref), 2e-3);
  EXPECT_GT(relRms(wrong, ref), 0.05);
}

// Environments with NaN, +-Inf, negative texels and a 6e4 sun (sanitised at load), a real HDRI with a
// 3.4e4 sun; with the luminance clamp every pixel's luminance stays at or below it.
TEST_F(GpuMirror, HardEnvironments) {
  Result<Environment> hard = loadEnvironment(DIFFENV_TEST_DATA_DIR "/hard/nan-inf-negative.exr");
  Result<Environment> city = loadEnvironment(DIFFENV_ASSET_DIR "/hdri/city.exr");
  ASSERT_TRUE(hard) << hard.error();
  ASSERT_TRUE(city) << city.error();
  for (const Environment* env : {&*hard, &*city})
    for (double clamp : {0.0, 10.0})
      for (double t : {0.0, 0.1, 0.5, 1.0})
        for (uint32_t method : {DE_METHOD_STRATIFIED, DE_METHOD_FILTERED}) {
          Case c = uniform(base(sphere(), *env), t, method);
          c.s.luminanceClamp = float(clamp);
          c.s.background = true;
          char name[80];
          std::snprintf(name, sizeof name, "%s clamp %g t=%g %s", env == &*hard ? "hard.exr" : "city.exr", clamp, t,
                        methodName(method));
          // hard.exr: neighbouring texels differ 1e5-fold (a 6e4 texel in 0.5 grey, 0.1 rad texels), so a
          // float rounding of 1e-7 rad in a direction is up to 1e-1 of a pixel: a looser RMS there.
          const Diff d = check(name, c, env == &*hard ? 1e-3 : kRms);
          if (clamp == 0.0) { EXPECT_LE(d.maxValue, kMaxRadiance) << name; }
        }
  // The clamp bounds the model's pixels (the background is drawn unclamped, so leave it out).
  Case c = uniform(base(sphere(), *city), 0.05, DE_METHOD_PAPER);
  c.s.luminanceClamp = 10.0f;
  const Diff d = compare(renderGpu(c), renderMirror(c));
  print("city.exr clamp 10, model only", d);
  EXPECT_LE(d.maxLuminance, 10.0 * (1.0 + 1e-5));
}

// float running mean on the GPU (RGBA32F blend: dst = src w + dst (1 - w), w = 1/(k+1)) against the double
// mean of the same frames: 256 frames of one sample, then 10 000 frames.
TEST_F(GpuMirror, AccumulationDoesNotDrift) {
  for (uint32_t frames : {256u, 10000u}) {
    Case c = uniform(base(), 0.3, DE_METHOD_STRATIFIED);
    c.s.samples = 1;
    c.s.background = true;
    c.frames = frames;
    c.w = c.h = frames > 1000 ? 16 : 32;
    double ms = 0.0;
    const ImageRGBA g = renderGpu(c, &ms);
    const Diff d = compare(g, renderMirror(c));
    char name[64];
    std::snprintf(name, sizeof name, "running mean, %u frames", frames);
    print(name, d);
    std::printf("  (%u GPU frames in %.0f ms)\n", frames, ms);
    EXPECT_EQ(d.nonFinite, 0);
    EXPECT_LE(d.rmsRel, kRms);
    EXPECT_LE(d.p999Rel, kP999);
  }
}

// Zero-area triangles, zero-length and NaN normals reaching the renderer unrepaired (the loader repairs
// them; this is the renderer's own guard): safeNormalize falls back to -v, never a NaN pixel.
TEST_F(GpuMirror, DegenerateGeometry) {
  Scene s = quad({0, 0, 1}, {0, 0, 1}, false);
  Primitive& p = s.primitives[0];
  p.vertices[6].normal = glm::vec3(0.0f);                       // zero length
  p.vertices[12].normal = glm::vec3(NAN, 0, 1);                 // NaN
  p.vertices[18].normal = glm::vec3(1e-30f, 0, 0);              // length^2 underflows float
  p.indices.insert(p.indices.end(), {0u, 1u, 2u, 5u, 5u, 5u});  // a zero-area sliver and a point
  for (double t : {0.0, 0.5}) {
    Case c = uniform(base(s), t, DE_METHOD_STRATIFIED);
    c.cam.yawDeg = 20.0;
    c.cam.pitchDeg = 10.0;
    char name[64];
    std::snprintf(name, sizeof name, "bad normals t=%g", t);
    check(name, c, kRms, kP999, 0.03);
  }
}

// ---- normal maps and the tint -------------------------------------------------------------------------

// A w x h RGBA normal map of the height h = a sin(2 pi k u) sin(2 pi k v) (8 bits, as a PNG would hold it).
Texture bumpsMap(int w, int h, int k, double a, double scale = 1.0) {
  Texture t;
  t.width = w;
  t.height = h;
  t.channels = 4;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const double u = (i + 0.5) / w, v = (j + 0.5) / h, f = 2.0 * DE_PI * k;
      const glm::dvec3 m = glm::normalize(glm::dvec3(-scale * a * f * std::cos(f * u) * std::sin(f * v),
                                                     -scale * a * f * std::sin(f * u) * std::cos(f * v), 1.0));
      for (int c = 0; c < 3; ++c) t.texels.push_back(uint8_t(std::lround((m[c] * 0.5 + 0.5) * 255.0)));
      t.texels.push_back(255);
    }
  return t;
}

// `s` with material 0 normal-mapped by `map` (scale `scale`) and every primitive's tangents from `tangent`.
Scene withNormalMap(Scene s, Texture map, float scale, const std::function<glm::vec4(const Vertex&)>& tangent) {
  s.textures.push_back(std::move(map));
  s.materials.at(0).normalTexture = int(s.textures.size()) - 1;
  s.materials[0].normalScale = scale;
  for (Primitive& p : s.primitives) {
    p.tangents.clear();
    for (const Vertex& v : p.vertices) p.tangents.push_back(tangent(v));
  }
  return s;
}

// The built-in sphere's tangent along +u: d/dphi of (sin phi, ., -cos phi), phi = (u - 1/2) 2 pi; w = +1 (the
// bitangent cross(n, t) points along +v, down from the north pole).
glm::vec4 sphereTangent(const Vertex& v) {
  const double phi = (v.uv.x - 0.5) * DE_TWO_PI;
  return glm::vec4(float(std::cos(phi)), 0.0f, float(std::sin(phi)), 1.0f);
}

// Normal-mapped plane and sphere, a map steep enough that mapped normals face away from the viewer, a map
// that filters to m = 0, degenerate tangents, a KHR_texture_transform'd map, and the base colour tint.
// The steep map and the tint's texture (channels jumping 0 .. 255 between texels) turn the rasteriser's
// 1/256-pixel vertex snapping into one-pixel errors at the sphere's silhouette (max 2e-2, at (32, 9)): a
// looser RMS there, as for the bumpy normals above.
TEST_F(GpuMirror, NormalMapsAndTint) {
  const Scene plainQuad = quad({0, 0, 1}, {0, 0, 1}, true, 8);
  const auto quadTangent = [](const Vertex&) { return glm::vec4(1, 0, 0, 1); };  // quad(+z): u along +x
  static const Scene plane = withNormalMap(plainQuad, bumpsMap(32, 32, 2, 0.08), 1.0f, quadTangent);
  static const Scene sphere = withNormalMap(makeSphereScene(64, 32), bumpsMap(64, 32, 4, 0.03), 1.0f, sphereTangent);
  static const Scene steep = withNormalMap(makeSphereScene(64, 32), bumpsMap(64, 32, 4, 0.03), 6.0f, sphereTangent);
  static const Scene grey = [&] {
    Texture g;
    g.width = g.height = 8;
    g.channels = 4;
    for (int i = 0; i < 64; ++i)
      for (uint8_t c : {uint8_t(127 + (i + i / 8) % 2), uint8_t(127 + (i + i / 8) % 2), uint8_t(127 + (i + i / 8) % 2),
                        uint8_t(255)})
        g.texels.push_back(c);
    return withNormalMap(plainQuad, g, 1.0f, quadTangent);
  }();
  static const Scene degenerate = [&] {
    Scene s = withNormalMap(makeSphereScene(64, 32), bumpsMap(64, 32, 4, 0.03), 1.0f, sphereTangent);
    std::vector<glm::vec4>& t = s.primitives[0].tangents;
    for (size_t i = 0; i < t.size(); i += 3)  // along the normal, zero, NaN: n itself at those vertices
      t[i] = i % 9 == 0   ? glm::vec4(s.primitives[0].vertices[i].normal, 1.0f)
             : i % 9 == 3 ? glm::vec4(0.0f)
                          : glm::vec4(NAN, 0.0f, 0.0f, 1.0f);
    return s;
  }();
  static const Scene transformed = [&] {
    Scene s = sphere;
    s.materials[0].normalUv.row0 = glm::vec3(1.2f * std::cos(0.4f), 1.2f * std::sin(0.4f), 0.1f);
    s.materials[0].normalUv.row1 = glm::vec3(-1.2f * std::sin(0.4f), 1.2f * std::cos(0.4f), -0.3f);
    return s;
  }();
  static const Scene tinted = [&] {
    Scene s = sphere;
    Texture base;  // 16 x 8 sRGB colours, opaque
    base.width = 16;
    base.height = 8;
    base.channels = 4;
    base.srgb = true;
    for (int i = 0; i < 128; ++i)
      for (uint8_t c : {uint8_t(i * 2), uint8_t(255 - i), uint8_t((i * 37) % 256), uint8_t(255)})
        base.texels.push_back(c);
    s.textures.push_back(base);
    s.materials[0].baseColorTexture = int(s.textures.size()) - 1;
    s.materials[0].baseColorFactor = glm::vec4(0.9f, 0.7f, 1.0f, 1.0f);
    return s;
  }();
  struct Item {
    const char* name;
    const Scene* scene;
    double t;
    bool tint = false;
    double maxRms = kRms;
  };
  for (const Item& it :
       {Item{"normal-mapped plane", &plane, 0.0}, Item{"normal-mapped plane", &plane, 0.25},
        Item{"normal-mapped sphere", &sphere, 0.0}, Item{"normal-mapped sphere", &sphere, 0.5},
        Item{"steep map (faces away)", &steep, 0.0, false, 1e-3},
        Item{"steep map (faces away)", &steep, 0.5, false, 1e-3}, Item{"map filtering to m = 0", &grey, 0.0},
        Item{"degenerate tangents", &degenerate, 0.0}, Item{"texture transform", &transformed, 0.25},
        Item{"tint", &tinted, 0.0, true, 1e-3}, Item{"tint", &tinted, 0.5, true, 1e-3}}) {
    Case c = uniform(base(*it.scene), it.t, DE_METHOD_STRATIFIED);
    if (it.scene == &plane || it.scene == &grey) {
      c.cam.pitchDeg = 25.0;
      c.cam.distance = 2.5;
    }
    c.s.tint = it.tint ? DE_TINT_BASECOLOR : DE_TINT_NONE;
    char name[80];
    std::snprintf(name, sizeof name, "%s t=%g", it.name, it.t);
    check(name, c, it.maxRms);
  }
  // With normal maps off, a normal-mapped scene draws as the plain one, bit for bit.
  Case on = uniform(base(sphere), 0.25, DE_METHOD_STRATIFIED), off = on;
  off.s.normalMaps = false;
  static const Scene plainSphere = makeSphereScene(64, 32);
  Case plain = uniform(base(plainSphere), 0.25, DE_METHOD_STRATIFIED);
  const ImageRGBA a = renderGpu(off), b = renderGpu(plain), m = renderGpu(on);
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_NE(a.rgba, m.rgba);
}

// Camera at 1e-3 radii (inside the sphere: only the background), 1e6 radii, pitch +-90, a 1x1 target.
TEST_F(GpuMirror, CameraExtremes) {
  struct Cam {
    double yaw, pitch, dist;
    int w, h;
  };
  for (const Cam& k : {Cam{30, 15, 1e-9, 64, 48}, Cam{30, 15, 1e6, 64, 48}, Cam{30, 90, 0, 64, 48},
                       Cam{30, -90, 0, 64, 48}, Cam{0, 0, 0, 1, 1}, Cam{0, 0, 0, 160, 1}}) {
    Case c = uniform(base(), 0.25, DE_METHOD_STRATIFIED);
    c.s.background = true;
    c.cam.yawDeg = k.yaw;
    c.cam.pitchDeg = k.pitch;
    c.cam.distance = k.dist;
    c.w = k.w;
    c.h = k.h;
    char name[80];
    std::snprintf(name, sizeof name, "camera yaw %g pitch %g dist %g %dx%d", k.yaw, k.pitch, k.dist, k.w, k.h);
    check(name, c, kRms, kP999, 0.05);
  }
}

// ---- the prefiltered estimator (docs/numerics.md, "The roughness pyramid") -------------------------------

namespace prefiltered {

// The GPU's prefiltered frames and what the renderer decided (levels, the first frame's weight).
struct Render {
  ImageRGBA img;
  double firstWeight = 1.0;
  bool ready = false;
};

Render renderPrefiltered(const Case& c, const PyramidQuality& q = {}) {
  const VulkanContext& ctx = gpu().ctx;
  Renderer r = createRenderer(ctx, uint32_t(c.w), uint32_t(c.h));
  Render out;
  try {
    r.pyramidQuality = q;
    setEnvironment(r, *c.env);
    setScene(r, *c.scene);
    requestPyramid(r, pyramidNeedsFor(r, c.s));
    stepPyramid(r, -1.0);
    out.ready = prefilteredReady(r);
    renderFrames(r, FrameInputs{cameraMatrices(c.cam, c.w, c.h), c.s}, c.frames);
    out.firstWeight = r.pyramidFrameWeight;
    out.img = readbackTarget(r);
  } catch (...) {
    destroyRenderer(r);
    throw;
  }
  destroyRenderer(r);
  return out;
}

// The same levels built on the CPU (the renderer uploads exactly these on a CPU device).
CpuPyramid cpuLevels(const Case& c, const PyramidQuality& q = {}) {
  const Environment& env = *c.env;
  std::vector<PyramidLevelData> levels;
  for (double t : pyramidNeeds(summarizeRoughness(*c.scene), c.s).values)
    levels.push_back(buildLevelCpu(env, double(float(t)),
                                   pyramidGridFor(t, env.levels[0].width, env.levels[0].height, q), q.density));
  return CpuPyramid(env, std::move(levels));
}

// The CPU mirror: shade.frag with kernel.glsl in double on the CPU-built levels, frame 0 the pyramid's
// lookup, frames k >= 1 the corrected estimator, weighted as recordFrame weighs them.
Mirror mirror(const Case& c, const CpuPyramid& p, double firstWeight) {
  const Environment& env = *c.env;
  const std::vector<GPixel> g = gbuffer(c);
  sh::LookupContext lc = cpuLookupContext(env, &p);
  sh::ScopedLookup scoped(lc);
  const double envW = env.levels[0].width, envH = env.levels[0].height;
  Mirror m;
  m.rgba.assign(g.size(), glm::dvec4(0.0));
  m.ambiguous.assign(g.size(), 0);
  for (int y = 0; y < c.h; ++y)
    for (int x = 0; x < c.w; ++x) {
      const size_t i = size_t(y) * c.w + x;
      const GPixel& px = g[i];
      // The corrected frames sample in frameFromAxis(b): on Duff's switch float and double may differ.
      m.ambiguous[i] = px.ambiguous || (c.frames > 1 && px.eitherFrame);
      if (!px.hit) continue;
      const uint32_t pixel = sh::pixelSeed(uint32_t(x), uint32_t(y), c.s.seed);
      glm::dvec3 mean = sh::shadeDiffused(px.n, px.v, px.t, DE_METHOD_PREFILTERED, pixel, 0, c.s.samples, 0.0, envW,
                                          envH, glm::dvec2(1.0, 0.0));
      for (uint32_t k = 1; k < c.frames; ++k) {
        const glm::dvec3 f = sh::shadeDiffused(px.n, px.v, px.t, DE_METHOD_PREFILTERED_CORRECTED, pixel, k, c.s.samples,
                                               0.0, envW, envH, glm::dvec2(1.0, 0.0));
        const double w = 1.0 / (double(k) + firstWeight);
        mean = mean * (1.0 - w) + f * w;
      }
      m.rgba[i] = glm::dvec4(mean, 1.0);
    }
  m.other = m.rgba;
  return m;
}

// The cone axis shade.frag computes at a pixel.
glm::dvec3 axisOf(const GPixel& px) {
  const glm::dvec3 ns = sh::faceViewer(px.n, px.v), r = sh::reflectRay(px.v, ns);
  return px.t > 0.0 ? sh::coneAxis(ns, r, px.t) : r;
}

// A map from a function of the texel centre's direction (level 0 and mips).
Environment analytic(int w, const std::function<glm::dvec3(glm::dvec3)>& f) {
  Environment env = environmentFrom(w, w / 2, [&](glm::dvec3 d, glm::dvec2) { return f(d); });
  env.name = "analytic";
  buildMips(env);
  return env;
}

double firstMoment(double t) {
  const double a = sh::coneHalfAngle(t);
  return std::sin(a) / a;
}

}  // namespace prefiltered

// The GPU's pyramid lookups and corrected frames against the CPU mirror on the same levels: a uniform t,
// the checker (a level and the environment itself) and a roughness range's levels between which t is
// interpolated, 1 and 4 frames.
TEST_F(GpuMirror, PrefilteredIsItsCpuMirror) {
  static const Environment env = makeBuiltinEnvironment(256);
  Case u = uniform(base(sphere(), env), 0.25, DE_METHOD_PREFILTERED);
  Case ch = base(sphere(), env);
  ch.s.method = DE_METHOD_PREFILTERED;
  ch.s.roughnessMode = RoughnessMode::Checker;
  ch.s.checkerA = 0.0f;
  ch.s.checkerB = 0.5f;
  for (const Case* base : {&u, &ch})
    for (uint32_t frames : {1u, 4u}) {
      Case c = *base;
      c.frames = frames;
      const prefiltered::Render g = prefiltered::renderPrefiltered(c);
      ASSERT_TRUE(g.ready);
      const CpuPyramid p = prefiltered::cpuLevels(c);
      const Diff d = compare(g.img, prefiltered::mirror(c, p, g.firstWeight));
      char name[96];
      std::snprintf(name, sizeof name, "prefiltered %s, %u frame%s (first weight %.0f)",
                    c.s.roughnessMode == RoughnessMode::Checker ? "checker 0/0.5" : "t=0.25", frames,
                    frames > 1 ? "s" : "", g.firstWeight);
      print(name, d);
      EXPECT_EQ(d.nonFinite, 0) << name;
      EXPECT_LE(d.coverage + d.ambiguous, long(0.05 * d.pixels) + 2) << name;
      EXPECT_LE(d.rmsRel, kRms) << name;
      EXPECT_LE(d.p999Rel, kP999) << name;
    }
}

// The seam (issue 11): in a map L = 1 + 0.5 x the kernel's expectation is 1 + 0.5 (sin a / a) b.x at
// every axis b, so every pixel has its exact value. The pixels whose axis lies within 1.5 grid cells of
// the u seam must be as close to it as the others (the old pyramid read about half the value there).
TEST_F(GpuMirror, PrefilteredSeamMatchesTheClosedForm) {
  static const Environment env = prefiltered::analytic(256, [](glm::dvec3 d) { return glm::dvec3(1.0 + 0.5 * d.x); });
  for (double t : {0.05, 0.1, 0.25, 0.5, 1.0}) {
    Case c = uniform(base(sphere(), env), t, DE_METHOD_PREFILTERED);
    c.w = c.h = 96;
    const prefiltered::Render g = prefiltered::renderPrefiltered(c);
    const std::vector<GPixel> px = gbuffer(c);
    const PyramidGrid grid = pyramidGridFor(t, 256, 128, PyramidQuality{});
    const double m1 = prefiltered::firstMoment(float(t));
    double seam = 0.0, other = 0.0;
    long nSeam = 0;
    for (size_t i = 0; i < px.size(); ++i) {
      if (!px[i].hit || px[i].ambiguous || g.img.rgba[4 * i + 3] < 0.5f) continue;
      const glm::dvec3 b = prefiltered::axisOf(px[i]);
      const double u = sh::dirToLatLong(b).x, want = 1.0 + 0.5 * m1 * b.x;
      const double e = std::abs(double(g.img.rgba[4 * i]) - want);
      const bool onSeam = std::min(u, 1.0 - u) * grid.width < 1.5;
      (onSeam ? seam : other) = std::max(onSeam ? seam : other, e);
      nSeam += onSeam;
    }
    std::printf("seam t=%.2f (grid %u): %ld seam pixels, worst error %.2e; elsewhere %.2e\n", t, grid.width, nSeam,
                seam, other);
    EXPECT_GT(nSeam, 10) << t;  // the default view shows the seam
    EXPECT_LE(seam, 1.5 * other + 1e-4) << t;
    EXPECT_LT(seam, 2e-3) << t;
  }
}

// The blur's shape (issue 11): second moments through the renderer. For L = 1 + (d.e)^2 the expectation
// is 1 + l_perp + (l_b - l_perp)(b.e)^2 (BRIEF); per pixel the error relative to l_perp, the across-axis
// moment, over pixels where e is mostly across the axis ((b.e)^2 < 1/2), for e = x, y, z.
TEST_F(GpuMirror, PrefilteredMomentsMatchTheClosedForms) {
  for (double t : {0.1, 0.5}) {
    const int w = t < 0.2 ? 512 : 256;
    const double a = sh::coneHalfAngle(float(t)), lb = 0.5 + std::sin(2.0 * a) / (4.0 * a), lp = 0.5 * (1.0 - lb);
    for (int axis = 0; axis < 3; ++axis) {
      const Environment env =
          prefiltered::analytic(w, [axis](glm::dvec3 d) { return glm::dvec3(1.0 + d[axis] * d[axis]); });
      Case c = uniform(base(sphere(), env), t, DE_METHOD_PREFILTERED);
      c.w = c.h = 64;
      const prefiltered::Render g = prefiltered::renderPrefiltered(c);
      const std::vector<GPixel> px = gbuffer(c);
      std::vector<double> rel;
      for (size_t i = 0; i < px.size(); ++i) {
        if (!px[i].hit || px[i].ambiguous || g.img.rgba[4 * i + 3] < 0.5f) continue;
        const glm::dvec3 b = prefiltered::axisOf(px[i]);
        if (b[axis] * b[axis] >= 0.5) continue;
        const double want = 1.0 + lp + (lb - lp) * b[axis] * b[axis];
        rel.push_back(std::abs(double(g.img.rgba[4 * i]) - want) / lp);
      }
      std::sort(rel.begin(), rel.end());
      ASSERT_FALSE(rel.empty());
      const double median = rel[rel.size() / 2], p95 = rel[size_t(0.95 * (rel.size() - 1))];
      std::printf("moments t=%.1f e=%c (%zu px): |error| / l_perp median %.2f %%, p95 %.2f %%\n", t, "xyz"[axis],
                  rel.size(), 100 * median, 100 * p95);
      EXPECT_LT(median, 0.02) << t << " " << axis;
      EXPECT_LT(p95, 0.05) << t << " " << axis;
    }
  }
}

// Issue 17: the levels of every t, built in the background (stepPyramid never waits for them), cover any t
// the slider can show: a prefiltered frame at a t with no level of its own is within a few times the
// tolerance of the one drawn with its exact level; meanwhile a paper mean is never restarted by a level.
TEST_F(GpuMirror, PyramidOfEveryTInTheBackground) {
  static const Environment env = makeBuiltinEnvironment(128);
  Case c = uniform(base(sphere(), env), 0.37, DE_METHOD_PREFILTERED);
  Owned renderer{createRenderer(gpu().ctx, uint32_t(c.w), uint32_t(c.h)), destroyRenderer};
  Renderer& r = *renderer;
  r.pyramidFollowsFrames = false;  // as the viewer: no level of 0.37 asked for
  setEnvironment(r, env);
  setScene(r, *c.scene);
  requestEveryRoughness(r, true);
  ShadingSettings paper = c.s;
  paper.method = DE_METHOD_PAPER;
  renderFrames(r, FrameInputs{cameraMatrices(c.cam, c.w, c.h), paper}, 2);
  const auto start = std::chrono::steady_clock::now();
  while (pyramidBusy(r) && std::chrono::steady_clock::now() - start < std::chrono::seconds(300)) {
    stepPyramid(r, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_FALSE(pyramidBusy(r)) << "the background build never finished";
  EXPECT_EQ(r.accumulated, 2u) << "a level restarted a paper mean";
  std::printf("every t: %zu levels, %.1f MB\n", r.pyramid.range.size(), double(gpuPyramidBytes(r.pyramid)) / 1048576.0);
  EXPECT_GE(r.pyramid.range.size(), 6u);
  for (double t : {0.02, 0.37, 0.66, 1.0}) {
    ShadingSettings at = c.s;
    at.uniformRoughness = float(t);
    EXPECT_TRUE(prefilteredCovers(r, at)) << t;
  }
  EXPECT_FALSE(prefilteredExact(r, c.s));  // 0.37 is covered, but it is not a level
  const FrameInputs in{cameraMatrices(c.cam, c.w, c.h), c.s};
  renderFrames(r, in, 1);
  const ImageRGBA fromRange = readbackTarget(r);
  requestPrefiltered(r, c.s);
  ASSERT_TRUE(stepPyramid(r, -1.0));
  renderFrames(r, in, 1);
  const ImageRGBA exact = readbackTarget(r);
  double e2 = 0.0;
  int n = 0;
  for (size_t i = 0; i < exact.rgba.size() / 4; ++i) {
    if (exact.rgba[4 * i + 3] == 0.0f) continue;  // no background: the sphere's pixels
    const auto px = [](const ImageRGBA& m, size_t k) {
      return sh::displayColor(glm::dvec3(m.rgba[4 * k], m.rgba[4 * k + 1], m.rgba[4 * k + 2]), 1.0, DE_TONEMAP_ACES);
    };
    const glm::dvec3 d = px(fromRange, i) - px(exact, i);
    e2 += glm::dot(d, d) / 3.0;
    ++n;
  }
  const double rms = std::sqrt(e2 / std::max(n, 1));
  std::printf("t = 0.37 from the levels of every t against its own level: display RMS %.2e over %d pixels\n", rms, n);
  ASSERT_GT(n, 100);
  EXPECT_LT(rms, 3.0 * PyramidQuality{}.tolerance);
}

// Issue 17: a heavy still frame drawn in bands of rows over several submissions (the viewer's grab) is
// exactly the frame drawn whole, the first frame of a mean and one accumulated onto it, background too.
TEST_F(GpuMirror, FrameInBandsIsTheWholeFrame) {
  Case c = uniform(base(), 0.3, DE_METHOD_PAPER);
  c.s.samples = 4;
  c.s.background = true;
  c.w = 96, c.h = 61;  // bands of unequal height
  Owned renderer{createRenderer(gpu().ctx, uint32_t(c.w), uint32_t(c.h)), destroyRenderer};
  Renderer& r = *renderer;
  setEnvironment(r, *c.env);
  setScene(r, *c.scene);
  const FrameInputs in{cameraMatrices(c.cam, c.w, c.h), c.s};
  renderFrames(r, in, 2);
  const ImageRGBA whole = readbackTarget(r);
  resizeTarget(r, uint32_t(c.w), uint32_t(c.h));  // a new target: undefined contents, cleared band by band
  updateFrameParams(r, in);
  const uint32_t cuts[] = {0, 7, 30, 31, uint32_t(c.h)};
  for (int frame = 0; frame < 2; ++frame)
    for (size_t b = 0; b + 1 < std::size(cuts); ++b) {
      submitNow(gpu().ctx,
                [&](VkCommandBuffer cmd) { recordFrame(r, cmd, frame == 0 && b == 0, cuts[b], cuts[b + 1]); });
      EXPECT_EQ(r.accumulated, uint32_t(b + 2 < std::size(cuts) ? frame : frame + 1))
          << "counts once, with its last band";
    }
  const ImageRGBA banded = readbackTarget(r);
  ASSERT_EQ(banded.rgba.size(), whole.rgba.size());
  size_t differ = 0;
  for (size_t i = 0; i < whole.rgba.size(); ++i) differ += banded.rgba[i] != whole.rgba[i];
  EXPECT_EQ(differ, 0u) << "of " << whole.rgba.size() << " values";
}

// The GPU build (prefilter.comp, for real GPUs) computes the CPU build's sums: node for node in float.
TEST_F(GpuMirror, PyramidGpuBuildIsTheCpuBuild) {
  static const Environment env = makeBuiltinEnvironment(64);
  for (double t : {0.1, 0.4, 1.0}) {
    PyramidQuality q;
    q.builder = PyramidBuilder::Gpu;
    Renderer r = createRenderer(gpu().ctx, 8, 8);
    PyramidLevelData fromGpu;
    try {
      r.pyramidQuality = q;
      setEnvironment(r, env);
      requestPyramidLevels(r, {t});
      ASSERT_TRUE(stepPyramid(r, -1.0));
      fromGpu = readbackPyramidLevel(gpu().ctx, r.pyramid, t);
    } catch (...) {
      destroyRenderer(r);
      throw;
    }
    destroyRenderer(r);
    const PyramidLevelData fromCpu = buildLevelCpu(env, double(float(t)), fromGpu.grid, q.density, 2);
    double scale = 0.0;
    for (uint32_t i = 0; i <= fromGpu.grid.height; ++i)
      for (uint32_t j = 0; j < fromGpu.grid.width; ++j)
        scale = std::max(scale, glm::length(fromCpu.node(int(j), int(i))));
    std::vector<double> rel;
    for (uint32_t i = 0; i <= fromGpu.grid.height; ++i)
      for (uint32_t j = 0; j < fromGpu.grid.width; ++j) {
        const glm::dvec3 a = fromGpu.node(int(j), int(i)), b = fromCpu.node(int(j), int(i));
        rel.push_back(glm::length(a - b) / std::max(glm::length(b), 1e-3 * scale));
      }
    std::sort(rel.begin(), rel.end());
    const double p99 = rel[size_t(0.99 * (rel.size() - 1))], worst = rel.back();
    std::printf("GPU build t=%.1f grid %ux%u: relative difference to the CPU build p99 %.2e, worst %.2e\n", t,
                fromGpu.grid.width, fromGpu.grid.height, p99, worst);
    // Float rounding only: the ring and node counts are the CPU's (prefilter.comp).
    EXPECT_LT(p99, 5e-5) << t;
    EXPECT_LT(worst, 1e-4) << t;
  }
}

}  // namespace
}  // namespace diffenv
