// nook info MODEL|MISSION: what a proxy model holds (triangles, bounds, area, groups, materials,
// textures); for CityJSON also what was read (city objects, LoD, skipped objects, the CRS and
// frame, triangles and area per semantic group); for 3D Tiles the tilesets, tiles and contents
// read and skipped, the CRS chosen, the frame and the heights. Given a mission, its proxy as the
// mission reads it.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/cityjson.h"
#include "core/error.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/tiles3d.h"

namespace nook::cli {

namespace {

void PrintCityJsonReport(const CityJsonReport& report) {
  std::printf("format: cityjson (CityJSON %s)\n", report.version.c_str());
  if (report.reference_system.empty()) {
    std::printf("crs: none (no metadata.referenceSystem)\n");
  } else {
    std::printf("crs: %s (metadata.referenceSystem \"%s\")\n", report.crs.empty() ? "unknown" : report.crs.c_str(),
                report.reference_system.c_str());
  }
  std::printf("offset_m: %.3f %.3f %.3f (proxy frame = CRS - offset_m)\n", report.offset_m.x(), report.offset_m.y(),
              report.offset_m.z());
  std::printf("city_objects: %d (%d read, %d without surfaces, %d without LoD %s skipped)\n", report.city_objects,
              report.objects_read, report.objects_without_geometry, report.objects_without_lod,
              report.lod_requested.empty() ? "-" : report.lod_requested.c_str());
  std::printf("lod: %s\n", report.lod_requested.empty() ? "the highest of each city object" : report.lod_requested.c_str());
  for (auto it = report.objects_per_lod.rbegin(); it != report.objects_per_lod.rend(); ++it) {
    std::printf("  LoD %-28s %d city objects\n", it->first.c_str(), it->second);
  }
  std::printf("polygons: %d (%d degenerate skipped, %d holes dropped, %d corners of self-intersecting rings clipped)\n",
              report.polygons, report.degenerate_polygons, report.holes_dropped, report.forced_clips);
  std::printf("geometries_skipped: %d (points, lines, templates)\n", report.geometries_skipped);
  std::printf("semantic_groups: %zu\n", report.per_group.size());
  for (const auto& [group, surface] : report.per_group) {
    std::printf("  %-32s %d triangles, %.1f m2\n", group.c_str(), surface.triangles, surface.area_m2);
  }
}

void PrintTiles3dReport(const Tiles3dReport& report) {
  std::printf("format: 3dtiles (3D Tiles %s)\n", report.version.c_str());
  std::printf("centre: latitude %.7f, longitude %.7f (WGS84)\n", report.centre_latitude_deg, report.centre_longitude_deg);
  std::printf("crs: %s (%s)\n", report.crs.c_str(),
              report.crs_from_location ? "the UTM zone of the centre" : "proxy.crs");
  std::printf("offset_m: %.3f %.3f %.3f (proxy frame = CRS - offset_m)\n", report.offset_m.x(), report.offset_m.y(),
              report.offset_m.z());
  std::printf("heights: %s\n", report.heights.c_str());
  std::printf("tilesets: %d (%d external)\n", report.tilesets, report.external_tilesets);
  std::printf("tiles: %d visited", report.tiles);
  if (report.lod_error_m) std::printf(", descent stopped at geometricError <= %g m in %d", *report.lod_error_m, report.tiles_stopped_by_lod);
  std::printf("\n");
  std::printf("contents_read:");
  for (const auto& [type, count] : report.contents_read) std::printf(" %d %s", count, type.c_str());
  std::printf("\ncontents_skipped:");
  for (const auto& [type, count] : report.contents_skipped) std::printf(" %d %s", count, type.c_str());
  if (report.contents_skipped.count("pnts")) std::printf(" (point clouds are not read as proxies)");
  std::printf("\ncontents_replaced: %d (coarser contents of REPLACE tiles, read at their children's level)\n",
              report.replaced_contents);
  for (const Tiles3dReport::Content& content : report.contents) {
    std::printf("  %-32s %s, %d triangles%s\n", content.path.c_str(), content.type.c_str(), content.triangles,
                content.rtc_center ? ", RTC_CENTER" : "");
  }
}

}  // namespace

Command MakeInfoCommand() {
  return {"info", "describe a proxy model, or a mission's: triangles, bounds, area, groups, materials, CityJSON and 3D Tiles contents",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook info: describe a proxy model (or the proxy of a mission file)", "nook info");
            std::string input;
            std::string up = "z";
            double unit_scale = 1.0;
            std::string lod;
            std::string format = "auto";
            std::string crs;
            double lod_error_m = -1;
            app.add_option("model", input,
                           "model file (OBJ, PLY, glTF, FBX, DAE, STL, 3DS, IFC, CityJSON, 3D Tiles tileset.json, ...) or mission JSON file")
                ->required();
            app.add_option("--up", up, "the file's up axis (y or z)")->check(CLI::IsMember({"y", "z"}));
            app.add_option("--unit-scale", unit_scale, "file units to metres")->check(CLI::PositiveNumber);
            app.add_option("--format", format, "reader: auto, assimp, cityjson or 3dtiles")
                ->check(CLI::IsMember({"auto", "assimp", "cityjson", "3dtiles"}));
            app.add_option("--crs", crs, "3D Tiles: the projected CRS to convert to (default: the UTM zone of the centre)");
            app.add_option("--lod-error-m", lod_error_m, "3D Tiles: stop at tiles whose geometricError is at most this")
                ->check(CLI::NonNegativeNumber);
            app.add_option("--lod", lod, "CityJSON: the LoD to read (\"2\", \"2.2\"; default: the highest of each object)");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;

            std::filesystem::path model = input;
            MeshLoadOptions options{up[0], unit_scale};
            options.format = *MeshFormatFromName(format);
            options.lod = lod;
            options.crs = crs;
            if (lod_error_m >= 0) options.lod_error_m = lod_error_m;
            // A .json that is neither CityJSON nor a tileset is a mission: describe its proxy as the
            // mission reads it.
            std::optional<Mission> mission;
            if (options.format == MeshFormat::kAuto && model.extension() == ".json" &&
                ResolveMeshFormat(model, MeshFormat::kAuto) == MeshFormat::kAssimp) {
              for (const char* flag : {"--up", "--unit-scale", "--lod", "--crs", "--lod-error-m"}) {
                if (app.count(flag)) {
                  throw InputError(std::string(flag) + ": a mission gives its proxy's own keys (proxy.up, proxy.unit_scale, "
                                   "proxy.lod, proxy.crs, proxy.lod_error_m); the option applies to a model file");
                }
              }
              mission = LoadMission(model);
              model = mission->proxy.path;
              options = mission->proxy.LoadOptions();
              std::printf("mission: %s\n", mission->file.c_str());
            }
            const MeshFormat resolved = ResolveMeshFormat(model, options.format);
            const bool cityjson = resolved == MeshFormat::kCityJson, tiles3d = resolved == MeshFormat::kTiles3d;
            CityJsonReport report;
            Tiles3dReport tiles_report;
            const Mesh mesh = cityjson  ? LoadCityJson(model, options, &report)
                              : tiles3d ? LoadTiles3d(model, options, &tiles_report)
                                        : LoadMesh(model, options);
            const MeshStatistics stats = ComputeMeshStatistics(mesh);
            const Eigen::Vector3d size = stats.bounds_max_m - stats.bounds_min_m;
            std::printf("file: %s\n", model.c_str());
            if (mission) {
              std::printf("proxy.crs: %s  proxy.offset_m: %.3f %.3f %.3f\n", mission->proxy.crs.empty() ? "none" : mission->proxy.crs.c_str(),
                          mission->proxy.offset_m.x(), mission->proxy.offset_m.y(), mission->proxy.offset_m.z());
            }
            if (cityjson) {
              PrintCityJsonReport(report);
            } else if (tiles3d) {
              PrintTiles3dReport(tiles_report);
            } else {
              std::printf("up: %c (converted to Z up)  unit_scale: %g\n", options.up, options.unit_scale);
            }
            std::printf("triangles: %d\n", stats.triangles);
            std::printf("vertices: %d (%d unique positions)\n", stats.vertices, stats.unique_positions);
            std::printf("area_m2: %.3f\n", stats.area_m2);
            std::printf("bounds_min_m: %.3f %.3f %.3f\n", stats.bounds_min_m.x(), stats.bounds_min_m.y(), stats.bounds_min_m.z());
            std::printf("bounds_max_m: %.3f %.3f %.3f\n", stats.bounds_max_m.x(), stats.bounds_max_m.y(), stats.bounds_max_m.z());
            if (cityjson || tiles3d) {
              const Eigen::Vector3d offset = cityjson ? report.offset_m : tiles_report.offset_m;
              const Eigen::Vector3d lo = stats.bounds_min_m + offset, hi = stats.bounds_max_m + offset;
              std::printf("bounds_min_crs: %.3f %.3f %.3f\n", lo.x(), lo.y(), lo.z());
              std::printf("bounds_max_crs: %.3f %.3f %.3f\n", hi.x(), hi.y(), hi.z());
            }
            std::printf("size_m: %.3f %.3f %.3f\n", size.x(), size.y(), size.z());
            std::printf("degenerate_triangles: %d\n", stats.degenerate_triangles);
            std::printf("boundary_edges: %d\n", stats.boundary_edges);
            std::printf("non_manifold_edges: %d\n", stats.non_manifold_edges);
            std::printf("groups: %zu\n", mesh.groups.size());
            for (size_t g = 0; g < mesh.groups.size(); ++g) {
              std::printf("  %-32s %d triangles\n", mesh.groups[g].c_str(), stats.triangles_per_group[g]);
            }
            int found = 0, missing = 0;
            std::printf("materials: %zu\n", mesh.materials.size());
            for (size_t m = 0; m < mesh.materials.size(); ++m) {
              const Material& material = mesh.materials[m];
              std::string texture = "-";
              if (!material.diffuse_texture_name.empty()) {
                texture = material.diffuse_texture_name + (material.diffuse_texture_found ? "" : " (MISSING)");
                (material.diffuse_texture_found ? found : missing)++;
              }
              std::printf("  %-32s %d triangles, texture %s\n", material.name.c_str(),
                          stats.triangles_per_material[m], texture.c_str());
            }
            std::printf("textures: %d found, %d missing\n", found, missing);
            return 0;
          }};
}

}  // namespace nook::cli
