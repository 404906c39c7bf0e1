#include "apps/rehearsal.h"

#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <sqlite3.h>
#include <fstream>
#include <map>
#include <sstream>

#include "apps/stages.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "evaluation/evaluate.h"

namespace nook::cli {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

void RehearsalOptions::Check() const {
  if (max_images < 0) throw InputError("--max-images must be >= 0 (0: every selected photo)");
  if (width_px < 64 || width_px > 20000) throw InputError("--width must be in [64, 20000] px");
  if (threads < 1 || threads > 256) throw InputError("--threads must be in [1, 256]");
  if (max_features < 100) throw InputError("rehearsal: max_features must be >= 100");
  if (neighbours < 1 || !(max_pair_distance_m > 0)) throw InputError("rehearsal: spatial matching needs neighbours >= 1 and a distance > 0");
}

namespace {

// --- the photos -----------------------------------------------------------------------------

// The plan reduced to the rehearsed photos: the chosen strips, 1 in `thinning` photos of each.
Plan SelectPhotos(const Plan& plan, const RehearsalOptions& options, int* thinning) {
  Plan selection = plan;
  selection.strips.clear();
  selection.path.clear();  // the flight path refers to photos that may be gone
  for (const std::string& id : options.strips) {
    if (std::none_of(plan.strips.begin(), plan.strips.end(), [&](const Strip& s) { return s.id == id; })) {
      throw InputError("--strips: " + id + " is not a strip of " + options.plan.string());
    }
  }
  for (const Strip& strip : plan.strips) {
    const bool chosen = options.strips.empty() ||
                        std::find(options.strips.begin(), options.strips.end(), strip.id) != options.strips.end();
    if (chosen && !strip.viewpoints.empty()) selection.strips.push_back(strip);
  }
  int count = 0;
  for (const Strip& strip : selection.strips) count += static_cast<int>(strip.viewpoints.size());
  if (count < 3) throw InputError(options.plan.string() + ": " + std::to_string(count) + " photos selected, the rehearsal needs at least 3");
  *thinning = 1;
  auto kept = [&](int k) {
    int n = 0;
    for (const Strip& strip : selection.strips) n += (static_cast<int>(strip.viewpoints.size()) + k - 1) / k;
    return n;
  };
  if (options.max_images > 0) {
    while (kept(*thinning) > options.max_images && *thinning < count) ++*thinning;
    if (kept(*thinning) > options.max_images) {
      throw InputError("--max-images " + std::to_string(options.max_images) + ": the " +
                       std::to_string(selection.strips.size()) + " strips keep at least one photo each");
    }
  }
  for (Strip& strip : selection.strips) {
    std::vector<Viewpoint> kept_viewpoints;
    for (size_t i = 0; i < strip.viewpoints.size(); i += *thinning) kept_viewpoints.push_back(strip.viewpoints[i]);
    strip.viewpoints = std::move(kept_viewpoints);
  }
  return selection;
}

// --- running COLMAP -------------------------------------------------------------------------

// The executable's path: `name` itself when it holds a slash, else the first match on PATH.
std::string FindExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

// Runs `program args...` with stdout and stderr into `log`; throws nook::Error naming the step
// and the log when it does not exit 0.
void RunStep(const std::string& step, const std::string& program, const std::vector<std::string>& args,
             const fs::path& log) {
  NOOK_LOG(kInfo) << "rehearse: colmap " << step << " (log: " << log.string() << ")";
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> argv_text = {program};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& arg : argv_text) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child < 0) throw Error("rehearse: cannot start colmap " + step);
  if (child == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(program.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) throw Error("rehearse: lost colmap " + step);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error("rehearse: colmap " + step + " failed (" +
                (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : std::string("killed")) +
                "); see " + log.string());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  NOOK_LOG(kInfo) << "rehearse: colmap " << step << " took " << std::lround(seconds) << " s";
}

// --- COLMAP text models ---------------------------------------------------------------------

struct ColmapCamera {
  std::string model;  // PINHOLE, OPENCV, FULL_OPENCV
  std::string params; // comma-separated, as feature_extractor takes them
  std::string line;   // the cameras.txt data line
};

// The first camera of a cameras.txt (nook render writes exactly one).
ColmapCamera ReadColmapCamera(const fs::path& path) {
  std::istringstream text(ReadFile(path));
  std::string line;
  while (std::getline(text, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string id, width, height, value;
    ColmapCamera camera;
    camera.line = line;
    fields >> id >> camera.model >> width >> height;
    while (fields >> value) camera.params += (camera.params.empty() ? "" : ",") + value;
    if (camera.model.empty() || camera.params.empty()) throw InputError(path.string() + ": camera line without parameters");
    return camera;
  }
  throw InputError(path.string() + ": no camera");
}

struct ModelImage {
  int id = 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // C = -R^T t
};
struct ModelPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double error_px = 0;
  int track_length = 0;
};
struct TextModel {
  std::map<std::string, ModelImage> images;  // by name
  std::vector<ModelPoint> points;
};

TextModel ReadTextModel(const fs::path& dir) {
  TextModel model;
  std::istringstream images(ReadFile(dir / "images.txt"));
  std::string line;
  bool pose_line = true;
  while (std::getline(images, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (!pose_line) {  // the POINTS2D line after each pose line
      pose_line = true;
      continue;
    }
    pose_line = false;
    std::istringstream fields(line);
    ModelImage image;
    double qw, qx, qy, qz, tx, ty, tz;
    int camera_id;
    std::string name;
    if (!(fields >> image.id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> camera_id >> name)) {
      throw InputError((dir / "images.txt").string() + ": unreadable image line \"" + line + "\"");
    }
    const Eigen::Matrix3d rotation = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
    image.centre = -rotation.transpose() * Eigen::Vector3d(tx, ty, tz);
    model.images[name] = image;
  }
  std::istringstream points(ReadFile(dir / "points3D.txt"));
  while (std::getline(points, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    long long id;
    int r, g, b;
    ModelPoint point;
    if (!(fields >> id >> point.position.x() >> point.position.y() >> point.position.z() >> r >> g >> b >>
          point.error_px)) {
      throw InputError((dir / "points3D.txt").string() + ": unreadable point line");
    }
    long long image_id, point2d;
    while (fields >> image_id >> point2d) ++point.track_length;
    model.points.push_back(point);
  }
  return model;
}

SparseModelStats Stats(const TextModel& model) {
  SparseModelStats stats;
  stats.images = static_cast<int>(model.images.size());
  stats.points = static_cast<int>(model.points.size());
  for (const ModelPoint& point : model.points) {
    stats.mean_reprojection_error_px += point.error_px;
    stats.mean_track_length += point.track_length;
  }
  if (stats.points > 0) {
    stats.mean_reprojection_error_px /= stats.points;
    stats.mean_track_length /= stats.points;
  }
  return stats;
}

// Binary model in `dir` -> text, in place.
void ToText(const std::string& colmap, const fs::path& dir, const fs::path& log) {
  RunStep("model_converter", colmap,
          {"model_converter", "--input_path", dir.string(), "--output_path", dir.string(), "--output_type", "TXT"},
          log);
}

// --- the rehearsal's parts ------------------------------------------------------------------

// Similarity fit of the model's centres to the planned ones; fills the centre-error figures.
void FitCentres(const TextModel& model, const std::map<std::string, Eigen::Vector3d>& truth, RehearsalResult* result) {
  std::vector<std::string> names;
  for (const auto& [name, image] : model.images) {
    if (truth.count(name)) names.push_back(name);
  }
  result->registered = static_cast<int>(names.size());
  result->registered_share = static_cast<double>(names.size()) / result->images;
  if (names.size() < 3) return;
  Eigen::Matrix3Xd from(3, names.size()), to(3, names.size());
  // Relative to the first true centre: UTM-sized coordinates would cost the fit its precision.
  const Eigen::Vector3d origin = truth.at(names[0]);
  for (size_t i = 0; i < names.size(); ++i) {
    from.col(i) = model.images.at(names[i]).centre;
    to.col(i) = truth.at(names[i]) - origin;
  }
  const Eigen::Matrix4d similarity = Eigen::umeyama(from, to, true);
  result->scale = similarity.block<3, 1>(0, 0).norm();
  double sum = 0, worst = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    const Eigen::Vector3d fitted = similarity.block<3, 3>(0, 0) * from.col(i) + similarity.block<3, 1>(0, 3);
    const double error = (fitted - to.col(i)).norm();
    sum += error;
    worst = std::max(worst, error);
  }
  result->centre_error_mean_m = sum / names.size();
  result->centre_error_max_m = worst;
  result->centre_error_mean_share = result->centre_error_mean_m / result->mean_distance_m;
  result->centre_error_max_share = result->centre_error_max_m / result->mean_distance_m;
}

// Image name -> id in COLMAP's database (its images table). Extraction threads number the photos
// in no fixed order, so the planned-pose model must take them from there.
std::map<std::string, int> DatabaseImageIds(const fs::path& database) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw Error("rehearse: cannot open COLMAP's database " + database.string());
  }
  std::map<std::string, int> ids;
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT image_id, name FROM images", -1, &statement, nullptr) == SQLITE_OK) {
    while (sqlite3_step(statement) == SQLITE_ROW) {
      const unsigned char* name = sqlite3_column_text(statement, 1);
      if (name) ids[reinterpret_cast<const char*>(name)] = sqlite3_column_int(statement, 0);
    }
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  if (ids.empty()) throw Error("rehearse: no images in COLMAP's database " + database.string());
  return ids;
}

