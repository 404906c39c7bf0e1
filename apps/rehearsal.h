// `nook rehearse`: does a photogrammetry tool reconstruct the planned photos where they were taken?
// (issue #19)
//
// The rehearsal renders a selection of a plan's photos (or reuses a `nook render` folder) and runs
// Debian's CPU COLMAP on them, as a survey team would on real photos:
//   1. feature_extractor with the rendered set's known intrinsics (one camera, its COLMAP model);
//   2. spatial_matcher on the photos' positions (each photo with its nearest neighbours), the
//      EXIF GPS positions with the planned height, written as COLMAP's location priors: COLMAP
//      3.8 ignores EXIF GPS without an altitude, which nook render omits without a vertical datum;
//   3. mapper with the intrinsics held fixed (poses from the images alone);
//   4. a similarity fit (Umeyama 1991, Eigen::umeyama, every registered photo, none dropped) from
//      the largest model's camera centres to the planned ones: the centre error after the fit, as
//      a share of the mean camera distance, says whether the reconstruction holds or folds;
//   5. point_triangulator from the known (planned) poses: the sparse points the photos support in
//      the proxy frame, each assigned to its nearest proxy triangle and summed per object
//      (mesh group), beside the views nook predicts for those triangles.
// Frames: plan.json's proxy frame throughout; COLMAP's images.txt holds camera_from_world.
// Outputs in out_dir: plan.json (the selection), render/ (unless reused), colmap/ (database,
// sparse/N, known/, triangulated/, one log per step) and rehearsal.json (written atomically).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nook::cli {

struct RehearsalOptions {
  std::filesystem::path plan;               // plan.json of nook plan or nook baseline
  std::filesystem::path out_dir;
  std::filesystem::path render_dir;         // a `nook render` folder of this plan to reuse; empty: render
  std::vector<std::string> strips;          // strip ids to keep; empty: every strip
  int max_images = 0;                       // > 0: keep 1 in k photos of each strip, k the least that fits
  int width_px = 1600;                      // render width (height keeps the aspect)
  int threads = 1;                          // COLMAP threads
  int max_features = 4096;                  // SIFT features per image
  int neighbours = 8;                       // spatial matching: photos per photo ...
  double max_pair_distance_m = 30.0;        // ... within this distance
  std::string colmap = "colmap";            // executable, looked up on PATH when it has no slash
  double max_point_distance_m = 0.05;       // a sparse point this close to the proxy lies on it
  // Goals (rehearsal.json's "passed"): registered share and mean centre error over the distance.
  double min_registered_share = 0.95;
  double max_centre_error_share = 0.01;

  // Throws nook::InputError naming the option (--max-images, --width, --threads).
  void Check() const;
};

struct SparseModelStats {
  int images = 0;
  int points = 0;
  double mean_reprojection_error_px = 0;
  double mean_track_length = 0;
};

struct RehearsalResult {
  int images = 0;                   // photos rehearsed
  int thinning = 1;                 // 1 in `thinning` photos of each strip kept
  int models = 0;                   // models the mapper made
  int registered = 0;               // photos in the largest
  double registered_share = 0;
  double scale = 0;                 // similarity scale, model to metres
  double centre_error_mean_m = 0, centre_error_max_m = 0;
  double mean_distance_m = 0;       // the photos' mean planned camera distance
  double centre_error_mean_share = 0, centre_error_max_share = 0;  // of mean_distance_m
  SparseModelStats mapped;          // the largest mapper model
  SparseModelStats known_poses;     // point_triangulator from the planned poses
  nlohmann::ordered_json per_object = nlohmann::ordered_json::array();
  bool passed = false;
  double seconds = 0;
  nlohmann::ordered_json ToJson() const;
};

// Runs the rehearsal; throws nook::InputError for bad options or plans, nook::Error when colmap
// is missing ("install it: apt-get install colmap") or a step fails (naming its log).
RehearsalResult RunRehearsalStage(const RehearsalOptions& options);

}  // namespace nook::cli
