#include "refinement/gap_filling.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <queue>
#include <unordered_map>
#include <string>

#include "core/error.h"
#include "core/logging.h"
#include "core/pose.h"
#include "evaluation/evaluate.h"
#include "evaluation/exposure.h"
#include "planner/flight_path.h"
#include "planner/safety.h"

namespace nook::refinement {
namespace {

using planner::AimAt;
using planner::AltitudeAnchor;
using planner::SafetyChecker;

constexpr double kPi = 3.14159265358979323846;
double DegToRad(double deg) { return deg * kPi / 180.0; }

// Upward views stay this far inside the gimbal's limit (and the evaluation's incidence limit).
constexpr double kGimbalMarginDeg = 2.0;

// What an open surface element (evaluation/surface_samples.h) has so far: the directions
// (element -> camera) of the views that see it at the GSD limit. Capped: beyond a handful the
// parallax test is long settled.
constexpr size_t kMaxDirections = 4;

// Fixed size: the greedy scoring copies states by the million.
struct ElementState {
  Eigen::Vector3f position;  // the element's centre, relative to the mesh origin
  std::array<Eigen::Vector3f, kMaxDirections> directions;
  uint8_t count = 0;
  bool open = false;  // a target element not yet covered
};

// How far an element is towards covered, 0..1: each view at the GSD counts 1 / min_views; views
// enough but too little parallax stop just short of 1.
double Progress(const ElementState& state, int min_views, double min_cos_parallax) {
  if (!state.open) return 1.0;
  if (state.count == 0) return 0.0;
  if (state.count < min_views) return static_cast<double>(state.count) / min_views;
  if (min_views <= 1) return 1.0;
  for (int i = 0; i < state.count; ++i) {
    for (int j = 0; j < i; ++j) {
      if (state.directions[i].dot(state.directions[j]) <= min_cos_parallax) return 1.0;
    }
  }
  return (min_views - 0.5) / min_views;
}

void AddDirection(ElementState* state, const Eigen::Vector3f& direction) {
  if (state->count < kMaxDirections) state->directions[state->count++] = direction;
}

// Alternative aims of a patch closer than this to its first are not tried.
constexpr double kMinAimSpacingM = 1.0;

struct Patch {
  int object = -1;               // the object whose target holds the seed element
  Eigen::Vector3d aim_m;         // an element centre of the patch near its area centre
  // aim_m first, then the patch's two ends along its horizontal tangent: where something stands
  // in front of the patch (the piers of an arcade before its back wall) the centre may be hidden
  // from every safe spot while its ends are not.
  std::vector<Eigen::Vector3d> aims_m;
  Eigen::Vector3d normal;        // area-weighted mean normal (unit)
  double area_m2 = 0.0;          // of its open elements
};

struct Candidate {
  Viewpoint viewpoint;
  Eigen::Vector3f position_local;  // viewpoint.position_m relative to the mesh origin
  int object = -1;
  std::vector<uint32_t> gains;  // states (open elements) it sees at the GSD limit
};

// Orthonormal tangents of `n`: t1 horizontal where n is not vertical.
void Tangents(const Eigen::Vector3d& n, Eigen::Vector3d* t1, Eigen::Vector3d* t2) {
  Eigen::Vector3d t = Eigen::Vector3d::UnitZ().cross(n);
  if (t.norm() < 0.1) t = Eigen::Vector3d::UnitX().cross(n);
  *t1 = t.normalized();
  *t2 = n.cross(*t1).normalized();
}

class GapFiller {
 public:
  GapFiller(const Mission& mission, const Mesh& mesh, const RayCaster& caster, const GapFillingOptions& options,
            Plan* plan)
      : mission_(mission),
        mesh_(mesh),
        caster_(caster),
        options_(options),
        plan_(plan),
        ground_(mesh, mission.flight.takeoff_sites_m),
        safety_(caster, mission.flight, mission.requirements.min_clearance_m, AltitudeAnchor(mission, ground_, *plan),
                &ground_) {
    evaluation::EvaluateOptions options_in = evaluation::OptionsForMission(mission);
    options_in.show_progress = false;
    eval_options_ = evaluation::ResolveOptions(*plan, options_in);
    // Coverage counts only views at the GSD limit or finer. A sample's GSD in a pinhole view is
    // sqrt(z^3 / (fx fy n.(C - X))) >= (distance / f) cos^1.5 of its off-axis angle (z = distance x
    // cos, n.(C - X) <= distance), the angle at most the image's half-diagonal: views farther than
    // that cannot count, so neither the plan's nor a candidate's are traced beyond it (a
    // district's views otherwise reach 10 d).
    const Camera& camera = plan->camera;
    double corner = 0.0;
    for (double u : {0.0, static_cast<double>(camera.width_px)}) {
      for (double v : {0.0, static_cast<double>(camera.height_px)}) {
        corner = std::max(corner, std::hypot((u - camera.cx_px) / camera.FxPx(), (v - camera.cy_px) / camera.FyPx()));
      }
    }
    const double gsd_limit = (1.0 + eval_options_.spec.gsd_tolerance) * plan->requirements.gsd_m;
    const double reach = 1.05 * gsd_limit * std::max(camera.FxPx(), camera.FyPx()) * std::pow(1.0 + corner * corner, 0.75);
    eval_options_.visibility.max_range_m = std::min(eval_options_.visibility.max_range_m, reach);
    model_ = evaluation::BuildSurfaceModel(mesh, eval_options_.spec.samples_per_m2);
    model_.exposed = evaluation::ExposedElements(model_, caster, evaluation::ExposureOf(eval_options_));
  }

