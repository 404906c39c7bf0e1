#include "planner/planner.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/logging.h"
#include "core/pose.h"
#include "planner/photographic_objects.h"
#include "planner/safety.h"
#include "planner/strip_units.h"

namespace nook::planner {
namespace {

using nlohmann::json;

std::string Padded(int value, int width) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%0*d", width, value);
  return buffer;
}
int Digits(int count, int minimum) {
  int digits = 1;
  for (int n = std::max(0, count - 1); n >= 10; n /= 10) ++digits;
  return std::max(minimum, digits);
}

std::string FormatMetres(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

// Convergent photography (paper 3.4): copies of a strip turned about each target point.
std::vector<BuiltStrip> ConvergentCopies(const BuiltStrip& base, const ConvergentSpec& convergent) {
  std::vector<BuiltStrip> copies;
  auto turned = [&](double heading_offset, double pitch_offset) {
    BuiltStrip copy;
    copy.object = base.object;
    copy.kind = "convergent";
    copy.face = base.face;
    copy.direction = base.direction;
    copy.surface_found = true;
    for (const Viewpoint& v : base.viewpoints) {
      Viewpoint turned_view = v;
      turned_view.heading_deg = WrapHeadingDeg(v.heading_deg + heading_offset);
      turned_view.pitch_deg = std::clamp(v.pitch_deg + pitch_offset, -90.0, 90.0);
      turned_view.position_m =
          v.target_m - ViewDirection(turned_view.heading_deg, turned_view.pitch_deg) * v.distance_m;
      copy.viewpoints.push_back(turned_view);
    }
    copies.push_back(std::move(copy));
  };
  for (double offset : convergent.heading_offsets_deg) turned(offset, 0.0);
  for (double offset : convergent.pitch_offsets_deg) turned(0.0, offset);
  return copies;
}

// Street canyons (paper 3.4 places v = p + IN * d; where something stands closer than d plus the
// clearance in front of a face, no camera fits there): the face's band is planned again at the
// distance that fits, with footprints and spacings scaled so the overlaps hold. The GSD gets finer.
std::vector<BuiltStrip> ReplanCloser(const std::vector<StructureLine>& lines, std::vector<BuiltStrip> strips,
                                     const StripGeometry& geometry, const RayCaster& caster,
                                     const PlannerOptions& options) {
  using Key = std::pair<int, int>;  // (object, group)
  const double d = geometry.stand_off_m;
  std::map<Key, double> group_free;
  std::map<Key, size_t> first_line;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].group < 0 || !strips[i].surface_found) continue;
    const Key key{lines[i].object, lines[i].group};
    const auto [it, inserted] = group_free.emplace(key, strips[i].free_stand_off_m);
    if (!inserted) it->second = std::min(it->second, strips[i].free_stand_off_m);
    first_line.emplace(key, i);
  }
  std::map<Key, double> replan;
  for (const auto& [key, free] : group_free) {
    // Below ~the clearance itself the wall cannot be approached at all: those viewpoints are dropped.
    if (free < 0.98 * d && free >= 1.05 * geometry.clearance_m) replan[key] = std::floor(free * 100) / 100;
  }
  if (replan.empty()) return strips;
  std::vector<StructureLine> closer;
  std::map<Key, std::pair<size_t, size_t>> closer_range;
  for (const auto& [key, stand_off] : replan) {
    const StructureLine& model = lines[first_line[key]];
    const StripGeometry near = geometry.AtStandOff(stand_off);
    const size_t begin = closer.size();
    const double lo = model.across_lo_m, hi = model.across_hi_m;
    for (double centre : FootprintCentres(hi - lo, near.footprint_height_m, near.line_spacing_m, false)) {
      StructureLine line = model;
      const Eigen::Vector3d shift = model.across * (lo + centre);
      line.start_m += shift;
      line.end_m += shift;
      line.stand_off_m = stand_off;
      line.footprint_along_m = model.footprint_along_m * stand_off / d;
      line.spacing_along_m = model.spacing_along_m * stand_off / d;
      line.group = -1;
      closer.push_back(line);
    }
    closer_range[key] = {begin, closer.size()};
  }
  std::vector<BuiltStrip> rebuilt = BuildStripUnits(closer, geometry, caster, options);
  std::vector<BuiltStrip> result;
  for (size_t i = 0; i < lines.size(); ++i) {
    const Key key{lines[i].object, lines[i].group};
    if (lines[i].group < 0 || !replan.count(key)) {
      result.push_back(std::move(strips[i]));
    } else if (first_line[key] == i) {
      const auto [begin, end] = closer_range[key];
      for (size_t k = begin; k < end; ++k) result.push_back(std::move(rebuilt[k]));
    }
  }
  return result;
}

