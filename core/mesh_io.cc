#include "core/mesh_io.h"

#include <cmath>
#include <map>
#include <tuple>

#include "core/cityjson.h"
#include "core/dem_terrain.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/osgb.h"
#include "core/point_cloud_io.h"
#include "core/surface_reconstruction.h"
#include "core/scene_import.h"
#include "core/tiles3d.h"

namespace nook {
namespace fs = std::filesystem;

const char* MeshFormatName(MeshFormat format) {
  switch (format) {
    case MeshFormat::kAuto: return "auto";
    case MeshFormat::kAssimp: return "assimp";
    case MeshFormat::kCityJson: return "cityjson";
    case MeshFormat::kTiles3d: return "3dtiles";
    case MeshFormat::kDem: return "dem";
    case MeshFormat::kOsgb: return "osgb";
    case MeshFormat::kPointCloud: return "points";
  }
  return "?";
}

std::optional<MeshFormat> MeshFormatFromName(const std::string& name) {
  for (MeshFormat format :
       {MeshFormat::kAuto, MeshFormat::kAssimp, MeshFormat::kCityJson, MeshFormat::kTiles3d, MeshFormat::kDem,
        MeshFormat::kOsgb, MeshFormat::kPointCloud}) {
    if (name == MeshFormatName(format)) return format;
  }
  return std::nullopt;
}

MeshFormat ResolveMeshFormat(const fs::path& path, MeshFormat format) {
  if (format != MeshFormat::kAuto) return format;
  // What is not a regular file goes to assimp's path, whose checks name it (core/model_files.h).
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return MeshFormat::kAssimp;
  if (IsCityJsonFile(path)) return MeshFormat::kCityJson;
  if (IsDemFileName(path)) return MeshFormat::kDem;
  if (IsOsgbTileSet(path)) return MeshFormat::kOsgb;
  if (IsPointCloudFile(path)) return MeshFormat::kPointCloud;
  return Is3dTilesFile(path) ? MeshFormat::kTiles3d : MeshFormat::kAssimp;
}

namespace {

Mesh LoadDem(const fs::path& path, const MeshLoadOptions& options) {
  DemTerrainOptions dem;
  dem.crs = options.crs;
  dem.offset_m = options.offset_m;
  dem.resolution_m = options.resolution_m;
  if (options.extent_m) {
    const std::array<double, 4>& e = *options.extent_m;
    dem.extent = DemExtent{e[0], e[1], e[2], e[3]};
  }
  DemTerrainReport report;
  Mesh mesh = LoadDemTerrain(path, dem, &report);
  NOOK_LOG(kInfo) << report.BriefReport();
  // A DEM read as the proxy is not terrain by name: a DSM holds the roofs it was made for, which
  // the terrain rule of core/terrain.h tells from the ground.
  for (std::string& group : mesh.groups) group = path.stem().string();
  return mesh;
}

// A point cloud read thinned, then reconstructed (ReconstructionSpec).
Mesh LoadPointCloudProxy(const fs::path& path, const MeshLoadOptions& options) {
  const ReconstructionSpec& spec = options.reconstruction;
  const std::optional<ReconstructionMethod> method = ReconstructionMethodFromName(spec.method);
  if (!method) throw InputError(path.string() + ": unknown reconstruction method \"" + spec.method + "\"");
  PointCloudReadOptions read;
  read.offset_m = options.offset_m;
  read.voxel_m = spec.resolution_m / 3.0;
  read.drop_classes = spec.drop_classes;
  PointCloudReport read_report;
  const PointCloud cloud = LoadPointCloud(path, read, &read_report);
  NOOK_LOG(kInfo) << path.filename().string() << ": " << read_report.BriefReport();
  if (read_report.crs_unit_m && std::abs(*read_report.crs_unit_m - 1.0) > 1e-9) {
    throw InputError(path.string() + ": the cloud's CRS " + read_report.crs + " is in units of " +
                     std::to_string(*read_report.crs_unit_m) +
                     " m; nook plans in metres: reproject it first (e.g. pdal translate with filters.reprojection)");
  }
  ReconstructionOptions reconstruction;
  reconstruction.method = *method;
  reconstruction.resolution_m = spec.resolution_m;
  reconstruction.source = path.string();
  ReconstructionReport report;
  Mesh mesh = ReconstructSurface(cloud, reconstruction, &report);
  NOOK_LOG(kInfo) << path.filename().string() << ": " << report.BriefReport();
  return mesh;
}

Mesh LoadProxyModel(const fs::path& path, const MeshLoadOptions& options);

}  // namespace

void MergeTerrain(const TerrainSource& terrain, const std::string& crs, const Eigen::Vector3d& offset_m, Mesh* mesh) {
  const std::string field = "proxy.terrain.path";
  if (crs.empty()) {
    throw InputError(field + ": a DEM merged as ground needs the proxy's CRS (proxy.crs) to place it");
  }
  Eigen::Vector3d lo, hi;
  MeshBounds(*mesh, &lo, &hi);
  DemTerrainOptions dem;
  dem.crs = crs;
  dem.offset_m = offset_m;
  dem.resolution_m = terrain.resolution_m;
  dem.extent = DemExtent{lo.x() + offset_m.x() - terrain.margin_m, lo.y() + offset_m.y() - terrain.margin_m,
                         hi.x() + offset_m.x() + terrain.margin_m, hi.y() + offset_m.y() + terrain.margin_m};
  DemTerrainReport report;
  Mesh ground;
  try {
    ground = LoadDemTerrain(terrain.path, dem, &report);
  } catch (const InputError& error) {
    throw InputError(field + ": " + error.what());
  }
  NOOK_LOG(kInfo) << "terrain: " << report.BriefReport();
  AppendMesh(ground, mesh);
}

Mesh LoadMesh(const fs::path& path, const MeshLoadOptions& options) {
  Mesh mesh = LoadProxyModel(path, options);
  if (options.terrain) MergeTerrain(*options.terrain, options.crs, options.offset_m.value_or(Eigen::Vector3d::Zero()), &mesh);
  return mesh;
}

namespace {

Mesh LoadProxyModel(const fs::path& path, const MeshLoadOptions& options) {
  const MeshFormat format = ResolveMeshFormat(path, options.format);
  if (format == MeshFormat::kDem) return LoadDem(path, options);
  if (format == MeshFormat::kPointCloud) return LoadPointCloudProxy(path, options);
  if (format == MeshFormat::kOsgb) {
    OsgbReport report;
    Mesh mesh = LoadOsgb(path, options, &report);
    NOOK_LOG(kInfo) << path.filename().string() << ": " << report.BriefReport();
    return mesh;
  }
  if (format == MeshFormat::kCityJson) {
    CityJsonReport report;
    Mesh mesh = LoadCityJson(path, options, &report);
    NOOK_LOG(kInfo) << path.filename().string() << ": " << report.BriefReport();
    return mesh;
  }
  if (format == MeshFormat::kTiles3d) {
    Tiles3dReport report;
    Mesh mesh = LoadTiles3d(path, options, &report);
    NOOK_LOG(kInfo) << path.filename().string() << ": " << report.BriefReport();
    return mesh;
  }
  if (options.up != 'y' && options.up != 'z') {
    throw InputError(path.string() + ": up axis must be 'y' or 'z'");
  }
  if (!(options.unit_scale > 0) || !std::isfinite(options.unit_scale)) {
    throw InputError(path.string() + ": unit_scale must be a positive number");
  }
  SceneFrame frame;
  frame.point = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d turned = options.up == 'y' ? Eigen::Vector3d(p.x(), -p.z(), p.y()) : p;
    return Eigen::Vector3d(turned * options.unit_scale);
  };
  if (options.up == 'y') frame.normal << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  ImportedScene scene = ImportSceneFile(path, options.allow_outside_files, frame);
  Mesh& mesh = scene.mesh;
  if (mesh.triangles.empty()) {
    throw InputError(path.string() + ": the model holds no triangles" +
                     (scene.skipped_faces ? " (only points or lines)" : ""));
  }
  if (scene.skipped_faces) {
    NOOK_LOG(kDebug) << path.string() << ": skipped " << scene.skipped_faces << " point/line faces";
  }
  PlaceVertices(scene.positions_in_frame, options.orient_outward, path.filename().string(), &mesh);
  return std::move(mesh);
}

}  // namespace

