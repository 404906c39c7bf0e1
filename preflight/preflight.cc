#include "preflight/preflight.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include "core/error.h"
#include "core/georeference.h"
#include "preflight/geometry.h"

namespace nook::preflight {
namespace {

constexpr double kDefaultMaxAltitudeM = 120.0;  // FlightSpec: EU open category
constexpr double kAngleToleranceDeg = 1e-6;
constexpr double kViewpointMatchM = 0.01;  // a photo waypoint flies its viewpoint's position

std::string Fixed(double value, int digits = 2) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string At(const Eigen::Vector3d& p) {
  return "(" + Fixed(p.x()) + ", " + Fixed(p.y()) + ", " + Fixed(p.z()) + ")";
}

struct SortieRange {
  size_t first = 0, last = 0;
};

// A problem found at a point, before it is attributed to a waypoint or a viewpoint.
struct Finding {
  std::string rule;
  std::string detail;
};

// The accuracy (metres) PROJ states for the operations `geo` uses, nullopt when unknown:
// Georeference::Report()'s horizontal_accuracy_m; with an absolute height reference
// (flight.height_reference egm96 or ellipsoid) also the vertical operation's, combined as
// sqrt(h^2 + v^2) (the clearance is a 3D distance). Heights relative to take-off need no vertical
// operation.
std::optional<double> OperationAccuracyM(const Georeference& geo, HeightReference height_reference) {
  const nlohmann::json report = geo.Report();
  auto number = [](const nlohmann::json& object, const char* key) -> std::optional<double> {
    if (!object.is_object() || !object.contains(key) || !object[key].is_number()) return std::nullopt;
    return object[key].get<double>();
  };
  const std::optional<double> horizontal = number(report, "horizontal_accuracy_m");
  if (!horizontal || height_reference == HeightReference::kRelativeToTakeoff) return horizontal;
  const nlohmann::json vertical = report.value("vertical", nlohmann::json::object());
  const std::optional<double> v = height_reference == HeightReference::kEgm96
                                      ? number(vertical.value("egm96", nlohmann::json::object()), "accuracy_m")
                                      : number(vertical, "accuracy_m");
  if (!v) return std::nullopt;
  return std::hypot(*horizontal, *v);
}

class Checker {
 public:
  Checker(const Plan& plan, const Mission& mission, const Mesh& mesh, const RayCaster& caster,
          const PreflightOptions& options, PreflightReport* report)
      : plan_(plan), mission_(mission), caster_(caster), options_(options), report_(report) {
    const FlightSpec& flight = mission.flight;
    clearance_m_ = mission.requirements.min_clearance_m;
    min_agl_m_ = flight.MinAglM();
    min_altitude_m_ = flight.min_altitude_m;
    max_altitude_m_ = flight.max_altitude_m.value_or(kDefaultMaxAltitudeM);
    sorties_ = Sorties();
    std::vector<Eigen::Vector3d> ground_points;
    for (const SortieRange& s : sorties_) ground_points.push_back(plan.path[s.first].position_m);
    ground_ = GroundModel(mesh, ground_points, options.ground);
    const double slope = ground_.MaxSlope();
    ground_lipschitz_ = std::isfinite(slope) ? std::sqrt(1.0 + slope * slope) : std::numeric_limits<double>::infinity();
  }

  void Run() {
    CheckPlanLevel();
    std::map<std::string, std::vector<size_t>> flown;  // viewpoint id -> photo waypoints
    for (size_t i = 0; i < plan_.path.size(); ++i) {
      if (plan_.path[i].photo && !plan_.path[i].viewpoint.empty()) flown[plan_.path[i].viewpoint].push_back(i);
    }
    for (size_t s = 0; s < sorties_.size(); ++s) CheckSortie(static_cast<int>(s) + 1, sorties_[s]);
    CheckViewpoints(flown);
  }

