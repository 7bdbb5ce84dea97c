// kernel.glsl — the paper's kernel (eqs 1-4), its samplers and estimators: one source for GLSL and C++.
//
// Written in the common subset of GLSL 4.60 and C++20 with glm: no swizzles, no out/inout parameters,
// no struct constructors, float literals without suffix (float in GLSL, double on the CPU, where
// renderer/core/shading.h includes this file with real = double). The includer defines
//   vec3 envLookup(vec3 dir, real lod)        bilinear lookup of the lat-long environment at a mip level
//   uint pyramidLevels()                      levels of the roughness pyramid, level 0 (t = 0) included
//   real pyramidT(uint k)                     roughness of level k (ascending; level 0: 0)
//   vec4 pyramidGrid(uint k)                  x, y: node grid W, H of level k >= 1
//   vec3 pyramidSample(vec2 uv, uint k)       bilinear lookup of level k (level 0: the environment)
//   vec3 pyramidNode(uint k, int j, int i)    node (j mod W, i) of level k >= 1
// before including this file.
#ifndef DE_KERNEL_GLSL
#define DE_KERNEL_GLSL

#define DE_PI 3.14159265358979323846
#define DE_TWO_PI 6.28318530717958647692
#define DE_INV_PI 0.31830988618379067154
#define DE_INV_TWO_PI 0.15915494309189533577

// ---- geometry of one shading point -----------------------------------------------------------------

// Eq 1: mirror reflection r = v - 2(n.v)n of the view ray v (eye -> surface) about the unit normal n.
vec3 reflectRay(vec3 v, vec3 n) {
  return v - 2.0 * dot(n, v) * n;
}

// The unit vector along d, or the fallback when d is 0 (or NaN). Scaled by its largest component before
// normalize(), which squares it: in float that overflows beyond |d| ~ 1.8e19 (a view ray across a scene
// 1e30 wide became 0 or NaN) and underflows below ~1e-19. docs/numerics.md, "Degenerate geometry".
vec3 safeDirection(vec3 d, vec3 fallback) {
  real m = max(max(abs(d.x), abs(d.y)), abs(d.z));
  return m > 0.0 ? normalize(d / m) : fallback;
}

// Unit interpolated normal; interpolating opposite normals can give (nearly) zero, then the fallback.
vec3 safeNormalize(vec3 n, vec3 fallback) {
  real len2 = dot(n, n);
  return len2 > 1.0e-24 ? n * inversesqrt(len2) : fallback;
}

// A shading normal that faces the viewer: n.v <= -eps. Interpolated normals near silhouettes, normal
// maps or flipped windings can face away (n.v > 0), which would send r into the surface. Such an n is
// bent toward the viewer inside the plane of n and v, the minimum change that makes it face the eye;
// it is continuous at n.v = -eps. See docs/numerics.md.
vec3 faceViewer(vec3 n, vec3 v) {
  real eps = 1.0e-3;
  real nv = dot(n, v);
  if (nv <= -eps) return n;
  return normalize(n - (nv + eps) * v);
}

// Eq 3: the cone axis b = normalize(t n + (1 - t) r). With a viewer-facing n, r.n >= eps, so
// |b|^2 >= t^2 + (1-t)^2 >= 1/2; the fallback to n only guards against a caller passing r = -n.
vec3 coneAxis(vec3 n, vec3 r, real t) {
  vec3 b = t * n + (1.0 - t) * r;
  real len2 = dot(b, b);
  return len2 > 1.0e-12 ? b * inversesqrt(len2) : n;
}

// Orthonormal frame (t1, t2, b) around a unit axis b: Duff et al. 2017, "Building an orthonormal basis,
// revisited" (branchless, no singularity: the sign flips at b.z = 0 where both branches are exact).
struct Frame {
  vec3 t1;
  vec3 t2;
  vec3 b;
};

Frame frameFromAxis(vec3 b) {
  real s = b.z >= 0.0 ? 1.0 : -1.0;
  real a = -1.0 / (s + b.z);
  real c = b.x * b.y * a;
  Frame f;
  f.t1 = vec3(1.0 + s * b.x * b.x * a, s * c, -s * b.x);
  f.t2 = vec3(c, s + b.y * b.y * a, -b.y);
  f.b = b;
  return f;
}

// Eq 2 in the frame: d = cos(phi) cos(theta) t1 + cos(phi) sin(theta) t2 + sin(phi) b, written with
// alpha = pi/2 - phi, the angle between d and the axis b.
vec3 frameToWorld(Frame f, real sinAlpha, real cosAlpha, real theta) {
  return (sinAlpha * cos(theta)) * f.t1 + (sinAlpha * sin(theta)) * f.t2 + cosAlpha * f.b;
}

// ---- the paper's kernel -------------------------------------------------------------------------------

