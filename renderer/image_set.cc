#include "renderer/image_set.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/progress.h"
#include "renderer/colmap_writer.h"
#include "renderer/overview.h"
#include "renderer/photo_metadata.h"

namespace nook {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

void ImageSetOptions::Validate() const {
  if (out_dir.empty()) throw InputError("--out: an output directory is required");
  if (scale < 0 || scale > 4) throw InputError("--scale " + std::to_string(scale) + ": must be in (0, 4]");
  if (width_px < 0) throw InputError("--width: must be positive");
  if (scale > 0 && width_px > 0) throw InputError("--scale and --width: give one of them");
  if (format != "jpg" && format != "png") throw InputError("--format " + format + ": must be jpg or png");
  if (jpeg_quality < 1 || jpeg_quality > 100) throw InputError("--jpeg-quality: must be in [1, 100]");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    throw InputError("--shard " + std::to_string(shard_index) + "/" + std::to_string(shard_count) +
                     ": needs 0 <= K < N");
  }
  if (!color && !depth && !normal && !triangle_id) throw InputError("--outputs: nothing to render");
}

Camera ImageSetCamera(const Camera& camera, const ImageSetOptions& options) {
  double scale = options.scale;
  if (scale == 0 && options.width_px > 0) scale = static_cast<double>(options.width_px) / camera.width_px;
  if (scale == 0) return camera;
  const int width = std::max(1, static_cast<int>(std::lround(camera.width_px * scale)));
  const int height = std::max(1, static_cast<int>(std::lround(camera.height_px * scale)));
  return camera.Scaled(width, height);
}

namespace {

struct SelectedImage {
  const Strip* strip;
  const Viewpoint* viewpoint;
  std::string stem;
};

void WriteImageFile(const fs::path& path, const cv::Mat& image, const std::vector<int>& parameters) {
  WriteFileAtomically(path, [&](const fs::path& temporary) {
    // OpenCV picks the encoder from the extension: write to "<tmp>.<ext>", then move onto the temp.
    const fs::path with_extension = temporary.string() + path.extension().string();
    if (!cv::imwrite(with_extension.string(), image, parameters)) throw Error("cannot write " + path.string());
    fs::rename(with_extension, temporary);
  });
}

// Height of the take-off point each photo is flown from (a sortie starts at its take-off site,
// plan.path's first waypoint of the sortie), for DJI's RelativeAltitude. Viewpoints the path
// does not fly fall back to the first take-off, or to the mesh's lowest point without a path.
class TakeoffHeights {
 public:
  TakeoffHeights(const Plan& plan, const Mesh& mesh) {
    if (plan.path.empty()) {
      Eigen::Vector3d lo, hi;
      MeshBounds(mesh, &lo, &hi);
      fallback_ = lo.z();
      return;
    }
    fallback_ = plan.path.front().position_m.z();
    double site_z = fallback_;
    std::vector<int> firsts;
    if (plan.stats.contains("sorties")) {
      for (const auto& sortie : plan.stats["sorties"]) firsts.push_back(sortie.value("first_waypoint", 0));
    }
    for (size_t i = 0; i < plan.path.size(); ++i) {
      if (std::find(firsts.begin(), firsts.end(), static_cast<int>(i)) != firsts.end()) site_z = plan.path[i].position_m.z();
      if (plan.path[i].photo) by_viewpoint_.emplace(plan.path[i].viewpoint, site_z);
    }
  }
  double Of(const std::string& viewpoint) const {
    const auto it = by_viewpoint_.find(viewpoint);
    return it == by_viewpoint_.end() ? fallback_ : it->second;
  }

 private:
  std::map<std::string, double> by_viewpoint_;
  double fallback_ = 0.0;
};

ordered_json Matrix4(const Eigen::Isometry3d& transform) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back(ordered_json::array({transform(r, 0), transform(r, 1), transform(r, 2), transform(r, 3)}));
  }
  return rows;
}

}  // namespace

