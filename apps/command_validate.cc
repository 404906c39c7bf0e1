// nook validate MISSION.json: checks a mission before any work; exit 0 or 1 with the reason.
#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/mission.h"

namespace nook::cli {

Command MakeValidateCommand() {
  return {"validate", "check a mission file (exit 0 when valid)", [](const std::vector<std::string>& args) {
            CLI::App app("nook validate: check a mission file before any work", "nook validate");
            std::string mission_path;
            app.add_option("mission", mission_path, "mission JSON file")->required();
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            const Mission mission = LoadMission(mission_path);
            std::printf("%s: valid (%zu objects, camera %s, GSD %.4g m, stand-off %.3f m)\n",
                        mission_path.c_str(), mission.objects.size(), mission.camera.name.c_str(),
                        mission.requirements.gsd_m, mission.StandOffDistanceM());
            return 0;
          }};
}

}  // namespace nook::cli