// Eq 4: phi runs from (1 - t) pi/2 to pi/2, so the angle from b runs from 0 to t pi/2.
real coneHalfAngle(real t) {
  return t * (0.5 * DE_PI);
}

// Samples the paper's kernel: theta = 2 pi u.x, alpha = (t pi/2) u.y (phi = pi/2 - alpha uniform).
// pdf = 1 / (2 pi * (t pi / 2) * sin(alpha)) = 1 / (pi^2 t sin(alpha)) per steradian, for alpha <= t pi/2.
vec3 sampleKernel(Frame f, real t, vec2 u) {
  real alpha = coneHalfAngle(t) * u.y;
  return frameToWorld(f, sin(alpha), cos(alpha), DE_TWO_PI * u.x);
}

// Density of sampleKernel per steradian at a direction whose angle from b is alpha.
// pdf = 1 / (pi^2 t sin(alpha)) inside the cone, 0 outside (and for t = 0, a delta along r).
real kernelPdf(real t, real alpha) {
  if (t <= 0.0 || alpha > coneHalfAngle(t) || alpha <= 0.0) return 0.0;
  return 1.0 / (DE_PI * DE_PI * t * sin(alpha));
}

// ---- environment parameterisation: equirectangular, +Y up, u = 0.5 looks down -Z -----------------------

vec2 dirToLatLong(vec3 d) {
  real rxz = sqrt(d.x * d.x + d.z * d.z);
  // atan(0, 0) is undefined in GLSL: at the poles any u is right, take 0.5.
  real u = rxz > 0.0 ? atan(d.x, -d.z) * DE_INV_TWO_PI + 0.5 : 0.5;
  real v = atan(rxz, d.y) * DE_INV_PI;  // accurate near the poles, unlike acos(d.y)
  return vec2(u, v);
}

vec3 latLongToDir(vec2 uv) {
  real phi = (uv.x - 0.5) * DE_TWO_PI;
  real polar = uv.y * DE_PI;
  real sp = sin(polar);
  return vec3(sp * sin(phi), cos(polar), -sp * cos(phi));
}

// Environment rotation rho about +Y (--env-rotation): world direction d reads the map at R_y(-rho) d, so
// the environment turns by +rho. rot = (cos rho, sin rho) (FrameParams.envRotation.xy). A rotation commutes
// with everything the kernel does to directions (reflection, cone axis, sampling about the axis), so the
// shading point's n and v are taken into the map's frame once, and the pyramid is read at the rotated axis:
// nothing is rebuilt when rho changes.
vec3 envFromWorld(vec3 d, vec2 rot) {
  return vec3(rot.x * d.x - rot.y * d.z, d.y, rot.y * d.x + rot.x * d.z);
}

// ---- random numbers ----------------------------------------------------------------------------------

