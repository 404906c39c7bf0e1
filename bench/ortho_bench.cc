// Ortho throughput: Mpx/s of DOM generation (render tiles only, next to the whole pipeline with
// GeoTIFF writing) and of dodging a 100 Mpx output tile by tile (statistics pass + apply pass,
// Wallis and MASK), all in one run on this machine.
//
// usage: bench_ortho [dom_megapixels=25] [dodge_megapixels=100] [pipeline]
//   "pipeline": only the DOM pipeline with Wallis (e.g. 900 Mpx = 30000 x 30000) and its peak memory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench/synthetic_terrain.h"
#include "core/error.h"
#include "ortho/ortho.h"

namespace {
using namespace nook;

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

using bench::MakeTerrain;

// Tile (x0, y0) of a synthetic lit checkerboard, generated on the fly (never the whole image).
void SyntheticTile(int x0, int y0, int width, int height, RgbaImage* tile) {
  for (int y = 0; y < tile->height; ++y) {
    for (int x = 0; x < tile->width; ++x) {
      const int gx = x0 + x, gy = y0 + y;
      const double gain = 0.45 + 0.55 * (gx + gy) / double(width + height);
      const uint8_t v = static_cast<uint8_t>(((gx / 16 + gy / 16) % 2 ? 200 : 50) * gain);
      uint8_t* p = tile->Pixel(x, y);
      p[0] = p[1] = p[2] = v;
      p[3] = 255;
    }
  }
}

void BenchDodging(double megapixels, DodgeMethod method) {
  const int side = static_cast<int>(std::sqrt(megapixels * 1e6));
  const int tile_px = 2048;
  DodgeOptions options;
  options.method = method;
  RgbaImage tile;
  double generate_s = 0;
  auto make = [&](int x0, int y0) {
    const auto t = std::chrono::steady_clock::now();
    tile = RgbaImage(std::min(tile_px, side - x0), std::min(tile_px, side - y0));
    SyntheticTile(x0, y0, side, side, &tile);
    generate_s += Seconds(t);
  };
  const auto start = std::chrono::steady_clock::now();
  LuminanceGrid grid(side, side);
  for (int y0 = 0; y0 < side; y0 += tile_px) {
    for (int x0 = 0; x0 < side; x0 += tile_px) make(x0, y0), grid.Add(x0, y0, tile);
  }
  const Dodger dodger(options, grid);
  StatisticsAccumulator after(side, side);
  for (int y0 = 0; y0 < side; y0 += tile_px) {
    for (int x0 = 0; x0 < side; x0 += tile_px) make(x0, y0), dodger.Apply(x0, y0, &tile), after.Add(x0, y0, tile);
  }
  const double seconds = Seconds(start) - generate_s;
  const double mpx = 1e-6 * side * side;
  std::printf("dodge %-6s %6d x %-6d %6.1f Mpx: %6.2f s, %7.1f Mpx/s (statistics + apply + after-statistics; "
              "block-mean std after %.2f)\n",
              DodgeMethodName(method), side, side, mpx, seconds, mpx / seconds, after.Result().block_mean_std);
}

// Peak resident memory of this process (VmHWM), in MiB.
double PeakMemoryMiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const double dom_mpx = argc > 1 ? std::atof(argv[1]) : 25.0;
  const double dodge_mpx = argc > 2 ? std::atof(argv[2]) : 100.0;
  try {
    const Mesh mesh = MakeTerrain(200000);
    const double gsd = 200.0 / std::sqrt(dom_mpx * 1e6);
    OrthoOptions options;
    options.gsd_m = gsd;
    options.out_dir = std::filesystem::temp_directory_path() / "nook_bench_ortho";
    const OrthoGrid grid = MakeDomGrid(mesh, Eigen::Vector3d::Zero(), gsd);
    const double mpx = 1e-6 * grid.width_px * grid.height_px;
    if (argc > 3 && std::string(argv[3]) == "pipeline") {
      options.dodge.method = DodgeMethod::kWallis;
      const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", Eigen::Vector3d(500000, 5400000, 0), options);
      std::printf("dom pipeline (wallis) %d x %d = %.1f Mpx: %.1f s, %.2f Mpx/s, peak memory %.0f MiB, %s\n",
                  summary.images[0].width_px, summary.images[0].height_px, summary.megapixels, summary.seconds,
                  summary.megapixels / summary.seconds, PeakMemoryMiB(), summary.backend.c_str());
      std::filesystem::remove_all(options.out_dir);
      return 0;
    }
    const Renderer renderer(mesh, RenderOptions{RenderBackend::kAuto, false});
    std::printf("renderer: %s, GL limit %d px\n", renderer.Description().c_str(), renderer.MaxImageSize());
    for (int tile : {4096, 2048, 1024}) {
      const auto start = std::chrono::steady_clock::now();
      int64_t opaque = 0;
      RenderOrthoTiles(renderer, grid, tile, [&](int, int, RgbaImage& t) { opaque += t.rgba[3]; });
      const double s = Seconds(start);
      std::printf("dom render only  %5d x %-5d %6.1f Mpx, tiles %4d: %6.2f s, %6.1f Mpx/s\n", grid.width_px,
                  grid.height_px, mpx, tile, s, mpx / s);
    }
    for (DodgeMethod method : {DodgeMethod::kNone, DodgeMethod::kWallis}) {
      options.dodge.method = method;
      const OrthoSummary summary = RunOrtho(mesh, "EPSG:32632", Eigen::Vector3d(500000, 5400000, 0), options);
      std::printf("dom pipeline (%s, deflate GeoTIFF) %6.1f Mpx: %6.2f s, %6.1f Mpx/s\n", DodgeMethodName(method),
                  summary.megapixels, summary.seconds, summary.megapixels / summary.seconds);
    }
    std::filesystem::remove_all(options.out_dir);
    for (DodgeMethod method : {DodgeMethod::kWallis, DodgeMethod::kMask}) BenchDodging(dodge_mpx, method);
  } catch (const Error& error) {
    std::fprintf(stderr, "bench_ortho: %s\n", error.what());
    return 1;
  }
  return 0;
}