void MeshBounds(const Mesh& mesh, Eigen::Vector3d* min_m, Eigen::Vector3d* max_m) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (mesh.positions.empty()) lo = hi = Eigen::Vector3f::Zero();
  *min_m = mesh.origin_m + lo.cast<double>();
  *max_m = mesh.origin_m + hi.cast<double>();
}

MeshStatistics ComputeMeshStatistics(const Mesh& mesh) {
  MeshStatistics stats;
  stats.triangles = mesh.NumTriangles();
  stats.vertices = mesh.NumVertices();
  MeshBounds(mesh, &stats.bounds_min_m, &stats.bounds_max_m);
  stats.triangles_per_group.assign(mesh.groups.size(), 0);
  stats.triangles_per_material.assign(mesh.materials.size(), 0);

  // Weld exactly coincident positions so edges are counted across split vertices (OBJ UV seams).
  std::map<std::tuple<float, float, float>, int> welded;
  std::vector<int> weld(mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f& p = mesh.positions[i];
    weld[i] = welded.emplace(std::make_tuple(p.x(), p.y(), p.z()), static_cast<int>(welded.size()))
                  .first->second;
  }
  stats.unique_positions = static_cast<int>(welded.size());

  std::map<std::pair<int, int>, int> edge_use;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const double area = mesh.TriangleArea(t);
    stats.area_m2 += area;
    ++stats.triangles_per_group[mesh.triangle_group[t]];
    ++stats.triangles_per_material[mesh.triangle_material[t]];
    const int a = weld[mesh.triangles[t][0]], b = weld[mesh.triangles[t][1]], c = weld[mesh.triangles[t][2]];
    if (a == b || b == c || a == c || area <= 1e-12) {
      ++stats.degenerate_triangles;
      continue;
    }
    for (auto [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      ++edge_use[{std::min(u, v), std::max(u, v)}];
    }
  }
  for (const auto& [edge, count] : edge_use) {
    if (count == 1) ++stats.boundary_edges;
    if (count >= 3) ++stats.non_manifold_edges;
  }
  return stats;
}

}  // namespace nook