// PCG hash (Jarzynski & Olano 2020, "Hash functions for GPU rendering").
uint pcgHash(uint v) {
  uint state = v * 747796405u + 2891336453u;
  uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

// 24 high bits to [0, 1): exact in float, so GPU and CPU see the same numbers.
real uintToUnit(uint x) {
  return real(x >> 8u) * (1.0 / 16777216.0);
}

uint pixelSeed(uint px, uint py, uint seed) {
  return pcgHash(px ^ pcgHash(py ^ pcgHash(seed)));
}

// Independent uniform pair number i of a pixel's stream in a frame (the paper's estimator).
vec2 randIndependent(uint pixel, uint frame, uint i) {
  uint h = pcgHash(pixel ^ pcgHash(frame * 0x9E3779B9u + i));
  return vec2(uintToUnit(h), uintToUnit(pcgHash(h)));
}

// Second dimension of the Sobol' sequence (the first is the bit reversal of the index).
uint sobolDim1(uint i) {
  uint r = 0u;
  uint v = 0x80000000u;
  while (i != 0u) {
    if ((i & 1u) != 0u) r ^= v;
    i = i >> 1u;
    v ^= v >> 1u;
  }
  return r;
}

// Nested uniform (Owen) scramble of a 32-bit fraction: Burley 2020, "Practical hash-based Owen
// scrambling", Laine-Karras style permutation on the reversed bits.
uint owenScramble(uint x, uint seed) {
  x = bitfieldReverse(x);
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return bitfieldReverse(x);
}

// Point i of the pixel's Owen-scrambled Sobol' (0,2)-sequence: stratified in every elementary interval,
// each pixel with its own scramble, so neighbours' errors are uncorrelated and the estimate unbiased.
// Frame k continues the same sequence at index k * n, so accumulation keeps the stratification.
vec2 randStratified(uint pixel, uint index) {
  uint seedA = pcgHash(pixel ^ 0xA511E9B3u);
  uint seedB = pcgHash(pixel ^ 0x63D83595u);
  uint j = owenScramble(index, pcgHash(pixel ^ 0x2F6B1C43u));  // shuffle the order of the points
  uint x = owenScramble(bitfieldReverse(j), seedA);
  uint y = owenScramble(sobolDim1(j), seedB);
  return vec2(uintToUnit(x), uintToUnit(y));
}

// ---- roughness sources --------------------------------------------------------------------------------

// Checker of two roughness values, `scale` squares per UV unit (the paper's fig 5).
real checkerRoughness(vec2 uv, real scale, real a, real b) {
  real s = floor(uv.x * scale) + floor(uv.y * scale);
  return s - 2.0 * floor(s * 0.5) < 0.5 ? a : b;
}

// UVs for meshes without them: spherical projection of the position about the mesh's centre.
vec2 fallbackUv(vec3 p, vec3 center) {
  vec3 d = p - center;
  real m = max(max(abs(d.x), abs(d.y)), abs(d.z));  // as safeDirection: no overflow of dot(d, d)
  return m > 0.0 ? dirToLatLong(normalize(d / m)) : vec2(0.5, 0.5);
}

// Roughness t of a surface point for a source DE_ROUGH_*: p = FrameParams.roughness (checker A, B,
// squares per UV unit, uniform t); materialT = roughnessFactor x texture value (the caller's lookup).
real surfaceRoughness(uint source, vec4 p, real materialT, vec2 uv) {
  real t = materialT;
  if (source == DE_ROUGH_UNIFORM) t = p.w;
  if (source == DE_ROUGH_CHECKER) t = checkerRoughness(uv, p.z, p.x, p.y);
  return clamp(t, 0.0, 1.0);
}

// ---- material textures: KHR_texture_transform, normal maps, the base colour tint ---------------------------

// A texture slot's coordinates: uv' = (r0 . (u, v, 1), r1 . (u, v, 1)) (MaterialParams; identity without
// KHR_texture_transform).
vec2 transformUv(vec4 r0, vec4 r1, vec2 uv) {
  return vec2(r0.x * uv.x + r0.y * uv.y + r0.z, r1.x * uv.x + r1.y * uv.y + r1.z);
}

// The glTF normal map: `texel` is the filtered RGB of normalTexture in [0, 1], m = (2 texel - 1) with x and y
// times `scale`, in the frame (t, b, n) of the unit normal n and the interpolated tangent (xyz; w: the
// bitangent's sign, b = w cross(n, t)). The interpolated tangent leaves the plane of n, so it is made
// perpendicular again (Gram-Schmidt). Where that frame or m is degenerate, n itself: a tangent within
// 1e-3 rad of n or of zero length (cancelling across a mirrored UV seam), or NaN, and a filtered m shorter
// than 1e-3 (neighbouring texels that average to (0.5, 0.5, 0.5)), whose direction is rounding noise.
// Comparisons are written so that a NaN takes the fallback. docs/numerics.md, "Normal maps".
vec3 perturbNormal(vec3 n, vec4 tangent, vec3 texel, real scale) {
  vec3 t = vec3(tangent.x, tangent.y, tangent.z);
  vec3 tp = t - dot(n, t) * n;
  real tp2 = dot(tp, tp);
  if (tp2 > 1.0e-6 * dot(t, t)) {
    tp = tp * inversesqrt(tp2);
    vec3 b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, tp);
    vec3 m = vec3((2.0 * texel.x - 1.0) * scale, (2.0 * texel.y - 1.0) * scale, 2.0 * texel.z - 1.0);
    real m2 = dot(m, m);
    if (m2 > 1.0e-6) return normalize(m.x * tp + m.y * b + m.z * n);
  }
  return n;
}

// --tint basecolor: the reflection times the material's base colour, baseColorFactor x the filtered texel
// (linear; sRGB decoded before filtering). Alpha is not used: nothing is blended.
vec3 tintReflection(vec3 c, vec4 factor, vec4 texel) {
  return c * vec3(factor.x * texel.x, factor.y * texel.y, factor.z * texel.z);
}

// ---- estimators of the kernel's expectation E[L(d)] -------------------------------------------------------

// Samples a pixel of roughness t spends out of the requested n: a mirror pixel needs one lookup, and a
// cone narrower than a few level-0 texels (pi / envH radians each) needs fewer than a wide one; the full
// n from a cone half-angle of 8 texels up.
uint samplesForRoughness(real t, uint n, real envH) {
  if (t <= 0.0) return 1u;
  real texels = coneHalfAngle(t) * envH * DE_INV_PI;
  return uint(clamp(ceil(real(n) * texels / 8.0), 1.0, real(max(n, 1u))));
}

