#include "renderer/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/camera.h"
#include "core/error.h"
#include "core/pose.h"
#include "core/ray_caster.h"

namespace nook {
namespace {

constexpr int kMarkerSegments = 48;
constexpr double kMarkerRadius = 0.35;  // ~22 px at 10 m with the test camera

// Appends a quad (two CCW triangles a-b-c, a-c-d) as group `group`.
void AddQuad(Mesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d, int group) {
  const int base = mesh->NumVertices();
  for (const Eigen::Vector3d& p : {a, b, c, d}) mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  mesh->triangles.emplace_back(base, base + 1, base + 2);
  mesh->triangles.emplace_back(base, base + 2, base + 3);
  for (int k = 0; k < 2; ++k) {
    mesh->triangle_material.push_back(0);
    mesh->triangle_group.push_back(group);
  }
}

// A 20 x 10 m wall facing south (-Y) at y = 10, and marker squares 0.2 m in front of it.
Mesh MakeWallWithMarkers(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& markers) {
  Mesh mesh;
  mesh.origin_m = origin;
  mesh.materials.push_back(Material{"wall"});
  mesh.groups = {"wall", "markers"};
  const Eigen::Vector3d o = origin;
  AddQuad(&mesh, o + Eigen::Vector3d(-10, 10, 0), o + Eigen::Vector3d(10, 10, 0), o + Eigen::Vector3d(10, 10, 10),
          o + Eigen::Vector3d(-10, 10, 10), 0);
  // Discs, not squares: a binary mask of a disc has a centroid accurate to a few hundredths of a
  // pixel, while an axis-aligned square's edges quantize to half a pixel.
  for (const Eigen::Vector3d& m : markers) {
    const int centre = mesh.NumVertices();
    mesh.positions.push_back((o + m - mesh.origin_m).cast<float>());
    for (int k = 0; k < kMarkerSegments; ++k) {
      const double angle = 2 * kPi * k / kMarkerSegments;
      const Eigen::Vector3d p = o + m + kMarkerRadius * Eigen::Vector3d(std::cos(angle), 0, std::sin(angle));
      mesh.positions.push_back((p - mesh.origin_m).cast<float>());
    }
    for (int k = 0; k < kMarkerSegments; ++k) {
      // Counter-clockwise seen from the south (-Y), the side the camera is on.
      mesh.triangles.emplace_back(centre, centre + 1 + (k + 1) % kMarkerSegments, centre + 1 + k);
      mesh.triangle_material.push_back(0);
      mesh.triangle_group.push_back(1);
    }
  }
  return mesh;
}

class RendererTest : public ::testing::TestWithParam<RenderBackend> {
 protected:
  std::unique_ptr<Renderer> MakeRenderer(const Mesh& mesh, RenderOptions options = {}) {
    options.backend = GetParam();
    try {
      return std::make_unique<Renderer>(mesh, options);
    } catch (const Error& error) {
      return nullptr;
    }
  }
};

#define CREATE_OR_SKIP(renderer, ...)                                                            \
  auto renderer = MakeRenderer(__VA_ARGS__);                                                     \
  if (!renderer) {                                                                               \
    try {                                                                                        \
      Renderer probe(Mesh{}, RenderOptions{GetParam()});                                         \
    } catch (const Error& error) {                                                               \
      GTEST_SKIP() << RenderBackendName(GetParam()) << " context cannot be created: " << error.what(); \
    }                                                                                            \
    FAIL() << "renderer creation failed";                                                        \
  }

// Centroid (COLMAP pixel convention) of the pixels showing each triangle pair of the marker group.
std::map<int, Eigen::Vector2d> MarkerCentroids(const RenderedImage& image, int first_marker_triangle) {
  std::map<int, Eigen::Vector3d> sums;  // marker -> (sum u, sum v, count)
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const uint32_t id = image.triangle_id[static_cast<size_t>(v) * image.width + u];
      if (id == 0 || static_cast<int>(id) - 1 < first_marker_triangle) continue;
      const int marker = (static_cast<int>(id) - 1 - first_marker_triangle) / kMarkerSegments;
      auto [it, inserted] = sums.emplace(marker, Eigen::Vector3d::Zero());
      it->second += Eigen::Vector3d(u + 0.5, v + 0.5, 1.0);
    }
  }
  std::map<int, Eigen::Vector2d> centroids;
  for (const auto& [marker, sum] : sums) centroids[marker] = sum.head<2>() / sum.z();
  return centroids;
}