struct PendingStrip {
  BuiltStrip strip;
  std::string id;
  std::vector<std::string> viewpoint_ids;
};

}  // namespace

void PlannerOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("planner options: " + what);
  };
  require(sample_spacing_fraction > 0 && sample_spacing_fraction <= 1, "sample_spacing_fraction must be in (0, 1]");
  require(max_sample_spacing_m > 0, "max_sample_spacing_m must be > 0");
  require(snap_tolerance_m > 0, "snap_tolerance_m must be > 0");
  require(search_fraction > 0, "search_fraction must be > 0");
  require(simplify_fraction >= 0 && simplify_fraction < 1, "simplify_fraction must be in [0, 1)");
  require(min_segment_fraction >= 0 && min_segment_fraction < 1, "min_segment_fraction must be in [0, 1)");
  require(max_facade_tilt_deg > 0 && max_facade_tilt_deg < 90, "max_facade_tilt_deg must be in (0, 90)");
  require(top_level_depth_fraction > 0 && top_level_depth_fraction < 1, "top_level_depth_fraction must be in (0, 1)");
  require(top_level_min_height_m >= 0, "top_level_min_height_m must be >= 0");
  require(top_level_margin_m >= 0, "top_level_margin_m must be >= 0");
  require(max_top_levels >= 1, "max_top_levels must be >= 1");
  require(min_roof_slope_deg > 0 && min_roof_slope_deg < 90 - max_facade_tilt_deg,
          "min_roof_slope_deg must be in (0, 90 - max_facade_tilt_deg)");
  require(min_roof_plane_fraction >= 0, "min_roof_plane_fraction must be >= 0");
  require(roof_plane_max_angle_deg > 0 && roof_plane_max_angle_deg < 45, "roof_plane_max_angle_deg must be in (0, 45)");
}