// Filtered importance sampling (Colbert & Krivanek, GPU Gems 3 ch 20): the mip level whose texel solid
// angle matches the solid angle one of n samples covers, 1 / (n pdf). Level-0 texels of the lat-long map
// subtend (2 pi / w)(pi / h) sin(polar angle) steradians.
real filteredLod(real pdf, real n, vec3 d, real w, real h) {
  real sinPolar = sqrt(max(1.0 - d.y * d.y, 1.0e-8));
  real omegaTexel = (DE_TWO_PI / w) * (DE_PI / h) * sinPolar;
  real omegaSample = 1.0 / (n * pdf);
  return max(0.5 * log2(omegaSample / omegaTexel), 0.0);
}

// Caps a sample's luminance at maxLum (0 disables): bounds fireflies from suns, at the cost of bias.
vec3 clampLuminance(vec3 c, real maxLum) {
  real lum = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
  return (maxLum > 0.0 && lum > maxLum) ? c * (maxLum / lum) : c;
}

// The paper literally: n independent uniform (theta, phi), full-resolution lookups.
vec3 estimatePaper(Frame f, real t, uint pixel, uint frame, uint n, real maxLum) {
  vec3 sum = vec3(0.0);
  for (uint i = 0u; i < n; ++i) {
    sum += clampLuminance(envLookup(sampleKernel(f, t, randIndependent(pixel, frame, i)), 0.0), maxLum);
  }
  return sum / real(n);
}

// The same kernel at the points of the pixel's scrambled Sobol' sequence.
vec3 estimateStratified(Frame f, real t, uint pixel, uint frame, uint n, real maxLum) {
  vec3 sum = vec3(0.0);
  for (uint i = 0u; i < n; ++i) {
    sum += clampLuminance(envLookup(sampleKernel(f, t, randStratified(pixel, frame * n + i)), 0.0), maxLum);
  }
  return sum / real(n);
}

// Stratified points, each lookup at the mip level of its solid angle (biased, smooth). The solid angle
// is that of one sample among all the frame's and earlier frames' samples, n (frame + 1): accumulated
// frames look up ever finer levels, so the running mean's bias shrinks like log(K)/K and the
// accumulated image converges to the kernel's expectation.
vec3 estimateFiltered(Frame f, real t, uint pixel, uint frame, uint n, real maxLum, real w, real h) {
  vec3 sum = vec3(0.0);
  real halfAngle = coneHalfAngle(t);
  real total = real(n) * (real(frame) + 1.0);
  for (uint i = 0u; i < n; ++i) {
    vec2 u = randStratified(pixel, frame * n + i);
    real alpha = halfAngle * u.y;
    vec3 d = frameToWorld(f, sin(alpha), cos(alpha), DE_TWO_PI * u.x);
    // The density is infinite on the axis; a sample there stands for its stratum's solid angle.
    real pdf = kernelPdf(t, max(alpha, halfAngle / (2.0 * total)));
    // pdf 0 only when alpha and its floor underflowed to 0 (flush-to-zero floats at t ~ 1e-38, doubles at
    // ~ 1e-323): the cone is below the arithmetic's resolution, a mirror lookup at level 0, not the
    // coarsest level that 1 / (n * 0) would pick. docs/numerics.md, "Roughness near 0".
    real lod = pdf > 0.0 ? filteredLod(pdf, total, d, w, h) : 0.0;
    sum += clampLuminance(envLookup(d, lod), maxLum);
  }
  return sum / real(n);
}

// ---- the roughness pyramid: the kernel prefiltered at the roughness values a scene shows ---------------
//
// A level of roughness t holds F_t(b) = E[L(d)] at the nodes of a lat-long grid, node (j, i) at
// (u, v) = (j / W, i / H), i = 0 .. H (both poles are rows). Level 0 is the environment itself (t = 0).
// Nodes are computed by one quadrature of the kernel, the same on the GPU (prefilterNode, prefilter.comp)
// and on the CPU (renderer/cpu/pyramid_build.cpp, which splats it once per row and convolves along u).

// The frame of the node at (u, v): t1 along the meridian (increasing v), t2 along increasing u. The
// quadrature below is then mirror-symmetric about the node's meridian and the same at every u up to a
// rotation about +Y, which is what lets the CPU build reuse one row's footprint for the whole row.
Frame nodeFrame(vec2 uv) {
  real phi = (uv.x - 0.5) * DE_TWO_PI;
  real polar = uv.y * DE_PI;
  real sp = sin(polar);
  real cp = cos(polar);
  real sf = sin(phi);
  real cf = cos(phi);
  Frame f;
  f.b = vec3(sp * sf, cp, -sp * cf);
  f.t1 = vec3(cp * sf, -sp, -cp * cf);
  f.t2 = vec3(cf, 0.0, sf);
  return f;
}

// Rings of the build's quadrature: midpoints of equal steps in the angle from b (the kernel's density is
// uniform in it), `density` rings per level-0 texel of pi / envH radians, at least 16.
uint prefilterRings(real t, real envH, real density) {
  real step = DE_PI / (envH * density);
  return uint(max(16.0, ceil(coneHalfAngle(t) / step - 0.01)));
}

