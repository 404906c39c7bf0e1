#include "planner/strip_units.h"

#include <algorithm>
#include <sstream>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/pose.h"

namespace nook::planner {
namespace {

// A hit counts as the surface a camera on the sketch side photographs when its normal is within
// 80 degrees of the sketch normal: grazing and back faces do not.
constexpr double kMinFacingCos = 0.17;
// Projection rays start this far in front of the sketch, so a sketch lying exactly on the proxy
// (a plane drawn on the facade) still meets it.
constexpr double kRayLead = 1e-3;
constexpr int kMaxSamplesPerLine = 4096;

struct Projection {
  bool valid = false;
  double offset = 0.0;  // surface point = sample + sketch_normal * offset
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

double MaxNormalZ(const StructureLine& line, const PlannerOptions& options) {
  return std::abs(line.sketch_normal.z()) < 1e-6 ? std::sin(DegToRad(options.max_facade_tilt_deg)) : 1.0;
}

void AddProjectionRays(const Eigen::Vector3d& point, const StructureLine& line, std::vector<Ray>* rays) {
  const Eigen::Vector3d origin = point + line.sketch_normal * kRayLead;
  rays->push_back({origin, -line.sketch_normal, 0.0, line.search_in_m + kRayLead});
  rays->push_back({origin, line.sketch_normal, 0.0, std::max(0.0, line.search_out_m - kRayLead)});
}

// The nearer of the inward and outward hits whose surface faces the camera side. A vertical sketch
// only takes facade-like surfaces (|normal.z| <= max_normal_z): roofs are the tops' business.
Projection ChooseProjection(const RayHit& in, const RayHit& out, const Eigen::Vector3d& sketch_normal,
                            double max_normal_z) {
  auto usable = [&](const RayHit& hit) {
    return hit.hit && hit.normal.dot(sketch_normal) > kMinFacingCos && std::abs(hit.normal.z()) <= max_normal_z;
  };
  Projection projection;
  if (usable(in)) projection = {true, kRayLead - in.t, in.normal};
  // Outwards, a facing surface is where the sketch sits inside the object and the ray leaves it.
  if (usable(out)) {
    const double offset = kRayLead + out.t;
    if (!projection.valid || offset < std::abs(projection.offset)) projection = {true, offset, out.normal};
  }
  return projection;
}

}  // namespace

StripGeometry StripGeometry::Make(const Camera& camera, const Requirements& requirements, double stand_off_m) {
  StripGeometry geometry;
  geometry.gsd_m = requirements.gsd_m;
  geometry.stand_off_m = stand_off_m;
  geometry.footprint_width_m = requirements.gsd_m * camera.width_px;
  geometry.footprint_height_m = requirements.gsd_m * camera.height_px;
  geometry.line_spacing_m = (1.0 - requirements.side_overlap) * geometry.footprint_height_m;
  geometry.shot_spacing_m = (1.0 - requirements.forward_overlap) * geometry.footprint_width_m;
  geometry.clearance_m = requirements.min_clearance_m;
  return geometry;
}

StripGeometry StripGeometry::AtStandOff(double new_stand_off_m) const {
  const double scale = new_stand_off_m / stand_off_m;
  StripGeometry scaled = *this;
  scaled.gsd_m = gsd_m * scale;
  scaled.stand_off_m = new_stand_off_m;
  scaled.footprint_width_m = footprint_width_m * scale;
  scaled.footprint_height_m = footprint_height_m * scale;
  scaled.line_spacing_m = line_spacing_m * scale;
  scaled.shot_spacing_m = shot_spacing_m * scale;
  return scaled;
}

std::vector<double> FootprintCentres(double length_m, double footprint_m, double spacing_m, bool stereo_ends) {
  NOOK_CHECK(footprint_m > 0 && spacing_m > 0) << "footprint " << footprint_m << ", spacing " << spacing_m;
  length_m = std::max(0.0, length_m);
  // The tolerance keeps an exact fit (L - F a multiple of s) from gaining a spurious shot.
  const double steps = std::ceil((length_m - footprint_m) / spacing_m - 1e-9);
  // Mission limits (core/limits.h) keep this far below; a count that does not fit an int would be
  // undefined behaviour in the cast below.
  constexpr double kMaxShotsPerStrip = 1e6;
  if (!(steps < kMaxShotsPerStrip)) {
    std::ostringstream message;
    message << "a strip of " << length_m << " m at a photo spacing of " << spacing_m << " m needs " << steps
            << " photos; at most " << kMaxShotsPerStrip
            << ": raise requirements.gsd_m or lower the overlaps (docs/limits.md)";
    throw InputError(message.str());
  }
  int count;
  if (stereo_ends) {
    count = length_m <= footprint_m - spacing_m ? 2 : static_cast<int>(steps) + 3;
  } else {
    count = length_m <= footprint_m ? 1 : static_cast<int>(steps) + 1;
  }
  std::vector<double> centres(count);
  for (int k = 0; k < count; ++k) centres[k] = length_m / 2 + (k - (count - 1) / 2.0) * spacing_m;
  return centres;
}

void OrientCamera(const Eigen::Vector3d& view, const Eigen::Vector3d& strip_direction, double* heading_deg,
                  double* pitch_deg) {
  HeadingPitchFromDirection(view, heading_deg, pitch_deg);
  if (std::hypot(view.x(), view.y()) < 1e-9 * view.norm()) {
    // Vertical view: the heading is free; turn the image x axis (cos h, -sin h) along the strip.
    *heading_deg = WrapHeadingDeg(RadToDeg(std::atan2(-strip_direction.y(), strip_direction.x())));
  }
}

std::vector<BuiltStrip> BuildStripUnits(std::span<const StructureLine> lines, const StripGeometry& geometry,
                                        const RayCaster& caster, const PlannerOptions& options) {
  const double spacing = std::min(options.max_sample_spacing_m,
                                  options.sample_spacing_fraction * geometry.footprint_width_m);
  // Dense samples of every line, all projected in one batch.
  std::vector<int> first_sample(lines.size() + 1, 0);
  std::vector<double> sample_along;
  std::vector<Ray> rays;
  for (size_t i = 0; i < lines.size(); ++i) {
    const StructureLine& line = lines[i];
    first_sample[i] = static_cast<int>(sample_along.size());
    const double length = (line.end_m - line.start_m).norm();
    if (line.project) {
      const int count = line.single_shot || length < 1e-9
                            ? 1
                            : std::clamp(static_cast<int>(std::ceil(length / spacing)) + 1, 2, kMaxSamplesPerLine);
      const Eigen::Vector3d along = count > 1 ? Eigen::Vector3d((line.end_m - line.start_m) / length)
                                              : Eigen::Vector3d::Zero();
      for (int s = 0; s < count; ++s) {
        const double a = count > 1 ? length * s / (count - 1) : 0.0;
        sample_along.push_back(a);
        AddProjectionRays(line.start_m + along * a, line, &rays);
      }
    }
  }
  first_sample[lines.size()] = static_cast<int>(sample_along.size());
  std::vector<RayHit> hits(rays.size());
  caster.IntersectBatch(rays, hits);

  // Per line: IN_i, the covered extent and the shot centres; shots get their own projection rays.
  std::vector<BuiltStrip> strips(lines.size());
  struct Shot {
    int line;
    double along;
    bool inside;              // on the sketch segment: projected by its own rays
    Projection fallback;      // the nearest sample's projection
  };
  std::vector<Shot> shots;
  std::vector<Eigen::Vector3d> line_direction(lines.size(), Eigen::Vector3d::Zero());
  std::vector<double> common_offset(lines.size(), 0.0);
  std::vector<bool> use_common(lines.size(), false);
  for (size_t i = 0; i < lines.size(); ++i) {
    const StructureLine& line = lines[i];
    BuiltStrip& strip = strips[i];
    strip.object = line.object;
    strip.kind = line.kind;
    strip.face = line.face;
    const double length = (line.end_m - line.start_m).norm();
    std::vector<Projection> projections;
    Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
    int first_valid = -1, last_valid = -1;
    std::vector<double> offsets;
    for (int s = first_sample[i]; s < first_sample[i + 1]; ++s) {
      const Projection p = ChooseProjection(hits[2 * s], hits[2 * s + 1], line.sketch_normal, MaxNormalZ(line, options));
      projections.push_back(p);
      if (!p.valid) continue;
      normal_sum += p.normal;  // equal sample spacing: a length-weighted sum
      offsets.push_back(p.offset);
      const int local = s - first_sample[i];
      if (first_valid < 0) first_valid = local;
      last_valid = local;
    }
    double lo = 0.0, hi = length;
    if (line.project) {
      if (first_valid < 0) continue;  // no surface behind this line: the caller decides
      const double half = projections.size() > 1 ? length / (projections.size() - 1) / 2 : 0.0;
      lo = std::max(0.0, sample_along[first_sample[i] + first_valid] - half);
      hi = std::min(length, sample_along[first_sample[i] + last_valid] + half);
    }
    strip.surface_found = true;
    Eigen::Vector3d direction = line.direction.value_or(normal_sum);
    if (direction.norm() < 1e-9) direction = line.sketch_normal;
    direction.normalize();
    strip.direction = direction;
    line_direction[i] = direction;
    // Off-vertical sketches keep one altitude only when every shot moves by the same offset.
    if (line.project && std::abs(line.sketch_normal.z()) > 1e-6) {
      std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
      use_common[i] = true;
      common_offset[i] = offsets[offsets.size() / 2];
    }
    const std::vector<double> centres =
        line.single_shot ? std::vector<double>{0.0}
                         : FootprintCentres(hi - lo, line.footprint_along_m, line.spacing_along_m, options.stereo_ends);
    for (double centre : centres) {
      const double along = lo + centre;
      Shot shot{static_cast<int>(i), along, along >= 0.0 && along <= length, {}};
      if (line.project) {
        // Nearest valid sample (ties towards the start) as the fallback projection.
        double best = std::numeric_limits<double>::infinity();
        for (int s = first_sample[i]; s < first_sample[i + 1]; ++s) {
          const Projection& p = projections[s - first_sample[i]];
          const double distance = std::abs(sample_along[s] - along);
          if (p.valid && distance < best) {
            best = distance;
            shot.fallback = p;
          }
        }
      }
      shots.push_back(shot);
    }
  }

  std::vector<Ray> shot_rays;
  shot_rays.reserve(2 * shots.size());
  for (const Shot& shot : shots) {
    const StructureLine& line = lines[shot.line];
    const double length = (line.end_m - line.start_m).norm();
    const Eigen::Vector3d along = length > 1e-9 ? Eigen::Vector3d((line.end_m - line.start_m) / length)
                                                : Eigen::Vector3d::Zero();
    AddProjectionRays(line.start_m + along * shot.along, line, &shot_rays);
  }
  std::vector<RayHit> shot_hits(shot_rays.size());
  caster.IntersectBatch(shot_rays, shot_hits);

  std::vector<Ray> free_rays;
  free_rays.reserve(shots.size());
  for (size_t k = 0; k < shots.size(); ++k) {

    const Shot& shot = shots[k];
    const StructureLine& line = lines[shot.line];
    const double length = (line.end_m - line.start_m).norm();
    const Eigen::Vector3d along = length > 1e-9 ? Eigen::Vector3d((line.end_m - line.start_m) / length)
                                                : Eigen::Vector3d::Zero();
    const Eigen::Vector3d on_sketch = line.start_m + along * shot.along;
    double offset = 0.0;
    if (line.project) {
      if (use_common[shot.line]) {
        offset = common_offset[shot.line];
      } else {
        const Projection own =
            ChooseProjection(shot_hits[2 * k], shot_hits[2 * k + 1], line.sketch_normal, MaxNormalZ(line, options));
        // Overhanging stereo shots keep to the line of the surface they continue.
        offset = own.valid && shot.inside ? own.offset : shot.fallback.offset;
      }
    }
    const Eigen::Vector3d& direction = line_direction[shot.line];
    const double d = line.stand_off_m > 0 ? line.stand_off_m : geometry.stand_off_m;
    Viewpoint viewpoint;
    viewpoint.target_m = on_sketch + line.sketch_normal * offset;
    viewpoint.position_m = viewpoint.target_m + direction * d;
    viewpoint.distance_m = d;
    OrientCamera(-direction, along, &viewpoint.heading_deg, &viewpoint.pitch_deg);
    strips[shot.line].viewpoints.push_back(viewpoint);
    // What stands in front of the target along IN bounds the stand-off (street canyons).
    free_rays.push_back({viewpoint.target_m + direction * 0.05, direction, 0.0, d + geometry.clearance_m});
  }
  std::vector<RayHit> free_hits(free_rays.size());
  caster.IntersectBatch(free_rays, free_hits);
  for (size_t k = 0; k < shots.size(); ++k) {
    if (!free_hits[k].hit) continue;  // overhanging shots count too: conservative
    double& free = strips[shots[k].line].free_stand_off_m;
    free = std::min(free, 0.05 + free_hits[k].t - geometry.clearance_m);
  }
  return strips;
}

std::vector<TopLine> MakeTopLines(int object, const Polygon2& polygon, double z_floor_m, double z_ceiling_m,
                                  const StripGeometry& geometry) {
  std::vector<TopLine> lines;
  if (polygon.size() < 3) return lines;
  const OrientedRectangle rectangle = MinimumAreaRectangle(ConvexHull(polygon));
  const Eigen::Vector2d axis = rectangle.long_axis;
  const Eigen::Vector2d across(-axis.y(), axis.x());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector2d& p : polygon) {
    lo = std::min(lo, p.dot(across));
    hi = std::max(hi, p.dot(across));
  }
  // Paper 3.3: the top is divided along its short side; lines across it are spaced by Eq. 1.
  const double half_band = geometry.footprint_height_m / 2;
  for (double centre : FootprintCentres(hi - lo, geometry.footprint_height_m, geometry.line_spacing_m, false)) {
    TopLine line;
    line.object = object;
    line.polygon = polygon;
    line.axis = axis;
    line.across = across;
    line.across_m = lo + centre;
    if (!BandExtent(polygon, axis, across, line.across_m - half_band, line.across_m + half_band,
                    &line.min_along_m, &line.max_along_m)) {
      continue;
    }
    line.z_floor_m = z_floor_m;
    line.z_ceiling_m = z_ceiling_m;
    lines.push_back(line);
  }
  return lines;
}

std::vector<BuiltStrip> BuildTopStrips(std::span<const TopLine> lines, const StripGeometry& geometry,
                                       const RayCaster& caster, const PlannerOptions& options) {
  const double spacing = std::max(0.05, std::min(options.max_sample_spacing_m * 2,
                                                 options.sample_spacing_fraction * geometry.footprint_width_m));
  const double half_band = geometry.footprint_height_m / 2;
  // A grid of downward rays over each band (inside the polygon) finds the highest surface under it.
  struct Sample {
    int line;
    double along, across;
  };
  std::vector<Sample> samples;
  std::vector<Ray> rays;
  for (size_t i = 0; i < lines.size(); ++i) {
    const TopLine& line = lines[i];
    const int na = std::clamp(static_cast<int>(std::ceil((line.max_along_m - line.min_along_m) / spacing)) + 1, 2, 2048);
    const int nb = std::clamp(static_cast<int>(std::ceil(2 * half_band / spacing)) + 1, 2, 512);
    for (int ib = 0; ib < nb; ++ib) {
      const double b = line.across_m - half_band + 2 * half_band * ib / (nb - 1);
      for (int ia = 0; ia < na; ++ia) {
        const double a = line.min_along_m + (line.max_along_m - line.min_along_m) * ia / (na - 1);
        const Eigen::Vector2d xy = line.axis * a + line.across * b;
        if (!PointInPolygon(xy, line.polygon)) continue;
        samples.push_back({static_cast<int>(i), a, b});
        rays.push_back({Eigen::Vector3d(xy.x(), xy.y(), line.z_ceiling_m), -Eigen::Vector3d::UnitZ(), 0.0,
                        line.z_ceiling_m - line.z_floor_m});
      }
    }
  }
  std::vector<RayHit> hits(rays.size());
  caster.IntersectBatch(rays, hits);

  // Per line, the surface under its band, sampled from above.
  std::vector<std::vector<TopSample>> under(lines.size());
  for (size_t s = 0; s < samples.size(); ++s) {
    if (!hits[s].hit) continue;
    const TopLine& line = lines[samples[s].line];
    const bool roof = line.roof_planes && (*line.roof_planes)[hits[s].triangle];
    under[samples[s].line].push_back({hits[s].point_m.z(), samples[s].along, samples[s].across, !roof});
  }
  std::vector<BuiltStrip> strips;
  std::vector<Ray> shot_rays;
  struct Shot {
    int strip, line;
    double level_z;
  };
  std::vector<Shot> shots;
  std::vector<Eigen::Vector3d> shot_positions;
  const double d = geometry.stand_off_m;
  for (size_t i = 0; i < lines.size(); ++i) {
    const TopLine& line = lines[i];
    BuiltStrip empty;
    empty.object = line.object;
    empty.kind = "top";
    empty.direction = Eigen::Vector3d::UnitZ();
    if (under[i].empty()) {  // no surface under the band: reported as such (surface_found false)
      strips.push_back(empty);
      continue;
    }
    for (const TopLevelRun& run : TopLevelRuns(line, under[i], geometry, options)) {
      BuiltStrip strip = empty;
      strip.surface_found = true;
      const double altitude = run.level_z_m + d;  // d above the highest surface of its level
      for (double centre : FootprintCentres(run.max_along_m - run.min_along_m, geometry.footprint_width_m,
                                            geometry.shot_spacing_m, options.stereo_ends)) {
        const Eigen::Vector2d xy = line.axis * (run.min_along_m + centre) + line.across * line.across_m;
        const Eigen::Vector3d position(xy.x(), xy.y(), altitude);
        shots.push_back({static_cast<int>(strips.size()), static_cast<int>(i), run.level_z_m});
        shot_positions.push_back(position);
        shot_rays.push_back({position, -Eigen::Vector3d::UnitZ(), 0.0, altitude - line.z_floor_m});
      }
      strips.push_back(std::move(strip));
    }
  }
  std::vector<RayHit> shot_hits(shot_rays.size());
  caster.IntersectBatch(shot_rays, shot_hits);
  for (size_t k = 0; k < shot_positions.size(); ++k) {
    const Shot& shot = shots[k];
    const Eigen::Vector3d& position = shot_positions[k];
    Viewpoint viewpoint;
    viewpoint.position_m = position;
    viewpoint.target_m = shot_hits[k].hit ? shot_hits[k].point_m
                                          : Eigen::Vector3d(position.x(), position.y(), shot.level_z);
    viewpoint.distance_m = position.z() - viewpoint.target_m.z();
    const Eigen::Vector3d axis3(lines[shot.line].axis.x(), lines[shot.line].axis.y(), 0.0);
    OrientCamera(-Eigen::Vector3d::UnitZ(), axis3, &viewpoint.heading_deg, &viewpoint.pitch_deg);
    strips[shot.strip].viewpoints.push_back(viewpoint);
  }
  return strips;
}

std::vector<TopLevelRun> TopLevelRuns(const TopLine& line, std::vector<TopSample> under, const StripGeometry& geometry,
                                      const PlannerOptions& options) {
  std::vector<TopLevelRun> runs;
  if (under.empty()) return runs;
  // Highest first (ties by position: deterministic).
  std::sort(under.begin(), under.end(), [](const TopSample& a, const TopSample& b) {
    return a.z_m != b.z_m ? a.z_m > b.z_m : a.along_m != b.along_m ? a.along_m < b.along_m : a.across_m < b.across_m;
  });
  double lo = under.front().along_m, hi = lo;
  for (const TopSample& sample : under) {
    lo = std::min(lo, sample.along_m);
    hi = std::max(hi, sample.along_m);
  }
  if (!line.levels) {  // one strip over the whole band, d above its highest surface (paper 3.3)
    runs.push_back({under.front().z_m, lo, hi});
    return runs;
  }
  // Per bin along the band, the highest surface near the flight line (within the clearance and a
  // margin across it): a lower level's camera may not stand where that is too close beneath it.
  const double reach = geometry.clearance_m + options.top_level_margin_m;
  const double bin = std::max(0.05, reach / 16);  // the clearance test errs by at most two bins
  const int bins = static_cast<int>(std::ceil((hi - lo) / bin)) + 1;
  std::vector<double> near_line(bins, -std::numeric_limits<double>::infinity());
  for (const TopSample& sample : under) {
    if (std::abs(sample.across_m - line.across_m) > reach) continue;
    double& z = near_line[static_cast<int>((sample.along_m - lo) / bin)];
    z = std::max(z, sample.z_m);
  }
  const int window = static_cast<int>(std::ceil(reach / bin));
  // Clear when every such surface is at least `reach` away: a bin's surface is at least
  // (|k - centre| - 1) bins away along the band, and its height below the camera makes up the rest.
  auto clear = [&](double along, double altitude) {
    const int centre = static_cast<int>((along - lo) / bin);
    for (int k = std::max(0, centre - window); k <= std::min(bins - 1, centre + window); ++k) {
      const double horizontal = std::max(0, std::abs(k - centre) - 1) * bin;
      if (horizontal >= reach) continue;
      if (near_line[k] > altitude - std::sqrt(reach * reach - horizontal * horizontal)) return false;
    }
    return true;
  };
  // Roof planes have strips of their own: they bound the clearance above, they are no level.
  const double highest = under.front().z_m;
  under.erase(std::remove_if(under.begin(), under.end(), [](const TopSample& s) { return !s.level; }), under.end());
  const double depth = options.top_level_depth_fraction * geometry.stand_off_m;
  const double gap = 0.5 * geometry.footprint_width_m;
  size_t first = 0;
  for (int level = 0; first < under.size() && level < options.max_top_levels; ++level) {
    const double top = under[first].z_m;
    // Below the floor's height band: the ground around the body, not one of its levels.
    if (level > 0 && top < line.z_floor_m + options.top_level_min_height_m) break;
    size_t last = first;
    while (last < under.size() && under[last].z_m >= top - depth) ++last;
    // The level's positions along the band where its camera, d above it, keeps clear of the
    // storeys above (the highest level always does).
    std::vector<double> along;
    for (size_t k = first; k < last; ++k) {
      if ((level == 0 && top >= highest) || clear(under[k].along_m, top + geometry.stand_off_m)) {
        along.push_back(under[k].along_m);
      }
    }
    first = last;
    if (along.empty()) continue;
    std::sort(along.begin(), along.end());
    // Contiguous runs of the level along the band (a terrace on both sides of a tower is two).
    double begin = along.front();
    for (size_t k = 1; k <= along.size(); ++k) {
      if (k < along.size() && along[k] - along[k - 1] <= gap) continue;
      runs.push_back({top, begin, along[k - 1]});
      if (k < along.size()) begin = along[k];
    }
  }
  return runs;
}

}  // namespace nook::planner
