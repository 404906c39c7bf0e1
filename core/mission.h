// The mission file: what to photograph, with which camera, at which GSD and overlap, how to fly.
// README.md "Mission file" documents every key; this header is its typed form.
//
// All `*_m` coordinates are in the proxy frame (the mesh's own frame after `up` and `unit_scale`,
// Z up, metres). `proxy.offset_m` + `proxy.crs` place that frame in the world.
// LoadMission validates everything before any work and throws nook::InputError naming the file,
// the JSON path of the field, the value and the constraint.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh_io.h"

namespace nook {

struct ProxySpec {
  std::filesystem::path path;  // absolute (resolved against the mission file's folder)
  // The reader (proxy.format); LoadMission resolves "auto", so a mission's proxy is kAssimp,
  // kCityJson or kTiles3d.
  MeshFormat format = MeshFormat::kAuto;
  std::string lod;             // CityJSON: the LoD read ("2.2"); "" = the highest of each city object
  // 3D Tiles: stop descending at tiles whose geometricError is at most this; absent: the leaves.
  std::optional<double> lod_error_m;
  char up = 'z';               // 'z' or 'y': the file's up axis
  double unit_scale = 1.0;     // file units -> metres
  // Proxy frame origin in the CRS: point in CRS = point in proxy frame + offset_m. For CityJSON,
  // whose vertices are CRS coordinates, and 3D Tiles, whose are ECEF, LoadMission fills it from
  // the file when the mission gives none (CityJsonHeader::default_offset_m,
  // TilesetHeader::default_offset_m), so every stage and export uses one frame.
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  // e.g. "EPSG:32650"; empty when the proxy is not geo-referenced. For CityJSON, LoadMission
  // takes it from metadata.referenceSystem when the mission gives none; for 3D Tiles it is the
  // UTM zone of the tileset's centre (TilesetHeader::crs), the CRS its vertices are converted to.
  std::string crs;
  // Textures, MTL libraries and glTF buffers outside the model's folder are refused unless this
  // is true (proxy.allow_outside_files): a model must not read /etc/passwd as vertex data.
  bool allow_outside_files = false;
  // DEM proxies: the grid step (proxy.resolution_m; 0 = the DEM's pixel) and the rectangle of the
  // CRS kept (proxy.extent: min x, min y, max x, max y; absent: the whole DEM).
  double resolution_m = 0.0;
  std::optional<std::array<double, 4>> extent;
  // Point-cloud proxies: proxy.reconstruction {method, resolution_m, drop_classes}.
  ReconstructionSpec reconstruction;
  // Any proxy: a DEM merged as its ground (proxy.terrain: {path, resolution_m, margin_m}).
  std::optional<TerrainSource> terrain;
  // The options LoadMesh reads this proxy with.
  MeshLoadOptions LoadOptions() const {
    MeshLoadOptions options;
    options.up = up;
    options.unit_scale = unit_scale;
    options.allow_outside_files = allow_outside_files;
    options.format = format;
    options.lod = lod;
    options.offset_m = offset_m;
    options.crs = crs;
    options.lod_error_m = lod_error_m;
    options.resolution_m = resolution_m;
    options.extent_m = extent;
    options.terrain = terrain;
    options.reconstruction = reconstruction;
    return options;
  }
};

// Paper Eq. 1: GSD and the overlaps that set structure-line and viewpoint spacing.
struct Requirements {
  double gsd_m = 0.0;            // required ground sampling distance (> 0)
  double side_overlap = 0.5;     // between neighbouring strips, [0, 1); paper: 50 %
  double forward_overlap = 0.7;  // between neighbouring photos of a strip, [0, 1); paper: 50-75 %
  double min_clearance_m = 3.0;  // nearest-surface distance every viewpoint and path point keeps
};

enum class ObjectType { kPoint, kLine, kPlane, kBody, kAuto };
const char* ObjectTypeName(ObjectType type);

// Extra viewpoints rotated about each surface point (paper 3.4, convergent photography).
struct ConvergentSpec {
  std::vector<double> heading_offsets_deg;
  std::vector<double> pitch_offsets_deg;
  bool corners = false;  // automatic shots at body corners (half the exterior angle)
  bool eaves = false;    // automatic upward-limited shots under eaves
  bool Empty() const {
    return heading_offsets_deg.empty() && pitch_offsets_deg.empty() && !corners && !eaves;
  }
};

// Regular prism footprint: `sides` corners on a circle of `radius_m` about `center_m`, the first
// at `rotation_deg` clockwise from north (or through `corner_m` when given instead of radius).
struct RegularPrism {
  int sides = 0;
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  double rotation_deg = 0.0;
  // Footprint corners, counter-clockwise seen from above.
  std::vector<Eigen::Vector2d> Corners() const;
};

struct RaySpec {
  Eigen::Vector3d from_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit
};

// One entry of `objects[]` (paper 3.2): point, line, plane, body or auto.
struct PhotographicObjectSpec {
  ObjectType type = ObjectType::kAuto;
  int index = 0;              // position in objects[]
  std::string json_path;      // "objects[3]", for messages
  std::string name;           // optional user label; "" when none
  // point: at_m (snapped to the nearest surface point) or a ray intersected with the mesh.
  std::optional<Eigen::Vector3d> at_m;
  std::optional<RaySpec> ray;
  // line: two points snapped to the surface.
  Eigen::Vector3d from_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_m = Eigen::Vector3d::Zero();
  // point, line: photographic direction overrides.
  std::optional<double> pitch_deg;
  std::optional<double> heading_deg;
  // plane: a polygon (3+ points, roughly planar) or a mesh group.
  std::vector<Eigen::Vector3d> polygon_m;
  std::string group;
  // body: regular or irregular prism, or footprint taken from the proxy ("auto").
  std::optional<RegularPrism> regular;
  std::vector<Eigen::Vector2d> footprint_m;  // counter-clockwise after loading
  bool footprint_auto = false;
  std::optional<double> z_min_m;  // absent only for footprint "auto" (taken from the mesh)
  std::optional<double> z_max_m;
  bool top = false;
  // auto and footprint "auto": limit to this region (XY polygon); empty = everything.
  std::vector<Eigen::Vector2d> region_m;
  ConvergentSpec convergent;
};

// A user no-fly volume: a vertical prism over an XY polygon between two heights (proxy frame).
struct NoFlyVolume {
  std::vector<Eigen::Vector2d> polygon_m;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
};

enum class HeightReference { kRelativeToTakeoff, kEgm96, kEllipsoid };

struct FlightSpec {
  // Take-off sites (`flight.takeoff_m`: one [x, y, z] or a list of them). Each strip is flown from
  // the nearest; none given: the planner chooses one beside each cluster of strips.
  std::vector<Eigen::Vector3d> takeoff_sites_m;
  double speed_mps = 3.0;                     // along strips
  double transition_speed_mps = 5.0;          // between strips
  double acceleration_mps2 = 1.0;
  double photo_stop_s = 1.0;                  // hover per photo (stop-and-shoot)
  std::vector<NoFlyVolume> no_fly;
  std::optional<double> min_altitude_m;       // relative to take-off
  std::optional<double> max_altitude_m;       // relative to take-off; default 120 (EU open category)
  // Lowest height above the ground beneath the drone (core/ground_model.h); MinAglM() gives the
  // default, 2 m: above people and parked cars. Terrain that is part of the proxy also keeps
  // requirements.min_clearance_m like any surface.
  std::optional<double> min_agl_m;
  static constexpr double kDefaultMinAglM = 2.0;
  double MinAglM() const { return min_agl_m.value_or(kDefaultMinAglM); }
  double battery_minutes = 0.0;               // 0: no split by battery
  double battery_reserve = 0.25;              // fraction kept in reserve, [0, 1)
  int max_waypoints = 0;                      // 0: no limit
  // Paper Eq. 3: cost = alpha * horizontal + beta * vertical + gamma * turn angle (rad).
  double cost_alpha = 1.0;
  double cost_beta = 3.0;
  double cost_gamma = 2.0;                    // metres-equivalent per radian of turn
  double gimbal_pitch_min_deg = -90.0;
  double gimbal_pitch_max_deg = 30.0;
  HeightReference height_reference = HeightReference::kRelativeToTakeoff;
};

// `evaluation.target`: the target surface chosen by a selection instead of the objects' rules
// (docs/evaluation.md "Target surface"; the same keys as coverage.json `target.selection`). Every
// given filter must hold; `nook evaluate --target-*` options replace the whole selection.
struct EvaluationTargetSpec {
  std::vector<std::string> groups;         // mesh group names (OBJ g/o)
  std::vector<std::string> materials;      // material names
  std::vector<Eigen::Vector2d> region_m;   // XY polygon (proxy frame, >= 3 points) holding the centroid
  std::optional<Eigen::Vector3d> normal;   // unit; face normal within normal_max_angle_deg of it
  double normal_max_angle_deg = 60.0;      // (0, 180]
  bool all = false;                        // every non-degenerate triangle
  bool Empty() const { return groups.empty() && materials.empty() && region_m.empty() && !normal && !all; }
};

struct EvaluationSpec {
  double max_incidence_deg = 70.0;
  int min_views = 2;
  double gsd_tolerance = 0.25;
  double min_parallax_deg = 5.0;
  double region_margin_m = 2.0;
  double samples_per_m2 = 4.0;
  EvaluationTargetSpec target;  // empty: the objects' rules
};

struct Mission {
  std::filesystem::path file;  // the mission file, absolute
  ProxySpec proxy;
  Camera camera;
  Requirements requirements;
  std::vector<PhotographicObjectSpec> objects;
  FlightSpec flight;
  EvaluationSpec evaluation;
  // Sections later stages own, validated by them; null when absent.
  nlohmann::json ortho;  // `nook ortho` options (docs/ortho.md)
  nlohmann::json run;    // `nook run` options: preview size, backend, ortho views (README)
  nlohmann::json raw;  // the file as parsed, for plan.json

  // Stand-off distance d = f_px * GSD (paper Eq. 2).
  double StandOffDistanceM() const { return camera.DistanceForGsd(requirements.gsd_m); }
};

// Parses and validates a mission file. Checks the proxy file exists and is readable (it does not
// load it). Throws nook::InputError "<file>: <json path>: <what is wrong>".
Mission LoadMission(const std::filesystem::path& file);
// Same from parsed JSON; `file` names the source in messages and anchors relative paths.
Mission ParseMission(const nlohmann::json& json, const std::filesystem::path& file);

}  // namespace nook