// Where the marker's pixels must be centred: the area centroid of its outline projected through
// K[R|t] and the lens (a distorted disc's centroid is not the projection of its centre).
Eigen::Vector2d ProjectedDiscCentroid(const Camera& camera, const Eigen::Isometry3d& camera_from_world,
                                      const Eigen::Vector3d& centre) {
  std::vector<Eigen::Vector2d> outline;
  for (int k = 0; k < kMarkerSegments; ++k) {
    const double angle = 2 * kPi * k / kMarkerSegments;
    const Eigen::Vector3d p = centre + kMarkerRadius * Eigen::Vector3d(std::cos(angle), 0, std::sin(angle));
    outline.push_back(camera.Project(camera_from_world * p));
  }
  double area = 0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < outline.size(); ++i) {
    const Eigen::Vector2d& a = outline[i];
    const Eigen::Vector2d& b = outline[(i + 1) % outline.size()];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += cross;
    weighted += (a + b) * cross;
  }
  return weighted / (3 * area);
}

Camera TestCamera() {
  Camera camera = Camera::FromSensor("test", 13.2, 8.8, 8.8, 960, 640);  // f = 640 px
  return camera;
}

void ExpectMarkersAtProjections(Renderer& renderer, Camera camera, double tolerance_px) {
  const std::vector<Eigen::Vector3d> markers = {{0, 9.8, 5}, {-3, 9.8, 2}, {4, 9.8, 7.5}, {-5.5, 9.8, 8}, {6, 9.8, 1.5}};
  const CameraPose pose{{0.3, -0.2, 5.1}, 0.0, 0.0};
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose);
  RenderRequest request;
  request.color = false;
  request.triangle_id = true;
  const RenderedImage image = renderer.Render(camera, world_from_camera, request);
  const auto centroids = MarkerCentroids(image, 2);
  ASSERT_EQ(centroids.size(), markers.size());
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  for (size_t m = 0; m < markers.size(); ++m) {
    const Eigen::Vector2d expected = ProjectedDiscCentroid(camera, camera_from_world, markers[m]);
    EXPECT_NEAR(centroids.at(static_cast<int>(m)).x(), expected.x(), tolerance_px) << "marker " << m;
    EXPECT_NEAR(centroids.at(static_cast<int>(m)).y(), expected.y(), tolerance_px) << "marker " << m;
  }
}

const std::vector<Eigen::Vector3d> kMarkers = {{0, 9.8, 5}, {-3, 9.8, 2}, {4, 9.8, 7.5}, {-5.5, 9.8, 8}, {6, 9.8, 1.5}};

TEST_P(RendererTest, MarkersLandAtKRtX) {
  CREATE_OR_SKIP(renderer, MakeWallWithMarkers(Eigen::Vector3d::Zero(), kMarkers));
  ExpectMarkersAtProjections(*renderer, TestCamera(), 0.1);
}

TEST_P(RendererTest, MarkersWithOffCentrePrincipalPoint) {
  CREATE_OR_SKIP(renderer, MakeWallWithMarkers(Eigen::Vector3d::Zero(), kMarkers));
  Camera camera = TestCamera();
  camera.cx_px = 431.25;
  camera.cy_px = 351.75;
  ExpectMarkersAtProjections(*renderer, camera, 0.1);
}

TEST_P(RendererTest, MarkersWithDistortion) {
  CREATE_OR_SKIP(renderer, MakeWallWithMarkers(Eigen::Vector3d::Zero(), kMarkers));
  Camera camera = TestCamera();
  camera.cx_px = 470.5;
  camera.distortion = {-0.15, 0.06, 0.0008, -0.0005, 0.0};
  ExpectMarkersAtProjections(*renderer, camera, 0.1);
  // The distortion is visible: undistorted projections are off by pixels at the image edge.
  Camera pinhole = camera;
  pinhole.distortion = {};
  const Eigen::Isometry3d camera_from_world = WorldFromCamera({{0.3, -0.2, 5.1}, 0.0, 0.0}).inverse();
  EXPECT_GT((camera.Project(camera_from_world * kMarkers[3]) - pinhole.Project(camera_from_world * kMarkers[3])).norm(), 3.0);
  // The outline centroid differs from the projected centre by a fraction of a pixel only.
  EXPECT_LT((ProjectedDiscCentroid(camera, camera_from_world, kMarkers[3]) - camera.Project(camera_from_world * kMarkers[3])).norm(), 1.0);
}

