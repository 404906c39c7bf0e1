// Shared helpers of the planner tests: synthetic proxies written as OBJ, missions around them, and
// the coverage check "seen by >= 2 viewpoints at <= 1.25 x the target GSD".
//
// Effective GSD of a surface sample in a view, as formats.md defines it for the whole project:
// sqrt(A_world / A_image_px) = 1 / sqrt(sigma_1 sigma_2) of the local Jacobian of the pinhole
// projection restricted to the surface's tangent plane (d / f_px for a facing plane at depth d,
// growing like 1 / sqrt(cos) with obliquity). `worst_direction` gives the stricter 1 / sigma_min,
// the largest distance one pixel spans, reported beside it. Seen: in front, inside the image (Camera::Project), facing the camera, and no
// triangle between the sample (lifted 5 mm along its normal) and the camera (RayCaster).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mesh.h"
#include "core/mission.h"
#include "core/obj_writer.h"
#include "core/plan.h"
#include "core/pose.h"
#include "core/ray_caster.h"
#include "planner/planner.h"
#include "tests/test_support.h"

namespace nook::testing {

// Appends quad a-b-c-d (counter-clockwise seen from outside) as two triangles; returns the first
// triangle's index.
inline int AddQuad(Mesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d, int group = 0) {
  const int first = mesh->NumVertices();
  for (const Eigen::Vector3d& p : {a, b, c, d}) mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  const int triangle = mesh->NumTriangles();
  mesh->triangles.emplace_back(first, first + 1, first + 2);
  mesh->triangles.emplace_back(first, first + 2, first + 3);
  for (int k = 0; k < 2; ++k) {
    mesh->triangle_material.push_back(0);
    mesh->triangle_group.push_back(group);
  }
  return triangle;
}

inline void AddTriangle(Mesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                        int group = 0) {
  const int first = mesh->NumVertices();
  for (const Eigen::Vector3d& p : {a, b, c}) mesh->positions.push_back((p - mesh->origin_m).cast<float>());
  mesh->triangles.emplace_back(first, first + 1, first + 2);
  mesh->triangle_material.push_back(0);
  mesh->triangle_group.push_back(group);
}

inline Mesh EmptyMesh(const std::vector<std::string>& groups = {"walls"}) {
  Mesh mesh;
  mesh.materials.emplace_back();
  mesh.materials.back().name = "default";
  mesh.groups = groups;
  return mesh;
}

// A closed prism over a counter-clockwise footprint: walls (returned triangle indices) and a flat
// cap at z1 (and at z0 when `bottom`).
inline std::vector<int> AddPrism(Mesh* mesh, const std::vector<Eigen::Vector2d>& footprint, double z0, double z1,
                                 bool bottom = true, int wall_group = 0, int cap_group = 0) {
  std::vector<int> walls;
  const size_t n = footprint.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = footprint[i];
    const Eigen::Vector2d& b = footprint[(i + 1) % n];
    const int t = AddQuad(mesh, {a.x(), a.y(), z0}, {b.x(), b.y(), z0}, {b.x(), b.y(), z1}, {a.x(), a.y(), z1},
                          wall_group);
    walls.push_back(t);
    walls.push_back(t + 1);
  }
  // Fan caps (the footprints used in the tests are star-shaped about their first corner).
  for (size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d& a = footprint[0];
    const Eigen::Vector2d& b = footprint[i];
    const Eigen::Vector2d& c = footprint[i + 1];
    AddTriangle(mesh, {a.x(), a.y(), z1}, {b.x(), b.y(), z1}, {c.x(), c.y(), z1}, cap_group);
    if (bottom) AddTriangle(mesh, {a.x(), a.y(), z0}, {c.x(), c.y(), z0}, {b.x(), b.y(), z0}, cap_group);
  }
  return walls;
}

inline std::vector<Eigen::Vector2d> RegularPolygon(int sides, double radius, double rotation_deg = 0.0,
                                                   const Eigen::Vector2d& center = Eigen::Vector2d::Zero()) {
  RegularPrism prism;
  prism.sides = sides;
  prism.radius_m = radius;
  prism.rotation_deg = rotation_deg;
  prism.center_m = center;
  return prism.Corners();
}