 private:
  // plan.stats.sorties, validated; the whole path as one sortie when there are none.
  std::vector<SortieRange> Sorties() {
    std::vector<SortieRange> result;
    const size_t n = plan_.path.size();
    if (n == 0) return result;
    bool broken = false;
    if (plan_.stats.contains("sorties") && plan_.stats["sorties"].is_array()) {
      size_t next = 0;
      for (const auto& s : plan_.stats["sorties"]) {
        const bool typed = s.is_object() && s.contains("first_waypoint") && s.contains("last_waypoint") &&
                           s["first_waypoint"].is_number_integer() && s["last_waypoint"].is_number_integer();
        const long long first = typed ? s["first_waypoint"].get<long long>() : -1;
        const long long last = typed ? s["last_waypoint"].get<long long>() : -1;
        if (!typed || first < static_cast<long long>(next) || last < first || last >= static_cast<long long>(n)) {
          AddPlanProblem("plan.stats.sorties[" + std::to_string(result.size()) + "]: first_waypoint/last_waypoint " +
                         (typed ? std::to_string(first) + "-" + std::to_string(last) : "missing") +
                         " are not an increasing range of " + std::to_string(n) +
                         " waypoints; the whole path is checked as one sortie");
          broken = true;
          break;
        }
        if (static_cast<size_t>(first) > next) {
          report_->warnings.push_back("waypoints " + std::to_string(next) + "-" + std::to_string(first - 1) +
                                      " belong to no sortie: they are neither exported nor checked");
        }
        result.push_back({static_cast<size_t>(first), static_cast<size_t>(last)});
        next = static_cast<size_t>(last) + 1;
      }
      if (!broken && !result.empty() && next < n) {
        report_->warnings.push_back("waypoints " + std::to_string(next) + "-" + std::to_string(n - 1) +
                                    " belong to no sortie: they are neither exported nor checked");
      }
    }
    if (broken || result.empty()) result = {{0, n - 1}};
    return result;
  }

  void Add(const std::string& rule, const std::string& where, const Eigen::Vector3d& position,
           const std::string& detail, int sortie = -1, int waypoint = -1, const std::string& viewpoint = "") {
    Violation v;
    v.rule = rule;
    v.where = where;
    v.message = where + " at " + At(position) + ": " + detail;
    v.position_m = position;
    v.sortie = sortie;
    v.waypoint = waypoint;
    v.viewpoint = viewpoint;
    report_->violations.push_back(std::move(v));
  }
  // A problem of the plan as a whole (no position).
  void AddPlanProblem(const std::string& detail) {
    Violation v;
    v.rule = kRulePlan;
    v.where = "plan";
    v.message = "plan: " + detail;
    report_->violations.push_back(std::move(v));
  }

  void CheckPlanLevel() {
    if (plan_.stats.contains("feasible") && plan_.stats["feasible"].is_boolean() &&
        !plan_.stats["feasible"].get<bool>()) {
      Violation v;
      v.rule = kRuleFeasible;
      v.where = "plan";
      v.message = "plan: plan.stats.feasible is false (the planner could not make this plan safe)";
      report_->violations.push_back(std::move(v));
    }
    if (plan_.path.empty()) {
      report_->warnings.push_back("the plan has no path: only the viewpoints of its strips are checked");
    }
    CheckGeoreference();
  }

  void CheckGeoreference() {
    const ProxySpec& proxy = mission_.proxy;
    if (proxy.crs.empty()) return;
    const double limit_m = options_.georeference_accuracy_fraction * clearance_m_;
    auto fail = [&](const std::string& detail) {
      Violation v;
      v.rule = kRuleGeoreference;
      v.where = "proxy.crs " + proxy.crs;
      v.message = v.where + ": " + detail;
      report_->violations.push_back(std::move(v));
    };
    try {
      const Georeference geo(proxy.crs, proxy.offset_m);
      const std::optional<double> accuracy_m = OperationAccuracyM(geo, mission_.flight.height_reference);
      if (!accuracy_m) {
        fail("PROJ states no accuracy for the coordinate operation (required: known and at most " + Fixed(limit_m) +
             " m, " + Fixed(options_.georeference_accuracy_fraction) + " x the clearance)");
      } else if (*accuracy_m > limit_m) {
        fail("the coordinate operation is accurate to " + Fixed(*accuracy_m) + " m, more than " + Fixed(limit_m) +
             " m (" + Fixed(options_.georeference_accuracy_fraction) + " x the clearance of " + Fixed(clearance_m_) +
             " m)");
      }
    } catch (const std::exception& error) {
      fail(std::string("cannot place the plan in the world: ") + error.what());
    }
  }

