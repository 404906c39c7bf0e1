#include "ortho/ortho.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unistd.h>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_reader.h"
#include "core/logging.h"
#include "core/mission_checks.h"
#include "core/progress.h"

namespace nook {
namespace fs = std::filesystem;
namespace {

nlohmann::json StatisticsJson(const ImageStatistics& s) {
  return {{"block_mean_std", s.block_mean_std}, {"gradient_energy", s.gradient_energy},
          {"mean_luminance", s.mean_luminance}, {"blocks_64px", s.blocks}};
}

// The effective dodging parameters of one image (every default written out, docs/ortho.md).
nlohmann::json DodgeJson(const DodgeOptions& o, const Dodger& dodger, double gain) {
  nlohmann::json j = {{"method", DodgeMethodName(o.method)}, {"gain", gain}, {"balance", o.balance},
                      {"grey", o.grey}};
  if (o.method != DodgeMethod::kNone) {
    j.update({{"target_mean", o.target_mean}, {"target_std", o.target_std}, {"brightness", o.brightness},
              {"contrast", o.contrast}, {"max_gain", o.max_gain},
              {"multiplier_range", {dodger.min_multiplier(), dodger.max_multiplier()}}});
  }
  if (o.method == DodgeMethod::kWallis) j["window_px"] = o.window_px;
  if (o.method == DodgeMethod::kMask) j["mask_sigma_px"] = o.mask_sigma_px;
  if (o.grey) j.update({{"grey_sigma_px", o.grey_sigma_px}, {"grey_sigma_luma", o.grey_sigma_luma}});
  return j;
}

nlohmann::json VectorJson(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

// Removes the temporaries of a run however it ends.
struct TemporaryFiles {
  std::vector<fs::path> paths;
  ~TemporaryFiles() {
    std::error_code ignored;
    for (const fs::path& path : paths) fs::remove(path, ignored);
  }
};

// Overlays for line drawing on facades: grid lines every grid_m and a scale bar, in plane metres.
void DrawOverlay(const OrthoGrid& grid, const OrthoOptions& options, int x0, int y0, RgbaImage* tile) {
  const double s = grid.pixel_size_m;
  auto set = [&](int x, int y, uint8_t value) {
    uint8_t* p = tile->Pixel(x, y);
    p[0] = p[1] = p[2] = value;
    p[3] = 255;
  };
  if (options.grid_m > 0) {
    // A pixel holds a line when a multiple of grid_m falls inside it.
    for (int x = 0; x < tile->width; ++x) {
      const double u = grid.u0_m + (x0 + x) * s;
      if (std::floor((u + s) / options.grid_m) != std::floor(u / options.grid_m)) {
        for (int y = 0; y < tile->height; ++y) set(x, y, 40);
      }
    }
    for (int y = 0; y < tile->height; ++y) {
      const double v = grid.v1_m - (y0 + y) * s;
      if (std::floor(v / options.grid_m) != std::floor((v - s) / options.grid_m)) {
        for (int x = 0; x < tile->width; ++x) set(x, y, 40);
      }
    }
  }
  if (options.scale_bar) {
    // The largest 1-2-5 length under a fifth of the width, in five black/white segments.
    const double target = 0.2 * grid.width_px * s;
    double length = std::pow(10.0, std::floor(std::log10(target)));
    for (double f : {5.0, 2.0}) {
      if (length * f <= target) {
        length *= f;
        break;
      }
    }
    const int margin = std::max(4, grid.width_px / 100);
    const int bar_w = static_cast<int>(std::lround(length / s));
    const int bar_h = std::max(3, grid.height_px / 150);
    const int top = grid.height_px - margin - bar_h;
    for (int y = std::max(0, top - y0); y < std::min(tile->height, top + bar_h - y0); ++y) {
      for (int x = std::max(0, margin - x0); x < std::min(tile->width, margin + bar_w - x0); ++x) {
        const int segment = (x0 + x - margin) * 5 / std::max(1, bar_w);
        set(x, y, segment % 2 ? 255 : 0);
      }
    }
  }
}

// Writes `source` (a finished GeoTIFF) as the final image in `format`.
void Finalise(const fs::path& source, const fs::path& target, const std::string& format, int jpeg_quality) {
  if (format == "tif") {
    std::error_code error;
    fs::rename(source, target, error);
    if (error) throw Error(target.string() + ": cannot rename: " + error.message());
    return;
  }
  WriteFileAtomically(target, [&](const fs::path& temporary) { CopyRaster(source, temporary, format, jpeg_quality); });
}

}  // namespace

void OrthoOptions::Validate() const {
  if (!(gsd_m > 0) || !std::isfinite(gsd_m)) throw InputError("--gsd = " + std::to_string(gsd_m) + ": must be > 0");
  if (tile_px < 16 || tile_px > 16384) throw InputError("--tile-px = " + std::to_string(tile_px) + ": must be in [16, 16384]");
  if (facade_format != "png" && facade_format != "tif" && facade_format != "jpg") {
    throw InputError("format = \"" + facade_format + "\": must be png, tif or jpg");
  }
  if (tiff.block_px < 16 || tiff.block_px > 4096 || tiff.block_px % 16) {
    throw InputError("block_px = " + std::to_string(tiff.block_px) + ": must be a multiple of 16 in [16, 4096]");
  }
  if (tiff.jpeg_quality < 1 || tiff.jpeg_quality > 100) throw InputError("jpeg_quality: must be in [1, 100]");
  if (grid_m < 0) throw InputError("grid_m = " + std::to_string(grid_m) + ": must be >= 0");
  if (facade_margin_m < 0 || !(facade_depth_m > 0)) throw InputError("facade margin_m must be >= 0 and depth_m > 0");
  if (extent && view.kind == OrthoViewKind::kFacades) throw InputError("--extent: not allowed with --view facades");
  if (extent && (!(extent->u1 > extent->u0) || !(extent->v1 > extent->v0))) {
    throw InputError("--extent: must be x0,y0,x1,y1 with x1 > x0 and y1 > y0");
  }
  if (out_dir.empty()) throw InputError("--out: an output directory is required");
  dodge.Validate();
}

OrthoOptions ReadOrthoOptions(const Mission& mission) {
  OrthoOptions options;
  options.gsd_m = mission.requirements.gsd_m;
  if (mission.ortho.is_null()) return options;
  const std::string file = mission.file.string();
  const JsonReader root(mission.ortho, file, "ortho");
  // The value parsers shared with the command line name the path but not the file.
  auto with_file = [&](const auto& parse) {
    try {
      return parse();
    } catch (const InputError& error) {
      throw InputError(file + ": " + error.what());
    }
  };
  root.ExpectObject();
  root.ExpectOnlyKeys({"view", "gsd_m", "extent_m", "tile_px", "format", "compression", "jpeg_quality", "block_px",
                       "overviews", "grid_m", "scale_bar", "shading", "msaa_samples", "backend", "facade", "dodge"});
  if (root.Has("view")) {
    options.view = with_file([&] { return OrthoViewSpec::Parse(root.String("view"), root.PathOf("view")); });
  }
  if (root.Has("gsd_m")) {
    options.gsd_m = root.Positive("gsd_m");
    if (options.gsd_m > 1.0) {
      root.FailAt("gsd_m", "= " + ShortJson(mission.ortho["gsd_m"]) + ": must be in (0, 1] (metres per pixel)");
    }
  }
  if (root.Has("extent_m")) {
    const std::vector<double> e = root.NumberList("extent_m");
    if (e.size() != 4 || !(e[2] > e[0]) || !(e[3] > e[1])) root.FailAt("extent_m", "must be [x0, y0, x1, y1] with x1 > x0, y1 > y0");
    if (options.view.kind == OrthoViewKind::kFacades) root.FailAt("extent_m", "not allowed with view \"facades\"");
    options.extent = PlaneExtent{e[0], e[1], e[2], e[3]};
  }
  if (root.Has("tile_px")) {
    root.InRange("tile_px", 16, 16384, false);
    options.tile_px = root.Integer("tile_px");
  }
  options.facade_format = root.String("format", options.facade_format);
  if (options.facade_format != "png" && options.facade_format != "tif" && options.facade_format != "jpg") {
    root.FailAt("format", "= \"" + options.facade_format + "\": must be png, tif or jpg");
  }
  if (root.Has("compression")) {
    options.tiff.compression =
        with_file([&] { return ParseTiffCompression(root.String("compression"), root.PathOf("compression")); });
  }
  if (root.Has("jpeg_quality")) {
    root.InRange("jpeg_quality", 1, 100, false);
    options.tiff.jpeg_quality = root.Integer("jpeg_quality");
  }
  if (root.Has("block_px")) {
    root.InRange("block_px", 16, 4096, false);
    options.tiff.block_px = root.Integer("block_px");
    if (options.tiff.block_px % 16) root.FailAt("block_px", "= " + ShortJson(mission.ortho["block_px"]) + ": must be a multiple of 16");
  }
  options.overviews = root.Bool("overviews", options.overviews);
  if (root.Has("grid_m")) options.grid_m = root.InRange("grid_m", 0, 1000, false);
  options.scale_bar = root.Bool("scale_bar", options.scale_bar);
  options.shading = root.Bool("shading", options.shading);
  if (root.Has("msaa_samples")) {
    root.InRange("msaa_samples", 0, 16, false);
    options.msaa_samples = root.Integer("msaa_samples");
  }
  if (root.Has("backend")) {
    options.backend = with_file([&] {
      try {
        return ParseRenderBackend(root.String("backend"));
      } catch (const InputError&) {
        throw InputError(root.PathOf("backend") + " = " + ShortJson(mission.ortho["backend"]) +
                         ": must be auto, egl or osmesa");
      }
    });
  }
  if (root.Has("facade")) {
    const JsonReader f = root.Child("facade");
    f.ExpectOnlyKeys({"margin_m", "depth_m", "min_area_m2", "max_planes", "max_tilt_deg", "merge_distance_m"});
    if (f.Has("margin_m")) options.facade_margin_m = f.InRange("margin_m", 0, 1000, false);
    if (f.Has("depth_m")) {
      options.facade_depth_m = f.Positive("depth_m");
      if (options.facade_depth_m > 1e4) f.FailAt("depth_m", "= " + ShortJson(f.value()["depth_m"]) + ": must be in (0, 10000]");
    }
    if (f.Has("min_area_m2")) options.facades.min_area_m2 = f.InRange("min_area_m2", 0, 1e6, false);
    if (f.Has("max_planes")) {
      f.InRange("max_planes", 1, 1000, false);
      options.facades.max_planes = f.Integer("max_planes");
    }
    if (f.Has("max_tilt_deg")) options.facades.max_tilt_deg = f.InRange("max_tilt_deg", 0, 45, false);
    if (f.Has("merge_distance_m")) options.facades.merge_distance_m = f.InRange("merge_distance_m", 0, 20, false);
  }
  if (root.Has("dodge")) {
    const JsonReader d = root.Child("dodge");
    d.ExpectOnlyKeys({"method", "target_mean", "target_std", "brightness", "contrast", "window_px", "max_gain",
                      "mask_sigma_px", "balance", "grey", "grey_sigma_px", "grey_sigma_luma"});
    DodgeOptions& o = options.dodge;
    if (d.Has("method")) o.method = with_file([&] { return ParseDodgeMethod(d.String("method"), d.PathOf("method")); });
    o.target_mean = d.Number("target_mean", o.target_mean);
    o.target_std = d.Number("target_std", o.target_std);
    o.brightness = d.Number("brightness", o.brightness);
    o.contrast = d.Number("contrast", o.contrast);
    o.window_px = d.Integer("window_px", o.window_px);
    o.max_gain = d.Number("max_gain", o.max_gain);
    o.mask_sigma_px = d.Number("mask_sigma_px", o.mask_sigma_px);
    o.balance = d.Bool("balance", o.balance);
    o.grey = d.Bool("grey", o.grey);
    o.grey_sigma_px = d.Number("grey_sigma_px", o.grey_sigma_px);
    o.grey_sigma_luma = d.Number("grey_sigma_luma", o.grey_sigma_luma);
    try {
      o.Validate();
    } catch (const InputError& error) {
      throw InputError(file + ": ortho." + error.what());
    }
  }
  return options;
}

std::vector<OrthoViewSpec> ReadRunOrthoViews(const Mission& mission) {
  const std::string file = mission.file.string();
  const RunSpec run = ReadRunSpec(mission.run, file);
  std::vector<OrthoViewSpec> views;
  for (size_t i = 0; i < run.ortho_views.size(); ++i) {
    try {
      views.push_back(OrthoViewSpec::Parse(run.ortho_views[i], "run.ortho_views[" + std::to_string(i) + "]"));
    } catch (const InputError& error) {
      throw InputError(file + ": " + error.what());
    }
  }
  return views;
}

std::vector<OrthoGrid> MakeOrthoGrids(const Mesh& mesh, const Eigen::Vector3d& offset_m, const OrthoOptions& options) {
  switch (options.view.kind) {
    case OrthoViewKind::kDom: return {MakeDomGrid(mesh, offset_m, options.gsd_m, options.extent)};
    case OrthoViewKind::kFacade:
      return {MakeFacadeGrid(mesh, offset_m, options.view.azimuth_deg, options.gsd_m, options.extent)};
    case OrthoViewKind::kFacades: {
      std::vector<OrthoGrid> grids;
      const std::vector<FacadePlane> planes = DetectFacadePlanes(mesh, options.facades);
      for (size_t i = 0; i < planes.size(); ++i) {
        OrthoGrid grid = MakeFacadePlaneGrid(planes[i], offset_m, options.gsd_m, options.facade_margin_m,
                                             options.facade_depth_m);
        char name[32];
        std::snprintf(name, sizeof name, "facade_%02zu", i + 1);
        grid.name = name;
        grids.push_back(grid);
      }
      return grids;
    }
  }
  return {};
}

void RenderOrthoTiles(const Renderer& renderer, const OrthoGrid& grid, int tile_px,
                      const std::function<void(int x0, int y0, RgbaImage& tile)>& sink) {
  const int tile = std::max(16, std::min(tile_px, renderer.MaxImageSize()));
  RenderRequest request;
  request.color = request.triangle_id = true;
  for (int y0 = 0; y0 < grid.height_px; y0 += tile) {
    for (int x0 = 0; x0 < grid.width_px; x0 += tile) {
      const int w = std::min(tile, grid.width_px - x0), h = std::min(tile, grid.height_px - y0);
      const RenderedImage rendered = renderer.RenderOrthographic(grid.TileView(x0, y0, w, h), request);
      RgbaImage rgba(w, h);
      const size_t n = static_cast<size_t>(w) * h;
      for (size_t i = 0; i < n; ++i) {
        if (!rendered.triangle_id[i]) continue;  // nothing there: transparent black
        uint8_t* p = &rgba.rgba[4 * i];
        p[0] = rendered.color[3 * i];
        p[1] = rendered.color[3 * i + 1];
        p[2] = rendered.color[3 * i + 2];
        p[3] = 255;
      }
      sink(x0, y0, rgba);
    }
  }
}

RgbaImage RenderOrthoImage(const Renderer& renderer, const OrthoGrid& grid, int tile_px) {
  RgbaImage image(grid.width_px, grid.height_px);
  RenderOrthoTiles(renderer, grid, tile_px, [&](int x0, int y0, RgbaImage& tile) {
    for (int y = 0; y < tile.height; ++y) {
      std::copy_n(tile.Pixel(0, y), 4 * tile.width, image.Pixel(x0, y0 + y));
    }
  });
  return image;
}

OrthoSummary RunOrtho(const Mission& mission, const Mesh& mesh, const OrthoOptions& options) {
  return RunOrtho(mesh, mission.proxy.crs, mission.proxy.offset_m, options);
}

OrthoSummary RunOrtho(const Mesh& mesh, const std::string& crs, const Eigen::Vector3d& offset_m,
                      const OrthoOptions& options) {
  options.Validate();
  const auto start = std::chrono::steady_clock::now();
  if (!crs.empty() && CrsWkt(crs).empty()) throw InputError("proxy.crs: unknown CRS \"" + crs + "\"");
  CreateDirectories(options.out_dir);
  // Staging rasters of a run that was killed (they can be tens of MB).
  if (const int stale = RemoveStaleTemporaries(options.out_dir); stale > 0) {
    NOOK_LOG(kInfo) << options.out_dir.string() << ": removed " << stale << " staging file(s) a killed run left behind";
  }
  const std::vector<OrthoGrid> grids = MakeOrthoGrids(mesh, offset_m, options);
  OrthoSummary summary;
  const bool dom = options.view.kind == OrthoViewKind::kDom;
  summary.crs = dom ? crs : "";
  summary.georeferenced = dom && !crs.empty();
  if (dom && crs.empty()) summary.message = "no proxy.crs: local GeoTIFF (proxy frame + offset_m) + world file";
  if (grids.empty()) {
    summary.message = "no facade plane found (none of at least " + std::to_string(options.facades.min_area_m2) + " m2)";
    return summary;
  }

  RenderOptions render_options;
  render_options.backend = options.backend;
  render_options.shading = options.shading;
  render_options.msaa_samples = options.msaa_samples;
  const Renderer renderer(mesh, render_options);
  summary.backend = renderer.Description();
  const int tile_px = std::max(16, std::min(options.tile_px, renderer.MaxImageSize()));
  NOOK_LOG(kInfo) << "ortho " << options.view.Name() << ": " << grids.size() << " image(s) at " << options.gsd_m
                  << " m, tiles of " << tile_px << " px, dodge " << DodgeMethodName(options.dodge.method) << ", "
                  << summary.backend;

  int64_t tiles = 0;
  for (const OrthoGrid& g : grids) {
    tiles += static_cast<int64_t>((g.width_px + tile_px - 1) / tile_px) * ((g.height_px + tile_px - 1) / tile_px);
  }
  // Without dodging or balancing the statistics are not needed first: render straight into the
  // output (one pass); else pass 1 renders into raw rasters and gathers the statistics.
  const bool one_pass = options.dodge.method == DodgeMethod::kNone && !options.dodge.grey &&
                        (grids.size() == 1 || !options.dodge.balance);
  ProgressReporter progress("ortho tiles", (one_pass ? 1 : 2) * tiles);
  TemporaryFiles temporaries;
  const std::string format = dom ? "tif" : options.facade_format;

  GeoTiffOptions raw_options;
  raw_options.compression = TiffCompression::kDeflate;  // cheap for empty areas; lossless
  std::vector<LuminanceGrid> luma;
  std::vector<StatisticsAccumulator> before;
  std::vector<fs::path> raw_paths;
  for (const OrthoGrid& g : grids) {
    luma.emplace_back(g.width_px, g.height_px);
    before.emplace_back(g.width_px, g.height_px);
    if (one_pass) continue;
    raw_paths.push_back(options.out_dir / ("." + g.name + ".raw" + std::to_string(getpid()) + ".tif"));
    temporaries.paths.push_back(raw_paths.back());
    auto raw = RasterFile::CreateGeoTiff(raw_paths.back(), g.width_px, g.height_px, raw_options);
    RenderOrthoTiles(renderer, g, tile_px, [&](int x0, int y0, RgbaImage& tile) {
      luma.back().Add(x0, y0, tile);
      before.back().Add(x0, y0, tile);
      raw->Write(x0, y0, tile);
      progress.Advance();
    });
    raw->Close();
  }
  std::vector<const LuminanceGrid*> grid_pointers;
  for (const LuminanceGrid& l : luma) grid_pointers.push_back(&l);
  const std::vector<double> gains = BalanceGains(grid_pointers, options.dodge);

  // Pass 2: dodge tile by tile (coefficients from the whole-image statistics), overlay, write.
  for (size_t i = 0; i < grids.size(); ++i) {
    const OrthoGrid& g = grids[i];
    const Dodger dodger(options.dodge, luma[i], gains[i]);
    StatisticsAccumulator after(g.width_px, g.height_px);
    const fs::path image_path = options.out_dir / (g.name + "." + format);
    const fs::path staged = options.out_dir / ("." + g.name + ".stage" + std::to_string(getpid()) + ".tif");
    temporaries.paths.push_back(staged);
    {
      GeoTiffOptions tiff = options.tiff;
      if (format != "tif") tiff.compression = TiffCompression::kDeflate;  // staging for PNG/JPEG
      auto out = RasterFile::CreateGeoTiff(staged, g.width_px, g.height_px, tiff);
      out->SetGeoTransform(g.GeoTransform());
      if (summary.georeferenced) out->SetCrs(crs);
      auto finish_tile = [&](int x0, int y0, RgbaImage& tile, bool dodged = false) {
        if (one_pass) before[i].Add(x0, y0, tile);
        if (!dodged) dodger.Apply(x0, y0, &tile);
        after.Add(x0, y0, tile);
        if (!dom) DrawOverlay(g, options, x0, y0, &tile);
        out->Write(x0, y0, tile);
        progress.Advance();
      };
      if (one_pass) {
        RenderOrthoTiles(renderer, g, tile_px, [&](int x0, int y0, RgbaImage& tile) { finish_tile(x0, y0, tile); });
      } else {
        auto raw = RasterFile::Open(raw_paths[i]);
        // The grey filter needs a halo of context around each tile: read it, filter, crop.
        const int halo = options.dodge.HaloPx();
        for (int y0 = 0; y0 < g.height_px; y0 += tile_px) {
          for (int x0 = 0; x0 < g.width_px; x0 += tile_px) {
            const int w = std::min(tile_px, g.width_px - x0), h = std::min(tile_px, g.height_px - y0);
            if (halo == 0) {
              RgbaImage tile = raw->Read(x0, y0, w, h);
              finish_tile(x0, y0, tile);
              continue;
            }
            const int hx0 = std::max(0, x0 - halo), hy0 = std::max(0, y0 - halo);
            const int hx1 = std::min(g.width_px, x0 + w + halo), hy1 = std::min(g.height_px, y0 + h + halo);
            RgbaImage wide = raw->Read(hx0, hy0, hx1 - hx0, hy1 - hy0);
            dodger.Apply(hx0, hy0, &wide);
            RgbaImage tile(w, h);
            for (int y = 0; y < h; ++y) std::copy_n(wide.Pixel(x0 - hx0, y0 - hy0 + y), 4 * w, tile.Pixel(0, y));
            finish_tile(x0, y0, tile, /*dodged=*/true);
          }
        }
      }
      if (options.overviews && format == "tif") out->BuildOverviews();
      out->Close();
    }
    Finalise(staged, image_path, format, options.tiff.jpeg_quality);

    OrthoImageResult result;
    result.name = g.name;
    result.image = image_path;
    result.width_px = g.width_px;
    result.height_px = g.height_px;
    result.geotransform = g.GeoTransform();
    result.gain = gains[i];
    result.before = before[i].Result();
    result.after = after.Result();
    result.world_file = fs::path(image_path).replace_extension(WorldFileExtension(image_path));
    WriteFileAtomically(result.world_file, WorldFileText(result.geotransform));

    nlohmann::json sidecar = {
        {"image", image_path.filename().string()},
        {"view", dom ? "dom" : (options.view.kind == OrthoViewKind::kFacade ? options.view.Name() : "facades")},
        {"width_px", g.width_px},
        {"height_px", g.height_px},
        {"pixel_size_m", g.pixel_size_m},
        {"geotransform", result.geotransform},
        {"world_file", result.world_file.filename().string()},
        {"world_file_convention", "centre of the upper-left pixel: C = GT0 + GT1/2, F = GT3 + GT5/2"},
        {"plane",
         {{"origin_proxy_m", VectorJson(g.origin_m)},
          {"origin_crs_m", VectorJson(g.origin_m + offset_m)},
          {"u_axis", VectorJson(g.u_axis)},
          {"v_axis", VectorJson(g.v_axis)},
          {"n_axis", VectorJson(g.n_axis())},
          {"image_plane_n_m", g.near_m},
          {"depth_range_m", g.depth_range_m}}},
        {"crs", crs.empty() ? nlohmann::json(nullptr) : nlohmann::json(crs)},
        {"offset_m", VectorJson(offset_m)},
        {"coordinates", dom ? (summary.georeferenced ? "CRS easting, northing" : "local: proxy x, y + offset_m")
                            : "facade: u along the facade from its left end, v = height (proxy z + offset_m.z), metres"},
        {"gsd_m", g.pixel_size_m},
        {"dodge", DodgeJson(options.dodge, dodger, gains[i])},
        {"settings",
         {{"tile_px", tile_px}, {"msaa_samples", options.msaa_samples}, {"shading", options.shading},
          {"backend", summary.backend}}},
    };
    if (!dom) sidecar["settings"].update({{"facade_margin_m", options.facade_margin_m}, {"facade_depth_m", options.facade_depth_m}});
    sidecar["dodge"]["before"] = StatisticsJson(result.before);
    sidecar["dodge"]["after"] = StatisticsJson(result.after);
    if (!dom) {
      const Eigen::Vector3d n = g.n_axis();
      sidecar["plane"]["facing_deg"] = std::fmod(std::atan2(n.x(), n.y()) * 180 / std::numbers::pi + 360.0, 360.0);
    }
    if (options.grid_m > 0 && !dom) sidecar["grid_m"] = options.grid_m;
    result.sidecar = options.out_dir / (g.name + ".json");
    WriteFileAtomically(result.sidecar, sidecar.dump(2) + "\n");
    NOOK_LOG(kDebug) << "wrote " << image_path.string() << " (" << g.width_px << " x " << g.height_px << " px)";
    summary.megapixels += 1e-6 * g.width_px * g.height_px;
    summary.images.push_back(result);
  }
  progress.Finish();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!summary.message.empty()) {
    NOOK_LOG(kWarning) << summary.message;
  }
  return summary;
}

}  // namespace nook
