#include "planner/safety.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/pose.h"
#include "planner/geometry2d.h"

namespace nook::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool InPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

std::string Fixed(double value, int digits = 2) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace

SafetyChecker::SafetyChecker(const RayCaster& caster, const FlightSpec& flight, double clearance_m,
                             const Eigen::Vector3d& takeoff_m, const GroundModel* ground)
    : caster_(caster), no_fly_(flight.no_fly), clearance_m_(clearance_m), takeoff_m_(takeoff_m), ground_(ground) {
  min_z_ = flight.min_altitude_m ? takeoff_m.z() + *flight.min_altitude_m : -kInf;
  max_z_ = takeoff_m.z() + flight.max_altitude_m.value_or(120.0);
  min_agl_m_ = flight.MinAglM();
  empty_mesh_ = caster.mesh().NumTriangles() == 0;
  if (!ground_) {
    own_ground_ = std::make_shared<GroundModel>(caster.mesh(), std::span<const Eigen::Vector3d>(&takeoff_m, 1));
    ground_ = own_ground_.get();
  }
}

double SafetyChecker::SurfaceDistance(const Eigen::Vector3d& point_m) const {
  if (empty_mesh_) return kInf;
  const NearestSurface nearest = caster_.Nearest(point_m);
  return nearest.found ? nearest.distance_m : kInf;
}

double SafetyChecker::NoFlyDistance(const Eigen::Vector3d& p, int* inside_volume) const {
  double best = kInf;
  for (size_t v = 0; v < no_fly_.size(); ++v) {
    const NoFlyVolume& volume = no_fly_[v];
    const bool in_xy = InPolygon(volume.polygon_m, p.head<2>());
    const double dxy = DistanceToBoundary(p.head<2>(), volume.polygon_m);
    const bool in_z = p.z() >= volume.z_min_m && p.z() <= volume.z_max_m;
    const double dz = in_z ? 0.0 : std::min(std::abs(p.z() - volume.z_min_m), std::abs(p.z() - volume.z_max_m));
    double d;
    if (in_xy && in_z) {
      d = -std::min(dxy, std::min(p.z() - volume.z_min_m, volume.z_max_m - p.z()));
      if (inside_volume) *inside_volume = static_cast<int>(v);
    } else {
      d = in_xy ? dz : (in_z ? dxy : std::hypot(dxy, dz));
    }
    best = std::min(best, d);
  }
  return best;
}

double SafetyChecker::FreeDistance(const Eigen::Vector3d& p, double margin_m, bool check_min_altitude) const {
  double free = SurfaceDistance(p) - clearance_m_ - margin_m;
  free = std::min(free, NoFlyDistance(p, nullptr));
  if (check_min_altitude) free = std::min(free, p.z() - min_z_);
  return std::min(free, max_z_ - p.z());
}

bool SafetyChecker::PointSafe(const Eigen::Vector3d& p, double margin_m) const {
  return FreeDistance(p, margin_m) >= -kToleranceM && ground_->HeightAboveGround(p) >= min_agl_m_ - kToleranceM &&
         (empty_mesh_ || !caster_.IsInside(p));
}

bool SafetyChecker::SegmentSafe(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin_m,
                                bool check_min_altitude) const {
  if (!empty_mesh_ && caster_.IsInside(a)) return false;
  if (check_min_altitude && ground_->MinHeightAboveGround(a, b) < min_agl_m_ - kToleranceM) return false;
  const double length = (b - a).norm();
  const Eigen::Vector3d dir = length > 0 ? Eigen::Vector3d((b - a) / length) : Eigen::Vector3d::Zero();
  double t = 0.0;
  while (true) {
    const double free = FreeDistance(a + t * dir, margin_m, check_min_altitude);
    if (free < -kToleranceM) return false;
    if (t >= length) return true;
    t = std::min(length, t + std::max(free, kMinStepM));
  }
}

bool SafetyChecker::PolylineSafe(const std::vector<Eigen::Vector3d>& points, double margin_m) const {
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    if (!SegmentSafe(points[i], points[i + 1], margin_m)) return false;
  }
  return points.size() != 1 || PointSafe(points[0], margin_m);
}

std::string SafetyChecker::Violation(const Eigen::Vector3d& p) const {
  // Under the ground first: such a point is often "inside" by ray parity too, and this says why.
  const double agl = ground_->HeightAboveGround(p);
  if (agl < 0) return Fixed(-agl) + " m under the ground";
  if (!empty_mesh_ && caster_.IsInside(p)) return "inside the proxy";
  const double surface = SurfaceDistance(p);
  if (surface < clearance_m_ - kToleranceM)
    return Fixed(surface) + " m from the proxy (clearance " + Fixed(clearance_m_) + " m)";
  int volume = -1;
  if (NoFlyDistance(p, &volume) < 0) return "in no-fly volume " + std::to_string(volume);
  if (agl < min_agl_m_ - kToleranceM) return Fixed(agl) + " m above the ground (minimum " + Fixed(min_agl_m_) + " m)";
  if (p.z() < min_z_) return "below the minimum altitude";
  if (p.z() > max_z_) return "above the maximum altitude";
  return "";
}

bool SafetyChecker::CrossesProxy(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (empty_mesh_) return false;
  Ray ray;
  ray.origin_m = a;
  ray.direction = b - a;
  ray.t_far = 1.0;
  return caster_.Occluded(ray);
}

void SafetyOptions::Check() const {
  if (!(repair_margin_m >= 0)) throw InputError("safety: repair_margin_m must be >= 0");
  if (!(lift_step_m > 0)) throw InputError("safety: lift_step_m must be > 0");
  if (!(max_lift_m >= 0) || !(max_push_m >= 0)) throw InputError("safety: max_lift_m, max_push_m must be >= 0");
}