  // Rules of one point. `exempt`: a point of the take-off column (no clearance, AGL, minimum
  // altitude or inside test). `takeoff_z`: the altitude reference.
  std::vector<Finding> PointFindings(const Eigen::Vector3d& p, double takeoff_z, bool exempt) {
    std::vector<Finding> out;
    const double tol = options_.tolerance_m;
    if (!exempt) {
      const NearestSurface nearest = caster_.Nearest(p);
      report_->min_clearance_found_m = std::min(report_->min_clearance_found_m, nearest.distance_m);
      if (nearest.distance_m < clearance_m_ - tol) {
        out.push_back({kRuleClearance,
                       Fixed(nearest.distance_m) + " m from the proxy (clearance " + Fixed(clearance_m_) + " m)"});
      }
      const InsideResult inside = InsideByRayParity(caster_, p);
      report_->inside_rays += inside.casts;
      if (inside.inside) {
        out.push_back({kRuleInside, "inside a closed solid of the proxy (" + std::to_string(inside.votes) + " of " +
                                        std::to_string(kInsideRays) + " rays)"});
      }
      const double agl = ground_.HeightAboveGround(p);
      if (agl < min_agl_m_ - tol) out.push_back({kRuleAgl, AglDetail(agl)});
      if (min_altitude_m_ && p.z() - takeoff_z < *min_altitude_m_ - tol) {
        out.push_back({kRuleAltitude, Fixed(p.z() - takeoff_z) + " m above take-off (flight.min_altitude_m " +
                                          Fixed(*min_altitude_m_) + " m)"});
      }
    }
    if (p.z() - takeoff_z > max_altitude_m_ + tol) {
      out.push_back(
          {kRuleAltitude, Fixed(p.z() - takeoff_z) + " m above take-off (maximum " + Fixed(max_altitude_m_) + " m)"});
    }
    for (size_t k = 0; k < mission_.flight.no_fly.size(); ++k) {
      if (PointInPrism(mission_.flight.no_fly[k], p))
        out.push_back({kRuleNoFly, "inside no-fly volume flight.no_fly[" + std::to_string(k) + "]"});
    }
    return out;
  }

  std::string AglDetail(double agl) const {
    if (agl < 0) return Fixed(-agl) + " m under the ground (minimum " + Fixed(min_agl_m_) + " m above it)";
    return Fixed(agl) + " m above the ground (minimum " + Fixed(min_agl_m_) + " m)";
  }

  std::vector<Finding> GimbalFindings(double pitch_deg) const {
    std::vector<Finding> out;
    const FlightSpec& flight = mission_.flight;
    if (pitch_deg < flight.gimbal_pitch_min_deg - kAngleToleranceDeg ||
        pitch_deg > flight.gimbal_pitch_max_deg + kAngleToleranceDeg) {
      out.push_back({kRuleGimbal, "gimbal pitch " + Fixed(pitch_deg, 1) + " deg outside the mission's range [" +
                                      Fixed(flight.gimbal_pitch_min_deg, 1) + ", " +
                                      Fixed(flight.gimbal_pitch_max_deg, 1) + "]"});
    }
    if (const std::optional<GimbalRange> range = AircraftGimbalRange(plan_.camera.name)) {
      if (pitch_deg < range->min_deg - kAngleToleranceDeg || pitch_deg > range->max_deg + kAngleToleranceDeg) {
        out.push_back({kRuleGimbal, "gimbal pitch " + Fixed(pitch_deg, 1) + " deg outside the " + range->aircraft +
                                        " range [" + Fixed(range->min_deg, 1) + ", " + Fixed(range->max_deg, 1) + "]"});
      }
    }
    return out;
  }

  static std::string WaypointWhere(int sortie, size_t index, const Waypoint& w) {
    std::string where = "sortie " + std::to_string(sortie) + " waypoint " + std::to_string(index);
    if (w.photo) where += " (photo " + (w.viewpoint.empty() ? std::string("without viewpoint id") : w.viewpoint) + ")";
    return where;
  }