// Length in level-0 texels of a ring (16 chords; u wraps; at a pole u is arbitrary, so no u distance).
real ringTexelLength(Frame f, real sinA, real cosA, real envW, real envH) {
  real len = 0.0;
  vec2 prev = dirToLatLong(frameToWorld(f, sinA, cosA, 0.0));
  for (uint j = 1u; j <= 16u; ++j) {
    vec2 uv = dirToLatLong(frameToWorld(f, sinA, cosA, DE_TWO_PI * real(j) / 16.0));
    real dx = abs(uv.x - prev.x) * envW;
    dx = min(dx, envW - dx);
    if (uv.y <= 0.0 || uv.y >= 1.0 || prev.y <= 0.0 || prev.y >= 1.0) dx = 0.0;
    real dy = (uv.y - prev.y) * envH;
    len += sqrt(dx * dx + dy * dy);
    prev = uv;
  }
  return len;
}

// Nodes on a ring: `density` per texel of the ring's angular length and per texel it crosses (u-texels
// narrow by sin(polar) toward a pole), even (mirror pairs about the meridian), at least 32.
uint prefilterRingNodes(Frame f, real sinA, real cosA, real envW, real envH, real density) {
  real step = DE_PI / (envH * density);
  // (- 0.01: a count a rounding error above a whole number, as on the ring around a pole, must not round
  // up on one side of the seam and not on the other, nor in float on the GPU and not in double.)
  real n = ceil(max(DE_TWO_PI * sinA / step, density * ringTexelLength(f, sinA, cosA, envW, envH)) - 0.01);
  n = clamp(n, 32.0, 1048576.0);
  return 2u * uint(ceil(0.5 * n));
}

// Ring i of nRings, node j of nNodes: the angle from the axis and the angle around it (phase 1/2, so
// that node j and node nNodes - 1 - j mirror each other about the meridian).
real prefilterRingAngle(real t, uint i, uint nRings) {
  return coneHalfAngle(t) * (real(i) + 0.5) / real(nRings);
}
real prefilterNodeAngle(uint j, uint nNodes) {
  return DE_TWO_PI * (real(j) + 0.5) / real(nNodes);
}

// One ring of the build's quadrature: the mean of n level-0 bilinear lookups.
vec3 prefilterRing(Frame f, real sa, real ca, uint n) {
  vec3 ring = vec3(0.0);
  for (uint j = 0u; j < n; ++j) ring += envLookup(frameToWorld(f, sa, ca, prefilterNodeAngle(j, n)), 0.0);
  return ring / real(n);
}

// The kernel's expectation at node uv of a level of roughness t, by the build's quadrature on level-0
// bilinear lookups (the CPU build computes the same sums by convolution; prefilter.comp takes the ring
// and node counts from the CPU, so that float and double never round a count differently).
vec3 prefilterNode(vec2 uv, real t, real envW, real envH, real density) {
  Frame f = nodeFrame(uv);
  uint rings = prefilterRings(t, envH, density);
  vec3 sum = vec3(0.0);
  for (uint i = 0u; i < rings; ++i) {
    real a = prefilterRingAngle(t, i, rings);
    real sa = sin(a);
    real ca = cos(a);
    sum += prefilterRing(f, sa, ca, prefilterRingNodes(f, sa, ca, envW, envH, density));
  }
  return sum / real(rings);
}

// Weight of the upper level t1 for roughness t in [t0, t1] (PYRAMID_LERP: see docs/performance.md).
real pyramidWeight(real t, real t0, real t1) {
  if (!(t1 > t0)) return 0.0;
  real a = t * t, a0 = t0 * t0, a1 = t1 * t1;
  return clamp((a - a0) / (a1 - a0), 0.0, 1.0);
}

// The last level whose roughness is <= t (levels ascend; level 0 is t = 0): a binary search of fixed
// length, so a pixel pays DE_PYRAMID_SEARCH_STEPS table reads however many levels there are (the range's
// every t is 20 and more; lavapipe runs every iteration for every pixel anyway).
uint pyramidBracket(real t) {
  uint lo = 0u;              // pyramidT(lo) <= t
  uint hi = pyramidLevels();  // levels from hi on are > t (or absent)
  for (uint i = 0u; i < uint(DE_PYRAMID_SEARCH_STEPS); ++i) {
    uint mid = (lo + hi) / 2u;
    bool up = hi - lo > 1u && pyramidT(mid) <= t;
    bool down = hi - lo > 1u && !(pyramidT(mid) <= t);
    lo = up ? mid : lo;
    hi = down ? mid : hi;
  }
  return lo;
}

// Levels k0 and k1 of the pyramid at axis b, blended with weight w of k1: the lookup pair.
vec3 pyramidPair(vec3 b, uint k0, uint k1, real w) {
  vec2 uv = dirToLatLong(b);
  return mix(pyramidSample(uv, k0), pyramidSample(uv, k1), w);
}