ImageSetSummary RenderImageSet(const Plan& plan, const ImageSetOptions& options) {
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  const Camera camera = ImageSetCamera(plan.camera, options);
  const fs::path images_dir = options.out_dir / "images";

  std::vector<SelectedImage> all;
  for (const Strip& strip : plan.strips) {
    if (!options.strip.empty() && strip.id != options.strip) continue;
    for (const Viewpoint& viewpoint : strip.viewpoints) all.push_back({&strip, &viewpoint, viewpoint.id});
  }
  if (!options.strip.empty() && all.empty()) throw InputError("--strip " + options.strip + ": no such strip in the plan");

  const Mesh mesh = LoadMesh(plan.proxy.path, plan.proxy.LoadOptions());
  std::unique_ptr<Georeference> georeference;
  if (!plan.proxy.crs.empty()) georeference = std::make_unique<Georeference>(plan.proxy.crs, plan.proxy.offset_m);
  const TakeoffHeights takeoff_heights(plan, mesh);

  CreateDirectories(images_dir);
  if (options.depth) CreateDirectories(options.out_dir / "depth");
  if (options.normal) CreateDirectories(options.out_dir / "normal");
  if (options.triangle_id) CreateDirectories(options.out_dir / "id");

  // The model files describe every selected image, whichever shard renders it, so every shard
  // writes the same bytes and any one of them is complete.
  std::vector<ColmapImage> colmap_images;
  ordered_json images_json = ordered_json::array();
  for (const SelectedImage& selected : all) {
    const Eigen::Isometry3d world_from_camera = WorldFromCamera(selected.viewpoint->Pose());
    const std::string name = selected.stem + "." + options.format;
    colmap_images.push_back({name, world_from_camera});
    ordered_json entry{{"name", name}, {"viewpoint", selected.viewpoint->id}, {"strip", selected.strip->id},
                       {"position_m", {selected.viewpoint->position_m.x(), selected.viewpoint->position_m.y(),
                                       selected.viewpoint->position_m.z()}},
                       {"heading_deg", selected.viewpoint->heading_deg},
                       {"pitch_deg", selected.viewpoint->pitch_deg},
                       {"world_from_camera", Matrix4(world_from_camera)}};
    if (georeference) {
      const GeodeticPoint p = georeference->ToWgs84(selected.viewpoint->position_m);
      entry["latitude_deg"] = p.latitude_deg;
      entry["longitude_deg"] = p.longitude_deg;
      // Only where the CRS gives absolute heights (a compound or 3D CRS); never a guess.
      if (std::isfinite(p.ellipsoidal_height_m)) entry["ellipsoidal_height_m"] = p.ellipsoidal_height_m;
    }
    images_json.push_back(std::move(entry));
  }
  WriteColmapModel(options.out_dir / "colmap", camera, colmap_images);
  ordered_json cameras_json{
      {"schema", "nook.cameras"}, {"version", 1}, {"frame", "proxy (local ENU, metres); camera axes OpenCV"},
      {"crs", plan.proxy.crs}, {"offset_m", {plan.proxy.offset_m.x(), plan.proxy.offset_m.y(), plan.proxy.offset_m.z()}},
      {"camera", {{"model", ColmapCameraParameters(camera)}, {"width_px", camera.width_px},
                  {"height_px", camera.height_px}, {"fx_px", camera.FxPx()}, {"fy_px", camera.FyPx()},
                  {"cx_px", camera.cx_px}, {"cy_px", camera.cy_px},
                  {"distortion", {camera.distortion.k1, camera.distortion.k2, camera.distortion.p1,
                                  camera.distortion.p2, camera.distortion.k3}}}},
      {"images", images_json}};
  WriteFileAtomically(options.out_dir / "cameras.json", cameras_json.dump(1) + "\n");

  ImageSetSummary summary;
  summary.width_px = camera.width_px;
  summary.height_px = camera.height_px;
  std::vector<size_t> mine;
  for (size_t i = 0; i < all.size(); ++i) {
    if (static_cast<int>(i % options.shard_count) == options.shard_index) mine.push_back(i);
  }
  summary.selected = static_cast<int>(mine.size());

  auto outputs_of = [&](const std::string& stem) {
    std::vector<fs::path> paths;
    if (options.color) paths.push_back(images_dir / (stem + "." + options.format));
    if (options.depth) paths.push_back(options.out_dir / "depth" / (stem + ".tiff"));
    if (options.normal) paths.push_back(options.out_dir / "normal" / (stem + ".tiff"));
    if (options.triangle_id) paths.push_back(options.out_dir / "id" / (stem + ".tiff"));
    return paths;
  };
  std::unique_ptr<Renderer> renderer;
  RenderedImage image;  // reused: every photo has the same size, so its buffers are allocated once
  ProgressReporter progress("images rendered", static_cast<int64_t>(mine.size()));
  for (size_t index : mine) {
    const SelectedImage& selected = all[index];
    const auto paths = outputs_of(selected.stem);
    if (std::all_of(paths.begin(), paths.end(), [](const fs::path& p) { return fs::exists(p); })) {
      ++summary.skipped;
      progress.Advance();
      continue;
    }
    if (!renderer) renderer = std::make_unique<Renderer>(mesh, options.render);
    RenderRequest request{options.color, options.depth, options.triangle_id, options.normal};
    renderer->Render(camera, WorldFromCamera(selected.viewpoint->Pose()), request, &image);
    const int w = image.width, h = image.height;
    if (options.color) {
      cv::Mat rgb(h, w, CV_8UC3, const_cast<uint8_t*>(image.color.data())), bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      const fs::path path = images_dir / (selected.stem + "." + options.format);
      if (options.format == "jpg") {
        WriteFileAtomically(path, [&](const fs::path& temporary) {
          const fs::path with_extension = temporary.string() + ".jpg";
          if (!cv::imwrite(with_extension.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality})) {
            throw Error("cannot write " + path.string());
          }
          PhotoMetadata metadata;
          metadata.camera = camera;
          metadata.gimbal_pitch_deg = selected.viewpoint->pitch_deg;
          double yaw = selected.viewpoint->heading_deg;
          if (yaw > 180) yaw -= 360;
          metadata.gimbal_yaw_deg = metadata.flight_yaw_deg = yaw;
          metadata.relative_altitude_m = selected.viewpoint->position_m.z() - takeoff_heights.Of(selected.viewpoint->id);
          if (georeference) {
            metadata.position = georeference->ToWgs84(selected.viewpoint->position_m);
            // EXIF altitude only where the CRS gives absolute (EGM96) heights.
            if (georeference->HasHeight(AbsoluteHeight::kEgm96)) {
              metadata.altitude_amsl_m = georeference->Egm96Height(selected.viewpoint->position_m);
            }
          }
          WritePhotoMetadata(with_extension, metadata);
          fs::rename(with_extension, temporary);
        });
      } else {
        WriteImageFile(path, bgr, {});
      }
    }
    if (options.depth) {
      WriteImageFile(options.out_dir / "depth" / (selected.stem + ".tiff"),
                     cv::Mat(h, w, CV_32FC1, const_cast<float*>(image.depth.data())), {});
    }
    if (options.normal) {
      WriteImageFile(options.out_dir / "normal" / (selected.stem + ".tiff"),
                     cv::Mat(h, w, CV_32FC3, const_cast<float*>(image.normal.data())), {});
    }
    if (options.triangle_id) {
      WriteImageFile(options.out_dir / "id" / (selected.stem + ".tiff"),
                     cv::Mat(h, w, CV_32SC1, const_cast<uint32_t*>(image.triangle_id.data())), {});
    }
    ++summary.rendered;
    progress.Advance();
  }
  progress.Finish();
  if (!renderer && (options.overview || options.contact_sheet)) {
    renderer = std::make_unique<Renderer>(mesh, options.render);
  }
  if (renderer) summary.backend = renderer->Description();
  if (options.contact_sheet && options.color) {
    std::vector<fs::path> existing;
    for (const SelectedImage& selected : all) {
      const fs::path path = images_dir / (selected.stem + "." + options.format);
      if (fs::exists(path)) existing.push_back(path);
    }
    WriteContactSheet(existing, options.out_dir / "contact_sheet.jpg");
  }
  if (options.overview && renderer) WriteOverview(*renderer, mesh, plan, options.out_dir / "overview.jpg");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace nook
