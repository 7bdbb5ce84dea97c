// error_view_test.cpp — the error view's grid and camera, its thread budget, its figures and its job.
#include "app/viewer/error_view.h"

#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "renderer/cpu/reference.h"

namespace diffenv {
namespace {

glm::dvec3 rayThrough(const CameraMatrices& c, int w, int h, int x, int y) {
  const glm::dmat4 inv(c.invViewProj);
  const glm::dvec2 ndc((x + 0.5) / w * 2.0 - 1.0, (y + 0.5) / h * 2.0 - 1.0);
  const glm::dvec4 a = inv * glm::dvec4(ndc, 0.0, 1.0), b = inv * glm::dvec4(ndc, 1.0, 1.0);
  return glm::normalize(glm::dvec3(b) / b.w - glm::dvec3(a) / a.w);
}

TEST(ErrorView, GridPixelsAreTargetPixels) {
  const ErrorGrid g = errorGrid(10, 7, 3);
  EXPECT_EQ(g.offset, 1);
  EXPECT_EQ(g.width, 3);   // target columns 1, 4, 7
  EXPECT_EQ(g.height, 2);  // rows 1, 4
  EXPECT_EQ(errorGrid(1280, 720, 4).width, 320);
  EXPECT_EQ(errorGrid(1280, 720, 4).height, 180);
  EXPECT_EQ(errorGrid(1, 1, 8).width, 0);  // no target pixel at offset 4
  const Scene scene = makeSphereScene(8, 4);
  for (auto [W, H, k] : {std::tuple{640, 360, 4}, {333, 201, 5}, {97, 61, 8}, {50, 40, 1}}) {
    const CameraMatrices full = cameraMatrices(defaultCamera(scene), W, H);
    const ErrorGrid grid = errorGrid(W, H, k);
    const CameraMatrices small = gridCamera(full, W, H, grid);
    for (auto [x, y] : {std::pair{0, 0}, {grid.width - 1, grid.height - 1}, {grid.width / 2, grid.height / 3}}) {
      const glm::dvec3 a = rayThrough(small, grid.width, grid.height, x, y);
      const glm::dvec3 b = rayThrough(full, W, H, x * k + grid.offset, y * k + grid.offset);
      EXPECT_LT(glm::length(a - b), 2e-6) << W << "x" << H << "/" << k << " at " << x << "," << y;
    }
  }
  EXPECT_EQ(firstGridColumnAt(g, 0), 0);  // columns 1, 4, 7
  EXPECT_EQ(firstGridColumnAt(g, 1), 0);
  EXPECT_EQ(firstGridColumnAt(g, 2), 1);
  EXPECT_EQ(firstGridColumnAt(g, 4), 1);
  EXPECT_EQ(firstGridColumnAt(g, 8), 3);
  EXPECT_EQ(firstGridColumnAt(g, 10), 3);
  ImageRGBA t;
  t.width = 10, t.height = 7;
  t.rgba.resize(10 * 7 * 4);
  for (int i = 0; i < 70; ++i) t.rgba[i * 4] = float(i);
  const ImageRGBA s = sampleGrid(t, g);
  ASSERT_EQ(s.width, 3);
  EXPECT_EQ(s.rgba[0], 1.0f + 10.0f);                // (1, 1)
  EXPECT_EQ(s.rgba[(1 * 3 + 2) * 4], 7.0f + 40.0f);  // (7, 4)
}

TEST(ErrorView, ThreadsAreTheCoresTheRendererLeaves) {
  EXPECT_EQ(referenceThreads(2, true, nullptr), 1);  // lavapipe on every core: one idle-priority thread
  EXPECT_EQ(referenceThreads(2, true, "2"), 1);
  EXPECT_EQ(referenceThreads(16, true, "4"), 12);
  EXPECT_EQ(referenceThreads(16, true, "junk"), 1);
  EXPECT_EQ(referenceThreads(8, false, "2"), 7);  // a GPU: all but the main thread's core
  EXPECT_EQ(referenceThreads(0, false, nullptr), 1);
}

TEST(ErrorView, Figures) {
  ImageRGBA a;
  a.width = 4, a.height = 2;
  a.rgba.assign(4 * 2 * 4, 0.25f);
  Result<ErrorFigures> same = errorFigures(a, a, DisplaySettings{});
  ASSERT_TRUE(same) << same.error();
  EXPECT_TRUE(std::isinf(same->psnr));
  EXPECT_EQ(same->maxError, 0.0);
  ImageRGBA b = a;
  b.rgba[0] = b.rgba[1] = b.rgba[2] = 0.5f;  // one pixel brighter
  Result<ErrorFigures> one = errorFigures(b, a, DisplaySettings{});
  ASSERT_TRUE(one);
  ASSERT_EQ(one->map.size(), 8u);
  EXPECT_GT(one->map[0], 0.05f);
  for (size_t i = 1; i < 8; ++i) EXPECT_EQ(one->map[i], 0.0f);
  EXPECT_NEAR(one->maxError, one->map[0], 1e-7);
  // PSNR of one pixel off by e among 8: -10 log10(e^2 / 8).
  EXPECT_NEAR(one->psnr, -10.0 * std::log10(double(one->map[0]) * one->map[0] / 8.0), 0.05);
  EXPECT_NEAR(psnrOfColumns(one->map, 4, 2, 0, 4), one->psnr, 1e-3);  // the whole map: compareImages' PSNR
  EXPECT_NEAR(psnrOfColumns(one->map, 4, 2, 0, 1), one->psnr - 10.0 * std::log10(4.0), 1e-3);
  EXPECT_TRUE(std::isinf(psnrOfColumns(one->map, 4, 2, 1, 4)));
  EXPECT_TRUE(std::isnan(psnrOfColumns(one->map, 4, 2, 2, 2)));
  ImageRGBA c;
  c.width = 3, c.height = 2;
  c.rgba.assign(24, 0.0f);
  EXPECT_FALSE(errorFigures(c, a, DisplaySettings{}));  // sizes differ: an error, no crash
}

TEST(ErrorView, JobGivesTheReferenceAndCancels) {
  auto scene = std::make_shared<const Scene>(makeSphereScene(24, 12));
  auto env = std::make_shared<const Environment>(makeBuiltinEnvironment(64));
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.3f;
  const CameraMatrices cam = cameraMatrices(defaultCamera(*scene), 16, 12);
  std::atomic<int> called{0};
  {
    ReferenceJob job(scene, env, cam, s, 16, 12, 1, [&] { ++called; });
    for (int i = 0; i < 2000 && !job.done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(job.done());
    ReferenceOptions o;
    o.width = 16, o.height = 12, o.threads = 1;
    const ImageRGBA direct = renderReference(*scene, *env, cam, s, o);
    EXPECT_EQ(job.image().rgba, direct.rgba);
    EXPECT_TRUE(job.error().empty());
    EXPECT_EQ(called.load(), 1);
  }
  // A grid of a bigger frame: exactly the frame's reference at the grid's pixels, coverage and colour
  // (the same rays, the rasteriser on the frame's own pixels).
  {
    const int W = 61, H = 47;
    const ErrorGrid g = errorGrid(W, H, 4);
    const CameraMatrices full = cameraMatrices(defaultCamera(*scene), W, H);
    ReferenceJob job(scene, env, full, s, W, H, g, 2, nullptr);
    ReferenceOptions o;
    o.width = W, o.height = H, o.threads = 2;
    const ImageRGBA expected = sampleGrid(renderReference(*scene, *env, full, s, o), g);
    for (int i = 0; i < 4000 && !job.done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ASSERT_TRUE(job.done());
    EXPECT_EQ(job.image().width, g.width);
    EXPECT_EQ(job.image().rgba, expected.rgba);
  }
  // A big job on a big map, cancelled at once: it stops long before the end (the pixels it is on), no image.
  // (No time bound: the job runs at idle priority, which a loaded machine may not schedule for seconds.)
  auto bigEnv = std::make_shared<const Environment>(makeBuiltinEnvironment(1024));
  s.uniformRoughness = 0.9f;
  const CameraMatrices big = cameraMatrices(defaultCamera(*scene), 640, 480);
  const auto start = std::chrono::steady_clock::now();
  ReferenceJob job(scene, bigEnv, big, s, 640, 480, 1, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  job.cancel();
  while (!job.done() && std::chrono::steady_clock::now() - start < std::chrono::seconds(300))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(job.done());
  EXPECT_TRUE(job.image().rgba.empty());
  EXPECT_LT(job.progress(), 0.5);  // the whole image takes minutes of CPU: it was not computed
}

}  // namespace
}  // namespace diffenv
