// nook ortho MISSION.json --view dom|facade:AZ|facades --gsd G --dodge ... --out DIR: orthographic
// DOM GeoTIFF and facade elevations of the proxy (paper 4.3). ortho/docs/ortho.md has the details.
#include <cstdio>
#include <sstream>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "apps/stages.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/mission.h"
#include "ortho/ortho.h"

namespace nook::cli {
namespace {

PlaneExtent ParseExtent(const std::string& text) {
  std::stringstream stream(text);
  std::string item;
  std::vector<double> values;
  try {
    while (std::getline(stream, item, ',')) values.push_back(std::stod(item));
  } catch (const std::exception&) {
    values.clear();
  }
  if (values.size() != 4 || !(values[2] > values[0]) || !(values[3] > values[1])) {
    throw InputError("--extent " + text + ": must be x0,y0,x1,y1 with x1 > x0 and y1 > y0 (metres)");
  }
  return {values[0], values[1], values[2], values[3]};
}

}  // namespace

Command MakeOrthoCommand() {
  return {"ortho", "orthographic DOM (GeoTIFF) and facade images, tiled, dodged, geo-referenced",
          [](const std::vector<std::string>& args) {
            CLI::App app("nook ortho: orthographic DOM and facade images of the proxy", "nook ortho");
            std::string mission_path, out_dir, view, dodge, extent, backend, format, compression;
            double gsd = 0, grid = -1;
            int tile_px = 0;
            bool overviews = false, scale_bar = false, shading = false;
            app.add_option("mission", mission_path, "mission.json (proxy, CRS; its \"ortho\" section sets defaults)")
                ->required();
            app.add_option("--out", out_dir, "output directory")->required();
            app.add_option("--view", view, "dom (default), facade:AZ (looking toward azimuth AZ deg) or facades");
            app.add_option("--gsd", gsd, "pixel size in metres (default: the mission's requirements.gsd_m)");
            app.add_option("--dodge", dodge, "none (default), wallis or mask")
                ->check(CLI::IsMember({"none", "wallis", "mask"}));
            app.add_option("--extent", extent, "dom: x0,y0,x1,y1 (proxy frame); facade:AZ: u0,v0,u1,v1 (plane)");
            app.add_option("--tile-px", tile_px, "render tile side in pixels (default 1024, capped to the GL limit)");
            app.add_option("--format", format, "facade image format: png (default), tif or jpg")
                ->check(CLI::IsMember({"png", "tif", "jpg"}));
            app.add_option("--compression", compression, "GeoTIFF compression: deflate (default), jpeg or none")
                ->check(CLI::IsMember({"deflate", "jpeg", "none"}));
            app.add_flag("--overviews", overviews, "build internal GeoTIFF overviews");
            app.add_option("--grid", grid, "facades: metric grid every GRID metres (0: none)");
            app.add_flag("--scale-bar", scale_bar, "facades: draw a scale bar");
            app.add_flag("--shading", shading, "sun shading instead of albedo");
            app.add_option("--backend", backend, "auto, egl or osmesa")->check(CLI::IsMember({"auto", "egl", "osmesa"}));
            AddLogOptions(app);
            if (!ParseArguments(app, args)) return 0;

            const Mission mission = LoadMission(mission_path);
            OrthoOptions options = OrthoOptionsForView(mission, view);  // command-line options override it
            options.out_dir = out_dir;
            if (gsd != 0) options.gsd_m = gsd;
            if (!dodge.empty()) options.dodge.method = ParseDodgeMethod(dodge, "--dodge");
            if (!extent.empty()) options.extent = ParseExtent(extent);
            if (tile_px != 0) options.tile_px = tile_px;
            if (!format.empty()) options.facade_format = format;
            if (!compression.empty()) options.tiff.compression = ParseTiffCompression(compression, "--compression");
            if (overviews) options.overviews = true;
            if (grid >= 0) options.grid_m = grid;
            if (scale_bar) options.scale_bar = true;
            if (shading) options.shading = true;
            if (!backend.empty()) options.backend = ParseRenderBackend(backend);
            const OrthoSummary summary = RunOrthoStage(mission, options);
            for (const OrthoImageResult& image : summary.images) {
              std::printf("%s: %d x %d px at %.4g m, block-mean std %.2f -> %.2f -> %s\n", image.name.c_str(),
                          image.width_px, image.height_px, options.gsd_m, image.before.block_mean_std,
                          image.after.block_mean_std, image.image.string().c_str());
            }
            if (!summary.message.empty()) std::printf("note: %s\n", summary.message.c_str());
            std::printf("%zu image(s), %.1f Mpx with %s in %.1f s (%s)\n", summary.images.size(), summary.megapixels,
                        summary.backend.c_str(), summary.seconds,
                        summary.georeferenced ? summary.crs.c_str() : "no CRS");
            // A view with nothing to show (a statue has no facade plane) is the model's, not an error.
            if (summary.images.empty()) {
              NOOK_LOG(kWarning) << "the " << (view.empty() ? "mission's" : view) << " view has nothing to show: no image written";
            }
            return 0;
          }};
}

}  // namespace nook::cli
