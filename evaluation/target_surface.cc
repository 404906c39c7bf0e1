#include "evaluation/target_surface.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "core/terrain.h"

namespace nook::evaluation {
namespace {

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double s = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

std::string Fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// Triangles of a plane given by a polygon: within `distance` of the filled polygon, normal within
// `max_angle` of the polygon normal, oriented like most of the nearby surface.
std::vector<int> PlaneTriangles(const Mesh& mesh, const std::vector<Eigen::Vector3d>& polygon,
                                const TargetRuleOptions& options) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), center = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < polygon.size(); ++i) {  // Newell's normal: robust for non-planar input
    const Eigen::Vector3d& a = polygon[i];
    const Eigen::Vector3d& b = polygon[(i + 1) % polygon.size()];
    normal += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                              (a.x() - b.x()) * (a.y() + b.y()));
    center += a;
  }
  if (polygon.size() < 3 || normal.norm() <= 0) return {};
  normal.normalize();
  center /= static_cast<double>(polygon.size());
  const Eigen::Vector3d u = (polygon[1] - polygon[0] - (polygon[1] - polygon[0]).dot(normal) * normal).normalized();
  const Eigen::Vector3d w = normal.cross(u);
  std::vector<Eigen::Vector2d> flat;
  for (const Eigen::Vector3d& p : polygon) flat.emplace_back((p - center).dot(u), (p - center).dot(w));
  std::vector<int> near;
  double orientation = 0.0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const Eigen::Vector3d x = mesh.TriangleCentroid(t) - center;
    const Eigen::Vector2d q(x.dot(u), x.dot(w));
    const double h = x.dot(normal);
    const double edge = PointInPolygon(q, flat) ? 0.0 : DistanceToPolygonBoundary(q, flat);
    if (std::hypot(h, edge) > options.plane_distance_m) continue;
    near.push_back(t);
    orientation += mesh.TriangleArea(t) * mesh.FaceNormal(t).dot(normal);
  }
  if (orientation < 0) normal = -normal;
  const double cos_max = std::cos(DegToRad(options.plane_max_angle_deg));
  std::vector<int> result;
  for (int t : near) {
    if (mesh.FaceNormal(t).dot(normal) >= cos_max) result.push_back(t);
  }
  return result;
}

}  // namespace

bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

double DistanceToPolygonBoundary(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < polygon.size(); ++i) {
    best = std::min(best, SegmentDistance(p, polygon[i], polygon[(i + 1) % polygon.size()]));
  }
  return best;
}

double TargetRuleOptions::UnreachableUndersideNz() const {
  const double reach_deg = gimbal_pitch_max_deg + max_incidence_deg - underside_margin_deg;
  // Every underside is within reach: no normal z is below -1.
  if (reach_deg >= 90.0) return -2.0;
  return -std::sin(reach_deg * 3.14159265358979323846 / 180.0);
}

nlohmann::ordered_json TargetSelectionJson(const EvaluationTargetSpec& selection) {
  nlohmann::ordered_json j;
  if (selection.all) j["all"] = true;
  if (!selection.groups.empty()) j["groups"] = selection.groups;
  if (!selection.materials.empty()) j["materials"] = selection.materials;
  if (!selection.region_m.empty()) {
    nlohmann::ordered_json region = nlohmann::ordered_json::array();
    for (const Eigen::Vector2d& p : selection.region_m) region.push_back({p.x(), p.y()});
    j["region_m"] = region;
  }
  if (selection.normal) {
    j["normal"] = {selection.normal->x(), selection.normal->y(), selection.normal->z()};
    j["normal_max_angle_deg"] = selection.normal_max_angle_deg;
  }
  return j;
}

