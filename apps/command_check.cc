// nook check PLAN.json [--json FILE]: the independent preflight of a plan (preflight/preflight.h),
// including one edited by hand. Prints one line per violation (rule, point, position, limit), the
// warnings, and a summary; exits 0 when the plan is clean and 1 on any violation.
#include <chrono>
#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/plan.h"
#include "core/ray_caster.h"
#include "preflight/preflight.h"

namespace nook::cli {

Command MakeCheckCommand() {
  return {"check", "independent preflight of a plan: clearance, inside, AGL, no-fly, gimbal, battery, limits",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook check: the independent preflight of a plan (exit 1 on any violation)", "nook check");
            std::string plan_path, json_path;
            app.add_option("plan", plan_path, "plan.json")->required();
            app.add_option("--json", json_path, "also write the report as JSON to this file");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;

            const auto start = std::chrono::steady_clock::now();
            const Plan plan = ReadPlan(plan_path);
            std::string mission_problem;
            const Mission mission = MissionOfPlan(plan, &mission_problem);
            const Mesh mesh = LoadMesh(plan.proxy.path, plan.proxy.LoadOptions());
            const RayCaster caster(mesh);
            preflight::PreflightReport report = preflight::CheckPlan(plan, mission, mesh, caster);
            if (!mission_problem.empty()) {
              // Without the plan's own mission the limits checked are defaults: not a clean bill.
              preflight::Violation v;
              v.rule = preflight::kRulePlan;
              v.where = "plan";
              v.message = "plan: " + mission_problem + ": default flight limits used";
              report.violations.insert(report.violations.begin(), v);
            }
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

            for (const preflight::Violation& v : report.violations)
              std::printf("%s: %s\n", v.rule.c_str(), v.message.c_str());
            for (const std::string& w : report.warnings) std::printf("warning: %s\n", w.c_str());
            std::printf("%s: %s (%.2f s)\n", plan_path.c_str(), report.BriefReport().c_str(), seconds);
            if (!json_path.empty()) WriteFileAtomically(json_path, report.ToJson().dump(1) + "\n");
            return report.ok() ? 0 : 1;
          }};
}

}  // namespace nook::cli