  void CheckSortie(int sortie, const SortieRange& range) {
    const std::vector<Waypoint>& path = plan_.path;
    const Eigen::Vector3d takeoff = path[range.first].position_m;
    const double xy_tol = options_.column_xy_tolerance_m;
    auto same_column = [&](size_t i, const Eigen::Vector3d& base) {
      return (path[i].position_m.head<2>() - base.head<2>()).norm() <= xy_tol;
    };
    // The take-off column: legs first..ascent_top-1 climb straight up from the take-off point.
    size_t ascent_top = range.first;
    while (ascent_top < range.last && same_column(ascent_top + 1, takeoff) &&
           path[ascent_top + 1].position_m.z() >= path[ascent_top].position_m.z()) {
      ++ascent_top;
    }
    // The landing column, only when the sortie lands back at its take-off point.
    size_t descent_top = range.last + 1;  // none
    const bool lands_home = (path[range.last].position_m - takeoff).norm() <= xy_tol;
    if (lands_home && range.last > range.first) {
      descent_top = range.last;
      while (descent_top > range.first && same_column(descent_top - 1, takeoff) &&
             path[descent_top - 1].position_m.z() >= path[descent_top].position_m.z()) {
        --descent_top;
      }
    } else if (range.last > range.first) {
      report_->warnings.push_back("sortie " + std::to_string(sortie) + " does not land at its take-off point " +
                                  At(takeoff) + " (it ends at " + At(path[range.last].position_m) +
                                  "): the landing is checked as any waypoint");
    }
    auto exempt_point = [&](size_t i) { return i < ascent_top || (descent_top <= range.last && i > descent_top); };
    auto column_leg = [&](size_t i) { return i < ascent_top || (descent_top <= range.last && i >= descent_top); };

    ++report_->sorties;
    // Points.
    std::vector<uint8_t> point_fails(path.size() - range.first, 0);  // per rule bits, for the legs
    for (size_t i = range.first; i <= range.last; ++i) {
      const Waypoint& w = path[i];
      ++report_->waypoints;
      std::vector<Finding> findings = PointFindings(w.position_m, takeoff.z(), exempt_point(i));
      if (w.photo) {
        const std::vector<Finding> gimbal = GimbalFindings(w.pitch_deg);
        findings.insert(findings.end(), gimbal.begin(), gimbal.end());
      }
      for (const Finding& f : findings) {
        Add(f.rule, WaypointWhere(sortie, i, w), w.position_m, f.detail, sortie, static_cast<int>(i),
            w.photo ? w.viewpoint : "");
        if (f.rule == kRuleClearance) point_fails[i - range.first] |= 1;
        if (f.rule == kRuleAgl) point_fails[i - range.first] |= 2;
      }
    }
    // Legs.
    for (size_t i = range.first; i < range.last; ++i) {
      ++report_->legs;
      const bool column = column_leg(i);
      const uint8_t ends_fail = point_fails[i - range.first] | point_fails[i + 1 - range.first];
      CheckLeg(sortie, i, column, range, ends_fail);
    }
    // Battery and waypoint counts.
    const double time_s = SortieFlightTimeS(path, range.first, range.last, mission_.flight, options_.time_model);
    report_->sortie_time_s.push_back(time_s);
    CheckBattery(sortie, range, time_s, takeoff);
    CheckWaypointCounts(sortie, range, takeoff);
  }