  GapFillingReport Run() {
    GapFillingReport report;
    evaluation::ObservationLog log = evaluation::ObserveViews(*plan_, caster_, model_, eval_options_);
    evaluation::Evaluation current = Evaluate(log);
    report.coverage_before = current.mission.target.Fraction();
    report.target_area_m2 = current.mission.target.target_area_m2;
    report.coverage_after = report.coverage_before;
    if (report.target_area_m2 <= 0 || plan_->NumViewpoints() == 0) return report;
    // Upward shots are the only way to the undersides (the strips look level or down), so they
    // have a budget of their own, of the same size.
    const int per_kind = std::max(24, static_cast<int>(options_.max_added_fraction * plan_->NumViewpoints()));
    std::array<int, 2> budget = {per_kind, per_kind};  // by Upward()
    // A shot must add a share of the target, but never more than a share of its own footprint:
    // at district scale 2e-4 of the target is a hundred square metres, far more than the patch a
    // single missed wall leaves.
    const double gsd = plan_->requirements.gsd_m;
    const double footprint_m2 = plan_->camera.width_px * gsd * plan_->camera.height_px * gsd;
    const double min_gain =
        std::max(options_.min_gain_m2, std::min(options_.min_gain_fraction * report.target_area_m2,
                                                options_.min_gain_footprint_fraction * footprint_m2));

    for (int round = 0; round < options_.max_rounds && (budget[0] > 0 || budget[1] > 0); ++round) {
      InitialiseState(current, log);
      const std::vector<Patch> patches = FindPatches();
      if (patches.empty()) break;
      std::vector<Candidate> candidates = MakeCandidates(patches);
      report.candidates_tried += static_cast<int>(candidates.size());
      report.unreachable = unreachable_;
      const std::vector<int> chosen = ChooseGreedily(&candidates, &budget, min_gain);
      if (chosen.empty()) break;
      const int first_view = plan_->NumViewpoints();
      AppendFillStrips(candidates, chosen, round);
      // Only the new views need tracing; their indices follow the old ones in Viewpoints() order.
      evaluation::VisibilityEvaluator evaluator(caster_, model_, plan_->camera, eval_options_.visibility);
      const std::vector<const Viewpoint*> views = plan_->Viewpoints();
      for (int v = first_view; v < static_cast<int>(views.size()); ++v) {
        evaluator.EvaluateView(views[v]->Pose(), static_cast<uint32_t>(v), &log);
      }
      log.views = static_cast<int>(views.size());
      current = Evaluate(log);
      report.viewpoints_added += static_cast<int>(chosen.size());
      report.rounds = round + 1;
      report.coverage_after = current.mission.target.Fraction();
      NOOK_LOG(kDebug) << "gap filling round " << round + 1 << ": " << chosen.size() << " of " << candidates.size()
                       << " candidates taken, coverage " << report.coverage_after;
    }
    report.budget_exhausted = budget[0] <= 0 || budget[1] <= 0;
    std::stable_sort(report.unreachable.begin(), report.unreachable.end(),
                     [](const UnreachablePatch& a, const UnreachablePatch& b) { return a.area_m2 > b.area_m2; });
    return report;
  }

