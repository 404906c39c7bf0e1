// nook rehearse PLAN.json --out DIR: render planned photos and reconstruct them with COLMAP, to see
// before flying whether they hold (apps/rehearsal.h).
#include <cstdio>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/rehearsal.h"

namespace nook::cli {

Command MakeRehearseCommand() {
  return {"rehearse", "reconstruct rendered planned photos with COLMAP (CPU) and check them against the plan",
          [](const std::vector<std::string>& args) {
            CLI::App app(
                "nook rehearse: render a plan's photos, reconstruct them with COLMAP and compare with the plan\n"
                "  nook rehearse plan.json --out rehearsal --strips o0_s00,o6_s00 --max-images 30",
                "nook rehearse");
            RehearsalOptions options;
            std::string plan, out_dir, render_dir, strips;
            app.add_option("plan", plan, "plan.json written by nook plan or nook baseline")->required();
            app.add_option("--out", out_dir, "output directory")->required();
            app.add_option("--strips", strips, "comma list of strip ids to rehearse (default: all)");
            app.add_option("--max-images", options.max_images, "thin each strip evenly to at most N photos in all");
            app.add_option("--width", options.width_px, "render width in pixels (default 1600)");
            app.add_option("--threads", options.threads, "COLMAP threads (default 1)");
            app.add_option("--render", render_dir, "reuse this `nook render` folder of the plan instead of rendering");
            app.add_option("--features", options.max_features, "SIFT features per photo (default 4096)");
            app.add_option("--colmap", options.colmap, "COLMAP executable (default: colmap on PATH)");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            options.plan = plan;
            options.out_dir = out_dir;
            options.render_dir = render_dir;
            std::stringstream list(strips);
            for (std::string id; std::getline(list, id, ',');) {
              if (!id.empty()) options.strips.push_back(id);
            }
            const RehearsalResult r = RunRehearsalStage(options);
            std::printf("registered %d of %d photos (%.1f %%) in the largest of %d models\n", r.registered, r.images,
                        100 * r.registered_share, r.models);
            std::printf("camera-centre error after a similarity fit (scale %.4f): mean %.4f m, max %.4f m = %.3f %% "
                        "(max %.3f %%) of the mean distance %.2f m\n",
                        r.scale, r.centre_error_mean_m, r.centre_error_max_m, 100 * r.centre_error_mean_share,
                        100 * r.centre_error_max_share, r.mean_distance_m);
            std::printf("mapper: %d points, reprojection error %.3f px, track length %.2f; planned poses: %d points, "
                        "%.3f px, track %.2f\n",
                        r.mapped.points, r.mapped.mean_reprojection_error_px, r.mapped.mean_track_length,
                        r.known_poses.points, r.known_poses.mean_reprojection_error_px, r.known_poses.mean_track_length);
            for (const auto& object : r.per_object) {
              std::printf("  %-24s predicted %8.1f m2, reconstructed %8.1f m2, agreement %.2f, %d points\n",
                          object["group"].get<std::string>().c_str(), object["predicted_area_m2"].get<double>(),
                          object["reconstructed_area_m2"].get<double>(), object["agreement"].get<double>(),
                          object["sparse_points"].get<int>());
            }
            std::printf("%s (goals: >= 95 %% registered, mean centre error < 1 %% of the distance) -> %s\n",
                        r.passed ? "PASS" : "FAIL", (options.out_dir / "rehearsal.json").c_str());
            return r.passed ? 0 : 1;
          }};
}

}  // namespace nook::cli
