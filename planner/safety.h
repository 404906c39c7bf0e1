// Flight safety (paper 3.5): clearance from the proxy, user no-fly volumes and altitude limits for
// points and whole segments, and the repair of strips that violate them (lift the strip, or push
// the offending viewpoints outward and re-aim them at their targets).
//
// Segment check: sphere tracing with RayCaster::Nearest. At a point with free distance f (the
// smallest of: proxy distance - clearance, distance outside every no-fly prism, height margins to
// the altitude limits) every point within f is free too (all terms are 1-Lipschitz), so the next
// sample is f further on, at least kMinStepM. A segment passes when every sample has
// f >= -kToleranceM; a violation narrower than kMinStepM can be missed, by at most kMinStepM.
// A segment never crosses the surface unseen (it would pass distance 0 < clearance). Points inside
// the closed proxy (a wall's interior) are caught by RayCaster::IsInside at the segment start.
//
// Above the ground: distance to the mesh cannot tell a point 10 m under a road (far from every
// triangle) from one above it, so every point also keeps flight.min_agl_m above the ground height
// field (core/ground_model.h), and segments are tested against it exactly
// (GroundModel::MinHeightAboveGround), apart from the vertical take-off column.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/ground_model.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/ray_caster.h"

namespace nook::planner {

class SafetyChecker {
 public:
  static constexpr double kMinStepM = 0.002;
  static constexpr double kToleranceM = 1e-6;

  // `takeoff_m` anchors the altitude limits (heights relative to take-off). max_altitude defaults
  // to 120 m (EU open category) when the mission gives none. `ground` (outlives the checker) is
  // the ground beneath the drone; null: a field built here from the mesh and the take-off point.
  // The minimum height above it is flight.MinAglM().
  SafetyChecker(const RayCaster& caster, const FlightSpec& flight, double clearance_m,
                const Eigen::Vector3d& takeoff_m, const GroundModel* ground = nullptr);

  double clearance_m() const { return clearance_m_; }
  const Eigen::Vector3d& takeoff_m() const { return takeoff_m_; }
  double MinZ() const { return min_z_; }  // lowest allowed z (proxy frame)
  double MaxZ() const { return max_z_; }  // highest allowed z
  double min_agl_m() const { return min_agl_m_; }
  const GroundModel& ground() const { return *ground_; }

  // Distance to the proxy surface (infinite for an empty mesh).
  double SurfaceDistance(const Eigen::Vector3d& point_m) const;
  // Free distance (see above), with an extra `margin_m` on the proxy clearance; negative inside
  // a no-fly volume, below/above the limits or too close. `check_min_altitude` false for the
  // take-off column.
  double FreeDistance(const Eigen::Vector3d& point_m, double margin_m = 0.0,
                      bool check_min_altitude = true) const;
  // Free, at least min_agl_m above the ground and not inside the closed proxy.
  bool PointSafe(const Eigen::Vector3d& point_m, double margin_m = 0.0) const;
  // Every point of [a, b] free and above the ground (a's inside test included; the ground only
  // when `check_min_altitude`).
  bool SegmentSafe(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double margin_m = 0.0,
                   bool check_min_altitude = true) const;
  // Polyline version.
  bool PolylineSafe(const std::vector<Eigen::Vector3d>& points, double margin_m = 0.0) const;
  // Why a point is unsafe ("" when safe): "inside the proxy", "1.2 m from the proxy", "in no-fly
  // volume 2", "above max altitude", ...
  std::string Violation(const Eigen::Vector3d& point_m) const;
  // True when [a, b] intersects a proxy triangle.
  bool CrossesProxy(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  const RayCaster& caster() const { return caster_; }

 private:
  double NoFlyDistance(const Eigen::Vector3d& point_m, int* inside_volume) const;

  const RayCaster& caster_;
  std::vector<NoFlyVolume> no_fly_;
  double clearance_m_;
  Eigen::Vector3d takeoff_m_;
  double min_z_, max_z_;
  double min_agl_m_;
  bool empty_mesh_;
  std::shared_ptr<const GroundModel> own_ground_;  // when the caller gave none
  const GroundModel* ground_;
};

struct SafetyOptions {
  double repair_margin_m = 0.2;  // pushed points keep clearance + this
  double lift_step_m = 0.5;
  double max_lift_m = 15.0;      // the largest strip lift tried
  double max_push_m = 8.0;       // the largest single-point push tried
  void Check() const;
};

// What happened to one strip.
struct StripSafety {
  std::string strip;
  std::string status;   // "ok", "pushed", "lifted", "rejected"
  std::string problem;  // the first violation found, "" when ok
  std::string message;  // one line for logs and plan.warnings
  int points_moved = 0;
  double lift_m = 0.0;
  double max_gsd_m = 0.0;  // facing GSD at the largest viewpoint-target distance after repair
};

// Checks every strip (viewpoints and the straight legs between them) and repairs what it can,
// in place. Rejected strips keep their viewpoints and are listed with status "rejected": the path
// leaves them out. `camera` converts distances to GSD.
std::vector<StripSafety> CheckAndRepairStrips(const SafetyChecker& safety, const Camera& camera,
                                              std::vector<Strip>* strips,
                                              const SafetyOptions& options = {});

// Re-aims a viewpoint at its target (heading, pitch, distance).
void AimAt(Viewpoint* viewpoint, const Eigen::Vector3d& target_m);

}  // namespace nook::planner
