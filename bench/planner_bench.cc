// Plans the whole Delfshaven district (853 LoD2 buildings, `auto` extraction) and prints the time
// of each stage and the viewpoint count. Goal: planning under 10 s on the 2-core CI machine.
//   bench_planner [MESH.obj] [GSD_M]   (defaults: ../shared/data/rotterdam_delfshaven_lod2, 5 mm)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/ray_caster.h"
#include "refinement/refine.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  try {
    nook::SetLogLevel(nook::LogLevel::kError);
    fs::path mesh_path = argc > 1 ? fs::path(argv[1]) : fs::path();
    if (mesh_path.empty()) {
      const char* data = std::getenv("NOOK_SHARED_DATA_DIR");
      const fs::path root = data != nullptr ? fs::path(data) : fs::path(NOOK_BENCH_SHARED_DATA_DIR);
      mesh_path = root / "rotterdam_delfshaven_lod2" / "delfshaven_lod2.obj";
    }
    const double gsd_m = argc > 2 ? std::atof(argv[2]) : 0.005;
    if (!fs::exists(mesh_path)) {
      std::fprintf(stderr, "bench_planner: %s not found (pass the mesh or set NOOK_SHARED_DATA_DIR)\n",
                   mesh_path.c_str());
      return 1;
    }
    using Clock = std::chrono::steady_clock;
    auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    const nlohmann::json document = {{"proxy", {{"path", fs::absolute(mesh_path).string()}}},
                                     {"camera", {{"preset", "dji_p4rtk"}}},
                                     {"requirements", {{"gsd_m", gsd_m}}},
                                     {"objects", nlohmann::json::array({{{"type", "auto"}}})}};
    const nook::Mission mission = nook::ParseMission(document, fs::temp_directory_path() / "bench_planner.json");
    const auto t0 = Clock::now();
    const nook::Mesh mesh = nook::LoadMesh(mission.proxy.path);
    const auto t1 = Clock::now();
    const nook::RayCaster caster(mesh);
    const auto t2 = Clock::now();
    const nook::Plan plan = nook::refinement::PlanAndRefine(mission, mesh, caster);
    const auto t3 = Clock::now();
    const nlohmann::json& object = plan.objects[0];
    std::printf("mesh: %s (%d triangles)\n", mesh_path.filename().c_str(), mesh.NumTriangles());
    std::printf("GSD %.4g m, stand-off %.3f m\n", gsd_m, plan.stand_off_m);
    std::printf("load %.3f s, BVH %.3f s, plan %.3f s (goal < 10 s)\n", seconds(t0, t1), seconds(t1, t2),
                seconds(t2, t3));
    std::printf("buildings %d, line objects %d, strips %zu, viewpoints %d, warnings %zu\n",
                object.value("buildings", 0), object.value("line_objects", 0), plan.strips.size(),
                plan.NumViewpoints(), plan.warnings.size());
    if (plan.stats.contains("gap_filling")) {
      const nlohmann::json& gaps = plan.stats["gap_filling"];
      std::printf("gap filling: %d viewpoints added in %d rounds (%d candidates), target coverage %.1f %% -> %.1f %%\n",
                  gaps.value("viewpoints_added", 0), gaps.value("rounds", 0), gaps.value("candidates", 0),
                  100 * gaps.value("coverage_before", 0.0), 100 * gaps.value("coverage_after", 0.0));
    }
    return seconds(t2, t3) < 10.0 ? 0 : 2;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "bench_planner: %s\n", error.what());
    return 1;
  }
}