  void CheckLeg(int sortie, size_t i, bool column, const SortieRange& range, uint8_t ends_fail) {
    const Eigen::Vector3d a = plan_.path[i].position_m;
    const Eigen::Vector3d b = plan_.path[i + 1].position_m;
    const std::string where =
        "sortie " + std::to_string(sortie) + " leg " + std::to_string(i) + "-" + std::to_string(i + 1);
    const double length = (b - a).norm();
    if (length <= 0) return;
    // Crossing the proxy: exact (Occluded on the segment); a column leg starts above the ground point.
    double t0 = 0.0, t1 = 1.0;
    if (column && i == range.first) t0 = std::min(1.0, options_.column_ground_offset_m / length);
    if (column && i + 1 == range.last) t1 = std::max(t0, 1.0 - options_.column_ground_offset_m / length);
    Ray ray;
    ray.origin_m = a;
    ray.direction = b - a;
    ray.t_near = t0;
    ray.t_far = t1;
    if (t1 > t0 && caster_.Occluded(ray)) {
      const RayHit hit = caster_.Intersect(ray);
      const Eigen::Vector3d at = hit.hit ? hit.point_m : a;
      Add(kRuleCrossing, where, at,
          "the leg passes through the proxy" +
              std::string(hit.hit ? " (triangle " + std::to_string(hit.triangle) + ")" : ""),
          sortie, static_cast<int>(i));
    }
    // No-fly prisms a leg enters whose ends are outside them (an end inside is reported as a point).
    for (size_t k = 0; k < mission_.flight.no_fly.size(); ++k) {
      const NoFlyVolume& volume = mission_.flight.no_fly[k];
      if (PointInPrism(volume, a) || PointInPrism(volume, b)) continue;
      if (const std::optional<double> t = SegmentPrismEntry(volume, a, b)) {
        Add(kRuleNoFly, where, a + *t * (b - a),
            "the leg enters no-fly volume flight.no_fly[" + std::to_string(k) + "]", sortie, static_cast<int>(i));
      }
    }
    // The maximum altitude is linear along the leg (ends suffice); the take-off column keeps no
    // clearance or AGL.
    if (!column) SampleLeg(sortie, i, where, a, b, ends_fail);
  }

  // Sphere tracing of clearance and AGL along [a, b]: the free distance of each term bounds how far
  // the leg can go before that term can fail (distance to the proxy is 1-Lipschitz, height above
  // the bilinear ground is sqrt(1 + slope^2)-Lipschitz), so stepping by it skips nothing; steps
  // grow with the free distance, so kilometre ferry legs far from everything take few samples.
  void SampleLeg(int sortie, size_t i, const std::string& where, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 uint8_t ends_fail) {
    const double length = (b - a).norm();
    const Eigen::Vector3d u = (b - a) / length;
    const double tol = options_.tolerance_m;
    double worst_distance = std::numeric_limits<double>::infinity(),
           worst_agl = std::numeric_limits<double>::infinity();
    Eigen::Vector3d worst_distance_at = a, worst_agl_at = a;
    double t = 0.0;
    while (true) {
      const Eigen::Vector3d p = a + t * u;
      ++report_->leg_samples;
      const double distance = caster_.Nearest(p).distance_m;
      const double agl = ground_.HeightAboveGround(p);
      if (distance < worst_distance) worst_distance = distance, worst_distance_at = p;
      if (agl < worst_agl) worst_agl = agl, worst_agl_at = p;
      if (t >= length) break;
      const double free_clearance = distance - (clearance_m_ - tol);
      const double free_agl = (agl - (min_agl_m_ - tol)) / ground_lipschitz_;
      double step = std::min(std::max(free_clearance, 0.0), std::max(free_agl, 0.0));
      if (free_clearance < 0 || free_agl < 0) step = std::max(step, options_.violation_step_m);
      step = std::max(step, options_.min_step_m);
      t = std::min(t + step, length);
    }
    report_->min_clearance_found_m = std::min(report_->min_clearance_found_m, worst_distance);
    // A leg is reported only when its ends keep the rule; an end that breaks it is reported as a point.
    if (!(ends_fail & 1) && worst_distance < clearance_m_ - tol) {
      Add(kRuleClearance, where, worst_distance_at,
          Fixed(worst_distance) + " m from the proxy (clearance " + Fixed(clearance_m_) + " m)", sortie,
          static_cast<int>(i));
    }
    if (!(ends_fail & 2) && worst_agl < min_agl_m_ - tol) {
      Add(kRuleAgl, where, worst_agl_at, AglDetail(worst_agl), sortie, static_cast<int>(i));
    }
  }