// Writes the photos' positions (proxy frame, metres) as the database's location priors, which
// spatial_matcher pairs neighbours by. COLMAP 3.8 takes EXIF GPS only with an altitude, and nook
// render writes none where the CRS has no vertical datum (renderer/photo_metadata.h): the priors
// would be NaN and the pairs arbitrary.
void SetPositionPriors(const fs::path& database, const std::map<std::string, Eigen::Vector3d>& positions) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(database.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw Error("rehearse: cannot open COLMAP's database " + database.string());
  }
  sqlite3_stmt* statement = nullptr;
  bool ok = sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr) == SQLITE_OK &&
            sqlite3_prepare_v2(db, "UPDATE images SET prior_tx = ?1, prior_ty = ?2, prior_tz = ?3 WHERE name = ?4", -1,
                               &statement, nullptr) == SQLITE_OK;
  for (auto it = positions.begin(); ok && it != positions.end(); ++it) {
    for (int k = 0; k < 3; ++k) sqlite3_bind_double(statement, k + 1, it->second[k]);
    sqlite3_bind_text(statement, 4, it->first.c_str(), -1, SQLITE_TRANSIENT);
    ok = sqlite3_step(statement) == SQLITE_DONE && sqlite3_changes(db) == 1;
    sqlite3_reset(statement);
  }
  sqlite3_finalize(statement);
  ok = ok && sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  if (!ok) throw Error("rehearse: cannot write the photos' positions into " + database.string());
}