// The prefiltered kernel at axis b: the two levels around t, blended (bilinear lookups: one frame's estimate).
vec3 pyramidLookup(vec3 b, real t) {
  uint k0 = pyramidBracket(t);
  uint k1 = min(k0 + 1u, pyramidLevels() - 1u);
  return pyramidPair(b, k0, k1, pyramidWeight(t, pyramidT(k0), pyramidT(k1)));
}

// The frame at a node direction bn next to the pixel's axis: f's tangents projected and orthonormalised
// (the kernel is zonal, so any frame gives the node's expectation; this one keeps the node's samples
// next to the pixel's, which is what makes their difference small).
Frame transportFrame(Frame f, vec3 bn) {
  vec3 t1 = normalize(f.t1 - dot(f.t1, bn) * bn);
  vec3 t2 = f.t2 - dot(f.t2, bn) * bn;
  t2 = normalize(t2 - dot(t2, t1) * t1);
  Frame g;
  g.t1 = t1;
  g.t2 = t2;
  g.b = bn;
  return g;
}

// An unbiased estimate of the kernel's expectation F_t(b) that uses the pyramid as a control variate:
// P(b) = sum_m w_m F_s(b_m) over the 4 nodes around b of the level s nearest to t (exact bilinear weights,
// node values fetched), plus the mean over n stratified samples u of
//   L(d(b, t, u)) - sum_m w_m L(d(b_m, s, u)),
// whose expectation is F_t(b) - P(b) whatever the pyramid's error: the node samples reuse u in frames
// parallel to b's, so where L is smooth the difference nearly cancels. Level 0 (the environment) is its
// own expectation. The running mean of these frames converges to F_t(b) (docs/performance.md).
vec3 estimatePrefilteredCorrected(vec3 b, real t, uint pixel, uint frame, uint n) {
  Frame f = frameFromAxis(b);
  vec2 uv = dirToLatLong(b);
  uint k0 = pyramidBracket(t);
  uint k1 = min(k0 + 1u, pyramidLevels() - 1u);
  real w = pyramidWeight(t, pyramidT(k0), pyramidT(k1));
  uint k = w > 0.5 ? k1 : k0;
  vec3 p = vec3(0.0);
  Frame nf[4];
  real nw[4];
  real halfAngleS = 0.0;
  if (k == 0u) {
    p = envLookup(b, 0.0);
    for (uint m = 0u; m < 4u; ++m) {
      nf[m] = f;
      nw[m] = 0.0;
    }
  } else {
    vec4 grid = pyramidGrid(k);
    real x = uv.x * grid.x;
    real y = uv.y * grid.y;
    real jf = floor(x);
    real iF = min(floor(y), grid.y - 1.0);
    real fx = x - jf;
    real fy = y - iF;
    for (uint m = 0u; m < 4u; ++m) {
      real dj = real(m & 1u);
      real di = real(m >> 1u);
      nw[m] = (dj > 0.5 ? fx : 1.0 - fx) * (di > 0.5 ? fy : 1.0 - fy);
      vec3 bn = latLongToDir(vec2((jf + dj) / grid.x, (iF + di) / grid.y));
      nf[m] = transportFrame(f, bn);
      p += nw[m] * pyramidNode(k, int(jf + dj), int(iF + di));
    }
    halfAngleS = coneHalfAngle(pyramidT(k));
  }
  real halfAngle = coneHalfAngle(t);
  vec3 sum = vec3(0.0);
  for (uint i = 0u; i < n; ++i) {
    vec2 u = randStratified(pixel, frame * n + i);
    real theta = DE_TWO_PI * u.x;
    real a = halfAngle * u.y;
    real as = halfAngleS * u.y;
    real sas = sin(as);
    real cas = cos(as);
    vec3 c = envLookup(frameToWorld(f, sin(a), cos(a), theta), 0.0);
    for (uint m = 0u; m < 4u; ++m) c -= nw[m] * envLookup(frameToWorld(nf[m], sas, cas, theta), 0.0);
    sum += c;
  }
  return p + sum / real(n);
}

// The kernel's expectation about a unit axis b (in the map's frame) at roughness t > 0, by the estimator
// `method` (DE_METHOD_*; prefiltered: the pyramid's lookup pair, or its corrected estimate on later frames).
// What shadeDiffused does once it has b, and the blurred background with b = the view ray (shadeBackground).
vec3 estimateAtAxis(vec3 b, real t, uint method, uint pixel, uint frame, uint nRequested, real maxLum, real envW,
                    real envH) {
  if (method == DE_METHOD_PREFILTERED) return pyramidLookup(b, t);
  uint count = samplesForRoughness(t, nRequested, envH);
  if (method == DE_METHOD_PREFILTERED_CORRECTED) return estimatePrefilteredCorrected(b, t, pixel, frame, count);
  Frame f = frameFromAxis(b);
  if (method == DE_METHOD_STRATIFIED) return estimateStratified(f, t, pixel, frame, count, maxLum);
  if (method == DE_METHOD_FILTERED) return estimateFiltered(f, t, pixel, frame, count, maxLum, envW, envH);
  return estimatePaper(f, t, pixel, frame, count, maxLum);
}

