// Window corners of real models land in facade images where the georeferencing says (issue #7).
//
// Each corner's 3D position comes from the model alone, never from the ortho code:
// - Ingolstadt LoD3 (4018115): a vertex of a glass pane (the untextured triangles of group
//   "Window"), one not hidden behind a pilaster and not next to another pane.
// - Rotterdam (two buildings; no window geometry, real photo textures): the strongest corners
//   (Shi-Tomasi) in the texture of the largest facade's largest triangle, which are corners of the
//   window panes in their white frames, carried to 3D through that triangle's UVs.
// Its pixel is predicted from the sidecar (plane origin, u/v axes) and the world file only, in the
// `facades` image of the largest plane and in the `facade:AZ` elevation looking at it. The corner
// found in the image must lie within 1 px in both axes: Ingolstadt by cornerSubPix on a
// glass-vs-rest image, Rotterdam by registering the warped texture around the corner.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "ortho/ortho.h"
#include "renderer/backend.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

// Every built backend renders the same products; a backend whose context cannot be created skips.
class WindowCorner : public ::testing::TestWithParam<RenderBackend> {
 protected:
  void SetUp() override {
    try {
      Renderer probe(Mesh{}, RenderOptions{GetParam()});
    } catch (const Error& error) {
      GTEST_SKIP() << RenderBackendName(GetParam()) << " context cannot be created: " << error.what();
    }
  }
};

// The issue asks for 1 px. Measured errors are under 0.2 px (see the report lines the tests
// print); an image shifted by 1.5 px against its georeferencing fails every check here (tried).
constexpr double kTolerancePx = 1.0;

// What a user of the products knows about a facade image: its plane from the sidecar and its
// pixel grid from the world file.
struct FacadeFrame {
  std::string name;                                  // facade_01, facade_335, ...
  Eigen::Vector3d origin_m, u_axis, v_axis, n_axis;  // proxy frame
  double facing_deg = 0;                             // azimuth of n_axis
  double pixel_u_m = 0, pixel_v_m = 0;               // world file A and E (E < 0: rows go down)
  double left_u_m = 0, top_v_m = 0;                  // u of the left image edge, v of the top edge
  cv::Mat bgra;                                      // the image

  // Pixel position of a proxy-frame point projected along n, in pixel-corner coordinates
  // ((0, 0) = upper-left corner of the image; the centre of pixel (c, r) is (c + 0.5, r + 0.5)).
  Eigen::Vector2d Predict(const Eigen::Vector3d& point_m) const {
    const double u = u_axis.dot(point_m - origin_m), v = v_axis.dot(point_m - origin_m);
    return {(u - left_u_m) / pixel_u_m, (v - top_v_m) / pixel_v_m};
  }
};

Eigen::Vector3d JsonVector(const nlohmann::json& value) {
  return {value.at(0).get<double>(), value.at(1).get<double>(), value.at(2).get<double>()};
}

