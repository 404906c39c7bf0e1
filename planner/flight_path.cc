#include "planner/flight_path.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/mesh_io.h"
#include "core/pose.h"
#include "planner/nearest_points.h"
#include "planner/takeoff_sites.h"

namespace nook::planner {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Vector3d Direction(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d d = to - from;
  return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
}

Waypoint TransitWaypoint(const Eigen::Vector3d& p) {
  Waypoint w;
  w.position_m = p;
  return w;
}

// Heading of transit waypoints along the flight direction (kept on vertical legs).
void FillTransitHeadings(std::vector<Waypoint>* path) {
  double heading = 0.0;
  for (size_t i = 0; i < path->size(); ++i) {
    Waypoint& w = (*path)[i];
    if (w.photo) {
      heading = w.heading_deg;
      continue;
    }
    if (i + 1 < path->size()) {
      const Eigen::Vector3d d = (*path)[i + 1].position_m - w.position_m;
      if (d.head<2>().norm() > 0.05) heading = WrapHeadingDeg(RadToDeg(std::atan2(d.x(), d.y())));
    }
    w.heading_deg = heading;
  }
}

}  // namespace

void PathOptions::Check() const {
  safety.Check();
  transitions.Check();
  tour.Check();
  if (!(takeoff_landing_allowance_s >= 0)) throw InputError("path: takeoff_landing_allowance_s must be >= 0");
  if (!(energy.mass_kg > 0) || !(energy.hover_power_w >= 0) || !(energy.climb_efficiency > 0))
    throw InputError("path: energy model needs mass_kg > 0, hover_power_w >= 0, climb_efficiency > 0");
}

std::string PathSummary::BriefReport() const {
  std::ostringstream out;
  out.precision(1);
  out << std::fixed << strips_flown << " strips flown (" << strips_rejected << " rejected), " << total.photos
      << " photos, " << sorties.size() << " sortie(s) from " << sites.size() << " take-off site(s), " << total.length_m << " m (" << total.climb_m
      << " m climb), " << total.time_s / 60 << " min, " << total.energy_wh << " Wh; transitions: " << straight
      << " straight, " << climbs << " climb, " << arounds << " around; tour " << tour.method;
  if (!feasible) out << "; INFEASIBLE: " << infeasible.size() << " sortie limit(s) broken";
  return out.str();
}

namespace {

std::string Fixed1(double value) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << value;
  return out.str();
}