void AimAt(Viewpoint* viewpoint, const Eigen::Vector3d& target_m) {
  const Eigen::Vector3d d = target_m - viewpoint->position_m;
  viewpoint->distance_m = d.norm();
  if (viewpoint->distance_m > 1e-9) HeadingPitchFromDirection(d, &viewpoint->heading_deg, &viewpoint->pitch_deg);
}

namespace {

// First violation of a strip ("" when safe): its viewpoints, then the legs between them.
std::string StripViolation(const SafetyChecker& safety, const Strip& strip) {
  for (const Viewpoint& v : strip.viewpoints) {
    const std::string why = safety.Violation(v.position_m);
    if (!why.empty()) return "viewpoint " + v.id + " " + why;
  }
  for (size_t i = 0; i + 1 < strip.viewpoints.size(); ++i) {
    const Eigen::Vector3d& a = strip.viewpoints[i].position_m;
    const Eigen::Vector3d& b = strip.viewpoints[i + 1].position_m;
    if (safety.CrossesProxy(a, b)) return "the leg " + strip.viewpoints[i].id + " -> " + strip.viewpoints[i + 1].id + " crosses the proxy";
    if (!safety.SegmentSafe(a, b)) return "the leg " + strip.viewpoints[i].id + " -> " + strip.viewpoints[i + 1].id + " breaks the clearance";
  }
  return "";
}

// Pushes one point out of the proxy's clearance zone along the nearest-surface normal, or up above
// the ground.
bool PushOut(const SafetyChecker& safety, const SafetyOptions& options, Eigen::Vector3d* p) {
  const Eigen::Vector3d start = *p;
  const double want = safety.clearance_m() + options.repair_margin_m;
  // Too low over the ground (or under it): straight up to the minimum height plus the margin.
  const double agl = safety.ground().HeightAboveGround(*p);
  if (agl < safety.min_agl_m()) {
    p->z() += safety.min_agl_m() + options.repair_margin_m - agl;
    if (safety.PointSafe(*p)) return (*p - start).norm() <= options.max_push_m;
  }
  const bool inside = safety.caster().mesh().NumTriangles() > 0 && safety.caster().IsInside(*p);
  for (int iter = 0; iter < 8; ++iter) {
    const NearestSurface nearest = safety.caster().Nearest(*p);
    if (!nearest.found) break;
    Eigen::Vector3d away = *p - nearest.point_m;
    if (away.norm() < 1e-9) away = safety.caster().mesh().FaceNormal(nearest.triangle);
    if (inside && iter == 0) away = -away;  // leave through the nearest wall face
    const double n = away.norm();
    if (n < 1e-12) return false;
    *p = nearest.point_m + away / n * want;
    if (safety.PointSafe(*p)) return (*p - start).norm() <= options.max_push_m;
  }
  return false;
}

double MaxGsd(const Strip& strip, const Camera& camera) {
  double d = 0;
  for (const Viewpoint& v : strip.viewpoints) d = std::max(d, v.distance_m);
  return camera.GsdAtDistance(d);
}

}  // namespace

std::vector<StripSafety> CheckAndRepairStrips(const SafetyChecker& safety, const Camera& camera,
                                              std::vector<Strip>* strips, const SafetyOptions& options) {
  options.Check();
  std::vector<StripSafety> report;
  for (Strip& strip : *strips) {
    StripSafety result;
    result.strip = strip.id;
    result.problem = StripViolation(safety, strip);
    if (result.problem.empty() || strip.viewpoints.empty()) {
      result.status = "ok";
      result.max_gsd_m = MaxGsd(strip, camera);
      report.push_back(result);
      continue;
    }
    // 1. Push the offending viewpoints outward and re-aim them (paper Fig. 6, second row).
    Strip pushed = strip;
    int moved = 0;
    bool push_ok = true;
    for (Viewpoint& v : pushed.viewpoints) {
      if (safety.PointSafe(v.position_m)) continue;
      if (!PushOut(safety, options, &v.position_m)) {
        push_ok = false;
        break;
      }
      AimAt(&v, v.target_m);
      ++moved;
    }
    if (push_ok && StripViolation(safety, pushed).empty()) {
      strip = pushed;
      result.status = "pushed";
      result.points_moved = moved;
    } else {
      // 2. Lift the whole strip (paper Fig. 6, first row).
      bool lifted = false;
      for (double dz = options.lift_step_m; dz <= options.max_lift_m + 1e-9; dz += options.lift_step_m) {
        Strip candidate = strip;
        for (Viewpoint& v : candidate.viewpoints) {
          v.position_m.z() += dz;
          AimAt(&v, v.target_m);
        }
        if (StripViolation(safety, candidate).empty()) {
          strip = candidate;
          result.status = "lifted";
          result.lift_m = dz;
          result.points_moved = static_cast<int>(strip.viewpoints.size());
          lifted = true;
          break;
        }
      }
      if (!lifted) result.status = "rejected";
    }
    result.max_gsd_m = MaxGsd(strip, camera);
    if (result.status == "pushed") {
      result.message = "strip " + strip.id + ": " + result.problem + "; pushed " + std::to_string(moved) +
                       " viewpoint(s) outward and re-aimed them, GSD now up to " + Fixed(1000 * result.max_gsd_m) + " mm";
    } else if (result.status == "lifted") {
      result.message = "strip " + strip.id + ": " + result.problem + "; lifted the strip by " + Fixed(result.lift_m) +
                       " m and re-aimed it, GSD now up to " + Fixed(1000 * result.max_gsd_m) + " mm";
    } else {
      result.message = "strip " + strip.id + ": " + result.problem +
                       "; no push or lift repairs it: left out of the path";
    }
    report.push_back(result);
  }
  return report;
}

}  // namespace nook::planner