// The planned poses as a COLMAP text model with the database's image ids.
void WriteKnownPoses(const fs::path& dir, const fs::path& render_model, const std::map<std::string, int>& database_id) {
  CreateDirectories(dir);
  std::istringstream images(ReadFile(render_model / "images.txt"));
  std::string out = "# planned poses of the rehearsed photos (nook rehearse)\n", line;
  bool pose_line = true;
  while (std::getline(images, line)) {
    if (!line.empty() && line[0] == '#') continue;
    if (!pose_line) {
      pose_line = true;
      continue;
    }
    pose_line = false;
    std::istringstream fields(line);
    std::string id, name, q[7], camera;
    fields >> id >> q[0] >> q[1] >> q[2] >> q[3] >> q[4] >> q[5] >> q[6] >> camera >> name;
    const auto id_of = database_id.find(name);
    if (id_of == database_id.end()) continue;
    out += std::to_string(id_of->second);
    for (const std::string& value : q) out += " " + value;
    out += " 1 " + name + "\n\n";
  }
  WriteFileAtomically(dir / "images.txt", out);
  WriteFileAtomically(dir / "cameras.txt", ReadFile(render_model / "cameras.txt"));
  WriteFileAtomically(dir / "points3D.txt", "");
}

// Sparse points per proxy triangle against the views nook predicts for it, summed per mesh group.
ordered_json CompareCoverage(const Plan& selection, const TextModel& triangulated, const RehearsalOptions& options,
                             const fs::path& out_dir) {
  const Mesh mesh = LoadMesh(selection.proxy.path, selection.proxy.LoadOptions());
  const RayCaster caster(mesh);
  std::vector<int> points(mesh.NumTriangles(), 0);
  for (const ModelPoint& point : triangulated.points) {
    const NearestSurface nearest = caster.Nearest(point.position, options.max_point_distance_m);
    if (nearest.found && nearest.triangle >= 0) ++points[nearest.triangle];
  }
  const Mission mission = MissionOfPlan(selection);
  evaluation::EvaluateOptions evaluate = evaluation::OptionsForMission(mission);
  evaluate.show_progress = false;
  const evaluation::Evaluation predicted = evaluation::EvaluatePlan(selection, mesh, mission.objects, evaluate);
  evaluation::WriteEvaluation(selection, mesh, predicted, out_dir / "coverage");

  struct Group {
    double area = 0, predicted = 0, reconstructed = 0, both = 0;
    int points = 0;
  };
  std::vector<Group> groups(mesh.groups.size());
  std::string csv = "triangle,group,area_m2,predicted_views,predicted_covered,sparse_points\n";
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const double area = predicted.areas_m2[t];
    const bool seen_twice = predicted.triangles[t].views >= 2;  // what two-view triangulation needs
    const bool has_points = points[t] > 0;
    Group& group = groups[mesh.triangle_group[t]];
    group.area += area;
    group.points += points[t];
    if (seen_twice) group.predicted += area;
    if (has_points) group.reconstructed += area;
    if (seen_twice && has_points) group.both += area;
    csv += std::to_string(t) + "," + mesh.groups[mesh.triangle_group[t]] + "," + std::to_string(area) + "," +
           std::to_string(predicted.triangles[t].views) + "," + (predicted.triangles[t].covered() ? "1" : "0") + "," +
           std::to_string(points[t]) + "\n";
  }
  WriteFileAtomically(out_dir / "triangles.csv", csv);
  ordered_json per_object = ordered_json::array();
  for (size_t g = 0; g < groups.size(); ++g) {
    const Group& group = groups[g];
    if (group.predicted == 0 && group.reconstructed == 0) continue;
    const double either = group.predicted + group.reconstructed - group.both;
    per_object.push_back({{"group", mesh.groups[g]},
                          {"area_m2", group.area},
                          {"predicted_area_m2", group.predicted},
                          {"reconstructed_area_m2", group.reconstructed},
                          {"agreement", either > 0 ? group.both / either : 1.0},
                          {"sparse_points", group.points}});
  }
  return per_object;
}

