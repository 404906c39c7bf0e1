// nook baseline orbit|structure-scan|oblique-grid|all MISSION.json --out DIR: baseline plans for
// comparison (same camera, GSD target, safety checks and path stage as nook's plan), written to
// DIR/plan.json with the flight exports; "all" also plans nook's own path and writes
// DIR/<name>/plan.json for the four and prints a table of their flight statistics.
#include <cstdio>
#include <filesystem>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/plan_writer.h"
#include "apps/stages.h"
#include "core/mission_checks.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "planner/baselines.h"
#include "planner/exports.h"
#include "planner/flight_path.h"
#include "refinement/refine.h"

namespace nook::cli {
namespace {

void PrintRow(const char* name, const Plan& plan) {
  const auto& s = plan.stats;
  std::printf("| %-14s | %6d | %9.1f | %7.1f | %9d | %8.1f | %9.1f | %7zu |\n", name, s.value("photos", 0),
              s.value("length_m", 0.0), s.value("climb_m", 0.0), s.value("altitude_changes", 0),
              s.value("time_s", 0.0) / 60.0, s.value("energy_wh", 0.0),
              s.contains("sorties") ? s["sorties"].size() : size_t{0});
}

}  // namespace

Command MakeBaselineCommand() {
  return {"baseline", "baseline plans: orbit, structure-scan, oblique-grid, or all (with a comparison table)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook baseline: baseline plans for comparison with nook's plan", "nook baseline");
            std::string kind, mission_path, out_dir;
            app.add_option("kind", kind, "orbit, structure-scan, oblique-grid or all")
                ->required()
                ->check(CLI::IsMember({"orbit", "structure-scan", "oblique-grid", "all"}));
            app.add_option("mission", mission_path, "mission JSON file")->required();
            app.add_option("--out", out_dir, "output folder (plan.json and the exports)")->required();
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            const std::filesystem::path out(out_dir);
            if (kind != "all") {
              const PlanStageResult result = RunBaselineStage(kind, mission_path, out);
              std::printf("%s: %s\n", (out / "plan.json").c_str(), result.outcome.path.message.c_str());
              return result.outcome.exit_code;
            }
            const Mission mission = LoadMission(mission_path);
            const Mesh mesh = LoadMesh(mission.proxy.path, mission.proxy.LoadOptions());
            CheckMissionOrThrow(mission, mesh);
            const RayCaster caster(mesh);
            std::printf("| plan           | photos | length m  | climb m | alt. chg. | time min | energy Wh | sorties |\n"
                        "|----------------|--------|-----------|---------|-----------|----------|-----------|---------|\n");
            Plan nook_plan = refinement::PlanAndRefine(mission, mesh, caster);
            FinishPlan(mission, mesh, caster, &nook_plan, out / "nook");
            PrintRow("nook", nook_plan);
            for (const char* name : {"orbit", "structure-scan", "oblique-grid"}) {
              Plan plan = planner::MakeBaselinePlan(planner::ParseBaselineKind(name), mission, mesh, caster);
              FinishPlan(mission, mesh, caster, &plan, out / name);
              PrintRow(name, plan);
            }
            return 0;
          }};
}

}  // namespace nook::cli
