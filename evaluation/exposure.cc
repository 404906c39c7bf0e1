#include "evaluation/exposure.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "core/orientation.h"

namespace nook::evaluation {

std::vector<float> ExposedFractions(const SurfaceModel& model, const RayCaster& caster, const ExposureOptions& options) {
  const OpenSpaceProbe probe(caster, options.sphere_directions, options.min_cos_normal, options.offset_m);
  int triangles = 0;
  for (const TriangleFrame& f : model.frames) triangles = std::max(triangles, f.triangle + 1);
  std::vector<float> exposed(triangles, 1.0f);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, model.frames.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const TriangleFrame& f = model.frames[i];
      if (!(f.area_m2 > 0)) continue;
      const int k = f.samples_per_side, samples = k * k;
      int open = 0;
      for (int j = 0; j < samples; ++j) {
        const Eigen::Vector2d b = SampleBarycentric(k, j);
        open += probe.Open(f.a_m + b.x() * f.edge1_m + b.y() * f.edge2_m, f.normal) ? 1 : 0;
      }
      exposed[f.triangle] = static_cast<float>(open) / samples;
    }
  });
  return exposed;
}

void ExcludeUnexposed(const std::vector<float>& exposed, double min_fraction, const std::vector<double>& areas_m2,
                      TargetSurface* target) {
  auto unexposed = [&](int t) { return t < static_cast<int>(exposed.size()) && exposed[t] < min_fraction - 1e-6; };
  int removed = 0;
  double removed_area = 0.0;
  for (size_t t = 0; t < target->mask.size(); ++t) {
    if (target->mask[t] && unexposed(static_cast<int>(t))) {
      target->mask[t] = 0;
      ++removed;
      removed_area += areas_m2[t];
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
      {"rule", "triangles with less than min_visible_fraction of their samples open to the outside (no camera can "
               "see them) are not target"},
      {"triangles", removed},
      {"area_m2", removed_area}};
}

}  // namespace nook::evaluation
