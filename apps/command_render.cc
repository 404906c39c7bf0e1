// nook render PLAN.json --out DIR: synthesise every planned photo as an image set.
#include <cstdio>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/stages.h"
#include "core/error.h"
#include "renderer/image_set.h"

namespace nook::cli {
namespace {

// Named apart from command_evaluate.cc's ParseShard: both compile into one unity source.
void ParseRenderShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    *index = std::stoi(text.substr(0, slash));
    *count = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError("--shard " + text + ": must be K/N, e.g. 0/4");
  }
}

}  // namespace

Command MakeRenderCommand() {
  return {"render", "render every planned photo off-screen (images, COLMAP model, cameras.json)",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook render: synthesise every planned photo as an image set", "nook render");
            std::string plan_path, backend = "auto", outputs = "color", shard;
            ImageSetOptions options;
            std::string out_dir;
            app.add_option("plan", plan_path, "plan.json written by nook plan or nook baseline")->required();
            app.add_option("--out", out_dir, "output directory")->required();
            app.add_option("--backend", backend, "auto, egl or osmesa")->check(CLI::IsMember({"auto", "egl", "osmesa"}));
            app.add_option("--scale", options.scale, "image size relative to the camera (e.g. 0.25)");
            app.add_option("--width", options.width_px, "image width in pixels (height keeps the aspect)");
            app.add_option("--outputs", outputs, "comma list of color, depth, normal, id");
            app.add_option("--strip", options.strip, "render only this strip id");
            app.add_option("--shard", shard, "K/N: render the images i with i mod N == K");
            app.add_option("--format", options.format, "jpg or png")->check(CLI::IsMember({"jpg", "png"}));
            app.add_option("--jpeg-quality", options.jpeg_quality, "JPEG quality 1-100");
            app.add_flag("--no-shading", [&](int64_t) { options.render.shading = false; }, "render albedo");
            app.add_flag("--no-world-detail", [&](int64_t) { options.render.world_detail = false; },
                         "render the bundled assets' tiling textures without their world-space detail");
            app.add_flag("--no-overview", [&](int64_t) { options.overview = options.contact_sheet = false; },
                         "skip the contact sheet and overview");
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;
            options.out_dir = out_dir;
            options.render.backend = ParseRenderBackend(backend);
            ParseImageOutputs(outputs, &options);
            if (!shard.empty()) ParseRenderShard(shard, &options.shard_index, &options.shard_count);
            const ImageSetSummary summary = RunRenderStage({plan_path, options});
            // Images already on disk are reused (resumable runs), not re-rendered.
            std::printf("rendered %d, reused %d already rendered, of %d images (%d x %d) with %s in %.1f s -> %s\n",
                        summary.rendered, summary.skipped, summary.selected, summary.width_px, summary.height_px,
                        summary.backend.c_str(), summary.seconds, out_dir.c_str());
            return 0;
          }};
}

}  // namespace nook::cli
