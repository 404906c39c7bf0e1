#include "planner/baselines.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/pose.h"

namespace nook::planner {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double Cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Convex hull of the proxy's vertices in XY, counter-clockwise (Andrew's monotone chain).
std::vector<Vector2d> FootprintHull(const Mesh& mesh) {
  std::vector<Vector2d> points;
  for (int i = 0; i < mesh.NumVertices(); ++i) points.push_back(mesh.Vertex(i).head<2>());
  std::sort(points.begin(), points.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Vector2d> hull(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// A viewpoint at `position` looking along heading/pitch, its target where the axis meets the proxy.
Viewpoint MakeViewpoint(const std::string& id, const Vector3d& position, double heading_deg, double pitch_deg,
                        const RayCaster& caster, double stand_off_m) {
  Viewpoint v;
  v.id = id;
  v.position_m = position;
  v.heading_deg = WrapHeadingDeg(heading_deg);
  v.pitch_deg = pitch_deg;
  Ray ray;
  ray.origin_m = position;
  ray.direction = ViewDirection(v.heading_deg, pitch_deg);
  const RayHit hit = caster.Intersect(ray);
  v.target_m = hit.hit ? hit.point_m : Vector3d(position + stand_off_m * ray.direction);
  v.distance_m = (v.target_m - position).norm();
  return v;
}

std::string Id(const char* prefix, int strip, int shot = -1) {
  char buffer[48];
  if (shot < 0) std::snprintf(buffer, sizeof buffer, "%s_s%02d", prefix, strip);
  else std::snprintf(buffer, sizeof buffer, "%s_s%02d_v%03d", prefix, strip, shot);
  return buffer;
}

// Layer heights from z0 to z1 spaced by at most `spacing` (at least one layer, centred).
std::vector<double> Layers(double z0, double z1, double spacing) {
  const int count = std::max(1, static_cast<int>(std::ceil((z1 - z0) / spacing)));
  std::vector<double> z;
  const double step = (z1 - z0) / count;
  for (int i = 0; i < count; ++i) z.push_back(z0 + (i + 0.5) * step);
  return z;
}

void Orbit(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const BaselineOptions& options,
           Plan* plan, const Vector3d& lo, const Vector3d& hi) {
  const double d = mission.StandOffDistanceM();
  const Eigen::Vector2d footprint = mission.camera.FootprintAtDistance(d);
  const std::vector<Vector2d> hull = FootprintHull(mesh);
  const Vector2d centre = 0.5 * (lo.head<2>() + hi.head<2>());
  double r_model = 0;
  for (const Vector2d& p : hull) r_model = std::max(r_model, (p - centre).norm());
  const double radius = r_model + d;
  // Arc spacing on the model's circumscribed circle gives the forward overlap there.
  const double step_rad = std::min(DegToRad(options.orbit_max_step_deg),
                                   (1 - mission.requirements.forward_overlap) * footprint.x() / std::max(1e-3, r_model));
  const int shots = std::max(3, static_cast<int>(std::ceil(2 * kPi / step_rad)));
  auto ring = [&](double z, double pitch_deg, const Vector3d& aim) {
    const int s = static_cast<int>(plan->strips.size());
    Strip strip;
    strip.id = Id("orbit", s);
    strip.kind = "orbit";
    for (int k = 0; k < shots; ++k) {
      const double a = 2 * kPi * k / shots;
      const Vector3d p(centre.x() + radius * std::sin(a), centre.y() + radius * std::cos(a), z);
      const Vector3d dir = aim - p;
      double heading, pitch;
      HeadingPitchFromDirection(Vector3d(dir.x(), dir.y(), 0), &heading, &pitch);
      strip.viewpoints.push_back(MakeViewpoint(Id("orbit", s, k), p, heading, pitch_deg, caster, d));
    }
    plan->strips.push_back(strip);
  };
  for (double z : Layers(lo.z(), hi.z(), (1 - mission.requirements.side_overlap) * footprint.y())) {
    ring(z, 0.0, Vector3d(centre.x(), centre.y(), z));
  }
  if (options.top_ring) ring(hi.z() + d * std::sin(DegToRad(45)), -45.0, Vector3d(centre.x(), centre.y(), hi.z()));
}

void StructureScan(const Mission& mission, const Mesh& mesh, const RayCaster& caster, Plan* plan,
                   const Vector3d& lo, const Vector3d& hi) {
  const double d = mission.StandOffDistanceM();
  const Eigen::Vector2d footprint = mission.camera.FootprintAtDistance(d);
  const double spacing = (1 - mission.requirements.forward_overlap) * footprint.x();
  const std::vector<Vector2d> hull = FootprintHull(mesh);
  NOOK_CHECK(hull.size() >= 3) << "structure scan of a degenerate footprint";
  // The offset path: each edge moved out by d, joined by arcs about the corners.
  struct Sample {
    Vector2d position, facing;
  };
  std::vector<Sample> samples;
  const size_t n = hull.size();
  double carry = 0.0;  // distance since the last image
  auto walk = [&](const std::vector<Sample>& dense) {
    for (size_t i = 0; i < dense.size(); ++i) {
      if (i > 0) carry += (dense[i].position - dense[i - 1].position).norm();
      if (samples.empty() || carry >= spacing - 1e-9) {
        samples.push_back(dense[i]);
        carry = 0.0;
      }
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const Vector2d a = hull[i], b = hull[(i + 1) % n], c = hull[(i + 2) % n];
    const Vector2d e1 = (b - a).normalized(), e2 = (c - b).normalized();
    const Vector2d n1(e1.y(), -e1.x()), n2(e2.y(), -e2.x());  // outward for counter-clockwise
    std::vector<Sample> dense;
    const int edge_steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
    for (int k = 0; k <= edge_steps; ++k) {
      const Vector2d on_edge = a + (b - a) * (static_cast<double>(k) / edge_steps);
      dense.push_back({on_edge + d * n1, -n1});
    }
    const double turn = std::atan2(n1.x() * n2.y() - n1.y() * n2.x(), n1.dot(n2));
    const int arc_steps = std::max(1, static_cast<int>(std::ceil(std::abs(turn) * d / 0.05)));
    for (int k = 1; k <= arc_steps; ++k) {
      const double t = turn * k / arc_steps;
      const Vector2d normal(n1.x() * std::cos(t) - n1.y() * std::sin(t), n1.x() * std::sin(t) + n1.y() * std::cos(t));
      dense.push_back({b + d * normal, -normal});
    }
    walk(dense);
  }
  const std::vector<double> layers = Layers(lo.z(), hi.z(), (1 - mission.requirements.side_overlap) * footprint.y());
  for (size_t l = 0; l < layers.size(); ++l) {
    const int s = static_cast<int>(plan->strips.size());
    Strip strip;
    strip.id = Id("scan", s);
    strip.kind = "structure-scan";
    for (size_t k = 0; k < samples.size(); ++k) {
      double heading, pitch;
      HeadingPitchFromDirection(Vector3d(samples[k].facing.x(), samples[k].facing.y(), 0), &heading, &pitch);
      const Vector3d p(samples[k].position.x(), samples[k].position.y(), layers[l]);
      strip.viewpoints.push_back(MakeViewpoint(Id("scan", s, static_cast<int>(k)), p, heading, 0.0, caster, d));
    }
    plan->strips.push_back(strip);
  }
}

void ObliqueGrid(const Mission& mission, const RayCaster& caster, const BaselineOptions& options, Plan* plan,
                 const Vector3d& lo, const Vector3d& hi) {
  const double d = mission.StandOffDistanceM();
  const Eigen::Vector2d footprint = mission.camera.FootprintAtDistance(d);
  const double pitch = options.grid_pitch_deg;
  const double sin_p = std::sin(DegToRad(-pitch)), cos_p = std::cos(DegToRad(-pitch));
  const double z = hi.z() + d * sin_p;  // slant distance d to the roof
  // The camera looks back (z - ground) / tan(pitch) horizontally: widen the area by that.
  const double look = (z - lo.z()) * cos_p / std::max(1e-3, sin_p);
  const Vector2d a = lo.head<2>() - Vector2d::Constant(look), b = hi.head<2>() + Vector2d::Constant(look);
  const double across = (1 - mission.requirements.side_overlap) * footprint.x();
  const double along = (1 - mission.requirements.forward_overlap) * footprint.y();
  for (int axis = 0; axis < 2; ++axis) {
    const int other = 1 - axis;
    const int lines = std::max(1, static_cast<int>(std::ceil((b[other] - a[other]) / across)) + 1);
    const int shots = std::max(1, static_cast<int>(std::ceil((b[axis] - a[axis]) / along)) + 1);
    for (int line = 0; line < lines; ++line) {
      const int s = static_cast<int>(plan->strips.size());
      Strip strip;
      strip.id = Id("grid", s);
      strip.kind = "grid";
      const bool forward = line % 2 == 0;
      // Heading along the line: +x is 90 deg, +y is 0 deg; alternate lines face the other way.
      const double heading = axis == 0 ? (forward ? 90.0 : 270.0) : (forward ? 0.0 : 180.0);
      for (int k = 0; k < shots; ++k) {
        Vector3d p;
        p[axis] = a[axis] + (b[axis] - a[axis]) * (shots == 1 ? 0.5 : static_cast<double>(k) / (shots - 1));
        p[other] = a[other] + (b[other] - a[other]) * (lines == 1 ? 0.5 : static_cast<double>(line) / (lines - 1));
        p.z() = z;
        strip.viewpoints.push_back(MakeViewpoint(Id("grid", s, k), p, heading, pitch, caster, d));
      }
      if (!forward) std::reverse(strip.viewpoints.begin(), strip.viewpoints.end());
      plan->strips.push_back(strip);
    }
  }
}

}  // namespace

BaselineKind ParseBaselineKind(const std::string& name) {
  if (name == "orbit") return BaselineKind::kOrbit;
  if (name == "structure-scan") return BaselineKind::kStructureScan;
  if (name == "oblique-grid") return BaselineKind::kObliqueGrid;
  throw InputError("baseline \"" + name + "\": must be orbit, structure-scan or oblique-grid");
}

const char* BaselineName(BaselineKind kind) {
  switch (kind) {
    case BaselineKind::kOrbit: return "orbit";
    case BaselineKind::kStructureScan: return "structure-scan";
    case BaselineKind::kObliqueGrid: return "oblique-grid";
  }
  return "";
}

void BaselineOptions::Check() const {
  if (!(orbit_max_step_deg > 0 && orbit_max_step_deg <= 90)) throw InputError("baseline: orbit_max_step_deg must be in (0, 90]");
  if (!(grid_pitch_deg < 0 && grid_pitch_deg >= -90)) throw InputError("baseline: grid_pitch_deg must be in [-90, 0)");
}

Plan MakeBaselinePlan(BaselineKind kind, const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                      const BaselineOptions& options) {
  options.Check();
  if (mesh.NumTriangles() == 0) throw InputError(mission.proxy.path.string() + ": the proxy has no triangles");
  Plan plan;
  plan.mission_file = mission.file;
  plan.mission = mission.raw;
  plan.proxy = mission.proxy;
  plan.camera = mission.camera;
  plan.requirements = mission.requirements;
  plan.stand_off_m = mission.StandOffDistanceM();
  plan.generator = BaselineName(kind);
  Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  switch (kind) {
    case BaselineKind::kOrbit: Orbit(mission, mesh, caster, options, &plan, lo, hi); break;
    case BaselineKind::kStructureScan: StructureScan(mission, mesh, caster, &plan, lo, hi); break;
    case BaselineKind::kObliqueGrid: ObliqueGrid(mission, caster, options, &plan, lo, hi); break;
  }
  return plan;
}

}  // namespace nook::planner