 private:
  // Coverage as `nook evaluate` measures it: the same elements, visibility and rule (views beyond
  // the reach above only add to view counts, never to coverage).
  evaluation::Evaluation Evaluate(const evaluation::ObservationLog& log) const {
    return evaluation::EvaluateObservations(*plan_, mesh_, model_, log, mission_.objects, eval_options_);
  }

  Eigen::Vector3f Local(const Eigen::Vector3d& p) const { return (p - model_.local_origin_m).cast<float>(); }

  // The states of `o`'s triangle's elements that the view sees at the GSD limit and are open.
  template <typename Visit>
  void ForOpenElementsAtGsd(const evaluation::ObservationLog& log, const evaluation::Observation& o, Visit&& visit) const {
    const int32_t first = state_first_[o.triangle];
    if (first < 0) return;
    const int k = model_.Frame(o.triangle).samples_per_side;
    for (int j = 0; j < k * k; ++j) {
      if (!state_[first + j].open || !evaluation::SightOf(log, o, k, j, gsd_limit_).at_gsd) continue;
      visit(static_cast<uint32_t>(first + j));
    }
  }

  // Target elements not yet covered (as the evaluation says), and what each has from the plan's
  // views. States exist for every element of a triangle with an open element.
  void InitialiseState(const evaluation::Evaluation& e, const evaluation::ObservationLog& log) {
    const int n = mesh_.NumTriangles();
    gsd_limit_ = e.criteria.GsdLimitM();
    min_views_ = e.criteria.min_views;
    min_cos_parallax_ = std::cos(DegToRad(e.criteria.min_parallax_deg));
    state_first_.assign(n, -1);
    state_.clear();
    state_triangle_.clear();
    for (int t = 0; t < n; ++t) {
      if (!e.target.mask[t] || !(e.areas_m2[t] > 0)) continue;
      const uint32_t first = model_.element_begin[t], count = model_.element_begin[t + 1] - first;
      bool any = false;
      for (uint32_t j = 0; j < count && !any; ++j) any = IsOpen(e.element_reasons[first + j]);
      if (!any) continue;
      state_first_[t] = static_cast<int32_t>(state_.size());
      for (uint32_t j = 0; j < count; ++j) {
        ElementState state;
        state.position = Local(model_.ElementCentre(t, static_cast<int>(j)));
        state.open = IsOpen(e.element_reasons[first + j]);
        state_.push_back(state);
        state_triangle_.push_back(t);
      }
    }
    const std::vector<Eigen::Vector3d> centers = evaluation::ViewCenters(*plan_);
    for (const evaluation::Observation& o : log.observations) {
      const Eigen::Vector3f center = Local(centers[o.view]);
      ForOpenElementsAtGsd(log, o, [&](uint32_t i) {
        AddDirection(&state_[i], (center - state_[i].position).normalized());
      });
    }
    object_of_.assign(n, -1);
    for (const evaluation::ObjectTarget& object : e.target.objects) {
      for (int t : object.triangles) {
        if (object_of_[t] < 0) object_of_[t] = object.object;
      }
    }
  }

  static bool IsOpen(uint8_t reason) {
    return reason != evaluation::kUnexposedElement && reason != static_cast<uint8_t>(evaluation::UncoveredReason::kCovered);
  }

  double ElementArea(uint32_t state) const {
    const evaluation::TriangleFrame& f = model_.Frame(state_triangle_[state]);
    return f.area_m2 / (f.samples_per_side * f.samples_per_side);
  }

