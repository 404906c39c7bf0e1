// The two context backends render the bundled tower alike: colour within PSNR 40 dB, depth and
// triangle ids identical (they are never MSAA-resolved).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "renderer/renderer.h"
#include "tests/test_support.h"

namespace nook {
namespace {

std::unique_ptr<Renderer> TryRenderer(const Mesh& mesh, RenderBackend backend, std::string* reason) {
  try {
    return std::make_unique<Renderer>(mesh, RenderOptions{backend});
  } catch (const Error& error) {
    *reason = error.what();
    return nullptr;
  }
}

TEST(BackendsTest, EglAndOsmesaAgreeOnTheBundledTower) {
  const Mesh mesh = LoadMesh(testing::AssetsDir() / "tower" / "tower.obj");
  std::string reason;
  auto osmesa = TryRenderer(mesh, RenderBackend::kOsmesa, &reason);
  if (!osmesa) GTEST_SKIP() << "OSMesa context cannot be created: " << reason;
  auto egl = TryRenderer(mesh, RenderBackend::kEgl, &reason);
  if (!egl) GTEST_SKIP() << "EGL context cannot be created: " << reason;
  const Camera camera = CameraPreset("dji_p4rtk").Scaled(912, 608);
  RenderRequest request;
  request.color = request.depth = request.triangle_id = true;
  for (const CameraPose& pose : {CameraPose{{0, -45, 20}, 0.0, -10.0}, CameraPose{{35, 10, 40}, 255.0, -35.0},
                                 CameraPose{{0, 0, 90}, 0.0, -90.0}}) {
    const RenderedImage a = osmesa->Render(camera, WorldFromCamera(pose), request);
    const RenderedImage b = egl->Render(camera, WorldFromCamera(pose), request);
    ASSERT_EQ(a.color.size(), b.color.size());
    double squared_error = 0;
    for (size_t i = 0; i < a.color.size(); ++i) {
      const double d = static_cast<double>(a.color[i]) - b.color[i];
      squared_error += d * d;
    }
    const double mse = squared_error / a.color.size();
    const double psnr = mse == 0 ? INFINITY : 10 * std::log10(255.0 * 255.0 / mse);
    EXPECT_GT(psnr, 40.0) << "heading " << pose.heading_deg;
    EXPECT_EQ(a.depth, b.depth);
    EXPECT_EQ(a.triangle_id, b.triangle_id);
    size_t surface = 0;
    for (uint32_t id : a.triangle_id) surface += id != 0;
    EXPECT_GT(surface, a.triangle_id.size() / 10);  // the tower fills the view
  }
}

}  // namespace
}  // namespace nook
