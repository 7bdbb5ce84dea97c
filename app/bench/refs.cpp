// refs.cpp — the bench's ground truth: CPU references cached in DIR/refs/ as float EXR with a key file.
#include "app/bench/refs.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "app/bench/report.h"
#include "renderer/cpu/reference.h"

namespace diffenv {

std::string referenceKey(const BenchScene& s, const std::string& envKey, const ShadingSettings& shading, int w, int h,
                         double density, const std::string& version, int subPixelBits) {
  std::ostringstream k;
  k.precision(17);
  k << "diffenv-bench-reference 1\n"
    << "version " << version << "\n"
    << "scene " << s.name << " | " << s.signature << "\n"
    << "env " << envKey << "\n"
    << "roughness " << uint32_t(shading.roughnessMode) << " " << shading.checkerA << " " << shading.checkerB << " "
    << shading.checkerScale << " " << shading.uniformRoughness << " clamp " << shading.luminanceClamp << " background "
    << shading.background << " env-rotation " << shading.envRotationDeg << "\n"
    << "camera " << s.camera.yawDeg << " " << s.camera.pitchDeg << " " << s.camera.distance << " " << s.camera.fovYDeg
    << " " << s.camera.target.x << " " << s.camera.target.y << " " << s.camera.target.z << " " << s.camera.radius
    << "\n"
    << "size " << w << "x" << h << "\n"
    << "density " << density << "\n"
    << "coverage raster " << subPixelBits << "\n";
  return k.str();
}

namespace {

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

ImageRGBA cachedReference(const BenchScene& s, const Environment& env, const std::string& envName,
                          const std::string& envKey, const ShadingSettings& shading, int w, int h, double density,
                          const std::string& refsDir, const std::string& version, bool* reused, int subPixelBits) {
  std::filesystem::create_directories(refsDir);
  std::string stem = refsDir + "/" + s.name + "-" + envName + "-" + std::to_string(w) + "x" + std::to_string(h);
  std::string exr = stem + ".exr", keyPath = stem + ".key";
  std::string key = referenceKey(s, envKey, shading, w, h, density, version, subPixelBits);
  if (reused) *reused = false;
  if (readAll(keyPath) == key) {
    Result<LoadedImage> img = readImage(exr);
    if (img && img->image.width == w && img->image.height == h && !img->isDisplay) {
      if (reused) *reused = true;
      std::fprintf(stderr, "reference %s / %s %dx%d: reused %s\n", s.name.c_str(), envName.c_str(), w, h, exr.c_str());
      return img->image;
    }
  }
  ReferenceOptions ro;
  ro.width = w;
  ro.height = h;
  ro.samplesPerTexel = density;
  ro.subPixelBits = subPixelBits;
  const bool tty = isatty(fileno(stderr));
  int lastDecile = -1;
  auto start = std::chrono::steady_clock::now();
  ro.progress = [&](double f) {
    int d = int(std::floor(f * 10.0));
    if (!tty || d == lastDecile) return;
    lastDecile = d;
    std::fprintf(stderr, "\rreference %s / %s %dx%d: %3d%%", s.name.c_str(), envName.c_str(), w, h, d * 10);
    std::fflush(stderr);
  };
  ImageRGBA img = renderReference(s.scene, env, cameraMatrices(s.camera, w, h), shading, ro);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "%sreference %s / %s %dx%d: computed in %.1f s\n", tty ? "\r" : "", s.name.c_str(),
               envName.c_str(), w, h, secs);
  WriteOptions wo;
  wo.exrPixel = ExrPixel::Float;
  Result<bool> wr = writeImage(exr, img, wo);
  if (!wr) throw std::runtime_error(wr.error());
  writeTextFile(keyPath, key);
  return img;
}

}  // namespace diffenv