  // Seeds in order of area (ties by element order); a patch takes the open elements near its seed
  // whose normals agree with it (a uniform grid of the patch radius finds them).
  std::vector<Patch> FindPatches() const {
    std::vector<uint32_t> open;
    for (uint32_t i = 0; i < state_.size(); ++i) {
      if (state_[i].open) open.push_back(i);
    }
    std::stable_sort(open.begin(), open.end(), [&](uint32_t a, uint32_t b) { return ElementArea(a) > ElementArea(b); });
    const double radius = options_.patch_radius_fraction * mission_.camera.height_px * plan_->requirements.gsd_m;
    const double min_cos = std::cos(DegToRad(options_.patch_max_angle_deg));
    auto cell_of = [radius](const Eigen::Vector3f& p) {
      return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / radius)), static_cast<int>(std::floor(p.y() / radius)),
                             static_cast<int>(std::floor(p.z() / radius)));
    };
    auto key = [](const Eigen::Vector3i& c) {
      return (static_cast<uint64_t>(static_cast<uint32_t>(c.x()) & 0x1FFFFF) << 42) |
             (static_cast<uint64_t>(static_cast<uint32_t>(c.y()) & 0x1FFFFF) << 21) |
             static_cast<uint64_t>(static_cast<uint32_t>(c.z()) & 0x1FFFFF);
    };
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    for (uint32_t i : open) grid[key(cell_of(state_[i].position))].push_back(i);
    std::vector<uint8_t> taken(state_.size(), 0);
    std::vector<Patch> patches;
    for (uint32_t seed : open) {
      if (taken[seed]) continue;
      if (static_cast<int>(patches.size()) >= options_.max_patches_per_round) break;
      const Eigen::Vector3f seed_position = state_[seed].position;
      const Eigen::Vector3d seed_normal = model_.Frame(state_triangle_[seed]).normal;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
      double area = 0.0;
      std::vector<uint32_t> members;
      const Eigen::Vector3i c = cell_of(seed_position);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find(key(c + Eigen::Vector3i(dx, dy, dz)));
            if (it == grid.end()) continue;
            for (uint32_t i : it->second) {
              if (taken[i]) continue;
              const Eigen::Vector3d n = model_.Frame(state_triangle_[i]).normal;
              if ((state_[i].position - seed_position).norm() > radius || n.dot(seed_normal) < min_cos) continue;
              members.push_back(i);
            }
          }
        }
      }
      std::sort(members.begin(), members.end());  // grid order is not deterministic across hash layouts
      for (uint32_t i : members) {
        taken[i] = 1;
        const double a = ElementArea(i);
        centre += a * state_[i].position.cast<double>();
        normal += a * model_.Frame(state_triangle_[i]).normal;
        area += a;
      }
      if (area <= 0 || normal.norm() < 1e-9) continue;
      centre /= area;
      Patch patch;
      patch.object = object_of_[state_triangle_[seed]];
      patch.normal = normal.normalized();
      patch.area_m2 = area;
      double best = std::numeric_limits<double>::infinity();
      for (uint32_t i : members) {
        const double distance = (state_[i].position.cast<double>() - centre).squaredNorm();
        if (distance < best) {
          best = distance;
          patch.aim_m = state_[i].position.cast<double>() + model_.local_origin_m;
        }
      }
      patch.aims_m = {patch.aim_m};
      Eigen::Vector3d t1, t2;
      Tangents(patch.normal, &t1, &t2);
      const auto [lowest, highest] = std::minmax_element(members.begin(), members.end(), [&](uint32_t a, uint32_t b) {
        return state_[a].position.cast<double>().dot(t1) < state_[b].position.cast<double>().dot(t1);
      });
      for (uint32_t end : {*lowest, *highest}) {
        const Eigen::Vector3d aim = state_[end].position.cast<double>() + model_.local_origin_m;
        if ((aim - patch.aim_m).norm() > kMinAimSpacingM) patch.aims_m.push_back(aim);
      }
      patches.push_back(patch);
    }
    return patches;
  }

  // Safe, seeing, gimbal-reachable viewpoints on cones about each patch normal, each scored by the
  // open triangles it sees at the GSD limit.
  std::vector<Candidate> MakeCandidates(const std::vector<Patch>& patches) {
    const double d = plan_->StandOffM();
    const double clearance = mission_.requirements.min_clearance_m;
    const double pitch_min = mission_.flight.gimbal_pitch_min_deg, pitch_max = mission_.flight.gimbal_pitch_max_deg;
    const double max_incidence_deg = eval_options_.spec.max_incidence_deg;
    std::vector<Candidate> candidates;
    unreachable_.clear();
    for (const Patch& patch : patches) {
      const size_t candidates_before = candidates.size();
      std::array<int, 4> failures{};  // by UnreachableReason
      auto fail = [&failures](UnreachableReason reason) { ++failures[static_cast<int>(reason)]; };
      Eigen::Vector3d t1, t2;
      Tangents(patch.normal, &t1, &t2);
      // What the centre aim found: the patch is reported beyond reach when its centre is (its
      // ends may still yield a shot, which is what the other aims are for).
      bool centre_reached = false;
      std::array<int, 4> centre_failures{};
      for (size_t aim = 0; aim < patch.aims_m.size(); ++aim) {
        if (candidates.size() > candidates_before) break;  // an aim that yields is enough
        const Eigen::Vector3d& aim_m = patch.aims_m[aim];
        for (double tilt_deg : options_.tilts_deg) {
          const double tilt = DegToRad(tilt_deg);
          const int turns = tilt_deg == 0.0 ? 1 : options_.directions_per_tilt;
          // A tilted view stretches a pixel's footprint by up to 1 / cos tilt across the tilt: stand
          // nearer by that factor (so even the coarser direction keeps the GSD), with a little
          // margin for off-axis pixels.
          const double distance = 0.95 * d * std::cos(tilt);
          for (int k = 0; k < turns; ++k) {
            const double turn = 2.0 * kPi * k / turns;
            Eigen::Vector3d direction =
                (std::cos(tilt) * patch.normal + std::sin(tilt) * (std::cos(turn) * t1 + std::sin(turn) * t2)).normalized();
            // A view from under the ground (a wall's base seen from below) is taken from the mirror
            // direction above instead (t1 is horizontal, so flipping t2 mirrors the height).
            const double lowest_z = ground_.HeightAt((aim_m + direction * distance).head<2>()) +
                                    safety_.min_agl_m() + options_.safety_margin_m;
            if ((aim_m + direction * distance).z() < lowest_z) {
              direction = (std::cos(tilt) * patch.normal + std::sin(tilt) * (std::cos(turn) * t1 - std::sin(turn) * t2))
                              .normalized();
            }
            // An underside (an eave's soffit, a balcony, an arcade's ceiling) needs the camera to
            // look up, at most as far as the gimbal goes: the direction comes down to that pitch,
            // keeping its azimuth, while the incidence stays within the evaluation's limit; the
            // stand-off shrinks with the incidence as for a tilt. A low eave leaves no room under
            // it for the steepest view (the clearance above the ground), so shallower ones follow.
            std::vector<std::pair<Eigen::Vector3d, double>> views;  // direction, stand-off
            const double steepest = pitch_max - kGimbalMarginDeg;
            if (-direction.z() > std::sin(DegToRad(steepest))) {
              const Eigen::Vector2d horizontal = direction.head<2>();
              if (horizontal.norm() < 1e-6) {  // straight below: the tilted cones give the azimuths
                fail(UnreachableReason::kGimbalRange);
                continue;
              }
              for (double pitch_deg : {steepest, steepest / 2, std::min(steepest, 5.0)}) {
                const double pitch = DegToRad(pitch_deg);
                Eigen::Vector3d lowered;
                lowered << std::cos(pitch) * horizontal.normalized(), -std::sin(pitch);
                const double incidence = std::acos(std::clamp(lowered.dot(patch.normal), -1.0, 1.0));
                if (incidence <= DegToRad(max_incidence_deg - kGimbalMarginDeg)) {
                  views.push_back({lowered, 0.95 * d * std::cos(incidence)});
                }
              }
              if (views.empty()) {
                fail(UnreachableReason::kGimbalRange);
                continue;
              }
            } else {
              views.push_back({direction, distance});
            }
            for (const auto& [view_direction, view_distance] : views) {
              const size_t candidates_of_direction = candidates.size();
              // Nearer stand-offs where the view is blocked (a street canyon: the facing building),
              // down to the free distance along the direction less the clearance.
              const RayHit blocker =
                  caster_.Intersect({aim_m + view_direction * 0.02, view_direction, 0.0, view_distance});
              const double free_range =
                  blocker.hit ? blocker.t - clearance - options_.safety_margin_m - 0.1 : view_distance;
              for (double factor : {1.0, 0.75, 0.55, 0.0}) {
                const double range = factor > 0 ? view_distance * factor : std::min(free_range, 0.55 * view_distance);
                if (factor == 0.0 && !(free_range < 0.55 * view_distance)) break;
                if (range < 1.05 * clearance) {
                  fail(UnreachableReason::kNoRoom);
                  break;
                }
                Viewpoint v;
                v.position_m = aim_m + view_direction * range;
                // Still too low (the base of a wall seen head-on): up to the minimum height above the
                // ground, looking down a little; the distance, and so the GSD, hardly changes. Where
                // the ground is part of the proxy its clearance counts too, and on a slope its
                // nearest point is not straight below: up by what the clearance still lacks.
                const double low = safety_.min_agl_m() + options_.safety_margin_m - ground_.HeightAboveGround(v.position_m);
              if (low > 0) v.position_m.z() += low;
              AimAt(&v, aim_m);
                v.target_m = aim_m;
                if (v.pitch_deg < pitch_min || v.pitch_deg > pitch_max) {
                  fail(UnreachableReason::kGimbalRange);
                  break;
                }
                if (!safety_.PointSafe(v.position_m, options_.safety_margin_m)) {
                  fail(UnreachableReason::kInsideClearance);
                  continue;
                }
                const Eigen::Vector3d sight = v.position_m - aim_m;
                const double sight_range = sight.norm();
                const Eigen::Vector3d sight_direction = sight / sight_range;
                const double lead = 0.02;
                if (caster_.Occluded(
                        {aim_m + sight_direction * lead, sight_direction, 0.0, sight_range - lead - 1e-3})) {
                  fail(UnreachableReason::kOccluded);
                  continue;
                }
                Candidate candidate;
                candidate.viewpoint = v;
                candidate.position_local = Local(v.position_m);
                candidate.object = patch.object;
                candidates.push_back(std::move(candidate));
                break;
              }
              if (candidates.size() > candidates_of_direction) break;
            }
          }
        }
        if (aim == 0) {
          centre_reached = candidates.size() > candidates_before;
          centre_failures = failures;
        }
      }  // aims
      if (!centre_reached) {
        UnreachablePatch unreachable;
        unreachable.aim_m = patch.aim_m;
        unreachable.normal = patch.normal;
        unreachable.area_m2 = patch.area_m2;
        unreachable.object = patch.object;
        int worst = 0;
        for (int r = 1; r < static_cast<int>(centre_failures.size()); ++r) {
          if (centre_failures[r] > centre_failures[worst]) worst = r;
        }
        unreachable.reason = static_cast<UnreachableReason>(worst);
        unreachable_.push_back(unreachable);
      }
    }
    // Score: what each sees of the open elements at the GSD limit.
    evaluation::VisibilityEvaluator evaluator(caster_, model_, plan_->camera, eval_options_.visibility);
    evaluation::ObservationLog log;
    log.oblique_views.assign(model_.frames.size(), 0);
    for (size_t c = 0; c < candidates.size(); ++c) {
      log.observations.clear();
      log.sample_masks.clear();
      evaluator.EvaluateView(candidates[c].viewpoint.Pose(), static_cast<uint32_t>(c), &log);
      for (const evaluation::Observation& o : log.observations) {
        ForOpenElementsAtGsd(log, o, [&](uint32_t i) { candidates[c].gains.push_back(i); });
      }
    }
    return candidates;
  }

  Eigen::Vector3f Direction(const Candidate& candidate, uint32_t state) const {
    return (candidate.position_local - state_[state].position).normalized();
  }

  double Gain(const Candidate& candidate) const {
    double gain = 0.0;
    for (uint32_t i : candidate.gains) {
      const ElementState& before = state_[i];
      const double now = Progress(before, min_views_, min_cos_parallax_);
      if (now >= 1.0) continue;
      ElementState after = before;
      AddDirection(&after, Direction(candidate, i));
      gain += ElementArea(i) * (Progress(after, min_views_, min_cos_parallax_) - now);
    }
    return gain;
  }

  // Lazy greedy set cover: gains only shrink as picks accumulate, so a popped candidate whose
  // fresh gain still beats the next stored one is the true best.
  static int Upward(const Candidate& candidate) { return candidate.viewpoint.pitch_deg > 0 ? 1 : 0; }

  // Takes from `budget` (by Upward()) what it picks.
  std::vector<int> ChooseGreedily(std::vector<Candidate>* candidates, std::array<int, 2>* budget, double min_gain) {
    using Entry = std::pair<double, int>;  // (gain, -index): ties go to the lower index
    std::priority_queue<Entry> queue;
    for (size_t c = 0; c < candidates->size(); ++c) queue.push({Gain((*candidates)[c]), -static_cast<int>(c)});
    std::vector<int> chosen;
    while (!queue.empty() && ((*budget)[0] > 0 || (*budget)[1] > 0)) {
      const auto [stored, negative] = queue.top();
      queue.pop();
      if (stored < min_gain) break;
      const int c = -negative;
      if ((*budget)[Upward((*candidates)[c])] <= 0) continue;
      const double gain = Gain((*candidates)[c]);
      if (!queue.empty() && gain < queue.top().first) {
        queue.push({gain, negative});
        continue;
      }
      if (gain < min_gain) break;
      chosen.push_back(c);
      --(*budget)[Upward((*candidates)[c])];
      for (uint32_t i : (*candidates)[c].gains) AddDirection(&state_[i], Direction((*candidates)[c], i));
    }
    std::sort(chosen.begin(), chosen.end());
    return chosen;
  }

  void AppendFillStrips(const std::vector<Candidate>& candidates, const std::vector<int>& chosen, int round) {
    int index = 0;
    for (int c : chosen) {
      const Candidate& candidate = candidates[c];
      char id[48];
      std::snprintf(id, sizeof(id), "o%d_f%d%03d", std::max(candidate.object, 0), round, index++);
      Strip strip;
      strip.id = id;
      strip.object = candidate.object;
      strip.kind = "fill";
      Viewpoint v = candidate.viewpoint;
      v.id = strip.id + "_v000";
      RoundForPlan(&v);
      strip.viewpoints.push_back(v);
      plan_->strips.push_back(std::move(strip));
    }
  }

  const Mission& mission_;
  const Mesh& mesh_;
  const RayCaster& caster_;
  const GapFillingOptions& options_;
  Plan* plan_;
  GroundModel ground_;  // before safety_, which reads it
  SafetyChecker safety_;
  evaluation::EvaluateOptions eval_options_;
  evaluation::SurfaceModel model_;
  std::vector<int32_t> state_first_;      // per mesh triangle: its first element's state, or -1
  std::vector<ElementState> state_;
  std::vector<int> state_triangle_;       // per state: its mesh triangle
  std::vector<UnreachablePatch> unreachable_;  // of the last MakeCandidates
  std::vector<int> object_of_;
  int min_views_ = 2;
  double min_cos_parallax_ = 1.0;
  double gsd_limit_ = 0.0;
};

}  // namespace

