#include "renderer/overview.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/pose.h"

namespace nook {
namespace fs = std::filesystem;

namespace {
void WriteJpeg(const fs::path& out, const cv::Mat& bgr) {
  WriteFileAtomically(out, [&](const fs::path& temporary) {
    if (!cv::imwrite(temporary.string() + ".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, 90})) {
      throw Error("cannot write " + out.string());
    }
    fs::rename(temporary.string() + ".jpg", temporary);
  });
}
}  // namespace

int WriteContactSheet(const std::vector<fs::path>& images, const fs::path& out, int thumb_width_px, int columns) {
  std::vector<cv::Mat> thumbnails;
  std::vector<std::string> captions;
  int thumb_height = 0;
  // Every k-th image of a large set, evenly spread: a district's 10,000 photos would make a sheet
  // past JPEG's 65,535 px and hold gigabytes of thumbnails.
  const size_t step = (images.size() + kMaxContactSheetThumbnails - 1) / kMaxContactSheetThumbnails;
  for (size_t k = 0; k < images.size(); k += std::max<size_t>(1, step)) {
    const fs::path& path = images[k];
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_REDUCED_COLOR_4);
    if (image.empty()) continue;
    cv::Mat thumbnail;
    const double scale = static_cast<double>(thumb_width_px) / image.cols;
    cv::resize(image, thumbnail, cv::Size(thumb_width_px, std::max(1, static_cast<int>(image.rows * scale))), 0, 0,
               cv::INTER_AREA);
    thumb_height = std::max(thumb_height, thumbnail.rows);
    thumbnails.push_back(thumbnail);
    captions.push_back(path.stem().string());
  }
  if (thumbnails.empty()) return 0;
  const int caption_px = 16, gap = 4;
  columns = std::min<int>(columns, static_cast<int>(thumbnails.size()));
  const int rows = (static_cast<int>(thumbnails.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * (thumb_height + caption_px + gap) + gap, columns * (thumb_width_px + gap) + gap, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (size_t i = 0; i < thumbnails.size(); ++i) {
    const int x = gap + static_cast<int>(i % columns) * (thumb_width_px + gap);
    const int y = gap + static_cast<int>(i / columns) * (thumb_height + caption_px + gap);
    thumbnails[i].copyTo(sheet(cv::Rect(x, y, thumbnails[i].cols, thumbnails[i].rows)));
    cv::putText(sheet, captions[i], cv::Point(x + 2, y + thumb_height + 12), cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  WriteJpeg(out, sheet);
  return static_cast<int>(thumbnails.size());
}

void WriteOverview(const Renderer& renderer, const Mesh& mesh, const Plan& plan, const fs::path& out, int width_px,
                   int height_px) {
  // Framed on the plan (its viewpoints, what they aim at and the path), the rest of the model in
  // view only as context: on a city model the plan is otherwise a dot.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Viewpoint* v : plan.Viewpoints()) {
    for (const Eigen::Vector3d& p : {v->position_m, v->target_m}) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  for (const Waypoint& w : plan.path) {
    lo = lo.cwiseMin(w.position_m);
    hi = hi.cwiseMax(w.position_m);
  }
  if (!lo.allFinite()) MeshBounds(mesh, &lo, &hi);
  const Eigen::Vector3d centre = (lo + hi) / 2;
  const double radius = std::max(1.0, (hi - lo).norm() / 2);
  Camera camera = Camera::FromSensor("overview", 36.0, 36.0 * height_px / width_px, 28.0, width_px, height_px);
  // From the south-south-west, 40 degrees down, far enough for the bounding sphere to fit.
  const double heading = 20.0, pitch = -40.0;
  const double half_fov = std::atan(0.5 * camera.sensor_height_mm / camera.focal_length_mm);
  const double distance = radius / std::sin(half_fov) * 1.05;
  const Eigen::Vector3d eye = centre - distance * ViewDirection(heading, pitch);
  const Eigen::Isometry3d world_from_camera = WorldFromCamera({eye, heading, pitch});
  const RenderedImage image = renderer.Render(camera, world_from_camera);
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.color.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);

  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  auto to_pixel = [&](const Eigen::Vector3d& p, cv::Point2d* pixel) {
    const Eigen::Vector3d in_camera = camera_from_world * p;
    if (in_camera.z() <= 0.1) return false;
    const Eigen::Vector2d uv = camera.Project(in_camera);
    *pixel = cv::Point2d(uv.x() - 0.5, uv.y() - 0.5);  // OpenCV drawing: pixel centres at integers
    return true;
  };
  auto line = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& colour, int thickness) {
    cv::Point2d pa, pb;
    if (to_pixel(a, &pa) && to_pixel(b, &pb)) cv::line(bgr, pa, pb, colour, thickness, cv::LINE_AA);
  };
  // The path as flown, or the strips in plan order when the plan has no path yet.
  if (!plan.path.empty()) {
    for (size_t i = 1; i < plan.path.size(); ++i) {
      const bool in_strip = !plan.path[i].strip.empty() && plan.path[i].strip == plan.path[i - 1].strip;
      line(plan.path[i - 1].position_m, plan.path[i].position_m,
           in_strip ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 160, 60), in_strip ? 2 : 1);
    }
  } else {
    for (const Strip& strip : plan.strips) {
      for (size_t i = 1; i < strip.viewpoints.size(); ++i) {
        line(strip.viewpoints[i - 1].position_m, strip.viewpoints[i].position_m, cv::Scalar(0, 200, 255), 2);
      }
    }
  }
  // Frusta: the camera centre joined to the image corners at a depth of a fifth of the stand-off.
  const double depth = std::max(0.3, 0.2 * plan.stand_off_m);
  const Camera& photo = plan.camera;
  const Eigen::Vector2d corners[4] = {{0, 0}, {static_cast<double>(photo.width_px), 0},
                                      {static_cast<double>(photo.width_px), static_cast<double>(photo.height_px)},
                                      {0, static_cast<double>(photo.height_px)}};
  for (const Viewpoint* v : plan.Viewpoints()) {
    const Eigen::Isometry3d view = WorldFromCamera(v->Pose());
    Eigen::Vector3d world_corners[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d ray = photo.PixelRay(corners[k]);
      world_corners[k] = view * (ray / ray.z() * depth);
    }
    for (int k = 0; k < 4; ++k) {
      line(v->position_m, world_corners[k], cv::Scalar(60, 60, 230), 1);
      line(world_corners[k], world_corners[(k + 1) % 4], cv::Scalar(60, 60, 230), 1);
    }
  }
  WriteJpeg(out, bgr);
}

}  // namespace nook
