// nook validate MISSION.json: checks a mission before any work; exit 0 or 1 with the reasons.
//
// Everything that needs no planning: the file (core/mission.h, which also reads the `run`
// section), the `ortho` section and run.ortho_views with the ortho stage's own parsers, and the
// mission against its proxy (core/mission_checks.h: coordinates near the model, its size, a model
// lying on its side). Errors print one line each on stderr and exit 1; warnings print
// "warning: ..." on stderr and keep exit 0.
#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/mission_checks.h"
#if NOOK_HAVE_ORTHO
#include "ortho/ortho.h"
#endif

namespace nook::cli {

Command MakeValidateCommand() {
  return {"validate", "check a mission file and its proxy before any work (exit 0 when valid)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook validate: check a mission file and its proxy model before any work", "nook validate");
            std::string mission_path;
            app.add_option("mission", mission_path, "mission JSON file")->required();
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            const Mission mission = LoadMission(mission_path);
#if NOOK_HAVE_ORTHO
            ReadOrthoOptions(mission);
            ReadRunOrthoViews(mission);
#endif
            const Mesh mesh = LoadMesh(mission.proxy.path, mission.proxy.LoadOptions());
            const MissionChecks checks = CheckMissionAgainstModel(mission, mesh);
            for (const std::string& warning : checks.warnings) std::fprintf(stderr, "warning: %s\n", warning.c_str());
            for (const std::string& error : checks.errors) {
              std::fprintf(stderr, "nook validate: error: %s\n", error.c_str());
            }
            if (!checks.ok()) return 1;
            Eigen::Vector3d bounds_min, bounds_max;
            MeshBounds(mesh, &bounds_min, &bounds_max);
            std::printf("%s: valid (%zu objects, camera %s, GSD %.4g m, stand-off %.3f m; model %d triangles, "
                        "bounds %s m)\n",
                        mission_path.c_str(), mission.objects.size(), mission.camera.name.c_str(),
                        mission.requirements.gsd_m, mission.StandOffDistanceM(), mesh.NumTriangles(),
                        FormatBounds(bounds_min, bounds_max).c_str());
            return 0;
          }};
}

}  // namespace nook::cli