// Writes the mesh as proxy.obj in `dir` and a mission around it; returns the loaded mission.
inline Mission WriteMission(const std::filesystem::path& dir, const Mesh& mesh, const nlohmann::json& objects,
                            double gsd_m, const nlohmann::json& extra = nlohmann::json::object()) {
  WriteObj(mesh, dir / "proxy.obj");
  nlohmann::json mission = {{"proxy", {{"path", "proxy.obj"}}},
                            {"camera", {{"preset", "dji_p4rtk"}}},
                            {"requirements", {{"gsd_m", gsd_m}}},
                            {"objects", objects}};
  for (const auto& [key, value] : extra.items()) {
    if (key == "requirements") {
      for (const auto& [k, v] : value.items()) mission["requirements"][k] = v;
    } else {
      mission[key] = value;
    }
  }
  return ParseMission(mission, dir / "mission.json");
}

inline std::vector<CameraPose> PosesOf(const Plan& plan) {
  std::vector<CameraPose> poses;
  for (const Viewpoint* v : plan.Viewpoints()) poses.push_back(v->Pose());
  return poses;
}

// Largest surface distance one pixel spans at `point` (unit `normal`) seen from `pose`; infinity
// behind the camera.
inline double EffectiveGsd(const Camera& camera, const Eigen::Isometry3d& world_from_camera,
                           const Eigen::Vector3d& point, const Eigen::Vector3d& normal, bool worst_direction = false) {
  const Eigen::Matrix3d camera_from_world = world_from_camera.linear().transpose();
  const Eigen::Vector3d p = camera_from_world * (point - world_from_camera.translation());
  if (p.z() <= 0) return std::numeric_limits<double>::infinity();
  Eigen::Matrix<double, 2, 3> projection;
  projection << camera.FxPx() / p.z(), 0, -camera.FxPx() * p.x() / (p.z() * p.z()), 0, camera.FyPx() / p.z(),
      -camera.FyPx() * p.y() / (p.z() * p.z());
  const Eigen::Vector3d n = camera_from_world * normal;
  const Eigen::Vector3d t1 = n.unitOrthogonal();
  const Eigen::Vector3d t2 = n.cross(t1).normalized();
  Eigen::Matrix<double, 3, 2> tangents;
  tangents << t1, t2;
  const Eigen::Matrix2d jacobian = projection * tangents;
  const Eigen::Vector2d singular = Eigen::JacobiSVD<Eigen::Matrix2d>(jacobian).singularValues();
  if (singular.minCoeff() <= 0) return std::numeric_limits<double>::infinity();
  // formats.md: sqrt(A_world / A_image_px) = 1 / sqrt(sigma_1 sigma_2); the worst direction is 1 / sigma_min.
  return worst_direction ? 1.0 / singular.minCoeff() : 1.0 / std::sqrt(singular(0) * singular(1));
}

struct CoverageResult {
  double area_m2 = 0.0;
  double covered_m2 = 0.0;  // seen by >= min_views views at <= tolerance x GSD
  int samples = 0;
  double Fraction() const { return area_m2 > 0 ? covered_m2 / area_m2 : 0.0; }
};

