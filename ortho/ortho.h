// Ortho products of the proxy (paper 4.3): DOM GeoTIFF and facade elevations, rendered in tiles,
// dodged, written block by block with GDAL. ortho/docs/ortho.md documents options and outputs.
//
// Pipeline per image: render tiles of at most tile_px (and the GL limit) -> RGBA tiles (alpha 0
// where no surface) -> [raw tiled GeoTIFF + luminance statistics, when dodging or balancing needs
// them first] -> dodge tile by tile -> final raster. Only a few tiles are ever in memory. Every output is written under a temporary name and
// renamed when complete.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mission.h"
#include "ortho/dodging.h"
#include "ortho/ortho_view.h"
#include "ortho/raster_io.h"
#include "renderer/renderer.h"

namespace nook {

struct OrthoOptions {
  OrthoViewSpec view;                 // dom | facade:AZ | facades
  double gsd_m = 0.0;                 // pixel size, > 0 (default: the mission's requirements.gsd_m)
  std::optional<PlaneExtent> extent;  // dom: proxy x0, y0, x1, y1; facade:AZ: u0, v0, u1, v1 (plane)
  int tile_px = 1024;                 // render tile side, [16, 16384]; capped to the GL limit
  DodgeOptions dodge;
  std::string facade_format = "png";  // png | tif | jpg (the DOM is always a GeoTIFF)
  GeoTiffOptions tiff;                // compression (deflate), block size, JPEG quality
  bool overviews = false;             // internal GeoTIFF overviews (DOM and tif facades)
  double grid_m = 0.0;                // facade metric grid spacing in metres; 0: none
  bool scale_bar = false;             // facade scale bar (bottom left)
  FacadeDetectionOptions facades;     // `facades` view plane detection
  double facade_margin_m = 1.0;       // facade image plane this far in front of the facade
  double facade_depth_m = 20.0;       // surfaces this far behind the facade plane still show
  RenderBackend backend = RenderBackend::kAuto;
  bool shading = false;               // false: albedo (textures already hold the light)
  int msaa_samples = 4;
  std::filesystem::path out_dir;      // required

  // Throws nook::InputError naming the option and the constraint.
  void Validate() const;
};

// Options from the mission: the `ortho` section (keys in docs/ortho.md, validated with JSON
// paths like "ortho.dodge.contrast") over the defaults; gsd_m defaults to requirements.gsd_m.
OrthoOptions ReadOrthoOptions(const Mission& mission);
// The views `nook run` makes: the mission's run.ortho_views (core/mission_checks.h RunSpec), parsed
// with OrthoViewSpec::Parse; errors name "run.ortho_views[i]" and the file.
std::vector<OrthoViewSpec> ReadRunOrthoViews(const Mission& mission);

// One written image.
struct OrthoImageResult {
  std::string name;                    // "dom", "facade_090", "facade_01"
  std::filesystem::path image;         // dom.tif, facade_01.png, ...
  std::filesystem::path world_file;    // .tfw / .pgw / .jgw
  std::filesystem::path sidecar;       // name.json
  int width_px = 0;
  int height_px = 0;
  std::array<double, 6> geotransform{};  // DOM: CRS; facades: facade u, v metres
  double gain = 1.0;                   // global balancing gain applied
  ImageStatistics before, after;       // luma statistics before / after dodging
};

struct OrthoSummary {
  std::vector<OrthoImageResult> images;
  std::string backend;          // renderer description
  std::string crs;              // DOM CRS; empty: local coordinates
  bool georeferenced = false;   // the DOM carries a CRS
  std::string message;          // e.g. "no proxy.crs: local GeoTIFF + world file"
  double megapixels = 0.0;      // written
  double seconds = 0.0;
};

// Renders and writes the products of `options.view` into options.out_dir (created). `mesh` is the
// mission's proxy, loaded in the proxy frame. Throws nook::InputError for bad options.
OrthoSummary RunOrtho(const Mission& mission, const Mesh& mesh, const OrthoOptions& options);
// Same with an explicit geo-reference (crs may be empty); for callers without a mission file.
OrthoSummary RunOrtho(const Mesh& mesh, const std::string& crs, const Eigen::Vector3d& offset_m,
                      const OrthoOptions& options);

// The grids `options.view` produces for `mesh` (DOM, one facade, or the detected facade planes).
std::vector<OrthoGrid> MakeOrthoGrids(const Mesh& mesh, const Eigen::Vector3d& offset_m, const OrthoOptions& options);

// Renders `grid` tile by tile (tiles of tile_px, capped to the GL limit) and hands each RGBA tile
// with its top-left pixel to `sink`, row-major tile order.
void RenderOrthoTiles(const Renderer& renderer, const OrthoGrid& grid, int tile_px,
                      const std::function<void(int x0, int y0, RgbaImage& tile)>& sink);
// The whole image in memory (tests, small images).
RgbaImage RenderOrthoImage(const Renderer& renderer, const OrthoGrid& grid, int tile_px);

}  // namespace nook
