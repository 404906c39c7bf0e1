// The real textured models of ../shared/data that the dodging test and bench measure (issue #20),
// and how their ortho images are rendered in memory. Header-only: included by
// tests/ortho/real_dodging_test.cc and bench/dodging_bench.cc.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/mesh_io.h"
#include "ortho/ortho.h"

namespace nook::real_textures {

struct RealTexturedModel {
  std::string name;     // "plateau", ...
  std::string path;     // relative to ../shared/data
  std::string view;     // "facades" or "dom"
  double gsd_m = 0.05;  // about the texel size of the model's textures
};

// PLATEAU and Helsinki are aerial textures, seen from above (DOM) as well as on the facades.
inline std::vector<RealTexturedModel> Models() {
  return {
      {"plateau_facades", "plateau_yokohama_lod2/plateau_53392642_lod2.obj", "facades", 0.05},
      {"plateau_dom", "plateau_yokohama_lod2/plateau_53392642_lod2.obj", "dom", 0.1},
      {"rotterdam_facades", "rotterdam_textured/specs_twobuildings/two-buildings-textures/twobuildings_t.obj", "facades", 0.05},
      {"helsinki_facades", "helsinki_sum_tile/tiny_test_c.ply", "facades", 0.05},
      {"helsinki_dom", "helsinki_sum_tile/tiny_test_c.ply", "dom", 0.1},
      {"ingolstadt_4018115_facades", "ingolstadt_lod3/4018115/4018115.obj", "facades", 0.03},
      {"ingolstadt_4018215_facades", "ingolstadt_lod3/4018215/4018215.obj", "facades", 0.03},
      {"ingolstadt_4018267_facades", "ingolstadt_lod3/4018267/4018267.obj", "facades", 0.03},
  };
}

// Every image of `model.view` at `model.gsd_m`, undodged, as RunOrtho renders them.
inline std::vector<RgbaImage> RenderModel(const RealTexturedModel& model, const std::filesystem::path& data_dir,
                                          RenderBackend backend) {
  const Mesh mesh = LoadMesh(data_dir / model.path);
  OrthoOptions options;
  options.view = OrthoViewSpec::Parse(model.view);
  options.gsd_m = model.gsd_m;
  const std::vector<OrthoGrid> grids = MakeOrthoGrids(mesh, Eigen::Vector3d::Zero(), options);
  RenderOptions render_options;
  render_options.backend = backend;
  render_options.shading = false;
  const Renderer renderer(mesh, render_options);
  std::vector<RgbaImage> images;
  for (const OrthoGrid& grid : grids) images.push_back(RenderOrthoImage(renderer, grid, options.tile_px));
  return images;
}

}  // namespace nook::real_textures
