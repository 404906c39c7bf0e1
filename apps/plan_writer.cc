#include "apps/plan_writer.h"

#include <cstdio>
#include <system_error>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/mission_checks.h"
#include "core/logging.h"
#include "planner/exports.h"
#include "preflight/preflight.h"

namespace nook::cli {

namespace {

// The first lines of a list on stderr, then how many more and where they all are: a pilot reads
// the first few, a district can have hundreds.
void PrintSome(const char* label, const std::vector<std::string>& lines, const std::string& where) {
  constexpr size_t kShown = 8;
  for (size_t i = 0; i < lines.size() && i < kShown; ++i) std::fprintf(stderr, "%s: %s\n", label, lines[i].c_str());
  if (lines.size() > kShown) {
    std::fprintf(stderr, "%s: ... and %zu more (%s)\n", label, lines.size() - kShown, where.c_str());
  }
}

}  // namespace

void CheckMissionOrThrow(const Mission& mission, const Mesh& mesh) {
  const MissionChecks checks = CheckMissionAgainstModel(mission, mesh);
  for (const std::string& warning : checks.warnings) NOOK_LOG(kWarning) << warning;
  checks.ThrowIfErrors();
}

PlanOutcome FinishPlan(const Mission& mission, const Mesh& mesh, const RayCaster& caster, Plan* plan,
                       const std::filesystem::path& dir) {
  const std::filesystem::path plan_path = dir / "plan.json";
  std::error_code error;
  if (std::filesystem::equivalent(plan_path, mission.file, error)) {
    throw InputError(mission.file.string() + ": the plan would overwrite the mission file; choose another --out folder");
  }
  PlanOutcome outcome;
  outcome.path = planner::BuildFlightPath(mission, caster, plan);
  // The transformation every geo-referenced export uses, with the accuracy PROJ states for it.
  if (!mission.proxy.crs.empty()) plan->stats["georeference"] = Georeference(mission.proxy.crs, mission.proxy.offset_m).Report();
  CreateDirectories(dir);
  WritePlan(*plan, plan_path);
  PrintSome("infeasible", outcome.path.infeasible, "plan.json stats.infeasible lists them");
  if (!outcome.path.ok) {
    outcome.exit_code = 1;
    return outcome;
  }
  // The independent preflight (nook check) of exactly what would be exported.
  const preflight::PreflightReport report = preflight::CheckPlan(*plan, mission, mesh, caster);
  for (const preflight::Violation& v : report.violations) {
    if (v.rule == preflight::kRuleFeasible) continue;  // said above, sortie by sortie
    outcome.violations.push_back(v.rule + ": " + v.message);
  }
  PrintSome("preflight", outcome.violations, "nook check " + plan_path.string() + " lists them");
  for (const std::string& warning : report.warnings) NOOK_LOG(kWarning) << "preflight: " << warning;
  NOOK_LOG(kInfo) << report.BriefReport();
  if (!outcome.path.feasible || !outcome.violations.empty()) {
    std::fprintf(stderr,
                 "%s: the plan cannot be flown as it is (%zu sortie limit(s) broken, %zu preflight violation(s)); "
                 "no flight-controller file written. Give more take-off sites (flight.takeoff_m), a larger "
                 "flight.battery_minutes, or split the objects.\n",
                 plan_path.c_str(), outcome.path.infeasible.size(), outcome.violations.size());
    outcome.exit_code = 2;
    return outcome;
  }
  const planner::ExportSummary exports = planner::WriteFlightExports(*plan, mission, dir);
  if (!exports.message.empty()) NOOK_LOG(kWarning) << exports.message;
  for (const std::string& skipped : exports.skipped) NOOK_LOG(kWarning) << "not written: " << skipped;
  for (const std::string& warning : exports.warnings) NOOK_LOG(kWarning) << warning;
  return outcome;
}

}  // namespace nook::cli