ordered_json StatsJson(const SparseModelStats& stats) {
  return {{"images", stats.images},
          {"points", stats.points},
          {"mean_reprojection_error_px", stats.mean_reprojection_error_px},
          {"mean_track_length", stats.mean_track_length}};
}

}  // namespace

ordered_json RehearsalResult::ToJson() const {
  return {{"images", images},
          {"thinning", thinning},
          {"models", models},
          {"registered", registered},
          {"registered_share", registered_share},
          {"similarity_scale", scale},
          {"mean_distance_m", mean_distance_m},
          {"centre_error_m", {{"mean", centre_error_mean_m}, {"max", centre_error_max_m}}},
          {"centre_error_share", {{"mean", centre_error_mean_share}, {"max", centre_error_max_share}}},
          {"mapped", StatsJson(mapped)},
          {"known_poses", StatsJson(known_poses)},
          {"per_object", per_object},
          {"passed", passed},
          {"seconds", seconds}};
}

RehearsalResult RunRehearsalStage(const RehearsalOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  const std::string colmap = FindExecutable(options.colmap);
  if (colmap.empty()) {
    throw Error("rehearse: " + options.colmap + " not found: install COLMAP (Debian/Ubuntu: apt-get install colmap; "
                "the CPU build is enough)");
  }
  const Plan plan = ReadPlan(options.plan);
  RehearsalResult result;
  const Plan selection = SelectPhotos(plan, options, &result.thinning);
  CreateDirectories(options.out_dir);
  const fs::path selection_path = options.out_dir / "plan.json";
  WritePlan(selection, selection_path);

  fs::path render_dir = options.render_dir;
  if (render_dir.empty()) {
    render_dir = options.out_dir / "render";
    ImageSetOptions images;
    images.out_dir = render_dir;
    images.width_px = options.width_px;
    images.overview = images.contact_sheet = false;
    RunRenderStage({selection_path, images});
  }
  std::vector<std::string> names;
  std::map<std::string, Eigen::Vector3d> truth;
  for (const Viewpoint* viewpoint : selection.Viewpoints()) {
    const std::string name = viewpoint->id + ".jpg";
    if (!fs::is_regular_file(render_dir / "images" / name)) {
      throw InputError((render_dir / "images" / name).string() + ": not rendered (nook render the plan first)");
    }
    names.push_back(name);
    truth[name] = viewpoint->position_m;
    result.mean_distance_m += viewpoint->distance_m;
  }
  std::sort(names.begin(), names.end());
  result.images = static_cast<int>(names.size());
  result.mean_distance_m /= result.images;

  const fs::path work = options.out_dir / "colmap";
  fs::remove_all(work);  // a database from an earlier run would renumber the images
  CreateDirectories(work / "sparse");
  std::string list;
  for (const std::string& name : names) list += name + "\n";
  WriteFileAtomically(work / "images.txt", list);
  const ColmapCamera camera = ReadColmapCamera(render_dir / "colmap" / "cameras.txt");
  const std::string database = (work / "database.db").string(), image_path = (render_dir / "images").string();
  const std::string threads = std::to_string(options.threads);
  const std::vector<std::string> fixed_intrinsics = {"--Mapper.ba_refine_focal_length", "0",
                                                     "--Mapper.ba_refine_principal_point", "0",
                                                     "--Mapper.ba_refine_extra_params", "0"};
  RunStep("feature_extractor", colmap,
          {"feature_extractor", "--database_path", database, "--image_path", image_path, "--image_list_path",
           (work / "images.txt").string(), "--ImageReader.camera_model", camera.model,
           "--ImageReader.single_camera", "1", "--ImageReader.camera_params", camera.params,
           "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", threads,
           "--SiftExtraction.max_num_features", std::to_string(options.max_features)},
          work / "features.log");
  // Relative to the first photo: the priors are Cartesian metres, small numbers.
  std::map<std::string, Eigen::Vector3d> priors;
  for (const auto& [name, position] : truth) priors[name] = position - truth.begin()->second;
  SetPositionPriors(database, priors);
  RunStep("spatial_matcher", colmap,
          {"spatial_matcher", "--database_path", database, "--SiftMatching.use_gpu", "0",
           "--SiftMatching.num_threads", threads, "--SpatialMatching.is_gps", "0", "--SpatialMatching.ignore_z", "0",
           "--SpatialMatching.max_num_neighbors", std::to_string(options.neighbours),
           "--SpatialMatching.max_distance", std::to_string(options.max_pair_distance_m)},
          work / "matching.log");
  std::vector<std::string> mapper = {"mapper", "--database_path", database, "--image_path", image_path,
                                     "--output_path", (work / "sparse").string(), "--Mapper.num_threads", threads};
  mapper.insert(mapper.end(), fixed_intrinsics.begin(), fixed_intrinsics.end());
  RunStep("mapper", colmap, mapper, work / "mapper.log");

  TextModel largest;
  for (const fs::directory_entry& entry : fs::directory_iterator(work / "sparse")) {
    if (!entry.is_directory()) continue;
    ++result.models;
    ToText(colmap, entry.path(), work / "convert.log");
    TextModel model = ReadTextModel(entry.path());
    if (model.images.size() > largest.images.size()) largest = std::move(model);
  }
  result.mapped = Stats(largest);
  FitCentres(largest, truth, &result);

  WriteKnownPoses(work / "known", render_dir / "colmap", DatabaseImageIds(database));
  CreateDirectories(work / "triangulated");
  std::vector<std::string> triangulator = {"point_triangulator", "--database_path", database, "--image_path",
                                           image_path, "--input_path", (work / "known").string(), "--output_path",
                                           (work / "triangulated").string()};
  triangulator.insert(triangulator.end(), fixed_intrinsics.begin(), fixed_intrinsics.end());
  RunStep("point_triangulator", colmap, triangulator, work / "triangulator.log");
  ToText(colmap, work / "triangulated", work / "convert.log");
  const TextModel triangulated = ReadTextModel(work / "triangulated");
  result.known_poses = Stats(triangulated);
  result.per_object = CompareCoverage(selection, triangulated, options, options.out_dir);

  result.passed = result.registered_share >= options.min_registered_share && result.registered >= 3 &&
                  result.centre_error_mean_share < options.max_centre_error_share;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteFileAtomically(options.out_dir / "rehearsal.json", result.ToJson().dump(1) + "\n");
  return result;
}

}  // namespace nook::cli