FacadeFrame ReadFacadeFrame(const OrthoImageResult& image) {
  FacadeFrame frame;
  const nlohmann::json plane = nlohmann::json::parse(ReadFile(image.sidecar)).at("plane");
  frame.origin_m = JsonVector(plane.at("origin_proxy_m"));
  frame.u_axis = JsonVector(plane.at("u_axis"));
  frame.v_axis = JsonVector(plane.at("v_axis"));
  frame.n_axis = JsonVector(plane.at("n_axis"));
  frame.facing_deg = plane.at("facing_deg").get<double>();
  frame.name = image.name;
  std::ifstream world(image.world_file);
  double d, b, c, f;
  EXPECT_TRUE(world >> frame.pixel_u_m >> d >> b >> frame.pixel_v_m >> c >> f) << image.world_file;
  // The world file holds the centre of the upper-left pixel.
  frame.left_u_m = c - 0.5 * frame.pixel_u_m;
  frame.top_v_m = f - 0.5 * frame.pixel_v_m;
  frame.bgra = cv::imread(image.image.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(frame.bgra.type(), CV_8UC4) << image.image;
  return frame;
}

// Renders `view` ("facades": the largest plane only) at `gsd_m`, no dodging.
FacadeFrame RenderFacade(const Mesh& mesh, const std::string& view, double gsd_m, RenderBackend backend,
                         const fs::path& dir) {
  OrthoOptions options;
  options.backend = backend;
  options.gsd_m = gsd_m;
  options.view = OrthoViewSpec::Parse(view);
  options.facades.max_planes = 1;
  options.out_dir = dir;
  const OrthoSummary summary = RunOrtho(mesh, "", Eigen::Vector3d::Zero(), options);
  EXPECT_EQ(summary.images.size(), 1u);
  return ReadFacadeFrame(summary.images.at(0));
}

// The largest facade plane's image and the whole-model elevation looking at the same facade.
std::vector<FacadeFrame> RenderLargestFacade(const Mesh& mesh, double gsd_m, RenderBackend backend,
                                             const fs::path& dir) {
  std::vector<FacadeFrame> frames{RenderFacade(mesh, "facades", gsd_m, backend, dir / "plane")};
  const double looking_deg = std::fmod(frames[0].facing_deg + 180.0, 360.0);
  frames.push_back(RenderFacade(mesh, "facade:" + std::to_string(looking_deg), gsd_m, backend, dir / "elevation"));
  EXPECT_GT(frames[1].n_axis.dot(frames[0].n_axis), 1 - 1e-9);
  return frames;
}

// The corner of `image` (CV_32FC1) that cornerSubPix converges to from `seed` over a
// (2 half_window + 1)^2 window: the point where the image gradients around it meet. Pixel-corner
// coordinates in and out (OpenCV puts pixel centres on integers).
Eigen::Vector2d RefineCorner(const cv::Mat& image, const Eigen::Vector2d& seed, int half_window) {
  std::vector<cv::Point2f> corners{cv::Point2f(static_cast<float>(seed.x() - 0.5), static_cast<float>(seed.y() - 0.5))};
  cv::cornerSubPix(image, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  return Eigen::Vector2d(corners[0].x + 0.5, corners[0].y + 0.5);
}

cv::Mat Luma(const cv::Mat& bgr_or_bgra) {
  cv::Mat gray;
  cv::cvtColor(bgr_or_bgra, gray, bgr_or_bgra.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  return gray;
}

// Finds the corner near the prediction and checks it lies within kTolerancePx. Then seeds the
// search 2 px off in each direction: the detector must come back to the same point, so it is a corner (on a
// plain edge it would slide) and a prediction 2 px wrong would show as 2 px wrong, not be absorbed.
void ExpectCornerAtPrediction(const cv::Mat& feature, const Eigen::Vector2d& predicted, int half_window,
                              const std::string& what) {
  const Eigen::Vector2d found = RefineCorner(feature, predicted, half_window);
  const Eigen::Vector2d error = found - predicted;
  std::printf("%s: predicted (%.2f, %.2f) px, found (%.2f, %.2f) px, error (%+.2f, %+.2f) px\n", what.c_str(),
              predicted.x(), predicted.y(), found.x(), found.y(), error.x(), error.y());
  EXPECT_LE(std::abs(error.x()), kTolerancePx) << what << " column";
  EXPECT_LE(std::abs(error.y()), kTolerancePx) << what << " row";
  for (const Eigen::Vector2d& shift : {Eigen::Vector2d(2, 0), Eigen::Vector2d(-2, 0), Eigen::Vector2d(0, 2),
                                       Eigen::Vector2d(0, -2), Eigen::Vector2d(2, 2), Eigen::Vector2d(-2, -2)}) {
    const Eigen::Vector2d again = RefineCorner(feature, predicted + shift, half_window);
    EXPECT_LT((again - found).norm(), 0.1) << what << ": seed shifted by " << shift.transpose() << " finds "
                                           << again.transpose() << " instead of " << found.transpose();
  }
}

// Where the texture around a point lands in the image, relative to where the georeferencing puts
// it: the texture is warped into image pixels by `image_from_texel` (the affine map of one
// triangle, from its UVs and its vertices' predicted pixels), a (2 radius + 1)^2 patch around
// `predicted` is matched by normalised cross-correlation over +-search px of the image, and the
// peak is refined by a parabola in each axis. Returns found - predicted in pixels and the peak
// correlation.
Eigen::Vector2d Register(const cv::Mat& texture, const cv::Mat& image_from_texel, const cv::Mat& image,
                         const Eigen::Vector2d& predicted, int radius, int search, double* correlation) {
  // Patch pixel (i, j) shows image pixel centre (cx - radius + i, cy - radius + j), cx, cy the
  // pixel that holds the prediction; the fractional part goes into the warp.
  const int cx = static_cast<int>(std::floor(predicted.x())), cy = static_cast<int>(std::floor(predicted.y()));
  cv::Mat patch_from_texel = image_from_texel.clone();
  patch_from_texel.at<double>(0, 2) -= cx - radius;
  patch_from_texel.at<double>(1, 2) -= cy - radius;
  cv::Mat patch;
  cv::warpAffine(texture, patch, patch_from_texel, cv::Size(2 * radius + 1, 2 * radius + 1), cv::INTER_LINEAR);
  const cv::Rect window(cx - radius - search, cy - radius - search, 2 * (radius + search) + 1,
                        2 * (radius + search) + 1);
  cv::Mat score;
  cv::matchTemplate(image(window), patch, score, cv::TM_CCOEFF_NORMED);
  cv::Point peak;
  double best;
  cv::minMaxLoc(score, nullptr, &best, nullptr, &peak);
  auto parabola = [](double left, double centre, double right) {
    const double curvature = left - 2 * centre + right;
    return curvature < 0 ? 0.5 * (left - right) / curvature : 0.0;
  };
  Eigen::Vector2d offset(peak.x - search, peak.y - search);
  if (peak.x > 0 && peak.x + 1 < score.cols) {
    offset.x() += parabola(score.at<float>(peak.y, peak.x - 1), best, score.at<float>(peak.y, peak.x + 1));
  }
  if (peak.y > 0 && peak.y + 1 < score.rows) {
    offset.y() += parabola(score.at<float>(peak.y - 1, peak.x), best, score.at<float>(peak.y + 1, peak.x));
  }
  *correlation = best;
  return offset;
}

// A glass pane of the LoD3 model: untextured triangles of group "Window" facing `n_axis`, joined
// by shared corner positions (the loader may split vertices).
struct GlassPane {
  double area_m2 = 0;
  std::vector<Eigen::Vector3d> corners_m;  // distinct vertex positions, proxy frame
};

std::vector<GlassPane> GlassPanesFacing(const Mesh& mesh, const Eigen::Vector3d& n_axis) {
  const auto window_group = std::find(mesh.groups.begin(), mesh.groups.end(), "Window");
  if (window_group == mesh.groups.end()) return {};
  std::map<std::array<long, 3>, int> position_ids;  // rounded to 0.1 mm
  std::vector<Eigen::Vector3d> positions;
  std::vector<int> parent;
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::vector<std::pair<int, int>> triangle_ids;  // (triangle, one of its position ids)
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.triangle_group[t] != window_group - mesh.groups.begin()) continue;
    if (!mesh.materials[mesh.triangle_material[t]].diffuse_texture.empty()) continue;  // frames
    if (mesh.FaceNormal(t).dot(n_axis) < 0.999) continue;
    int ids[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]);
      const std::array<long, 3> key{std::lround(p.x() * 1e4), std::lround(p.y() * 1e4), std::lround(p.z() * 1e4)};
      const auto [it, added] = position_ids.emplace(key, static_cast<int>(positions.size()));
      if (added) {
        positions.push_back(p);
        parent.push_back(it->second);
      }
      ids[k] = it->second;
    }
    parent[find(ids[1])] = find(ids[0]);
    parent[find(ids[2])] = find(ids[0]);
    triangle_ids.emplace_back(t, ids[0]);
  }
  std::map<int, GlassPane> panes;
  for (const auto& [t, id] : triangle_ids) panes[find(id)].area_m2 += mesh.TriangleArea(t);
  for (size_t i = 0; i < positions.size(); ++i) {
    const auto pane = panes.find(find(static_cast<int>(i)));
    if (pane != panes.end()) pane->second.corners_m.push_back(positions[i]);
  }
  std::vector<GlassPane> result;
  for (auto& [root, pane] : panes) result.push_back(std::move(pane));
  std::stable_sort(result.begin(), result.end(),
                   [](const GlassPane& a, const GlassPane& b) { return a.area_m2 > b.area_m2; });
  return result;
}