// One take-off site's strips: their safety and repair, order, transitions and sorties (steps 1-7),
// appended to plan->path and summary->sorties.
void FlySite(const Mission& mission, const RayCaster& caster, const GroundModel& ground, const TakeoffSite& site,
             int site_index, const PathOptions& options, Plan* plan, PathSummary* summary) {
  const FlightSpec& flight = mission.flight;
  const CostWeights weights = CostWeights::From(flight);
  const Eigen::Vector3d takeoff = site.position_m;
  const SafetyChecker safety(caster, flight, mission.requirements.min_clearance_m, takeoff, &ground);

  // 1. Safety of the strips.
  std::vector<Strip> site_strips;
  for (int s : site.strips) site_strips.push_back(plan->strips[s]);
  std::vector<StripSafety> results = CheckAndRepairStrips(safety, plan->camera, &site_strips, options.safety);
  std::vector<int> flown;  // indices into plan->strips
  for (size_t i = 0; i < site.strips.size(); ++i) {
    const int s = site.strips[i];
    plan->strips[s] = std::move(site_strips[i]);
    const StripSafety& result = summary->safety[s] = std::move(results[i]);
    if (result.status != "ok") {
      plan->warnings.push_back({plan->strips[s].object, result.message});
      NOOK_LOG(kWarning) << result.message;
    }
    if (result.status == "rejected") ++summary->strips_rejected;
    else if (!plan->strips[s].viewpoints.empty()) flown.push_back(s);
  }
  if (flown.empty()) return;

  // 2. The safe height above take-off: the depot of the tour.
  const auto top = SafeHeight(safety, takeoff, options.transitions.margin_m);
  if (!top || !ColumnClear(safety, takeoff, *top)) {
    const std::string message = "take-off site " + std::to_string(site_index + 1) + " at (" + Fixed1(takeoff.x()) +
                                ", " + Fixed1(takeoff.y()) + ", " + Fixed1(takeoff.z()) +
                                "): no clear climb to a safe height; its " + std::to_string(flown.size()) +
                                " strips are left out";
    plan->warnings.push_back({-1, message});
    NOOK_LOG(kWarning) << message;
    summary->strips_rejected += static_cast<int>(flown.size());
    if (summary->message.empty()) summary->message = message;
    return;
  }
  const Eigen::Vector3d depot = *top;

  // 3. Ends and their flight directions (leaving at end e = flying towards it).
  // The cost matrix below holds 4 n^2 doubles and as many transition checks: refuse a tour too
  // large for them before allocating it (core/limits.h).
  if (flown.size() > kMaxStripsPerTour) {
    throw InputError(mission.file.string() + ": " + std::to_string(flown.size()) +
                     " strips to fly from one take-off site; at most " + std::to_string(kMaxStripsPerTour) +
                     " (fewer objects or sides, a coarser requirements.gsd_m, or more flight.takeoff_m sites; "
                     "docs/limits.md)");
  }
  const int n = static_cast<int>(flown.size()) + 1;
  std::vector<Eigen::Vector3d> end_point(2 * n, depot), out_dir(2 * n, Eigen::Vector3d::Zero());
  std::vector<double> node_cost(n, 0.0);
  for (int k = 1; k < n; ++k) {
    const std::vector<Viewpoint>& vps = plan->strips[flown[k - 1]].viewpoints;
    end_point[2 * k] = vps.front().position_m;
    end_point[2 * k + 1] = vps.back().position_m;
    if (vps.size() > 1) {
      out_dir[2 * k] = Direction(vps[1].position_m, vps[0].position_m);
      out_dir[2 * k + 1] = Direction(vps[vps.size() - 2].position_m, vps.back().position_m);
    }
    std::vector<Eigen::Vector3d> points;
    for (const Viewpoint& v : vps) points.push_back(v.position_m);
    node_cost[k] = PolylineCost(points, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), weights);
  }

  // 4. Eq. 3 costs between the ends: straight when clear, else the grid detour estimate.
  Eigen::Vector3d region_lo = depot, region_hi = depot;
  for (const Eigen::Vector3d& p : end_point) {
    region_lo = region_lo.cwiseMin(p);
    region_hi = region_hi.cwiseMax(p);
  }
  if (caster.mesh().NumTriangles() > 0) {
    Eigen::Vector3d lo, hi;
    MeshBounds(caster.mesh(), &lo, &hi);
    const Eigen::Vector3d pad = Eigen::Vector3d::Constant(safety.clearance_m() + options.transitions.margin_m + 3.0);
    region_lo = region_lo.cwiseMin(lo - pad);
    region_hi = region_hi.cwiseMax(hi + pad);
  }
  // Detours around a no-fly volume need the space beside it.
  for (const NoFlyVolume& volume : flight.no_fly) {
    for (const Eigen::Vector2d& c : volume.polygon_m) {
      const double pad = safety.clearance_m() + 3.0;
      region_lo = region_lo.cwiseMin(Eigen::Vector3d(c.x() - pad, c.y() - pad, volume.z_min_m));
      region_hi = region_hi.cwiseMax(Eigen::Vector3d(c.x() + pad, c.y() + pad, volume.z_max_m + pad));
    }
  }
  region_lo -= Eigen::Vector3d::Constant(3.0);
  region_hi += Eigen::Vector3d::Constant(3.0);
  const TransitionPlanner transitions(safety, weights, region_lo, region_hi, options.transitions);
  const int m = 2 * n;
  std::vector<double> matrix(static_cast<size_t>(m) * m, kInfeasibleCost);
  std::vector<uint8_t> blocked(static_cast<size_t>(m) * m, 0);
  // Legs are tested against the proxy between near ends only: each end's kLegNeighbours nearest
  // (nearest_points.h) and the depot's. A good tour joins near ends; a far leg keeps its straight
  // cost untested, and every leg the tour takes is planned exactly and checked when the
  // waypoints are built (step 7), so the leg tests grow with the ends, not with their square.
  constexpr int kLegNeighbours = 32;
  std::vector<uint8_t> tested(static_cast<size_t>(m) * m, 0);
  {
    const std::vector<std::vector<int>> near_ends = NearestPoints(end_point, kLegNeighbours);
    for (int a = 0; a < m; ++a) {
      for (int b : near_ends[a]) tested[static_cast<size_t>(std::min(a, b)) * m + std::max(a, b)] = 1;
      tested[a] = tested[static_cast<size_t>(m) + a] = 1;  // to and from the depot's ends (0, 1)
    }
  }
  tbb::parallel_for(0, m, [&](int a) {
    for (int b = a + 1; b < m; ++b) {
      if ((a >> 1) == (b >> 1)) continue;
      if (!tested[static_cast<size_t>(a) * m + b]) {
        matrix[a * m + b] = matrix[b * m + a] = PolylineCost({end_point[a], end_point[b]}, out_dir[a], -out_dir[b], weights);
        continue;
      }
      if (safety.SegmentSafe(end_point[a], end_point[b])) {
        const double c = PolylineCost({end_point[a], end_point[b]}, out_dir[a], -out_dir[b], weights);
        matrix[a * m + b] = matrix[b * m + a] = c;
      } else {
        blocked[a * m + b] = 1;
      }
    }
  });
  if (std::find(blocked.begin(), blocked.end(), 1) != blocked.end()) {
    // Grid detours for the blocked pairs a < b (the costs are symmetric) among each end's
    // kDetourNeighbours nearest blocked ends: a good tour joins near ends, and one search per
    // end that must settle every far end explores the whole grid (a district: minutes). Farther
    // blocked pairs get an estimate, kFarDetourFactor x the straight cost; the legs the tour
    // takes are planned exactly (and checked) when the waypoints are built.
    constexpr size_t kDetourNeighbours = 24;
    constexpr double kFarDetourFactor = 1.5;
    std::vector<uint8_t> near(static_cast<size_t>(m) * m, 0);  // b among a's nearest blocked ends
    tbb::parallel_for(0, m, [&](int a) {
      std::vector<std::pair<double, int>> candidates;
      for (int b = 0; b < m; ++b) {
        if (blocked[static_cast<size_t>(std::min(a, b)) * m + std::max(a, b)]) {
          candidates.emplace_back((end_point[a] - end_point[b]).norm(), b);
        }
      }
      const size_t keep = std::min(candidates.size(), kDetourNeighbours);
      std::partial_sort(candidates.begin(), candidates.begin() + keep, candidates.end());
      for (size_t k = 0; k < keep; ++k) near[static_cast<size_t>(a) * m + candidates[k].second] = 1;
    });
    std::vector<std::vector<int>> wanted(m), estimated(m);
    for (int a = 0; a < m; ++a) {
      for (int b = a + 1; b < m; ++b) {
        if (!blocked[static_cast<size_t>(a) * m + b]) continue;
        const bool searched = near[static_cast<size_t>(a) * m + b] || near[static_cast<size_t>(b) * m + a];
        (searched ? wanted[a] : estimated[a]).push_back(b);
      }
    }
    const std::vector<std::vector<double>> grid = transitions.GridCosts(end_point, end_point, &wanted);
    for (int a = 0; a < m; ++a) {
      for (int b : wanted[a]) {
        if (!std::isfinite(grid[a][b])) continue;
        // (No directions: zero vectors; a default-constructed Eigen vector is uninitialised.)
        const Eigen::Vector3d none = Eigen::Vector3d::Zero();
        const double turns = PolylineCost({end_point[a], end_point[b]}, out_dir[a], -out_dir[b], weights) -
                             PolylineCost({end_point[a], end_point[b]}, none, none, weights);
        matrix[a * m + b] = matrix[b * m + a] = grid[a][b] + turns;
      }
      for (int b : estimated[a]) {
        matrix[a * m + b] = matrix[b * m + a] =
            kFarDetourFactor * PolylineCost({end_point[a], end_point[b]}, out_dir[a], -out_dir[b], weights);
      }
    }
  }

  // 5. Strips no feasible transition reaches are left out.
  std::vector<char> reachable(n, 0);
  reachable[0] = 1;
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (!reachable[i]) continue;
      for (int j = 0; j < n; ++j) {
        if (reachable[j]) continue;
        for (int ea : {2 * i, 2 * i + 1}) {
          for (int eb : {2 * j, 2 * j + 1}) {
            if (matrix[ea * m + eb] < kInfeasibleCost) reachable[j] = 1, changed = true;
          }
        }
      }
    }
  }
  std::vector<int> keep = {0};
  for (int k = 1; k < n; ++k) {
    if (reachable[k]) {
      keep.push_back(k);
      continue;
    }
    const Strip& strip = plan->strips[flown[k - 1]];
    const std::string message = "strip " + strip.id + ": no collision-free transition reaches it; left out of the path";
    plan->warnings.push_back({strip.object, message});
    NOOK_LOG(kWarning) << message;
    ++summary->strips_rejected;
  }
  const int nk = static_cast<int>(keep.size());
  std::vector<double> kept_matrix(static_cast<size_t>(4) * nk * nk, kInfeasibleCost), kept_cost(nk);
  for (int i = 0; i < nk; ++i) {
    kept_cost[i] = node_cost[keep[i]];
    for (int j = 0; j < nk; ++j) {
      for (int s = 0; s < 2; ++s) {
        for (int t = 0; t < 2; ++t) {
          kept_matrix[(2 * i + s) * 2 * nk + 2 * j + t] = matrix[(2 * keep[i] + s) * m + 2 * keep[j] + t];
        }
      }
    }
  }

  // 6. The order (Eq. 3).
  const TourProblem problem = TourProblem::FromMatrix(nk, std::move(kept_matrix), std::move(kept_cost));
  const TourResult tour = SolveTour(problem, options.tour);

  // 7. Waypoints, sortie by sortie: strips in tour order until the battery or the waypoint limit.
  auto end_of = [&](int kept_end) { return 2 * keep[kept_end >> 1] + (kept_end & 1); };
  const size_t first_sortie = summary->sorties.size();
  const double usable_s = flight.battery_minutes > 0 ? flight.battery_minutes * 60.0 * (1.0 - flight.battery_reserve) -
                                                           options.takeoff_landing_allowance_s
                                                     : kInf;
  const int max_waypoints = flight.max_waypoints > 0 ? flight.max_waypoints : std::numeric_limits<int>::max();
  struct Leg {
    Transition to;  // from the previous exit (or depot) to this strip's entry
    int entry = 0;  // end index in end_point
  };
  std::map<std::pair<int, int>, Transition> cache;
  auto transition = [&](int a, int b) -> const Transition& {
    auto key = std::make_pair(a, b);
    auto it = cache.find(key);
    if (it == cache.end()) {
      it = cache.emplace(key, transitions.Plan(end_point[a], out_dir[a], end_point[b], -out_dir[b])).first;
    }
    return it->second;
  };
  auto append_strip = [&](std::vector<Waypoint>* out, int entry) {
    const Strip& strip = plan->strips[flown[(entry >> 1) - 1]];
    const bool reversed = entry & 1;
    for (size_t i = 0; i < strip.viewpoints.size(); ++i) {
      const Viewpoint& v = strip.viewpoints[reversed ? strip.viewpoints.size() - 1 - i : i];
      Waypoint w;
      w.position_m = v.position_m;
      w.heading_deg = v.heading_deg;
      w.pitch_deg = v.pitch_deg;
      w.photo = true;
      w.strip = strip.id;
      w.viewpoint = v.id;
      out->push_back(w);
    }
  };
  auto append_transition = [&](std::vector<Waypoint>* out, const Transition& t) {
    for (size_t i = 1; i + 1 < t.points.size(); ++i) out->push_back(TransitWaypoint(t.points[i]));
  };
  // Waypoints of one sortie flying `legs` then home.
  auto build_sortie = [&](const std::vector<Leg>& legs, const Transition& home) {
    std::vector<Waypoint> out = {TransitWaypoint(takeoff), TransitWaypoint(depot)};
    for (const Leg& leg : legs) {
      append_transition(&out, leg.to);
      append_strip(&out, leg.entry);
    }
    append_transition(&out, home);
    out.push_back(TransitWaypoint(depot));
    out.push_back(TransitWaypoint(takeoff));
    FillTransitHeadings(&out);
    return out;
  };
  std::vector<Leg> legs;
  std::vector<Waypoint> current;
  int previous_exit = 1;  // the depot
  auto close_sortie = [&]() {
    if (legs.empty()) return;
    Sortie sortie;
    sortie.first_waypoint = static_cast<int>(plan->path.size());
    for (const Leg& leg : legs) sortie.strips.push_back(plan->strips[flown[(leg.entry >> 1) - 1]].id);
    plan->path.insert(plan->path.end(), current.begin(), current.end());
    sortie.last_waypoint = static_cast<int>(plan->path.size()) - 1;
    sortie.stats = ComputePathStats(plan->path, sortie.first_waypoint, sortie.last_waypoint, flight, options.energy);
    sortie.site = site_index;
    summary->sorties.push_back(sortie);
    legs.clear();
    current.clear();
    previous_exit = 1;
  };
  auto reject = [&](const Strip& strip) {
    const std::string message = "strip " + strip.id + ": no collision-free transition found; left out of the path";
    plan->warnings.push_back({strip.object, message});
    NOOK_LOG(kWarning) << message;
    ++summary->strips_rejected;
  };
  for (size_t k = 1; k < tour.entries.size(); ++k) {
    const int entry = end_of(tour.entries[k]);
    const Strip& strip = plan->strips[flown[(entry >> 1) - 1]];
    const Transition& home = transition(entry ^ 1, 0);
    if (!home.feasible) {
      reject(strip);
      continue;
    }
    // Try to append to the current sortie, else start a new one from the depot.
    for (int attempt = 0; attempt < 2; ++attempt) {
      const Transition& to = transition(previous_exit, entry);
      if (!to.feasible) {
        if (legs.empty()) {
          reject(strip);
          break;
        }
        close_sortie();
        continue;
      }
      std::vector<Leg> trial = legs;
      trial.push_back({to, entry});
      std::vector<Waypoint> candidate = build_sortie(trial, home);
      const PathStats stats = ComputePathStats(candidate, 0, candidate.size() - 1, flight, options.energy);
      const bool fits = stats.time_s <= usable_s && stats.waypoints <= max_waypoints;
      if (fits || legs.empty()) {
        // A strip that alone does not fit still gets its sortie: the plan is then infeasible
        // (step 9), which names the sortie and its strip.
        legs = std::move(trial);
        current = std::move(candidate);
        previous_exit = entry ^ 1;
        break;
      }
      close_sortie();
    }
  }
  close_sortie();

  // 8. The transitions actually flown and their true Eq. 3 cost.
  auto count = [&](const Transition& t) {
    summary->flown_cost += t.cost;
    if (t.kind == "straight") ++summary->straight;
    else if (t.kind == "climb") ++summary->climbs;
    else if (t.kind == "around") ++summary->arounds;
  };
  {
    int exit_end = 1;
    size_t sortie_index = first_sortie, strips_in_sortie = 0;
    for (size_t k = 1; k < tour.entries.size() && sortie_index < summary->sorties.size(); ++k) {
      const int entry = end_of(tour.entries[k]);
      const std::string& id = plan->strips[flown[(entry >> 1) - 1]].id;
      const Sortie& sortie = summary->sorties[sortie_index];
      if (std::find(sortie.strips.begin(), sortie.strips.end(), id) == sortie.strips.end()) continue;
      count(transition(exit_end, entry));
      summary->flown_cost += node_cost[entry >> 1];
      exit_end = entry ^ 1;
      if (++strips_in_sortie == sortie.strips.size()) {
        count(transition(exit_end, 0));
        exit_end = 1;
        strips_in_sortie = 0;
        ++sortie_index;
      }
    }
  }
  // The tours of all sites: costs and bounds add up.
  if (summary->tour.entries.empty()) {
    summary->tour = tour;
  } else {
    summary->tour.cost += tour.cost;
    summary->tour.lower_bound += tour.lower_bound;
    summary->tour.exact = summary->tour.exact && tour.exact;
    summary->tour.feasible = summary->tour.feasible && tour.feasible;
    summary->tour.kicks += tour.kicks;
    summary->tour.seconds += tour.seconds;
    summary->tour.entries.insert(summary->tour.entries.end(), tour.entries.begin(), tour.entries.end());
  }
}

}  // namespace

