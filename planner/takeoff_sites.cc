#include "planner/takeoff_sites.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "core/union_find.h"

namespace nook::planner {
namespace {

struct Box2 {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  void Add(const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void Add(const Box2& other) {
    lo = lo.cwiseMin(other.lo);
    hi = hi.cwiseMax(other.hi);
  }
  double Gap(const Box2& other) const {
    const Eigen::Vector2d d = (other.lo - hi).cwiseMax(lo - other.hi).cwiseMax(Eigen::Vector2d::Zero());
    return d.norm();
  }
};

Box2 StripBox(const Strip& strip) {
  Box2 box;
  for (const Viewpoint& v : strip.viewpoints) box.Add(v.position_m.head<2>());
  return box;
}

}  // namespace

std::optional<Eigen::Vector3d> SafeHeight(const SafetyChecker& safety, const Eigen::Vector3d& takeoff, double margin_m) {
  const double start = std::max(safety.MinZ(), takeoff.z() + std::max(safety.clearance_m(), safety.min_agl_m()) + margin_m);
  for (double z = start; z <= safety.MaxZ(); z += 0.5) {
    const Eigen::Vector3d p(takeoff.x(), takeoff.y(), z);
    if (safety.PointSafe(p, margin_m)) return p;
  }
  return std::nullopt;
}

bool ColumnClear(const SafetyChecker& safety, const Eigen::Vector3d& takeoff, const Eigen::Vector3d& top) {
  // From kTakeoffSurveyToleranceM up: a take-off point given on sloping ground sits a few
  // millimetres inside it as often as above it (rounding, survey error), and the column would
  // cross the ground it stands on. A roof or an overhang above the site still crosses it.
  const Eigen::Vector3d foot = takeoff + Eigen::Vector3d::UnitZ() * std::min(kTakeoffSurveyToleranceM, top.z() - takeoff.z());
  return !safety.CrossesProxy(foot, top) && safety.SegmentSafe(top, top);
}

namespace {

// The ground field interpolates between its cells, so over rough terrain (a DSM) it lies up to
// decimetres off the mesh. A chosen site stands on the surface itself where that lies within
// the survey tolerance of the field, so that no check finds the column crossing the ground it
// starts from.
Eigen::Vector3d OnTheSurface(const RayCaster& caster, const Eigen::Vector3d& point) {
  if (caster.mesh().NumTriangles() == 0) return point;
  const Ray down{point + Eigen::Vector3d::UnitZ() * kTakeoffSurveyToleranceM, -Eigen::Vector3d::UnitZ(), 0.0,
                 2 * kTakeoffSurveyToleranceM};
  const RayHit hit = caster.Intersect(down);
  return hit.hit && hit.normal.z() > 0 ? hit.point_m : point;
}

}  // namespace

std::optional<Eigen::Vector3d> TakeoffBeside(const Mission& mission, const RayCaster& caster, const GroundModel& ground,
                                             const std::vector<const Viewpoint*>& viewpoints,
                                             const TakeoffSiteOptions& options) {
  if (viewpoints.empty()) return std::nullopt;
  const double clearance = mission.requirements.min_clearance_m;
  Eigen::Vector2d lo = viewpoints.front()->position_m.head<2>(), hi = lo;
  for (const Viewpoint* v : viewpoints) {
    lo = lo.cwiseMin(v->position_m.head<2>());
    hi = hi.cwiseMax(v->position_m.head<2>());
  }
  // Candidates: behind the cameras (the space a camera looks out of is open; up to 64 of them,
  // evenly through the list), then rings about the viewpoints' box, south first.
  std::vector<Eigen::Vector2d> candidates;
  const size_t stride = std::max<size_t>(1, viewpoints.size() / 64);
  for (size_t i = 0; i < viewpoints.size(); i += stride) {
    const Viewpoint& v = *viewpoints[i];
    Eigen::Vector2d back = (v.position_m - v.target_m).head<2>();
    if (back.norm() < 1e-6) continue;  // nadir: the rings serve it
    candidates.push_back(v.position_m.head<2>() + back.normalized() * (clearance + options.first_offset_m));
  }
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  for (int ring = 0; ring < options.rings; ++ring) {
    const double off = clearance + options.first_offset_m + ring * options.ring_step_m;
    for (const Eigen::Vector2d& xy : {Eigen::Vector2d(centre.x(), lo.y() - off), Eigen::Vector2d(lo.x() - off, centre.y()),
                                      Eigen::Vector2d(centre.x(), hi.y() + off), Eigen::Vector2d(hi.x() + off, centre.y()),
                                      Eigen::Vector2d(lo.x() - off, lo.y() - off), Eigen::Vector2d(lo.x() - off, hi.y() + off),
                                      Eigen::Vector2d(hi.x() + off, hi.y() + off), Eigen::Vector2d(hi.x() + off, lo.y() - off)}) {
      candidates.push_back(xy);
    }
  }
  // Nearest to the photos first (ties keep the order above), but never within the clearance +
  // the offset of any of them: the drone climbs in its own column.
  auto nearest = [&](const Eigen::Vector2d& xy) {
    double best = std::numeric_limits<double>::infinity();
    for (const Viewpoint* v : viewpoints) best = std::min(best, (v->position_m.head<2>() - xy).norm());
    return best;
  };
  std::vector<std::pair<double, size_t>> order;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const double d = nearest(candidates[i]);
    if (d >= clearance + options.first_offset_m - 1e-6) order.emplace_back(d, i);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const bool empty_mesh = caster.mesh().NumTriangles() == 0;
  for (const auto& [distance, i] : order) {
    const Eigen::Vector2d& xy = candidates[i];
    const Eigen::Vector3d takeoff = OnTheSurface(caster, {xy.x(), xy.y(), ground.empty() ? 0.0 : ground.HeightAt(xy)});
    if (!empty_mesh && caster.IsInside(takeoff + Eigen::Vector3d(0, 0, 0.5))) continue;
    const SafetyChecker safety(caster, mission.flight, clearance, takeoff, &ground);
    const auto top = SafeHeight(safety, takeoff, options.margin_m);
    if (top && ColumnClear(safety, takeoff, *top)) return takeoff;
  }
  return std::nullopt;
}

std::vector<TakeoffSite> ChooseTakeoffSites(const Mission& mission, const RayCaster& caster, const GroundModel& ground,
                                            const std::vector<Strip>& strips, const TakeoffSiteOptions& options) {
  std::vector<int> used;
  for (size_t s = 0; s < strips.size(); ++s) {
    if (!strips[s].viewpoints.empty()) used.push_back(static_cast<int>(s));
  }
  std::vector<TakeoffSite> sites;
  const std::vector<Eigen::Vector3d>& named = mission.flight.takeoff_sites_m;
  if (!named.empty()) {
    for (const Eigen::Vector3d& p : named) sites.push_back({p, {}});
    for (int s : used) {
      const Strip& strip = strips[s];
      const Eigen::Vector2d middle = strip.viewpoints[strip.viewpoints.size() / 2].position_m.head<2>();
      size_t best = 0;
      for (size_t k = 1; k < named.size(); ++k) {
        if ((named[k].head<2>() - middle).norm() < (named[best].head<2>() - middle).norm()) best = k;
      }
      sites[best].strips.push_back(s);
    }
    sites.erase(std::remove_if(sites.begin(), sites.end(), [](const TakeoffSite& site) { return site.strips.empty(); }),
                sites.end());
    if (sites.empty()) sites.push_back({named.front(), {}});
    return sites;
  }

  // Single linkage over the strips' boxes (union-find; the first strip of a group names it).
  std::vector<Box2> boxes;
  for (int s : used) boxes.push_back(StripBox(strips[s]));
  UnionFind groups(static_cast<int>(used.size()));
  for (size_t i = 0; i < used.size(); ++i) {
    for (size_t j = i + 1; j < used.size(); ++j) {
      if (boxes[i].Gap(boxes[j]) <= options.cluster_gap_m) groups.Unite(static_cast<int>(i), static_cast<int>(j));
    }
  }
  std::vector<Box2> group_boxes(used.size());
  for (size_t i = 0; i < used.size(); ++i) group_boxes[groups.Find(static_cast<int>(i))].Add(boxes[i]);
  // A site per group, or per tile of a group wider than max_site_extent_m (by the strip's middle).
  std::map<std::tuple<int, int64_t, int64_t>, int> site_of;
  std::vector<Box2> site_boxes;
  for (size_t i = 0; i < used.size(); ++i) {
    const int root = groups.Find(static_cast<int>(i));
    const Box2& group = group_boxes[root];
    std::tuple<int, int64_t, int64_t> key{root, 0, 0};
    if ((group.hi - group.lo).maxCoeff() > options.max_site_extent_m) {
      const Eigen::Vector2d middle = 0.5 * (boxes[i].lo + boxes[i].hi);
      key = {root, static_cast<int64_t>(std::floor((middle.x() - group.lo.x()) / options.max_site_extent_m)),
             static_cast<int64_t>(std::floor((middle.y() - group.lo.y()) / options.max_site_extent_m))};
    }
    const auto [it, inserted] = site_of.try_emplace(key, static_cast<int>(sites.size()));
    if (inserted) {
      sites.push_back({Eigen::Vector3d::Zero(), {}});
      site_boxes.emplace_back();
    }
    sites[it->second].strips.push_back(used[i]);
    site_boxes[it->second].Add(boxes[i]);
  }
  if (sites.empty()) {
    // Nothing to fly: a site beside the model keeps the path stage's messages meaningful.
    Box2 box;
    for (int i = 0; i < caster.mesh().NumVertices(); ++i) box.Add(caster.mesh().Vertex(i).head<2>());
    if (caster.mesh().NumVertices() == 0) box.Add(Eigen::Vector2d::Zero());
    sites.push_back({Eigen::Vector3d::Zero(), {}});
    site_boxes.push_back(box);
  }
  for (size_t k = 0; k < sites.size(); ++k) {
    const Box2& box = site_boxes[k];
    std::vector<const Viewpoint*> viewpoints;
    for (int s : sites[k].strips) {
      for (const Viewpoint& v : strips[s].viewpoints) viewpoints.push_back(&v);
    }
    const auto takeoff = TakeoffBeside(mission, caster, ground, viewpoints, options);
    if (takeoff) {
      sites[k].position_m = *takeoff;
    } else {
      // No clear column anywhere near: the first candidate, which the path stage then refuses
      // with its message ("no clear climb from the take-off point").
      const Eigen::Vector2d xy(0.5 * (box.lo.x() + box.hi.x()),
                               box.lo.y() - mission.requirements.min_clearance_m - options.first_offset_m);
      sites[k].position_m = Eigen::Vector3d(xy.x(), xy.y(), ground.empty() ? 0.0 : ground.HeightAt(xy));
    }
  }
  return sites;
}

Eigen::Vector3d AltitudeAnchor(const Mission& mission, const GroundModel& ground, const Plan& plan) {
  if (!mission.flight.takeoff_sites_m.empty()) return mission.flight.takeoff_sites_m.front();
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int count = 0;
  for (const Strip& strip : plan.strips) {
    for (const Viewpoint& v : strip.viewpoints) {
      sum += v.position_m.head<2>();
      ++count;
    }
  }
  const Eigen::Vector2d xy = count > 0 ? Eigen::Vector2d(sum / count) : Eigen::Vector2d::Zero();
  return {xy.x(), xy.y(), ground.empty() ? 0.0 : ground.HeightAt(xy)};
}

}  // namespace nook::planner
