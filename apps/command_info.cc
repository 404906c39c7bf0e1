// nook info MESH: what a proxy model holds (triangles, bounds, area, groups, materials, textures).
#include <cstdio>
#include <filesystem>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/mesh_io.h"

namespace nook::cli {

Command MakeInfoCommand() {
  return {"info", "describe a mesh: triangles, bounds, area, groups, materials, textures",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook info: describe a proxy mesh", "nook info");
            std::string mesh_path;
            std::string up = "z";
            double unit_scale = 1.0;
            app.add_option("mesh", mesh_path, "mesh file (OBJ, PLY, glTF, FBX, DAE, STL, 3DS, IFC, ...)")->required();
            app.add_option("--up", up, "the file's up axis (y or z)")->check(CLI::IsMember({"y", "z"}));
            app.add_option("--unit-scale", unit_scale, "file units to metres")->check(CLI::PositiveNumber);
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;

            const Mesh mesh = LoadMesh(mesh_path, {up[0], unit_scale});
            const MeshStatistics stats = ComputeMeshStatistics(mesh);
            const Eigen::Vector3d size = stats.bounds_max_m - stats.bounds_min_m;
            std::printf("file: %s\n", mesh_path.c_str());
            std::printf("up: %s (converted to Z up)  unit_scale: %g\n", up.c_str(), unit_scale);
            std::printf("triangles: %d\n", stats.triangles);
            std::printf("vertices: %d (%d unique positions)\n", stats.vertices, stats.unique_positions);
            std::printf("area_m2: %.3f\n", stats.area_m2);
            std::printf("bounds_min_m: %.3f %.3f %.3f\n", stats.bounds_min_m.x(), stats.bounds_min_m.y(), stats.bounds_min_m.z());
            std::printf("bounds_max_m: %.3f %.3f %.3f\n", stats.bounds_max_m.x(), stats.bounds_max_m.y(), stats.bounds_max_m.z());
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