// Shades one point: n unit normal, v unit view ray (eye -> point), both in world space, t roughness in
// [0, 1], envRot the environment rotation (envFromWorld).
vec3 shadeDiffused(vec3 n, vec3 v, real t, uint method, uint pixel, uint frame, uint nRequested,
                   real maxLum, real envW, real envH, vec2 envRot) {
  vec3 vm = envFromWorld(v, envRot);
  vec3 ns = faceViewer(envFromWorld(n, envRot), vm);
  vec3 r = reflectRay(vm, ns);
  if (t <= 0.0) {  // the mirror: one lookup along r (level 0 of the pyramid is the environment)
    bool pre = method == DE_METHOD_PREFILTERED || method == DE_METHOD_PREFILTERED_CORRECTED;
    return clampLuminance(pre ? pyramidLookup(r, t) : envLookup(r, 0.0), maxLum);
  }
  return estimateAtAxis(coneAxis(ns, r, t), t, method, pixel, frame, nRequested, maxLum, envW, envH);
}

// The background blurred by the same kernel (--background-roughness T > 0): with no surface there is no
// normal, so the view ray v (unit, world space) plays r and is the cone's axis b itself (eq 3 with n = r):
// the expectation over the cone of half-angle T pi/2 about v, by the same estimators.
// With prefiltered, T is the same at every pixel, so its bracket in the pyramid is found once per frame by the
// caller (renderer.cpp: backgroundLevels) and the pixel does the lookup pair alone (pyramidPair with k0, k1, w).
vec3 shadeBackground(vec3 v, real t, uint method, uint pixel, uint frame, uint nRequested, real maxLum, real envW,
                     real envH, vec2 envRot) {
  return estimateAtAxis(envFromWorld(v, envRot), t, method, pixel, frame, nRequested, maxLum, envW, envH);
}

// ---- debug views (--view): what the kernel is handed at a pixel -------------------------------------------

// Turbo (Mikhailov 2019, Google's polynomial fit): a colour map of x in [0, 1], sRGB-encoded display values.
vec3 turboColor(real x) {
  x = clamp(x, 0.0, 1.0);
  real x2 = x * x;
  real x3 = x2 * x;
  real x4 = x2 * x2;
  real x5 = x4 * x;
  real r = 0.13572138 + 4.61539260 * x - 42.66032258 * x2 + 132.13108234 * x3 - 152.94239396 * x4 + 59.28637943 * x5;
  real g = 0.09140261 + 2.19418839 * x + 4.84296658 * x2 - 14.18503333 * x3 + 4.27729857 * x4 + 2.82956604 * x5;
  real b = 0.10667330 + 12.64194608 * x - 60.58204836 * x2 + 110.36276771 * x3 - 89.90310912 * x4 + 27.34824973 * x5;
  return clamp(vec3(r, g, b), vec3(0.0), vec3(1.0));
}

// The display value (sRGB-encoded, in [0, 1]) a debug view shows for roughness t, unit shading normal n and
// UV uv: roughness t as grey; the cone's half-angle t pi/2 over 0 .. pi/2 through turboColor; 0.5 n + 0.5;
// (fract(u), fract(v), 0). DE_VIEW_SHADED has none (black).
vec3 debugViewDisplay(uint view, real t, vec3 n, vec2 uv) {
  if (view == DE_VIEW_ROUGHNESS) return vec3(t);
  if (view == DE_VIEW_CONE) return turboColor(coneHalfAngle(t) / (0.5 * DE_PI));
  if (view == DE_VIEW_NORMAL) return 0.5 * n + vec3(0.5);
  if (view == DE_VIEW_UV) return vec3(uv.x - floor(uv.x), uv.y - floor(uv.y), 0.0);
  return vec3(0.0);
}