TEST_P(RendererTest, DepthAndIdAgreeWithRayCasting) {
  // A wall with a box in front: depth discontinuities and oblique faces.
  Mesh mesh = MakeWallWithMarkers(Eigen::Vector3d::Zero(), {});
  AddQuad(&mesh, {-2, 6, 0}, {2, 6, 0}, {2, 6, 4}, {-2, 6, 4}, 0);
  AddQuad(&mesh, {2, 6, 0}, {3, 8, 0}, {3, 8, 4}, {2, 6, 4}, 0);
  CREATE_OR_SKIP(renderer, mesh);
  const RayCaster caster(mesh);
  const Camera camera = TestCamera();
  const CameraPose pose{{1.0, 0.0, 4.0}, 10.0, -5.0};
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(pose);
  RenderRequest request;
  request.color = false;
  request.depth = true;
  request.triangle_id = true;
  const RenderedImage image = renderer->Render(camera, world_from_camera, request);
  int checked = 0, depth_ok = 0, id_ok = 0;
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      const Eigen::Vector3d ray_in_camera = camera.PixelRay({u + 0.5, v + 0.5});
      const RayHit hit = caster.Intersect({pose.position_m, world_from_camera.linear() * ray_in_camera});
      const size_t i = static_cast<size_t>(v) * image.width + u;
      ++checked;
      const double expected_depth = hit.hit ? hit.t * ray_in_camera.z() : 0.0;  // z-depth
      if (std::abs(image.depth[i] - expected_depth) <= 1e-3) ++depth_ok;
      if (static_cast<int>(image.triangle_id[i]) == hit.triangle + 1) ++id_ok;
    }
  }
  EXPECT_GE(depth_ok, 0.999 * checked) << depth_ok << " / " << checked;
  EXPECT_GE(id_ok, 0.995 * checked) << id_ok << " / " << checked;
}

TEST_P(RendererTest, UtmCoordinatesRenderAsAtTheOrigin) {
  const Eigen::Vector3d utm(678000.0, 5403815.0, 0.0);
  CREATE_OR_SKIP(local, MakeWallWithMarkers(Eigen::Vector3d::Zero(), kMarkers));
  CREATE_OR_SKIP(far, MakeWallWithMarkers(utm, kMarkers));
  const Camera camera = TestCamera();
  const CameraPose pose{{0.3, -0.2, 5.1}, 0.0, 0.0};
  RenderRequest request;
  request.triangle_id = true;
  const RenderedImage a = local->Render(camera, WorldFromCamera(pose), request);
  CameraPose far_pose = pose;
  far_pose.position_m += utm;
  const RenderedImage b = far->Render(camera, WorldFromCamera(far_pose), request);
  const auto ca = MarkerCentroids(a, 2), cb = MarkerCentroids(b, 2);
  ASSERT_EQ(ca.size(), cb.size());
  for (const auto& [marker, centroid] : ca) EXPECT_LT((centroid - cb.at(marker)).norm(), 0.05);
  int differing = 0;
  for (size_t i = 0; i < a.triangle_id.size(); ++i) differing += a.triangle_id[i] != b.triangle_id[i];
  EXPECT_LT(differing, 0.001 * a.triangle_id.size());
}

TEST_P(RendererTest, BackgroundWhereNothingIsAndNormalsFromIds) {
  CREATE_OR_SKIP(renderer, MakeWallWithMarkers(Eigen::Vector3d::Zero(), {}));
  const Camera camera = TestCamera();
  RenderRequest request;
  request.depth = request.triangle_id = request.normal = true;
  // Looking up past the wall top: the upper rows see sky.
  const RenderedImage image = renderer->Render(camera, WorldFromCamera({{0, 0, 9}, 0.0, 20.0}), request);
  EXPECT_EQ(image.triangle_id[5], 0u);
  EXPECT_EQ(image.depth[5], 0.f);
  const size_t bottom = static_cast<size_t>(image.height - 2) * image.width + image.width / 2;
  ASSERT_NE(image.triangle_id[bottom], 0u);
  EXPECT_NEAR(image.normal[3 * bottom + 1], -1.0f, 1e-6);  // the wall faces south
  EXPECT_EQ(image.color.size(), static_cast<size_t>(image.width) * image.height * 3);
}