// Whether, seen along -n_axis, some triangle lies more than 5 mm in front of `point_m` (so the
// glass there is hidden, e.g. behind a pilaster). Plain barycentric tests, no renderer.
bool Hidden(const Mesh& mesh, const Eigen::Vector3d& point_m, const Eigen::Vector3d& u_axis,
            const Eigen::Vector3d& v_axis, const Eigen::Vector3d& n_axis) {
  const Eigen::Vector2d p(u_axis.dot(point_m), v_axis.dot(point_m));
  const double depth = n_axis.dot(point_m);
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    Eigen::Vector3d c[3];
    mesh.TriangleCorners(t, &c[0], &c[1], &c[2]);
    Eigen::Vector2d q[3];
    for (int k = 0; k < 3; ++k) q[k] = Eigen::Vector2d(u_axis.dot(c[k]), v_axis.dot(c[k]));
    Eigen::Matrix2d m;
    m << q[1] - q[0], q[2] - q[0];
    if (std::abs(m.determinant()) < 1e-10) continue;  // edge-on (reveals, sills)
    const Eigen::Vector2d w = m.inverse() * (p - q[0]);
    if (w.x() < 0 || w.y() < 0 || w.x() + w.y() > 1) continue;
    const double d = n_axis.dot(c[0] + w.x() * (c[1] - c[0]) + w.y() * (c[2] - c[0]));
    if (d > depth + 0.005) return true;
  }
  return false;
}