real srgbToLinear(real c) {
  return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

// The linear value a debug view writes into the HDR target: its display value decoded, so that the display
// of debug views (no exposure, the clamp curve, sRGB: displayForView) shows exactly that value
// (a PNG pixel is round(255 x value)).
vec3 debugViewColor(uint view, real t, vec3 n, vec2 uv) {
  vec3 d = debugViewDisplay(view, t, n, uv);
  return vec3(srgbToLinear(d.x), srgbToLinear(d.y), srgbToLinear(d.z));
}

// ---- display ---------------------------------------------------------------------------------------------

// Narkowicz's fit of the ACES filmic curve.
vec3 tonemapAces(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral, as its specification states it (KhronosGroup/ToneMapping, PBR_Neutral/README.md):
// F90 = 0.04, Ks = 0.8 - F90 (highlight compression starts), Kd = 0.15 (desaturation speed). Colours with
// every channel in [0.08, 0.8] come out as c - 0.04: base colours under white light are reproduced.
vec3 tonemapNeutral(vec3 c) {
  real ks = 0.8 - 0.04;
  real kd = 0.15;
  real x = min(c.x, min(c.y, c.z));
  real f = x <= 0.08 ? x - 6.25 * x * x : 0.04;  // x - x^2 / (4 F90) up to 2 F90
  vec3 m = c - f;
  real p = max(m.x, max(m.y, m.z));
  if (p <= ks) return m;
  real pn = 1.0 - (1.0 - ks) * (1.0 - ks) / (p + 1.0 - 2.0 * ks);
  real g = 1.0 / (kd * (p - pn) + 1.0);
  return m * (pn / p * g) + vec3(pn) * (1.0 - g);
}

// AgX's default contrast sigmoid on the log encoding, Wrensch's 6th-order polynomial fit ("Minimal AgX",
// iolite-engine.com, 2023; the one three.js uses).
real agxContrast(real x) {
  real x2 = x * x;
  real x4 = x2 * x2;
  return 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
}

// AgX (Troy Sobotka) as three.js's AgXToneMapping implements it (r162 on, after Filament's AgxToneMapper):
// linear Rec.709 to Rec.2020, Blender's AgX Base inset matrix, log2 encoding over [-12.47393, 4.026069] EV
// (log2 of 0.18 x 2^-10 and 0.18 x 2^6.5: middle grey at 10/16.5), the sigmoid, the outset matrix, a 2.2
// power back to linear, Rec.2020 to Rec.709, clamped to [0, 1] (the simple gamut map three.js does). Matrices
// in columns as GLSL writes them; the two inverses (three.js computes them with inverse()) evaluated once in
// exact arithmetic and checked against their sources in renderer/core/shading_test.cpp.
vec3 tonemapAgx(vec3 c) {
  // Inverse of BT.2407's Rec.2020 -> Rec.709 (rec2020ToRec709 below).
  mat3 rec709ToRec2020 = mat3(vec3(0.6274094404617218, 0.0691248390441791, 0.01642335802650197),
                              vec3(0.3292602521938686, 0.9195486137864192, 0.08804784762388682),
                              vec3(0.0432718935897224, 0.01132076676217352, 0.895616713685177));
  mat3 inset = mat3(vec3(0.856627153315983, 0.137318972929847, 0.11189821299995),
                    vec3(0.0951212405381588, 0.761241990602591, 0.0767994186031903),
                    vec3(0.0482516061458583, 0.101439036467562, 0.811302368396859));
  // Inverse of Filament's AgXOutsetMatrixInv.
  mat3 outset = mat3(vec3(1.1271005818144366, -0.14132976349843826, -0.14132976349843826),
                     vec3(-0.11060664309660322, 1.1578237022162718, -0.11060664309660292),
                     vec3(-0.01649393871783457, -0.016493938717834253, 1.2519364065950402));
  // ITU-R BT.2407-2017, Rec.2020 -> Rec.709 (its rows are the columns here).
  mat3 rec2020ToRec709 = mat3(vec3(1.6605, -0.1246, -0.0182), vec3(-0.5876, 1.1329, -0.1006),
                              vec3(-0.0728, -0.0083, 1.1187));
  real minEv = -12.47393;
  real maxEv = 4.026069;
  vec3 v = inset * max(rec709ToRec2020 * c, vec3(0.0));
  v = clamp((log2(max(v, vec3(1.0e-10))) - minEv) / (maxEv - minEv), 0.0, 1.0);
  v = outset * vec3(agxContrast(v.x), agxContrast(v.y), agxContrast(v.z));
  v = pow(max(v, vec3(0.0)), vec3(2.2));
  return clamp(rec2020ToRec709 * v, 0.0, 1.0);
}

vec3 tonemap(vec3 c, uint op) {
  vec3 x = max(c, vec3(0.0));
  if (op == DE_TONEMAP_ACES) return tonemapAces(x);
  if (op == DE_TONEMAP_REINHARD) return x / (x + 1.0);
  if (op == DE_TONEMAP_NEUTRAL) return tonemapNeutral(x);
  if (op == DE_TONEMAP_AGX) return tonemapAgx(x);
  return min(x, vec3(1.0));
}

real linearToSrgb(real c) {
  return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

// Linear radiance to display sRGB in [0, 1]: exposure scale, tone curve, sRGB transfer.
vec3 displayColor(vec3 c, real exposureScale, uint op) {
  vec3 m = tonemap(c * exposureScale, op);
  return vec3(linearToSrgb(m.x), linearToSrgb(m.y), linearToSrgb(m.z));
}

#endif  // DE_KERNEL_GLSL