  void CheckBattery(int sortie, const SortieRange& range, double time_s, const Eigen::Vector3d& takeoff) {
    const FlightSpec& flight = mission_.flight;
    const std::string where = "sortie " + std::to_string(sortie);
    const size_t index = static_cast<size_t>(sortie - 1);
    if (plan_.stats.contains("sorties") && plan_.stats["sorties"].is_array() && index < plan_.stats["sorties"].size()) {
      const auto& s = plan_.stats["sorties"][index];
      if (s.is_object() && s.contains("time_s") && s["time_s"].is_number() && time_s > 0) {
        const double stated = s["time_s"].get<double>();
        if (std::abs(stated - time_s) > options_.stats_disagreement_fraction * time_s) {
          report_->warnings.push_back(where + ": plan.stats says " + Fixed(stated / 60, 1) +
                                      " min of flight, the preflight estimates " + Fixed(time_s / 60, 1) +
                                      " min (more than " + Fixed(100 * options_.stats_disagreement_fraction, 0) +
                                      " % apart)");
        }
      }
    }
    if (!(flight.battery_minutes > 0)) return;
    const double usable_s = flight.battery_minutes * 60.0 * (1.0 - flight.battery_reserve);
    if (time_s > usable_s) {
      Add(kRuleBattery, where, takeoff,
          "estimated flight time " + Fixed(time_s, 0) + " s (" + Fixed(time_s / 60, 1) + " min) exceeds the usable " +
              Fixed(usable_s, 0) + " s of the battery by " + Fixed(time_s - usable_s, 0) +
              " s (flight.battery_minutes " + Fixed(flight.battery_minutes, 1) + ", reserve " +
              Fixed(100 * flight.battery_reserve, 0) + " %; the estimate includes " +
              Fixed(options_.time_model.takeoff_landing_allowance_s, 0) + " s for take-off and landing)",
          sortie, static_cast<int>(range.first));
    }
  }

  void CheckWaypointCounts(int sortie, const SortieRange& range, const Eigen::Vector3d& takeoff) {
    const std::string where = "sortie " + std::to_string(sortie);
    const int count = static_cast<int>(range.last - range.first + 1);
    const int max_waypoints = mission_.flight.max_waypoints;
    if (max_waypoints > 0 && count > max_waypoints) {
      Add(kRuleWaypoints, where, takeoff,
          std::to_string(count) + " waypoints, more than flight.max_waypoints " + std::to_string(max_waypoints), sortie,
          static_cast<int>(range.first));
    }
    if (mission_.proxy.crs.empty()) return;  // no flight-controller file is written
    const int airborne = std::max(0, count - 2);
    for (const ExportFormat format : options_.export_formats) {
      const ExportLimit& limit = ExportLimitOf(format);
      if (!limit.enforced || limit.max_waypoints <= 0 || airborne <= limit.max_waypoints) continue;
      const std::string detail = std::to_string(airborne) + " airborne waypoints in " + limit.file +
                                 ", more than the " + std::to_string(limit.max_waypoints) + " of " + limit.name;
      if (format == ExportFormat::kLitchi && options_.litchi_chaining) {
        report_->warnings.push_back(where + ": " + detail +
                                    ": Litchi 4.24+ chains 99-waypoint blocks in flight, and "
                                    "needs the RC link at each block");
      } else {
        Add(kRuleWaypoints, where, takeoff, detail, sortie, static_cast<int>(range.first));
      }
    }
  }

