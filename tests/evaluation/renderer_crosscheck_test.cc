// Cross-check of the evaluation's visibility against the renderer's triangle-id output at the
// camera's full resolution, on the bundled tower (assets/tower) seen by four views of its mission's
// camera (DJI P4 RTK, 5472 x 3648 px) at the mission's stand-off distance.
//
// The two definitions differ by design (docs/evaluation.md "Cross-check with the renderer"): the
// id image is one point sample per pixel, the evaluation a fixed set of surface elements per
// triangle. To compare visibility itself, the evaluation runs here without the filters the id
// image does not have (incidence limit 90 deg, no range limit) and with a denser sampling than
// the default.
//   pixels -> elements: of the triangles covering more than 4 px in the id image, the share the
//                       evaluation sees (any element) must be >= 99 %;
//   elements -> pixels: of the elements the evaluation sees, the share whose centre projects onto
//                       a pixel (or a neighbour of it) that shows the element's triangle must be
//                       >= 99 %: element by element, the evaluation sees what the photo shows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/pose.h"
#include "core/ray_caster.h"
#include "evaluation/surface_samples.h"
#include "evaluation/visibility.h"
#include "renderer/renderer.h"
#include "tests/test_support.h"

namespace nook::evaluation {
namespace {

constexpr double kSamplesPerM2 = 256.0;  // ~6 cm apart, ~8 px at the mission's 8 mm GSD (k <= 64)
constexpr int kMinPixels = 4;           // "covers more than 4 px"
constexpr double kMinAgreement = 0.99;

// Per triangle, pixels showing it in the id image.
std::vector<int> PixelsPerTriangle(const RenderedImage& image, int num_triangles) {
  std::vector<int> pixels(num_triangles, 0);
  for (uint32_t id : image.triangle_id) {
    if (id != 0 && static_cast<int>(id) <= num_triangles) ++pixels[id - 1];
  }
  return pixels;
}

// Triangles the log's view sees (one flag per mesh triangle).
std::vector<uint8_t> SeenTriangles(const ObservationLog& log, int num_triangles) {
  std::vector<uint8_t> seen(num_triangles, 0);
  for (const Observation& o : log.observations) seen[o.triangle] = 1;
  return seen;
}

// True when the pixel under `uv` or one of its 8 neighbours shows triangle `t` (an element centre
// near the triangle's edge may fall on the neighbour's pixel).
bool ShownNear(const RenderedImage& image, const Eigen::Vector2d& uv, int t) {
  const int u = static_cast<int>(std::floor(uv.x())), v = static_cast<int>(std::floor(uv.y()));
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      const int x = u + du, y = v + dv;
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      if (image.triangle_id[static_cast<size_t>(y) * image.width + x] == static_cast<uint32_t>(t + 1)) return true;
    }
  }
  return false;
}

// Viewpoint at `from_m` aimed at `to_m` (proxy frame).
CameraPose Aim(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) {
  CameraPose pose;
  pose.position_m = from_m;
  HeadingPitchFromDirection(to_m - from_m, &pose.heading_deg, &pose.pitch_deg);
  return pose;
}

struct Disagreements {
  int pixel_triangles = 0, pixel_triangles_seen = 0;        // > 4 px in the id image; of those seen
  int back_facing = 0, back_facing_seams = 0;               // of the unseen: back-facing; of those seams
  int grazing = 0, partly_hidden = 0;                       // unseen front-facing: > 80 deg, or not
  int elements = 0, elements_rendered = 0;                  // seen elements; of those shown at their pixel
  void Add(const Disagreements& o) {
    pixel_triangles += o.pixel_triangles;
    pixel_triangles_seen += o.pixel_triangles_seen;
    back_facing += o.back_facing;
    back_facing_seams += o.back_facing_seams;
    grazing += o.grazing;
    partly_hidden += o.partly_hidden;
    elements += o.elements;
    elements_rendered += o.elements_rendered;
  }
};

