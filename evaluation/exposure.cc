#include "evaluation/exposure.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "core/orientation.h"
#include "core/terrain.h"

namespace nook::evaluation {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The upward views an underside's room is probed along: the gimbal's limit less this, and half
// that elevation; azimuths the way it faces and this far to either side.
constexpr double kGimbalMarginDeg = 2.0;
constexpr double kIncidenceMarginDeg = 5.0;
const double kAzimuthSpreadRad = 40.0 * kPi / 180.0;

}  // namespace

std::vector<uint8_t> ExposedElements(const SurfaceModel& model, const RayCaster& caster, const ExposureOptions& options) {
  const OpenSpaceProbe probe(caster, options.sphere_directions, options.min_cos_normal, options.offset_m);
  // A terrain mesh is open at its edges, so surface under it (a wall's foot buried in a slope)
  // finds a way out sideways: such an element is closed when the first surface straight above
  // it is terrain.
  const Terrain terrain = DetectTerrain(caster.mesh());
  auto under_terrain = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& normal) {
    if (terrain.triangles == 0) return false;
    const RayHit hit = caster.Intersect({x + options.offset_m * normal, Eigen::Vector3d::UnitZ(), 0.0,
                                         std::numeric_limits<double>::infinity()});
    return hit.hit && terrain.mask[hit.triangle] != 0;
  };
  // An underside is open where a camera fits under it, over something to fly above (exposure.h).
  // The hemisphere probe would call it closed over a wide terrain, which every downward ray hits.
  const double clearance = options.camera_clearance_m;
  auto underside_open = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& normal) {
    const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d start = x + options.offset_m * normal;
    const RayHit below = caster.Intersect({start, down, 0.0, std::numeric_limits<double>::infinity()});
    // Seen from behind, the surface below is the inside of a solid the element is buried in.
    if (!below.hit || below.normal.dot(down) >= 0) return false;
    // A camera looking up at it within the gimbal's limit, its azimuth the way the element faces
    // (any, for a level ceiling), stands the clearance away on a free line of sight and keeps
    // the clearance above whatever lies under it.
    const Eigen::Vector2d facing = normal.head<2>();
    std::vector<Eigen::Vector2d> azimuths;
    if (facing.norm() > 0.1) {
      const Eigen::Vector2d a = facing.normalized();
      const double c = std::cos(kAzimuthSpreadRad), s = std::sin(kAzimuthSpreadRad);
      azimuths = {a, {c * a.x() - s * a.y(), s * a.x() + c * a.y()}, {c * a.x() + s * a.y(), -s * a.x() + c * a.y()}};
    } else {
      for (int k = 0; k < 8; ++k) azimuths.emplace_back(std::cos(k * kPi / 4), std::sin(k * kPi / 4));
    }
    const double elevation = (options.gimbal_pitch_max_deg - kGimbalMarginDeg) * kPi / 180.0;
    const double min_cos = std::cos((options.max_incidence_deg - kIncidenceMarginDeg) * kPi / 180.0);
    bool camera_fits = false;
    for (const Eigen::Vector2d& a : azimuths) {
      for (double e : {elevation, 0.75 * elevation, 0.5 * elevation}) {
        if (camera_fits) break;
        const Eigen::Vector3d view(std::cos(e) * a.x(), std::cos(e) * a.y(), -std::sin(e));  // element -> camera
        if (view.dot(normal) < min_cos) continue;
        if (caster.Occluded({start, view, 0.0, clearance})) continue;
        const Eigen::Vector3d camera = start + clearance * view;
        const RayHit ground = caster.Intersect({camera, down, 0.0, clearance});
        if (!ground.hit) camera_fits = true;
      }
    }
    if (!camera_fits) return false;
    // And the air under it reaches the outside (an eave's edge, an arcade's openings), unlike an
    // attic floor's inside a closed house.
    const Eigen::Vector3d air = x + down * (0.5 * std::min(below.t, clearance));
    return probe.Open(x, normal) || probe.Open(air, Eigen::Vector3d::UnitZ());
  };
  std::vector<uint8_t> exposed(model.total_samples, 1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, model.frames.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const TriangleFrame& f = model.frames[i];
      if (!(f.area_m2 > 0)) continue;
      const int k = f.samples_per_side;
      const int64_t first = model.element_begin[f.triangle];
      for (int j = 0; j < k * k; ++j) {
        const Eigen::Vector2d b = SampleBarycentric(k, j);
        const Eigen::Vector3d x = f.a_m + b.x() * f.edge1_m + b.y() * f.edge2_m;
        const bool open = f.normal.z() < options.underside_normal_z ? underside_open(x, f.normal) : probe.Open(x, f.normal);
        exposed[first + j] = open && !under_terrain(x, f.normal) ? 1 : 0;
      }
    }
  });
  return exposed;
}

std::vector<float> ExposedFractions(const SurfaceModel& model) {
  std::vector<float> fractions(model.frames.size(), 1.0f);
  if (model.exposed.empty()) return fractions;
  for (size_t t = 0; t < fractions.size(); ++t) {
    const int64_t first = model.element_begin[t], count = model.element_begin[t + 1] - first;
    int64_t open = 0;
    for (int64_t e = first; e < first + count; ++e) open += model.exposed[e];
    fractions[t] = static_cast<float>(static_cast<double>(open) / static_cast<double>(count));
  }
  return fractions;
}

void ExcludeUnexposed(const SurfaceModel& model, const std::vector<double>& areas_m2, TargetSurface* target) {
  const std::vector<float> exposed = ExposedFractions(model);
  auto unexposed = [&](int t) { return exposed[t] <= 0.0f; };
  int removed = 0;
  double unexposed_area = 0.0;
  for (size_t t = 0; t < target->mask.size(); ++t) {
    if (!target->mask[t]) continue;
    unexposed_area += areas_m2[t] * (1.0 - exposed[t]);
    if (unexposed(static_cast<int>(t))) {
      target->mask[t] = 0;
      ++removed;
    }
  }
  for (ObjectTarget& object : target->objects) {
    std::vector<int> triangles, face;
    for (size_t i = 0; i < object.triangles.size(); ++i) {
      if (unexposed(object.triangles[i])) continue;
      triangles.push_back(object.triangles[i]);
      if (i < object.face.size()) face.push_back(object.face[i]);
    }
    object.triangles = std::move(triangles);
    object.face = std::move(face);
  }
  target->rule_json["unexposed"] = {
      {"rule", "surface elements not open to the outside (no camera can see them) are not target"},
      {"triangles", removed},
      {"area_m2", unexposed_area}};
}

}  // namespace nook::evaluation