PathSummary BuildFlightPath(const Mission& mission, const RayCaster& caster, Plan* plan, const PathOptions& options) {
  options.Check();
  PathSummary summary;
  const FlightSpec& flight = mission.flight;
  const CostWeights weights = CostWeights::From(flight);
  plan->path.clear();
  summary.safety.resize(plan->strips.size());
  for (size_t s = 0; s < plan->strips.size(); ++s) {
    summary.safety[s].strip = plan->strips[s].id;
    summary.safety[s].status = "ok";
  }

  // Where each strip is flown from; the ground beneath the drone includes those sites.
  const GroundModel terrain(caster.mesh());
  const std::vector<TakeoffSite> sites = ChooseTakeoffSites(mission, caster, terrain, plan->strips, options.sites);
  std::vector<Eigen::Vector3d> site_points;
  for (const TakeoffSite& site : sites) site_points.push_back(site.position_m);
  const GroundModel ground(caster.mesh(), site_points);
  summary.takeoff_m = sites.front().position_m;
  for (size_t k = 0; k < sites.size(); ++k) {
    summary.sites.push_back(sites[k].position_m);
    FlySite(mission, caster, ground, sites[k], static_cast<int>(k), options, plan, &summary);
  }

  // 9. Statistics and feasibility: a sortie the battery cannot fly, or with more waypoints than
  // allowed, makes the plan infeasible (nook plan then writes no flight-controller file).
  summary.strips_flown = 0;
  for (const Sortie& s : summary.sorties) summary.strips_flown += static_cast<int>(s.strips.size());
  // The totals add up the sorties: carrying the drone between take-off sites is not flown.
  for (const Sortie& sortie : summary.sorties) {
    PathStats& t = summary.total;
    const PathStats& s = sortie.stats;
    t.waypoints += s.waypoints;
    t.photos += s.photos;
    t.horizontal_m += s.horizontal_m;
    t.climb_m += s.climb_m;
    t.descent_m += s.descent_m;
    t.length_m += s.length_m;
    t.altitude_changes += s.altitude_changes;
    t.turn_sum_deg += s.turn_sum_deg;
    t.time_s += s.time_s;
    t.energy_wh += s.energy_wh;
  }
  const double usable_s = flight.battery_minutes > 0 ? flight.battery_minutes * 60.0 * (1.0 - flight.battery_reserve)
                                                     : std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < summary.sorties.size(); ++i) {
    const PathStats& stats = summary.sorties[i].stats;
    const Sortie& sortie = summary.sorties[i];
    const std::string strips = sortie.strips.size() == 1 ? ", strip " + sortie.strips.front()
                                                         : ", " + std::to_string(sortie.strips.size()) + " strips";
    const std::string name = "sortie " + std::to_string(i + 1) + " (take-off site " + std::to_string(sortie.site + 1) +
                             strips + ")";
    const double needed_s = stats.time_s + options.takeoff_landing_allowance_s;
    if (needed_s > usable_s) {
      summary.infeasible.push_back(name + ": " + Fixed1(needed_s / 60.0) + " min of flight with take-off and landing, the battery gives " +
                                   Fixed1(usable_s / 60.0) + " min (" + Fixed1(flight.battery_minutes) +
                                   " min less the " + Fixed1(100.0 * flight.battery_reserve) + " % reserve)");
    }
    if (flight.max_waypoints > 0 && stats.waypoints > flight.max_waypoints) {
      summary.infeasible.push_back(name + ": " + std::to_string(stats.waypoints) + " waypoints, flight.max_waypoints is " +
                                   std::to_string(flight.max_waypoints));
    }
  }
  summary.feasible = summary.infeasible.empty();
  summary.ok = summary.strips_flown > 0;
  if (summary.ok) summary.message = summary.BriefReport();
  else if (summary.message.empty()) summary.message = "no strip can be flown safely";

  nlohmann::json sorties = nlohmann::json::array();
  for (size_t i = 0; i < summary.sorties.size(); ++i) {
    const Sortie& s = summary.sorties[i];
    nlohmann::json j = s.stats.ToJson();
    j["index"] = i + 1;
    j["first_waypoint"] = s.first_waypoint;
    j["last_waypoint"] = s.last_waypoint;
    j["strips"] = s.strips;
    j["site"] = s.site + 1;
    const Eigen::Vector3d& site = summary.sites[s.site];
    j["takeoff_m"] = {site.x(), site.y(), site.z()};
    sorties.push_back(j);
  }
  nlohmann::json repairs = nlohmann::json::array();
  for (const StripSafety& r : summary.safety) {
    if (r.status == "ok") continue;
    repairs.push_back({{"strip", r.strip}, {"status", r.status}, {"problem", r.problem}, {"points_moved", r.points_moved},
                       {"lift_m", r.lift_m}, {"max_gsd_m", r.max_gsd_m}});
  }
  // What the planner recorded (objects, gap filling) stays; the flight statistics are replaced.
  const nlohmann::json total = summary.total.ToJson();
  for (const auto& [key, value] : total.items()) plan->stats[key] = value;
  plan->stats["takeoff_m"] = {summary.takeoff_m.x(), summary.takeoff_m.y(), summary.takeoff_m.z()};
  nlohmann::json sites_json = nlohmann::json::array();
  for (const Eigen::Vector3d& p : summary.sites) sites_json.push_back({p.x(), p.y(), p.z()});
  plan->stats["takeoff_sites"] = sites_json;
  plan->stats["min_agl_m"] = flight.MinAglM();
  plan->stats["feasible"] = summary.feasible;
  plan->stats["infeasible"] = summary.infeasible;
  plan->stats["strips_flown"] = summary.strips_flown;
  plan->stats["strips_rejected"] = summary.strips_rejected;
  plan->stats["sorties"] = sorties;
  plan->stats["energy_model"] = options.energy.ToJson();
  plan->stats["tour"] = {{"method", summary.tour.method}, {"cost", summary.tour.cost},
                         {"lower_bound", summary.tour.lower_bound}, {"exact", summary.tour.exact},
                         {"flown_cost", summary.flown_cost},
                         {"weights", {{"alpha", weights.alpha}, {"beta", weights.beta}, {"gamma", weights.gamma}}}};
  plan->stats["transitions"] = {{"straight", summary.straight}, {"climb", summary.climbs}, {"around", summary.arounds}};
  plan->stats["repairs"] = repairs;
  return summary;
}

}  // namespace nook::planner