TEST(RendererCrosscheck, TowerVisibilityAgreesWithTheIdImage) {
  const Mission mission = LoadMission(nook::testing::AssetsDir() / "tower" / "mission.json");
  const Mesh mesh = LoadMesh(mission.proxy.path, {mission.proxy.up, mission.proxy.unit_scale});
  const Camera camera = mission.camera;
  ASSERT_EQ(camera.width_px, 5472);
  RenderOptions render_options;
  render_options.backend = RenderBackend::kAuto;
  render_options.msaa_samples = 0;  // the id output is never resolved; colour is not requested
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = std::make_unique<Renderer>(mesh, render_options);
  } catch (const Error& error) {
    GTEST_SKIP() << "no GL context can be created: " << error.what();
  }
  if (renderer->MaxImageSize() < camera.width_px) {
    GTEST_SKIP() << "GL renderbuffers up to " << renderer->MaxImageSize() << " px, the camera needs " << camera.width_px;
  }

  const SurfaceModel model = BuildSurfaceModel(mesh, kSamplesPerM2);
  const RayCaster caster(mesh);
  // Visibility alone: no incidence or range filter (the id image has none).
  VisibilityOptions visibility;
  visibility.max_incidence_deg = 90.0;
  VisibilityEvaluator evaluator(caster, model, camera, visibility);

  const double d = mission.StandOffDistanceM();  // 29.2 m at 8 mm
  const std::vector<CameraPose> poses = {
      Aim({0, -(12.5 + d), 8}, {0, -12.5, 6}),       // south, first storey and terrace
      Aim({9.5 + d, 3, 26}, {9.5, 0, 24}),           // east, third storey under its eave
      Aim({-0.7 * d, 0.7 * d, 45}, {-4, 4, 32}),     // north-west from above, eaves and roof
      Aim({2, -0.6 * d, 48 + 0.8 * d}, {0, 0, 46}),  // roof and finial, steeply down
  };
  const int n = mesh.NumTriangles();
  Disagreements total;
  for (size_t v = 0; v < poses.size(); ++v) {
    const RenderedImage image = renderer->Render(camera, WorldFromCamera(poses[v]), {.color = false, .triangle_id = true});
    ASSERT_EQ(image.width, camera.width_px);
    ASSERT_EQ(image.height, camera.height_px);
    const std::vector<int> pixels = PixelsPerTriangle(image, n);
    ObservationLog log;
    evaluator.EvaluateView(poses[v], 0, &log);
    const std::vector<uint8_t> seen = SeenTriangles(log, n);
    const Eigen::Vector3d center = poses[v].position_m;
    const Eigen::Isometry3d camera_from_world = WorldFromCamera(poses[v]).inverse();
    Disagreements view;
    for (const Observation& o : log.observations) {
      const int k = model.Frame(o.triangle).samples_per_side;
      for (int j = 0; j < k * k; ++j) {
        if (!SightOf(log, o, k, j, visibility.gsd_limit_m).seen) continue;
        ++view.elements;
        const Eigen::Vector2d uv = camera.Project(camera_from_world * model.ElementCentre(o.triangle, j));
        view.elements_rendered += ShownNear(image, uv, static_cast<int>(o.triangle));
      }
    }
    std::vector<uint8_t> back_missed(n, 0);
    for (int t = 0; t < n; ++t) {
      const TriangleFrame& f = model.Frame(t);
      if (pixels[t] > kMinPixels) {
        const Eigen::Vector3d to_camera = center - f.centroid_m;
        const double cos_incidence = f.normal.dot(to_camera) / to_camera.norm();
        if (cos_incidence <= 0) {  // the id image shows a back face; the evaluation never does
          view.back_facing += !seen[t];
          back_missed[t] = !seen[t];
        } else {
          ++view.pixel_triangles;
          view.pixel_triangles_seen += seen[t];
          if (!seen[t]) ++(cos_incidence < std::cos(80.0 * kPi / 180.0) ? view.grazing : view.partly_hidden);
        }
      }
    }
    // A back face in the id image: a seam when the ray through each of its pixels (up to 8
    // tried) hits another triangle, the front face the rasteriser left a pixel gap in.
    const Eigen::Isometry3d world_from_camera = WorldFromCamera(poses[v]);
    std::vector<int> tried(n, 0), own_hits(n, 0);
    for (int p = 0; p < image.width * image.height; ++p) {
      const uint32_t id = image.triangle_id[p];
      if (id == 0 || !back_missed[id - 1] || tried[id - 1] >= 8) continue;
      ++tried[id - 1];
      Ray ray;
      ray.origin_m = center;
      ray.direction = world_from_camera.linear() *
                      camera.PixelRay(Eigen::Vector2d(p % image.width + 0.5, p / image.width + 0.5));
      own_hits[id - 1] += caster.Intersect(ray).triangle == static_cast<int>(id) - 1;
    }
    for (int t = 0; t < n; ++t) view.back_facing_seams += back_missed[t] && own_hits[t] == 0;
    std::printf("view %zu: %d/%d front-facing triangles over %d px seen by the evaluation (misses: %d grazing > 80 "
                "deg, %d partly hidden), %d back faces in the id image (%d of them seams); %d/%d seen elements "
                "shown at their pixel\n",
                v, view.pixel_triangles_seen, view.pixel_triangles, kMinPixels, view.grazing, view.partly_hidden,
                view.back_facing, view.back_facing_seams, view.elements_rendered, view.elements);
    total.Add(view);
  }
  ASSERT_GT(total.pixel_triangles, 1000);
  ASSERT_GT(total.elements, 10000);
  const double pixels_to_samples = static_cast<double>(total.pixel_triangles_seen) / total.pixel_triangles;
  const double with_back_faces =
      static_cast<double>(total.pixel_triangles_seen) / (total.pixel_triangles + total.back_facing);
  const double elements_to_pixels = static_cast<double>(total.elements_rendered) / total.elements;
  std::printf("renderer %s: pixels -> elements %.4f (%d of %d front-facing (triangle, view) pairs over %d px; "
              "misses: %d grazing, %d partly hidden), %.4f counting the %d back faces of the id image (%d seams); "
              "elements -> pixels %.4f (%d of %d)\n",
              renderer->Description().c_str(), pixels_to_samples, total.pixel_triangles_seen, total.pixel_triangles,
              kMinPixels, total.grazing, total.partly_hidden, with_back_faces, total.back_facing,
              total.back_facing_seams, elements_to_pixels, total.elements_rendered, total.elements);
  EXPECT_GE(pixels_to_samples, kMinAgreement);
  EXPECT_GE(elements_to_pixels, kMinAgreement);
  // The back faces the id image shows are rasteriser seams, not surface a camera photographs.
  EXPECT_GE(total.back_facing_seams, total.back_facing * 9 / 10);
}

}  // namespace
}  // namespace nook::evaluation
