// Synthetic scenes with closed-form answers for the evaluation tests: a facade in the XZ plane
// facing -Y (south), rectangles in front of it, and strip plans of facing cameras.
#pragma once

#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/plan.h"
#include "evaluation/evaluate.h"

namespace nook::testing {

// Adds a rectangle x in [x0, x1], z in [z0, z1] at y, split in cells of `cell_m` (two triangles
// each), facing -Y, as group `group` (created when new).
inline void AddFacade(Mesh* mesh, double x0, double x1, double z0, double z1, double y, double cell_m,
                      const std::string& group) {
  if (mesh->materials.empty()) mesh->materials.emplace_back();
  int g = -1;
  for (size_t i = 0; i < mesh->groups.size(); ++i) {
    if (mesh->groups[i] == group) g = static_cast<int>(i);
  }
  if (g < 0) {
    mesh->groups.push_back(group);
    g = static_cast<int>(mesh->groups.size()) - 1;
  }
  const int nx = static_cast<int>(std::lround((x1 - x0) / cell_m)), nz = static_cast<int>(std::lround((z1 - z0) / cell_m));
  const int first = mesh->NumVertices();
  for (int k = 0; k <= nz; ++k) {
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector3d p(x0 + (x1 - x0) * i / nx, y, z0 + (z1 - z0) * k / nz);
      mesh->positions.push_back((p - mesh->origin_m).cast<float>());
    }
  }
  auto index = [&](int i, int k) { return first + k * (nx + 1) + i; };
  for (int k = 0; k < nz; ++k) {
    for (int i = 0; i < nx; ++i) {
      // Counter-clockwise seen from -Y: (x right, z up).
      mesh->triangles.emplace_back(index(i, k), index(i + 1, k), index(i + 1, k + 1));
      mesh->triangles.emplace_back(index(i, k), index(i + 1, k + 1), index(i, k + 1));
      mesh->triangle_material.insert(mesh->triangle_material.end(), 2, 0);
      mesh->triangle_group.insert(mesh->triangle_group.end(), 2, g);
    }
  }
}

// The 40 x 20 m facade at y = 0 in cells of `cell_m`.
inline Mesh MakeFacade(double cell_m = 1.0) {
  Mesh mesh;
  mesh.origin_m = Eigen::Vector3d(20, 0, 10);
  AddFacade(&mesh, 0, 40, 0, 20, 0, cell_m, "facade");
  return mesh;
}

// 100 x 80 px, f = 100 px: at 10 m a 10 x 8 m footprint at GSD 0.1 m, edges on whole metres.
inline Camera SmallCamera() { return Camera::FromSensor("test_100x80", 10.0, 8.0, 10.0, 100, 80); }

// A plan of facing cameras (heading 0: looking +Y) at y = -distance, one strip per z.
inline Plan MakeFacadePlan(const Camera& camera, double distance_m, const std::vector<double>& strip_z,
                           const std::vector<double>& shot_x, double gsd_m) {
  Plan plan;
  plan.camera = camera;
  plan.requirements.gsd_m = gsd_m;
  plan.stand_off_m = distance_m;
  plan.generator = "test";
  for (size_t s = 0; s < strip_z.size(); ++s) {
    Strip strip;
    strip.id = "s" + std::to_string(s);
    strip.object = -1;
    strip.kind = "facade";
    for (size_t v = 0; v < shot_x.size(); ++v) {
      Viewpoint viewpoint;
      viewpoint.id = strip.id + "_v" + std::to_string(v);
      viewpoint.position_m = Eigen::Vector3d(shot_x[v], -distance_m, strip_z[s]);
      viewpoint.heading_deg = 0;
      viewpoint.pitch_deg = 0;
      viewpoint.target_m = Eigen::Vector3d(shot_x[v], 0, strip_z[s]);
      viewpoint.distance_m = distance_m;
      strip.viewpoints.push_back(viewpoint);
    }
    plan.strips.push_back(strip);
  }
  return plan;
}

// Shots every `step` from `from` to `to` inclusive.
inline std::vector<double> Range(double from, double to, double step) {
  std::vector<double> values;
  for (double v = from; v <= to + 1e-9; v += step) values.push_back(v);
  return values;
}

// Evaluation options without the progress line (tests run without a terminal anyway, but some
// runners attach one).
inline evaluation::EvaluateOptions QuietOptions() {
  evaluation::EvaluateOptions options;
  options.show_progress = false;
  return options;
}

}  // namespace nook::testing