TEST_P(WindowCorner, IngolstadtGlassPaneCornerLandsWithinOnePixel) {
  NOOK_REQUIRE_SHARED_DATA();
  const Mesh mesh = LoadMesh(testing::SharedDataDir() / "ingolstadt_lod3/4018115/4018115.obj");
  const std::vector<FacadeFrame> frames =
      RenderLargestFacade(mesh, 0.02, GetParam(), testing::MakeTempDir("window_ingolstadt"));
  const FacadeFrame& plane = frames[0];
  ASSERT_FALSE(plane.bgra.empty());
  const std::vector<GlassPane> panes = GlassPanesFacing(mesh, plane.n_axis);
  ASSERT_GT(panes.size(), 10u);
  auto plane_uv = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(plane.u_axis.dot(p - plane.origin_m), plane.v_axis.dot(p - plane.origin_m));
  };
  // The corner: panes largest first, corners top-left, top-right, bottom-right, bottom-left; the
  // first whose nearest vertex of another pane is over 0.25 m away (the detector sees one corner,
  // not a mullion's two) and whose glass is in front just inside it (along both edges and the
  // diagonal; the largest pane's top-right corner is behind a pilaster, for one).
  const std::array<Eigen::Vector2d, 4> kCornerDirections = {Eigen::Vector2d(-1, 1), Eigen::Vector2d(1, 1),
                                                            Eigen::Vector2d(1, -1), Eigen::Vector2d(-1, -1)};
  std::optional<Eigen::Vector3d> corner_m;
  Eigen::Vector2d outward;  // plane (u, v) direction from the pane's inside toward the corner
  size_t pane_index = 0;
  for (; pane_index < panes.size() && !corner_m; ++pane_index) {
    const GlassPane& pane = panes[pane_index];
    for (const Eigen::Vector2d& direction : kCornerDirections) {
      const Eigen::Vector3d& candidate = *std::max_element(
          pane.corners_m.begin(), pane.corners_m.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
            return direction.dot(plane_uv(a)) < direction.dot(plane_uv(b));
          });
      double nearest_m = 1e300;
      for (size_t other = 0; other < panes.size(); ++other) {
        if (other == pane_index) continue;
        for (const Eigen::Vector3d& p : panes[other].corners_m) {
          nearest_m = std::min(nearest_m, (plane_uv(p) - plane_uv(candidate)).norm());
        }
      }
      bool visible = nearest_m > 0.25;
      for (double s : {0.01, 0.05, 0.1}) {
        for (const Eigen::Vector2d& inward :
             {Eigen::Vector2d(s, 0.01), Eigen::Vector2d(0.01, s), Eigen::Vector2d(s, s)}) {
          const Eigen::Vector3d at = candidate - direction.x() * inward.x() * plane.u_axis -
                                     direction.y() * inward.y() * plane.v_axis;
          visible = visible && !Hidden(mesh, at, plane.u_axis, plane.v_axis, plane.n_axis);
        }
      }
      if (visible) {
        corner_m = candidate;
        outward = direction;
        break;
      }
    }
  }
  ASSERT_TRUE(corner_m.has_value());
  std::printf("Ingolstadt 4018115: pane #%zu by area of %zu (%.2f m2), corner (%+.0f, %+.0f) at plane "
              "(u, v) = (%.3f, %.3f) m, proxy (%.3f, %.3f, %.3f)\n",
              pane_index, panes.size(), panes[pane_index - 1].area_m2, outward.x(), outward.y(),
              plane_uv(*corner_m).x(), plane_uv(*corner_m).y(), corner_m->x(), corner_m->y(), corner_m->z());

  for (const FacadeFrame& frame : frames) {
    ASSERT_FALSE(frame.bgra.empty());
    const Eigen::Vector2d predicted = frame.Predict(*corner_m);
    ASSERT_TRUE(predicted.x() > 10 && predicted.y() > 10 && predicted.x() < frame.bgra.cols - 10 &&
                predicted.y() < frame.bgra.rows - 10)
        << frame.name << ": " << predicted.transpose();
    // Glass is blue (Kd 0.39 0.58 0.93), frames (wood texture) and walls are not: blue minus red
    // is +137 on glass and negative elsewhere.
    std::vector<cv::Mat> channels;
    cv::split(frame.bgra, channels);
    cv::Mat blueness;
    cv::subtract(channels[0], channels[2], blueness, cv::noArray(), CV_32F);
    const Eigen::Vector2d outward_px(outward.x(), -outward.y());  // image rows go down
    for (double step : {2.5, 5.0}) {
      const Eigen::Vector2d in = predicted - step * outward_px, out = predicted + step * outward_px;
      EXPECT_GT(blueness.at<float>(static_cast<int>(in.y()), static_cast<int>(in.x())), 100) << frame.name;
      EXPECT_LT(blueness.at<float>(static_cast<int>(out.y()), static_cast<int>(out.x())), 0) << frame.name;
    }
    ExpectCornerAtPrediction(blueness, predicted, 4, "Ingolstadt glass pane corner, " + frame.name);
  }
}