TargetSurface SelectTargetSurface(const Mesh& mesh, const std::vector<PhotographicObjectSpec>& objects,
                                  const Plan& plan, const EvaluationTargetSpec& selection,
                                  const TargetRuleOptions& options, const SurfaceModel* model) {
  TargetSurface target;
  const int n = mesh.NumTriangles();
  const Terrain terrain = DetectTerrain(mesh);
  target.terrain = terrain.mask;
  // Elements taken per object: whole triangles for the triangle rules, some for points and lines.
  std::vector<uint8_t> elements;
  if (model != nullptr) elements.assign(model->total_samples, 0);
  auto take_whole = [&](const std::vector<int>& triangles) {
    if (model == nullptr) return;
    for (int t : triangles) std::fill(elements.begin() + model->element_begin[t], elements.begin() + model->element_begin[t + 1], 1);
  };
  Eigen::Vector3d bounds_lo, bounds_hi;
  MeshBounds(mesh, &bounds_lo, &bounds_hi);
  const double unreachable_nz = options.UnreachableUndersideNz();
  auto faces_down = [&](int t) { return mesh.FaceNormal(t).z() < unreachable_nz; };

  for (const PhotographicObjectSpec& spec : objects) {
    ObjectTarget object;
    object.object = spec.index;
    object.name = spec.name.empty() ? spec.json_path : spec.name;
    object.type = ObjectTypeName(spec.type);
    std::vector<int>& tris = object.triangles;
    std::vector<Eigen::Vector2d> footprint;  // body faces
    if (spec.type == ObjectType::kPlane && !spec.polygon_m.empty()) {
      tris = PlaneTriangles(mesh, spec.polygon_m, options);
      object.rule = "plane polygon: centroid within " + Fmt(options.plane_distance_m) + " m, normal within " +
                    Fmt(options.plane_max_angle_deg) + " deg";
    } else if (spec.type == ObjectType::kPlane) {
      const auto group = std::find(mesh.groups.begin(), mesh.groups.end(), spec.group);
      const int g = group == mesh.groups.end() ? -2 : static_cast<int>(group - mesh.groups.begin());
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int t = 0; t < n; ++t) {
        if (mesh.triangle_group[t] == g) mean += mesh.TriangleArea(t) * mesh.FaceNormal(t);
      }
      const double cos_max = std::cos(DegToRad(options.plane_max_angle_deg));
      for (int t = 0; t < n; ++t) {
        if (mesh.triangle_group[t] == g && mesh.FaceNormal(t).dot(mean.normalized()) >= cos_max) tris.push_back(t);
      }
      object.rule = "plane group \"" + spec.group + "\": normal within " + Fmt(options.plane_max_angle_deg) +
                    " deg of the group's mean normal";
    } else if (spec.type == ObjectType::kBody) {
      if (spec.regular) {
        footprint = spec.regular->Corners();
      } else if (!spec.footprint_m.empty()) {
        footprint = spec.footprint_m;
      } else if (!spec.region_m.empty()) {
        footprint = spec.region_m;
      } else {
        footprint = {{bounds_lo.x(), bounds_lo.y()}, {bounds_hi.x(), bounds_lo.y()}, {bounds_hi.x(), bounds_hi.y()},
                     {bounds_lo.x(), bounds_hi.y()}};
      }
      const double z_min = spec.z_min_m.value_or(bounds_lo.z());
      const double z_max = spec.z_max_m.value_or(bounds_hi.z());
      const double margin = options.region_margin_m;
      for (int t = 0; t < n; ++t) {
        const Eigen::Vector3d c = mesh.TriangleCentroid(t);
        const Eigen::Vector3d normal = mesh.FaceNormal(t);
        const Eigen::Vector2d xy = c.head<2>();
        if (normal.isZero() || faces_down(t) || c.z() <= z_min + 0.01 || c.z() > z_max + margin) continue;
        if (!spec.top && normal.z() > options.up_facing_nz) continue;
        if (!PointInPolygon(xy, footprint) && DistanceToPolygonBoundary(xy, footprint) > margin) continue;
        tris.push_back(t);
      }
      object.rule = "body prism grown by " + Fmt(margin) + " m, above z_min " + Fmt(z_min) + " m, not an underside beyond the gimbal's reach" +
                    (spec.top ? "" : ", no roof (top false)");
    } else if (spec.type == ObjectType::kLine || spec.type == ObjectType::kPoint) {
      // The surface each of the object's viewpoints aims at, within a fraction of its footprint.
      struct Aim {
        Eigen::Vector3d target, from;
        double radius;
        bool facing;
      };
      std::vector<Aim> aims;
      const double fraction = options.aim_radius_fraction;
      for (const Strip& strip : plan.strips) {
        // Fill shots (refinement/gap_filling.h) serve the target; they must not widen it.
        if (strip.object != spec.index || strip.kind == "fill") continue;
        for (const Viewpoint& v : strip.viewpoints) {
          const double distance = v.distance_m > 0 ? v.distance_m : (v.target_m - v.position_m).norm();
          aims.push_back({v.target_m, v.position_m, fraction * plan.camera.FootprintAtDistance(distance).minCoeff(), true});
        }
      }
      if (aims.empty()) {  // no viewpoints: the object's own points, at the stand-off footprint
        // The mission's stand-off (d = f_px x GSD), not the plan's: a baseline flies farther out,
        // and its target must be the same surface as nook's plan's for a fair comparison.
        const double stand_off = std::max(plan.camera.DistanceForGsd(plan.requirements.gsd_m), 1e-3);
        const double radius = fraction * plan.camera.FootprintAtDistance(stand_off).minCoeff();
        if (spec.type == ObjectType::kPoint && spec.at_m) aims.push_back({*spec.at_m, *spec.at_m, radius, false});
        if (spec.type == ObjectType::kLine) {
          const int steps = std::max(1, static_cast<int>(std::ceil((spec.to_m - spec.from_m).norm() / (0.5 * radius))));
          for (int i = 0; i <= steps; ++i) {
            const Eigen::Vector3d p = spec.from_m + (spec.to_m - spec.from_m) * (static_cast<double>(i) / steps);
            aims.push_back({p, p, radius, false});
          }
        }
      }
      // A point is in the target when it lies within an aim's radius and faces its camera.
      auto aimed_at = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& normal) {
        for (const Aim& aim : aims) {
          if ((x - aim.target).norm() > aim.radius) continue;
          if (aim.facing && normal.dot(aim.from - x) <= 0) continue;
          return true;
        }
        return false;
      };
      double max_radius = 0;
      for (const Aim& aim : aims) max_radius = std::max(max_radius, aim.radius);
      for (int t = 0; t < n; ++t) {
        const Eigen::Vector3d normal = mesh.FaceNormal(t);
        if (normal.isZero() || faces_down(t)) continue;
        if (model == nullptr) {
          if (aimed_at(mesh.TriangleCentroid(t), normal)) tris.push_back(t);
          continue;
        }
        // Element by element (a large wall triangle holds the footprint of many points); triangles
        // farther than the largest radius from every aim are skipped by their bounding sphere.
        const TriangleFrame& f = model->Frame(t);
        const double reach = std::max({(f.a_m - f.centroid_m).norm(), (f.a_m + f.edge1_m - f.centroid_m).norm(),
                                       (f.a_m + f.edge2_m - f.centroid_m).norm()}) + max_radius;
        bool near = false;
        for (const Aim& aim : aims) near = near || (aim.target - f.centroid_m).norm() <= reach;
        if (!near) continue;
        const int k = f.samples_per_side;
        bool any = false;
        for (int j = 0; j < k * k; ++j) {
          if (!aimed_at(k == 1 ? f.centroid_m : model->ElementCentre(t, j), normal)) continue;
          elements[model->element_begin[t] + j] = 1;
          any = true;
        }
        if (any) tris.push_back(t);
      }
      object.rule = "surface within " + Fmt(fraction) + " x footprint of the points its viewpoints aim at, facing them";
    } else {  // auto: what the planner extracted is not in plan.json; use its region
      for (int t = 0; t < n; ++t) {
        if (mesh.FaceNormal(t).isZero() || faces_down(t) || terrain.mask[t]) continue;
        if (!spec.region_m.empty() && !PointInPolygon(mesh.TriangleCentroid(t).head<2>(), spec.region_m)) continue;
        tris.push_back(t);
      }
      object.rule = spec.region_m.empty() ? "auto: every triangle but terrain and undersides beyond the gimbal's reach"
                                          : "auto: triangles in its region but terrain and undersides beyond the gimbal's reach";
    }
    if (spec.type != ObjectType::kLine && spec.type != ObjectType::kPoint) take_whole(tris);
    object.face.assign(tris.size(), -1);
    if (spec.type == ObjectType::kBody) {
      for (size_t i = 0; i < tris.size(); ++i) {
        const Eigen::Vector3d c = mesh.TriangleCentroid(tris[i]);
        if (mesh.FaceNormal(tris[i]).z() > options.up_facing_nz) {
          object.face[i] = -2;
          continue;
        }
        double best = std::numeric_limits<double>::infinity();
        for (size_t e = 0; e < footprint.size(); ++e) {
          const double d = SegmentDistance(c.head<2>(), footprint[e], footprint[(e + 1) % footprint.size()]);
          if (d < best) {
            best = d;
            object.face[i] = static_cast<int>(e);
          }
        }
      }
    }
    target.objects.push_back(std::move(object));
  }

  target.mask.assign(n, 0);
  if (!selection.Empty()) {
    const double cos_max = std::cos(DegToRad(selection.normal_max_angle_deg));
    for (int t = 0; t < n; ++t) {
      const Eigen::Vector3d normal = mesh.FaceNormal(t);
      if (normal.isZero()) continue;
      if (!selection.groups.empty() &&
          std::find(selection.groups.begin(), selection.groups.end(), mesh.groups[mesh.triangle_group[t]]) ==
              selection.groups.end()) continue;
      if (!selection.materials.empty() &&
          std::find(selection.materials.begin(), selection.materials.end(),
                    mesh.materials[mesh.triangle_material[t]].name) == selection.materials.end()) continue;
      if (!selection.region_m.empty() && !PointInPolygon(mesh.TriangleCentroid(t).head<2>(), selection.region_m)) continue;
      if (selection.normal && normal.dot(selection.normal->normalized()) < cos_max) continue;
      target.mask[t] = 1;
    }
    std::vector<int> selected;
    for (int t = 0; t < n; ++t) {
      if (target.mask[t]) selected.push_back(t);
    }
    elements.assign(elements.size(), 0);
    take_whole(selected);
    target.rule = "selection";
    target.rule_json = {{"mode", "selection"}, {"selection", TargetSelectionJson(selection)}};
  } else if (!objects.empty()) {
    for (const ObjectTarget& object : target.objects) {
      for (int t : object.triangles) target.mask[t] = 1;
    }
    target.rule = "objects";
    nlohmann::ordered_json rules = nlohmann::ordered_json::array();
    for (const ObjectTarget& object : target.objects) rules.push_back({{"object", object.object}, {"rule", object.rule}});
    target.rule_json = {{"mode", "objects"}, {"objects", rules}};
  } else {
    std::vector<int> all;
    for (int t = 0; t < n; ++t) {
      target.mask[t] = !mesh.FaceNormal(t).isZero() && !faces_down(t) && !terrain.mask[t];
      if (target.mask[t]) all.push_back(t);
    }
    take_whole(all);
    target.rule = "all";
    target.rule_json = {{"mode", "all"}, {"rule", "every triangle but terrain and undersides beyond the gimbal's reach (no objects)"}};
  }
  if (model != nullptr) target.element_mask = std::move(elements);
  target.rule_json["terrain"] = {
      {"rule", "up-facing surface connected over shared corners, reaching the base of the scene and spanning half "
               "its extent: context, a target only when an object or evaluation.target selects it"},
      {"triangles", terrain.triangles},
      {"area_m2", terrain.area_m2}};
  nlohmann::ordered_json options_json = {{"plane_distance_m", options.plane_distance_m},
                                         {"plane_max_angle_deg", options.plane_max_angle_deg},
                                         {"region_margin_m", options.region_margin_m},
                                         {"gimbal_pitch_max_deg", options.gimbal_pitch_max_deg},
                                         {"unreachable_underside_normal_z", unreachable_nz},
                                         {"up_facing_normal_z", options.up_facing_nz},
                                         {"aim_radius_fraction", options.aim_radius_fraction}};
  target.rule_json["options"] = options_json;
  return target;
}

}  // namespace nook::evaluation