  void CheckViewpoints(const std::map<std::string, std::vector<size_t>>& flown) {
    const bool no_path = plan_.path.empty();
    const double takeoff_z = sorties_.empty() ? 0.0 : plan_.path[sorties_.front().first].position_m.z();
    std::map<std::string, int> known;
    for (const Strip& strip : plan_.strips) {
      for (const Viewpoint& v : strip.viewpoints) {
        ++report_->viewpoints;
        known[v.id] = 1;
        const std::string where = "strip " + strip.id + " viewpoint " + v.id;
        const auto it = flown.find(v.id);
        if (it != flown.end()) {
          // Flown: its waypoints were checked; the drone flies the waypoint, not this copy.
          for (const size_t i : it->second) {
            if ((plan_.path[i].position_m - v.position_m).norm() > kViewpointMatchM) {
              report_->warnings.push_back(where + " is at " + At(v.position_m) + " but waypoint " + std::to_string(i) +
                                          " flies it at " + At(plan_.path[i].position_m));
            }
          }
          continue;
        }
        std::vector<Finding> findings = PointFindings(v.position_m, takeoff_z, false);
        const std::vector<Finding> gimbal = GimbalFindings(v.pitch_deg);
        findings.insert(findings.end(), gimbal.begin(), gimbal.end());
        for (const Finding& f : findings) {
          if (no_path) {
            Add(f.rule, where, v.position_m, f.detail, -1, -1, v.id);
          } else {
            report_->warnings.push_back(where + " (not in the path, not flown) at " + At(v.position_m) + ": " + f.rule +
                                        ": " + f.detail);
          }
        }
      }
    }
    for (const auto& [id, indices] : flown) {
      if (!known.count(id)) {
        report_->warnings.push_back("waypoint " + std::to_string(indices.front()) + " photographs viewpoint " + id +
                                    ", which no strip holds");
      }
    }
  }

  const Plan& plan_;
  const Mission& mission_;
  const RayCaster& caster_;
  const PreflightOptions& options_;
  PreflightReport* report_;
  double clearance_m_ = 0, min_agl_m_ = 0, max_altitude_m_ = 0;
  std::optional<double> min_altitude_m_;
  std::vector<SortieRange> sorties_;
  GroundModel ground_;
  double ground_lipschitz_ = 1.0;
};

}  // namespace

int PreflightReport::Count(const std::string& rule) const {
  return static_cast<int>(
      std::count_if(violations.begin(), violations.end(), [&](const Violation& v) { return v.rule == rule; }));
}

nlohmann::ordered_json PreflightReport::ToJson() const {
  nlohmann::ordered_json out;
  out["ok"] = ok();
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Violation& v : violations) {
    nlohmann::ordered_json j;
    j["rule"] = v.rule;
    j["where"] = v.where;
    j["message"] = v.message;
    j["position_m"] = {v.position_m.x(), v.position_m.y(), v.position_m.z()};
    j["sortie"] = v.sortie;
    j["waypoint"] = v.waypoint;
    j["viewpoint"] = v.viewpoint;
    list.push_back(std::move(j));
  }
  out["violations"] = std::move(list);
  out["warnings"] = warnings;
  nlohmann::ordered_json checked;
  checked["sorties"] = sorties;
  checked["waypoints"] = waypoints;
  checked["legs"] = legs;
  checked["viewpoints"] = viewpoints;
  checked["leg_samples"] = leg_samples;
  checked["inside_rays"] = inside_rays;
  if (std::isfinite(min_clearance_found_m)) checked["min_clearance_found_m"] = min_clearance_found_m;
  checked["sortie_time_s"] = sortie_time_s;
  out["checked"] = std::move(checked);
  return out;
}

std::string PreflightReport::BriefReport() const {
  std::string out = "preflight: ";
  if (ok()) {
    out += "OK, no violation";
  } else {
    std::map<std::string, int> by_rule;
    for (const Violation& v : violations) ++by_rule[v.rule];
    out += std::to_string(violations.size()) + (violations.size() == 1 ? " violation (" : " violations (");
    bool first = true;
    for (const auto& [rule, count] : by_rule) {
      out += (first ? "" : ", ") + rule + " " + std::to_string(count);
      first = false;
    }
    out += ")";
  }
  out += ", " + std::to_string(warnings.size()) + (warnings.size() == 1 ? " warning" : " warnings");
  out += "; checked " + std::to_string(sorties) + (sorties == 1 ? " sortie, " : " sorties, ") +
         std::to_string(waypoints) + " waypoints, " + std::to_string(legs) + " legs (" + std::to_string(leg_samples) +
         " samples), " + std::to_string(viewpoints) + " viewpoints";
  if (std::isfinite(min_clearance_found_m)) out += "; closest approach " + Fixed(min_clearance_found_m) + " m";
  return out;
}

PreflightReport CheckPlan(const Plan& plan, const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                          const PreflightOptions& options) {
  PreflightReport report;
  Checker checker(plan, mission, mesh, caster, options, &report);
  checker.Run();
  return report;
}


}  // namespace nook::preflight