// Fraction of the area of `triangles` seen by at least `min_views` of `poses` at an effective GSD
// of at most gsd_tolerance * gsd_m (samples ~samples_per_m2, each weighted by its area).
inline CoverageResult SeenCoverage(const Mesh& mesh, const RayCaster& caster, const std::vector<int>& triangles,
                                   const Camera& camera, const std::vector<CameraPose>& poses, double gsd_m,
                                   double gsd_tolerance = 1.25, int min_views = 2, double samples_per_m2 = 4.0,
                                   std::vector<Eigen::Vector3d>* uncovered = nullptr, bool worst_direction = false,
                                   bool open_samples_only = false) {
  struct Sample {
    Eigen::Vector3d point, normal;
    double weight;
  };
  std::vector<Sample> samples;
  CoverageResult result;
  for (int t : triangles) {
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    const double area = mesh.TriangleArea(t);
    if (area <= 0) continue;
    result.area_m2 += area;
    const int count = std::max(1, static_cast<int>(std::round(area * samples_per_m2)));
    for (int k = 0; k < count; ++k) {
      // Low-discrepancy points folded into the triangle.
      double r1 = (k + 0.5) / count, r2 = std::fmod(0.5 + k * 0.6180339887498949, 1.0);
      if (r1 + r2 > 1) {
        r1 = 1 - r1;
        r2 = 1 - r2;
      }
      samples.push_back({a + r1 * (b - a) + r2 * (c - a), mesh.FaceNormal(t), area / count});
    }
  }
  if (open_samples_only) {
    // Surface no camera anywhere can see (behind an attached bay, under a window pane, inside a
    // wall) is not asked of any plan: keep the samples from which the normal or one of the 26
    // grid directions over its hemisphere leaves the model.
    std::vector<Eigen::Vector3d> directions;
    for (int x = -1; x <= 1; ++x) {
      for (int y = -1; y <= 1; ++y) {
        for (int z = -1; z <= 1; ++z) {
          if (x != 0 || y != 0 || z != 0) directions.push_back(Eigen::Vector3d(x, y, z).normalized());
        }
      }
    }
    std::vector<Sample> open;
    result.area_m2 = 0.0;
    for (const Sample& sample : samples) {
      bool escapes = false;
      for (size_t k = 0; k <= directions.size() && !escapes; ++k) {
        const Eigen::Vector3d d = k == directions.size() ? sample.normal : directions[k];
        if (d.dot(sample.normal) < 0.1) continue;
        escapes = !caster.Occluded({sample.point + sample.normal * 0.005, d, 0.0, 1e9});
      }
      if (!escapes) continue;
      open.push_back(sample);
      result.area_m2 += sample.weight;
    }
    samples = std::move(open);
  }
  result.samples = static_cast<int>(samples.size());
  std::vector<Eigen::Isometry3d> frames;
  for (const CameraPose& pose : poses) frames.push_back(WorldFromCamera(pose));
  const double max_gsd = gsd_tolerance * gsd_m;
  const double max_range = 4.0 * max_gsd * camera.FocalPx();
  std::vector<Ray> rays;
  std::vector<int> ray_sample;
  for (size_t s = 0; s < samples.size(); ++s) {
    const Sample& sample = samples[s];
    for (const Eigen::Isometry3d& frame : frames) {
      const Eigen::Vector3d to_camera = frame.translation() - sample.point;
      const double distance = to_camera.norm();
      if (distance > max_range || to_camera.dot(sample.normal) <= 0) continue;
      const Eigen::Vector3d in_camera = frame.linear().transpose() * (sample.point - frame.translation());
      if (in_camera.z() <= 0 || !camera.InImage(camera.Project(in_camera))) continue;
      if (EffectiveGsd(camera, frame, sample.point, sample.normal, worst_direction) > max_gsd) continue;
      const Eigen::Vector3d origin = sample.point + sample.normal * 0.005;
      rays.push_back({origin, frame.translation() - origin, 0.0, 1.0 - 1e-4});
      ray_sample.push_back(static_cast<int>(s));
    }
  }
  std::vector<uint8_t> occluded(rays.size());
  caster.OccludedBatch(rays, occluded);
  std::vector<int> views(samples.size(), 0);
  for (size_t r = 0; r < rays.size(); ++r) {
    if (!occluded[r]) ++views[ray_sample[r]];
  }
  for (size_t s = 0; s < samples.size(); ++s) {
    if (views[s] >= min_views) {
      result.covered_m2 += samples[s].weight;
    } else if (uncovered != nullptr) {
      uncovered->push_back(samples[s].point);
    }
  }
  return result;
}

// Smallest nearest-surface distance over all viewpoints of the plan.
inline double MinClearance(const Plan& plan, const RayCaster& caster) {
  double minimum = std::numeric_limits<double>::infinity();
  for (const Viewpoint* v : plan.Viewpoints()) minimum = std::min(minimum, caster.Nearest(v->position_m).distance_m);
  return minimum;
}

}  // namespace nook::testing
