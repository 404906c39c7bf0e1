// nook plan MISSION.json --out DIR: photographic objects -> structure lines -> strip units (paper
// 3.2-3.4) -> safe, ordered flight path (3.5), written to DIR/plan.json (core/plan.h; the schema is
// in the README) with the flight-controller exports beside it.
#include <cstdio>
#include <filesystem>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/stages.h"
#include "planner/flight_path.h"
#include "refinement/refine.h"

namespace nook::cli {

Command MakePlanCommand() {
  return {"plan", "plan the strips and viewpoints of a mission (writes DIR/plan.json)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook plan: photographic objects -> structure lines -> elementary strip units",
                         "nook plan");
            std::string mission_path;
            std::string out_dir;
            app.add_option("mission", mission_path, "mission JSON file")->required();
            app.add_option("--out", out_dir, "output folder (plan.json is written there)")->required();
            refinement::PlanningOptions options;
            bool no_gap_filling = false;
            app.add_flag("--no-gap-filling", no_gap_filling,
                         "only the strips of the objects: no shots for what they leave uncovered");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            options.gap_filling.enabled = !no_gap_filling;

            const PlanStageResult result = RunPlanStage({mission_path, out_dir, options});
            const Plan& plan = result.plan;
            const planner::PathSummary& path = result.outcome.path;
            const std::filesystem::path plan_path = std::filesystem::path(out_dir) / "plan.json";
            const double seconds = result.seconds;

            std::printf("%s: %zu objects, %zu strips, %d viewpoints\n", plan_path.c_str(), plan.objects.size(),
                        plan.strips.size(), plan.NumViewpoints());
            std::printf("stand-off d = %.3f m (GSD %.4g m, camera %s), %zu warnings, %.2f s\n", plan.stand_off_m,
                        plan.requirements.gsd_m, plan.camera.name.c_str(), plan.warnings.size(), seconds);
            std::printf("path: %s\n", path.BriefReport().c_str());
            for (const auto& object : plan.objects) {
              std::printf("  %-12s %-6s %5d strips %6d viewpoints  %s\n",
                          object.value("json_path", std::string()).c_str(),
                          object.value("type", std::string()).c_str(), object.value("strips", 0),
                          object.value("viewpoints", 0), object.value("name", std::string()).c_str());
            }
            if (!path.ok) std::fprintf(stderr, "nook plan: no strip can be flown safely: %s\n", path.message.c_str());
            return result.outcome.exit_code;
          }};
}

}  // namespace nook::cli
