// `nook asset NAME --out DIR`: writes one of the bundled demo proxies (OBJ/MTL, textures,
// mission.json); `nook asset --list` names them.
#include <cstdio>
#include <string>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/procedural/assets.h"
#include "apps/procedural/heritage_suite.h"
#include "core/error.h"

namespace nook::cli {

Command MakeAssetCommand() {
  return {"asset", "generate a bundled demo proxy (tower, city_wall, courtyard)",
          [](const std::vector<std::string>& args) {
            CLI::App app(
                "nook asset: generate a bundled demo proxy (textured OBJ/MTL + mission.json)\n"
                "  nook asset tower --out assets/tower     regenerates the committed copy",
                "nook asset");
            std::string name;
            std::string out_dir;
            bool list = false;
            int count = 40;
            uint64_t seed = 1;
            double gsd_m = 0.005;
            app.add_option("name", name, "asset to generate (see --list), or \"suite\": the generalisation suite");
            app.add_option("--count", count, "suite: number of instances (default 40)");
            app.add_option("--seed", seed, "suite: seed (default 1)");
            app.add_option("--gsd", gsd_m, "suite: requirements.gsd_m of its missions (default 0.005)");
            app.add_option("-o,--out", out_dir, "output folder (created when missing)");
            app.add_flag("-l,--list", list, "list the known assets and exit");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            if (list) {
              for (const procedural::AssetInfo& asset : procedural::Assets()) {
                std::printf("%-10s %s\n", asset.name.c_str(), asset.description.c_str());
              }
              std::printf("%-10s %s\n", "suite", "seeded heritage-like buildings for the generalisation suite (--count, --seed)");
              return 0;
            }
            if (name.empty()) throw InputError("asset: give an asset name (nook asset --list names them)");
            if (out_dir.empty()) throw InputError("asset: --out DIR is required");
            if (name == "suite") {
              if (!(gsd_m >= 1e-4 && gsd_m <= 1)) throw InputError("asset suite: --gsd must be in [0.0001, 1] m");
              const std::vector<std::filesystem::path> dirs = procedural::WriteSuite(out_dir, count, seed, gsd_m);
              std::printf("wrote %zu suite instances (seed %llu) into %s, each with model.obj, mission_auto.json and "
                          "mission_objects.json\n",
                          dirs.size(), static_cast<unsigned long long>(seed), out_dir.c_str());
              return 0;
            }
            const procedural::GeneratedAsset asset = procedural::GenerateAsset(name, out_dir);
            std::printf(
                "wrote %s: %s (%d triangles, %d vertices, %zu groups, %zu materials), %zu textures, %s\n",
                asset.name.c_str(), asset.obj_path.string().c_str(), asset.mesh.NumTriangles(),
                asset.mesh.NumVertices(), asset.mesh.groups.size(), asset.mesh.materials.size(),
                asset.texture_paths.size(), asset.mission_path.string().c_str());
            return 0;
          }};
}

}  // namespace nook::cli