TEST_P(RendererTest, ReusedImageMatchesFreshRenders) {
  // One RenderedImage through changing views and requests: every frame equals a fresh render, and
  // outputs not requested come back empty.
  CREATE_OR_SKIP(renderer, MakeWallWithMarkers(Eigen::Vector3d::Zero(), kMarkers));
  const Camera camera = TestCamera();
  RenderRequest all;
  all.depth = all.triangle_id = all.normal = true;
  const RenderRequest color_only;
  RenderRequest depth_only;
  depth_only.color = false;
  depth_only.depth = true;
  RenderedImage reused;
  for (const auto& [pose, request] : {std::pair{CameraPose{{0.3, -0.2, 5.1}, 0.0, 0.0}, all},
                                      std::pair{CameraPose{{2, -4, 6}, 10.0, 5.0}, color_only},
                                      std::pair{CameraPose{{-1, -3, 4}, 350.0, -5.0}, depth_only},
                                      std::pair{CameraPose{{0, 0, 9}, 0.0, 20.0}, all}}) {
    renderer->Render(camera, WorldFromCamera(pose), request, &reused);
    const RenderedImage fresh = renderer->Render(camera, WorldFromCamera(pose), request);
    EXPECT_EQ(reused.width, camera.width_px);
    EXPECT_EQ(reused.height, camera.height_px);
    EXPECT_EQ(reused.color, fresh.color);
    EXPECT_EQ(reused.depth, fresh.depth);
    EXPECT_EQ(reused.triangle_id, fresh.triangle_id);
    EXPECT_EQ(reused.normal, fresh.normal);
    EXPECT_EQ(reused.color.empty(), !request.color);
    EXPECT_EQ(reused.depth.empty(), !request.depth);
    EXPECT_EQ(reused.triangle_id.empty(), !request.triangle_id);
    EXPECT_EQ(reused.normal.empty(), !request.normal);
  }
}

std::vector<RenderBackend> Backends() { return {RenderBackend::kOsmesa, RenderBackend::kEgl}; }

INSTANTIATE_TEST_SUITE_P(Backends, RendererTest, ::testing::ValuesIn(Backends()),
                         [](const auto& info) { return std::string(RenderBackendName(info.param)); });

}  // namespace
}  // namespace nook

namespace nook {
namespace {

TEST_P(RendererTest, OrthographicTopDownHasExactScale) {
  // A 4 x 2 m plate at z = 1 seen from above at 1 cm pixels: 400 x 200 px of plate, exactly placed.
  Mesh mesh;
  mesh.origin_m = Eigen::Vector3d(678000, 5403800, 0);
  mesh.materials.push_back(Material{"plate"});
  mesh.groups = {"plate"};
  AddQuad(&mesh, mesh.origin_m + Eigen::Vector3d(1, 1, 1), mesh.origin_m + Eigen::Vector3d(5, 1, 1),
          mesh.origin_m + Eigen::Vector3d(5, 3, 1), mesh.origin_m + Eigen::Vector3d(1, 3, 1), 0);
  CREATE_OR_SKIP(renderer, mesh);
  const OrthographicView view = OrthographicView::TopDown(mesh.origin_m.x(), mesh.origin_m.y(), mesh.origin_m.x() + 6,
                                                          mesh.origin_m.y() + 4, 10.0, 0.01);
  ASSERT_EQ(view.width_px, 600);
  ASSERT_EQ(view.height_px, 400);
  RenderRequest request;
  request.triangle_id = request.depth = true;
  const RenderedImage image = renderer->RenderOrthographic(view, request);
  int covered = 0, min_col = 1 << 30, max_col = -1, min_row = 1 << 30, max_row = -1;
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const size_t i = static_cast<size_t>(r) * image.width + c;
      if (!image.triangle_id[i]) continue;
      ++covered;
      min_col = std::min(min_col, c);
      max_col = std::max(max_col, c);
      min_row = std::min(min_row, r);
      max_row = std::max(max_row, r);
      EXPECT_NEAR(image.depth[i], 9.0f, 1e-4f);
    }
  }
  EXPECT_EQ(covered, 400 * 200);
  EXPECT_EQ(min_col, 100);  // x = 1 m
  EXPECT_EQ(max_col, 499);
  EXPECT_EQ(min_row, 100);  // y = 3 m is 1 m below the top edge (y = 4 m): north up
  EXPECT_EQ(max_row, 299);
}

}  // namespace
}  // namespace nook