const char* UnreachableReasonName(UnreachableReason reason) {
  switch (reason) {
    case UnreachableReason::kInsideClearance: return "inside_clearance";
    case UnreachableReason::kOccluded: return "occluded";
    case UnreachableReason::kGimbalRange: return "beyond_gimbal_range";
    case UnreachableReason::kNoRoom: return "not_open";
  }
  return "unknown";
}

void GapFillingOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw InputError("gap filling options: " + what);
  };
  require(max_rounds >= 0, "max_rounds must be >= 0");
  require(max_patches_per_round > 0, "max_patches_per_round must be > 0");
  require(patch_radius_fraction > 0, "patch_radius_fraction must be > 0");
  require(!tilts_deg.empty(), "tilts_deg must not be empty");
  for (double tilt : tilts_deg) require(tilt >= 0 && tilt < 80, "tilts_deg must be in [0, 80)");
  require(directions_per_tilt > 0, "directions_per_tilt must be > 0");
  require(max_added_fraction >= 0, "max_added_fraction must be >= 0");
  require(min_gain_m2 >= 0 && min_gain_fraction >= 0 && min_gain_footprint_fraction >= 0,
          "min_gain_m2, min_gain_fraction and min_gain_footprint_fraction must be >= 0");
}

GapFillingReport FillCoverageGaps(const Mission& mission, const Mesh& mesh, const RayCaster& caster,
                                  const GapFillingOptions& options, Plan* plan) {
  options.Check();
  if (!options.enabled || mesh.NumTriangles() == 0 || plan->NumViewpoints() == 0) return {};
  GapFiller filler(mission, mesh, caster, options, plan);
  return filler.Run();
}

}  // namespace nook::refinement