TEST_P(WindowCorner, RotterdamTextureWindowCornersLandWithinOnePixel) {
  NOOK_REQUIRE_SHARED_DATA();
  const Mesh mesh = LoadMesh(testing::SharedDataDir() /
                             "rotterdam_textured/specs_twobuildings/two-buildings-textures/twobuildings_t.obj");
  const std::vector<FacadeFrame> frames =
      RenderLargestFacade(mesh, 0.05, GetParam(), testing::MakeTempDir("window_rotterdam"));
  const FacadeFrame& plane = frames[0];
  ASSERT_FALSE(mesh.uvs.empty());
  // The facade's largest textured triangle facing the image plane.
  int best = -1;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.materials[mesh.triangle_material[t]].diffuse_texture.empty()) continue;
    if (mesh.FaceNormal(t).dot(plane.n_axis) < 0.999) continue;
    if (best < 0 || mesh.TriangleArea(t) > mesh.TriangleArea(best)) best = t;
  }
  ASSERT_GE(best, 0);
  const Material& material = mesh.materials[mesh.triangle_material[best]];
  const cv::Mat texture = Luma(cv::imread(material.diffuse_texture, cv::IMREAD_COLOR));
  ASSERT_FALSE(texture.empty()) << material.diffuse_texture;
  // Its footprint in the texture (OpenCV pixel coordinates: texel centres on integers, row 0 at
  // the top; OBJ v is up), shrunk by 6 texels so that neighbouring atlas patches stay out.
  Eigen::Vector3d vertex_m[3];
  mesh.TriangleCorners(best, &vertex_m[0], &vertex_m[1], &vertex_m[2]);
  Eigen::Vector2d texel[3];
  std::vector<cv::Point> footprint;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2f& uv = mesh.uvs[mesh.triangles[best][k]];
    texel[k] = Eigen::Vector2d(uv.x() * texture.cols - 0.5, (1.0 - uv.y()) * texture.rows - 0.5);
    footprint.emplace_back(static_cast<int>(std::lround(texel[k].x())), static_cast<int>(std::lround(texel[k].y())));
  }
  cv::Mat mask = cv::Mat::zeros(texture.size(), CV_8UC1);
  cv::fillConvexPoly(mask, footprint, cv::Scalar(255));
  cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 6);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(texture, corners, 3, 0.01, 4.0, mask, 3);
  ASSERT_EQ(corners.size(), 3u);
  Eigen::Matrix2d texel_edges;
  texel_edges << texel[1] - texel[0], texel[2] - texel[0];
  std::printf("Rotterdam: triangle %d (%.1f m2), texture %s\n", best, mesh.TriangleArea(best),
              fs::path(material.diffuse_texture).filename().c_str());

  for (const FacadeFrame& frame : frames) {
    ASSERT_FALSE(frame.bgra.empty());
    const cv::Mat image = Luma(frame.bgra);
    // The triangle's affine map texture -> image from its vertices' predicted pixels.
    cv::Point2f texel_points[3], image_points[3];
    for (int k = 0; k < 3; ++k) {
      texel_points[k] = cv::Point2f(texel[k].x(), texel[k].y());
      const Eigen::Vector2d p = frame.Predict(vertex_m[k]) - Eigen::Vector2d(0.5, 0.5);
      image_points[k] = cv::Point2f(p.x(), p.y());
    }
    const cv::Mat image_from_texel = cv::getAffineTransform(texel_points, image_points);
    for (const cv::Point2f& corner : corners) {
      const Eigen::Vector2d w = texel_edges.inverse() * (Eigen::Vector2d(corner.x, corner.y) - texel[0]);
      const Eigen::Vector3d corner_m =
          vertex_m[0] + w.x() * (vertex_m[1] - vertex_m[0]) + w.y() * (vertex_m[2] - vertex_m[0]);
      ASSERT_FALSE(Hidden(mesh, corner_m, frame.u_axis, frame.v_axis, frame.n_axis));
      const Eigen::Vector2d predicted = frame.Predict(corner_m);
      ASSERT_TRUE(predicted.x() > 20 && predicted.y() > 20 && predicted.x() < frame.bgra.cols - 20 &&
                  predicted.y() < frame.bgra.rows - 20)
          << frame.name << ": " << predicted.transpose();  // room for the patch and the search
      double correlation = 0;
      const Eigen::Vector2d error = Register(texture, image_from_texel, image, predicted, 10, 5, &correlation);
      std::printf("Rotterdam %s: texel (%.0f, %.0f), proxy (%.3f, %.3f, %.3f): predicted (%.2f, %.2f) px, error "
                  "(%+.2f, %+.2f) px, correlation %.3f\n",
                  frame.name.c_str(), corner.x, corner.y, corner_m.x(), corner_m.y(), corner_m.z(), predicted.x(),
                  predicted.y(), error.x(), error.y(), correlation);
      EXPECT_GT(correlation, 0.9) << frame.name;
      EXPECT_LE(std::abs(error.x()), kTolerancePx) << frame.name << " column";
      EXPECT_LE(std::abs(error.y()), kTolerancePx) << frame.name << " row";
      // A prediction 2 px off would be reported as 2 px off (the test can fail).
      for (const Eigen::Vector2d& shift : {Eigen::Vector2d(2, 0), Eigen::Vector2d(0, -2)}) {
        cv::Mat shifted = image_from_texel.clone();
        shifted.at<double>(0, 2) += shift.x();
        shifted.at<double>(1, 2) += shift.y();
        const Eigen::Vector2d wrong = Register(texture, shifted, image, predicted + shift, 10, 5, &correlation);
        EXPECT_LT((wrong - (error - shift)).norm(), 0.25) << frame.name << " shift " << shift.transpose();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, WindowCorner, ::testing::Values(RenderBackend::kOsmesa, RenderBackend::kEgl),
                         [](const auto& info) { return std::string(RenderBackendName(info.param)); });

}  // namespace
}  // namespace nook
