// env_sampling.cpp — mip chain and bilinear/trilinear lookups that mirror the GPU sampler exactly.
#include <algorithm>
#include <cmath>

#include "renderer/io/environment.h"

namespace diffenv {

void buildMips(Environment& env) {
  env.levels.resize(1);
  while (env.levels.back().width > 1 || env.levels.back().height > 1) {
    const EnvLevel& src = env.levels.back();
    EnvLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.rgba.assign(size_t(dst.width) * dst.height * 4, 0.0f);
    // Each destination texel averages the source texels it covers: 2x2, or 3 along an odd edge.
    for (int y = 0; y < dst.height; ++y) {
      int y0 = src.height == 1 ? 0 : 2 * y;
      int y1 = src.height == 1 ? 0 : (y == dst.height - 1 ? src.height - 1 : 2 * y + 1);
      for (int x = 0; x < dst.width; ++x) {
        int x0 = src.width == 1 ? 0 : 2 * x;
        int x1 = src.width == 1 ? 0 : (x == dst.width - 1 ? src.width - 1 : 2 * x + 1);
        double sum[4] = {0, 0, 0, 0};
        int count = 0;
        for (int sy = y0; sy <= y1; ++sy)
          for (int sx = x0; sx <= x1; ++sx) {
            const float* p = &src.rgba[(size_t(sy) * src.width + sx) * 4];
            for (int c = 0; c < 4; ++c) sum[c] += p[c];
            ++count;
          }
        float* q = &dst.rgba[(size_t(y) * dst.width + x) * 4];
        for (int c = 0; c < 4; ++c) q[c] = float(sum[c] / count);
      }
    }
    env.levels.push_back(std::move(dst));
  }
}

glm::dvec3 sampleLevel(const EnvLevel& level, glm::dvec2 uv) {
  const int w = level.width, h = level.height;
  double x = uv.x * w - 0.5, y = uv.y * h - 0.5;
  // A NaN or absurd coordinate (a NaN direction) is black, as in the reference's level-0 lookup, instead
  // of an undefined float-to-integer conversion below. docs/numerics.md.
  if (!(std::abs(x) < 1e15 && std::abs(y) < 1e15)) return glm::dvec3(0.0);
  double fx = std::floor(x), fy = std::floor(y);
  double ax = x - fx, ay = y - fy;
  // u repeats (seamless across the wrap), v clamps to the edge rows (the poles).
  long ix = long(fx), iy = long(fy);
  auto wrapX = [w](long i) {
    long m = i % w;
    return int(m < 0 ? m + w : m);
  };
  auto clampY = [h](long i) { return int(std::clamp<long>(i, 0, h - 1)); };
  int x0 = wrapX(ix), x1 = wrapX(ix + 1), y0 = clampY(iy), y1 = clampY(iy + 1);
  auto texel = [&](int tx, int ty) {
    const float* p = &level.rgba[(size_t(ty) * w + tx) * 4];
    return glm::dvec3(p[0], p[1], p[2]);
  };
  glm::dvec3 top = texel(x0, y0) * (1.0 - ax) + texel(x1, y0) * ax;
  glm::dvec3 bottom = texel(x0, y1) * (1.0 - ax) + texel(x1, y1) * ax;
  return top * (1.0 - ay) + bottom * ay;
}

glm::dvec3 sampleEnvironment(const Environment& env, glm::dvec2 uv, double lod) {
  const int last = int(env.levels.size()) - 1;
  if (!(lod > 0.0)) return sampleLevel(env.levels[0], uv);  // also NaN lod -> level 0
  if (lod >= last) return sampleLevel(env.levels[last], uv);
  int l0 = int(std::floor(lod));
  double f = lod - l0;
  glm::dvec3 a = sampleLevel(env.levels[l0], uv);
  if (f == 0.0) return a;
  return a * (1.0 - f) + sampleLevel(env.levels[l0 + 1], uv) * f;
}

}  // namespace diffenv