Plan PlanMission(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const PlannerOptions& options,
                 ProgressReporter* progress) {
  options.Check();
  Plan plan;
  plan.mission_file = mission.file;
  plan.mission = mission.raw;
  plan.proxy = mission.proxy;
  plan.camera = mission.camera;
  plan.requirements = mission.requirements;
  const Requirements& requirements = mission.requirements;
  const double clearance = requirements.min_clearance_m;
  double stand_off = mission.StandOffDistanceM();
  if (stand_off < clearance) {
    // The GSD asks for a camera closer than is safe: fly at the clearance and say what that costs.
    const double safe = clearance * 1.05;
    std::ostringstream message;
    message << "stand-off d = f_px * GSD = " << FormatMetres(stand_off) << " m is less than min_clearance_m = "
            << FormatMetres(clearance) << " m: the GSD of " << requirements.gsd_m
            << " m is not reachable safely; planned at " << FormatMetres(safe) << " m (GSD "
            << FormatMetres(mission.camera.GsdAtDistance(safe)) << " m)";
    plan.warnings.push_back({-1, message.str()});
    stand_off = safe;
  }
  plan.stand_off_m = Round6(stand_off);
  const StripGeometry geometry = StripGeometry::Make(mission.camera, requirements, stand_off);

  // Objects -> structure lines and top lines (paper 3.2, 3.3).
  std::vector<ResolvedObject> resolved;
  for (const PhotographicObjectSpec& object : mission.objects) {
    resolved.push_back(ResolveObject(mission, object, mesh, caster, geometry, options));
    if (progress != nullptr) progress->Advance();
  }
  // Structure lines -> strip units (paper 3.4), all objects in one ray batch.
  std::vector<StructureLine> lines;
  std::vector<TopLine> tops;
  for (const ResolvedObject& object : resolved) {
    lines.insert(lines.end(), object.lines.begin(), object.lines.end());
    tops.insert(tops.end(), object.tops.begin(), object.tops.end());
  }
  const std::vector<BuiltStrip> line_strips =
      ReplanCloser(lines, BuildStripUnits(lines, geometry, caster, options), geometry, caster, options);
  const std::vector<BuiltStrip> top_strips = BuildTopStrips(tops, geometry, caster, options);

  std::vector<std::vector<const BuiltStrip*>> by_object(mission.objects.size());
  for (const BuiltStrip& strip : line_strips) by_object[strip.object].push_back(&strip);
  for (const BuiltStrip& strip : top_strips) by_object[strip.object].push_back(&strip);
  std::vector<PendingStrip> pending;
  std::vector<int> missed(mission.objects.size(), 0);
  for (size_t o = 0; o < mission.objects.size(); ++o) {
    const PhotographicObjectSpec& object = mission.objects[o];
    bool any_surface = false;
    std::vector<BuiltStrip> strips;
    for (const BuiltStrip* strip : by_object[o]) {
      if (!strip->surface_found) {
        ++missed[o];
        continue;
      }
      any_surface = true;
      strips.push_back(*strip);
      for (BuiltStrip& copy : ConvergentCopies(*strip, object.convergent)) strips.push_back(std::move(copy));
    }
    if (!any_surface && resolved[o].warnings.empty()) {
      FailObject(mission, object, "", resolved[o].no_surface_message.empty() ? "resolves to no proxy surface"
                                                                               : resolved[o].no_surface_message);
    }
    const int strip_digits = Digits(static_cast<int>(strips.size()), 2);
    for (size_t s = 0; s < strips.size(); ++s) {
      PendingStrip entry;
      entry.id = "o" + std::to_string(o) + "_s" + Padded(static_cast<int>(s), strip_digits);
      const int viewpoint_digits = Digits(static_cast<int>(strips[s].viewpoints.size()), 3);
      for (size_t v = 0; v < strips[s].viewpoints.size(); ++v) {
        entry.viewpoint_ids.push_back(entry.id + "_v" + Padded(static_cast<int>(v), viewpoint_digits));
      }
      entry.strip = std::move(strips[s]);
      pending.push_back(std::move(entry));
    }
    for (const std::string& warning : resolved[o].warnings) plan.warnings.push_back({static_cast<int>(o), warning});
  }

  // Safety: clearance to the nearest surface, line of sight to the target, gimbal range.
  std::vector<std::pair<int, int>> refs;
  for (size_t s = 0; s < pending.size(); ++s) {
    for (size_t v = 0; v < pending[s].strip.viewpoints.size(); ++v) refs.push_back({static_cast<int>(s), static_cast<int>(v)});
  }
  std::vector<uint8_t> too_close(refs.size(), 0);
  tbb::parallel_for(size_t{0}, refs.size(), [&](size_t i) {
    const Viewpoint& v = pending[refs[i].first].strip.viewpoints[refs[i].second];
    too_close[i] = caster.Nearest(v.position_m, clearance * (1.0 - 1e-9)).found ? 1 : 0;
  });
  // A viewpoint too close to a neighbouring wall (an inner corner) slides along its strip towards
  // the strip's middle, up to one shot spacing: the overlap grows, the GSD holds.
  int slid = 0;
  for (size_t i = 0; i < refs.size(); ++i) {
    if (!too_close[i]) continue;
    std::vector<Viewpoint>& viewpoints = pending[refs[i].first].strip.viewpoints;
    if (viewpoints.size() < 2) continue;
    const int v = refs[i].second;
    const int neighbour = v + 1 < static_cast<int>(viewpoints.size()) ? v + 1 : v - 1;
    const Eigen::Vector3d middle = (viewpoints.front().position_m + viewpoints.back().position_m) / 2;
    Eigen::Vector3d towards = middle - viewpoints[v].position_m;
    const double step = (viewpoints[neighbour].position_m - viewpoints[v].position_m).norm() / 8;
    if (towards.norm() < 1e-6 || step < 1e-6) continue;
    towards.normalize();
    for (int k = 1; k <= 8; ++k) {
      const Eigen::Vector3d shift = towards * (step * k);
      const Eigen::Vector3d position = viewpoints[v].position_m + shift;
      if (caster.Nearest(position, clearance * (1.0 - 1e-9)).found) continue;
      viewpoints[v].position_m = position;
      viewpoints[v].target_m += shift;
      too_close[i] = 0;
      ++slid;
      break;
    }
  }
  // Still too close (a narrow street, a neighbour's corner): come nearer to the target along the
  // view axis, down to 1.05 x the clearance. The GSD gets finer; the strip keeps its altitude
  // when IN is horizontal.
  int pulled = 0;
  for (size_t i = 0; i < refs.size(); ++i) {
    if (!too_close[i]) continue;
    Viewpoint& v = pending[refs[i].first].strip.viewpoints[refs[i].second];
    const Eigen::Vector3d axis = v.position_m - v.target_m;
    const double distance = axis.norm();
    if (distance <= 1.05 * clearance || std::abs(axis.z()) > 1e-9 * distance) continue;
    for (int k = 1; k <= 8; ++k) {
      const double nearer = distance - (distance - 1.05 * clearance) * k / 8;
      const Eigen::Vector3d position = v.target_m + axis * (nearer / distance);
      if (caster.Nearest(position, clearance * (1.0 - 1e-9)).found) continue;
      v.position_m = position;
      v.distance_m = nearer;
      too_close[i] = 0;
      ++pulled;
      break;
    }
  }
  // Still too close, to the ground rising beneath a low strip (a wall on a slope): rise, up to
  // half of d, still aimed at the target. The distance, and so the GSD, grows by at most 12 %.
  int lifted = 0;
  constexpr double kLiftMarginM = 0.1;
  for (size_t i = 0; i < refs.size(); ++i) {
    if (!too_close[i]) continue;
    Viewpoint& v = pending[refs[i].first].strip.viewpoints[refs[i].second];
    const int steps = 16;
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector3d position = v.position_m + Eigen::Vector3d::UnitZ() * (0.5 * geometry.stand_off_m * k / steps);
      if (caster.Nearest(position, clearance + kLiftMarginM).found) continue;  // not just at the boundary
      v.position_m = position;
      AimAt(&v, v.target_m);
      too_close[i] = 0;
      ++lifted;
      break;
    }
  }
  if (slid + pulled + lifted > 0) {
    NOOK_LOG(kDebug) << slid << " viewpoints slid along their strips, " << pulled
                     << " came nearer their targets and " << lifted << " rose to keep the clearance";
  }
  std::vector<Ray> sight_rays(refs.size());
  for (size_t i = 0; i < refs.size(); ++i) {
    const Viewpoint& v = pending[refs[i].first].strip.viewpoints[refs[i].second];
    const Eigen::Vector3d to_camera = v.position_m - v.target_m;
    const double length = to_camera.norm();
    const Eigen::Vector3d unit = length > 0 ? Eigen::Vector3d(to_camera / length) : Eigen::Vector3d::UnitZ();
    const double lead = std::min(0.02, 0.5 * length);
    sight_rays[i] = {v.target_m + unit * lead, unit, 0.0, std::max(0.0, length - lead - 1e-3)};
  }
  std::vector<uint8_t> hidden(refs.size(), 0);
  if (options.require_line_of_sight) caster.OccludedBatch(sight_rays, hidden);

  const double pitch_min = mission.flight.gimbal_pitch_min_deg, pitch_max = mission.flight.gimbal_pitch_max_deg;
  size_t ref = 0;
  for (PendingStrip& entry : pending) {
    Strip strip;
    strip.id = entry.id;
    strip.object = entry.strip.object;
    strip.kind = entry.strip.kind;
    strip.face = entry.strip.face;
    int close = 0, blocked = 0, gimbal = 0;
    const int total = static_cast<int>(entry.strip.viewpoints.size());
    for (int v = 0; v < total; ++v, ++ref) {
      Viewpoint viewpoint = entry.strip.viewpoints[v];
      if (too_close[ref]) {
        ++close;
        continue;
      }
      if (hidden[ref]) {
        ++blocked;
        continue;
      }
      if (viewpoint.pitch_deg < pitch_min - 1e-9 || viewpoint.pitch_deg > pitch_max + 1e-9) {
        ++gimbal;
        continue;
      }
      viewpoint.id = entry.viewpoint_ids[v];
      RoundForPlan(&viewpoint);
      strip.viewpoints.push_back(viewpoint);
    }
    if (close + blocked + gimbal > 0) {
      std::ostringstream message;
      message << "strip " << entry.id << ": " << (close + blocked + gimbal) << " of " << total
              << " viewpoints dropped (";
      const char* separator = "";
      if (close > 0) {
        message << close << " closer than min_clearance_m = " << FormatMetres(clearance) << " m to the proxy";
        separator = ", ";
      }
      if (blocked > 0) {
        message << separator << blocked << " without a line of sight to their target";
        separator = ", ";
      }
      if (gimbal > 0) message << separator << gimbal << " with a pitch outside the gimbal's range";
      message << ")";
      plan.warnings.push_back({strip.object, message.str()});
    }
    if (!strip.viewpoints.empty()) plan.strips.push_back(std::move(strip));
  }

  // objects[]: what each object resolved to, and its shots.
  plan.objects = json::array();
  for (size_t o = 0; o < mission.objects.size(); ++o) {
    const PhotographicObjectSpec& object = mission.objects[o];
    json entry = resolved[o].resolved;
    entry["index"] = object.index;
    entry["type"] = ObjectTypeName(object.type);
    entry["name"] = object.name;
    entry["json_path"] = object.json_path;
    entry["structure_lines_without_surface"] = missed[o];
    plan.objects.push_back(std::move(entry));
  }
  CountObjectShots(&plan);
  plan.stats["objects"] = mission.objects.size();

  const size_t kMaxLogged = 10;
  for (size_t i = 0; i < plan.warnings.size() && i < kMaxLogged; ++i) {
    const PlanWarning& warning = plan.warnings[i];
    NOOK_LOG(kWarning) << (warning.object >= 0 ? mission.objects[warning.object].json_path + ": " : std::string())
                       << warning.message;
  }
  if (plan.warnings.size() > kMaxLogged) {
    NOOK_LOG(kWarning) << "... and " << plan.warnings.size() - kMaxLogged << " more warnings (plan.json lists them)";
  }
  return plan;
}

void CountObjectShots(Plan* plan) {
  for (size_t o = 0; o < plan->objects.size(); ++o) {
    int strips = 0, viewpoints = 0;
    for (const Strip& strip : plan->strips) {
      if (strip.object != static_cast<int>(o)) continue;
      ++strips;
      viewpoints += static_cast<int>(strip.viewpoints.size());
    }
    plan->objects[o]["strips"] = strips;
    plan->objects[o]["viewpoints"] = viewpoints;
  }
}

}  // namespace nook::planner
