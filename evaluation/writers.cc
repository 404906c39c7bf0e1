#include "evaluation/writers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace nook::evaluation {
namespace {

Rgb Lerp(const Rgb& a, const Rgb& b, double s) {
  s = std::clamp(s, 0.0, 1.0);
  Rgb out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::lround(a[i] + s * (b[i] - a[i])));
  return out;
}

template <typename T>
void Append(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof value);
}

}  // namespace

Rgb GsdColor(const TriangleMetrics& m, double target_gsd_m) {
  if (m.views == 0) return {150, 150, 150};
  // log2(ratio) in [-1, 1]: -1 blue, 0 green, 0.5 yellow, 1 red.
  const double x = std::clamp(std::log2(m.best_gsd_m / target_gsd_m), -1.0, 1.0);
  if (x < 0) return Lerp({40, 90, 220}, {40, 180, 70}, x + 1);
  if (x < 0.5) return Lerp({40, 180, 70}, {240, 220, 40}, 2 * x);
  return Lerp({240, 220, 40}, {215, 40, 35}, 2 * (x - 0.5));
}

Rgb ViewsColor(const TriangleMetrics& m) {
  if (m.views == 0) return {150, 150, 150};
  if (m.views == 1) return {215, 40, 35};
  if (m.views == 2) return {245, 140, 40};
  if (m.views <= 4) return {240, 220, 40};
  if (m.views <= 8) return {40, 180, 70};
  return {40, 90, 220};
}

Rgb CoveredColor(const TriangleMetrics& m, bool in_target) {
  if (!in_target) return {205, 205, 205};
  // Blended by the covered share of its target elements: a large triangle half covered is amber.
  const double f = m.target_elements > 0 ? static_cast<double>(m.elements_by_reason[0]) / m.target_elements : 0.0;
  auto mix = [f](int uncovered, int covered) { return static_cast<uint8_t>(std::lround(uncovered + f * (covered - uncovered))); };
  return {mix(215, 40), mix(40, 180), mix(35, 70)};
}

std::string TrianglesCsv(const Mesh& mesh, const Evaluation& e) {
  std::string out =
      "triangle,group,material,area_m2,centroid_x_m,centroid_y_m,centroid_z_m,normal_x,normal_y,normal_z,target,"
      "views,gsd_views,oblique_views,best_gsd_m,median_gsd_m,min_incidence_deg,max_parallax_deg,gsd_parallax_deg,"
      "reconstructability,covered,reason,exposed_fraction,covered_fraction\n";
  char line[512];
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const TriangleMetrics& m = e.triangles[t];
    const Eigen::Vector3d c = mesh.TriangleCentroid(t), n = mesh.FaceNormal(t);
    // Group and material names are quoted: they may hold commas.
    std::string group = mesh.groups[mesh.triangle_group[t]], material = mesh.materials[mesh.triangle_material[t]].name;
    for (std::string* s : {&group, &material}) {
      std::string quoted = "\"";
      for (char ch : *s) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      *s = quoted + "\"";
    }
    std::snprintf(line, sizeof line,
                  "%d,%s,%s,%.6g,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%d,%d,%d,%d,%.6g,%.6g,%.3f,%.3f,%.3f,%.5g,%d,%s,%.5g,%.5g\n", t,
                  group.c_str(), material.c_str(), e.areas_m2[t], c.x(), c.y(), c.z(), n.x(), n.y(), n.z(),
                  static_cast<int>(e.target.mask[t]), m.views, m.gsd_views, m.oblique_views, m.best_gsd_m,
                  m.median_gsd_m, m.min_incidence_deg, m.max_parallax_deg, m.gsd_parallax_deg, m.reconstructability,
                  m.covered() ? 1 : 0, UncoveredReasonName(m.reason), m.TargetShare(), m.CoveredShare());
    out += line;
  }
  return out;
}

std::string CoveragePly(const Mesh& mesh, const Evaluation& e) {
  char header[1024];
  std::snprintf(header, sizeof header,
                "ply\nformat binary_little_endian 1.0\ncomment nook coverage: face colour by best GSD (green = "
                "target %.6g m)\ncomment origin_m %.6f %.6f %.6f (add to the vertices for the proxy frame)\n"
                "element vertex %d\nproperty float x\nproperty float y\nproperty float z\nelement face %d\n"
                "property list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar "
                "blue\nproperty int views\nproperty float gsd_m\nproperty float median_gsd_m\nproperty uchar "
                "covered\nproperty uchar target\nproperty uchar reason\nproperty float covered_fraction\nend_header\n",
                e.criteria.target_gsd_m, mesh.origin_m.x(), mesh.origin_m.y(), mesh.origin_m.z(), mesh.NumVertices(),
                mesh.NumTriangles());
  std::string out = header;
  out.reserve(out.size() + mesh.positions.size() * 12 + mesh.triangles.size() * 30);
  for (const Eigen::Vector3f& p : mesh.positions) {
    Append(&out, p.x());
    Append(&out, p.y());
    Append(&out, p.z());
  }
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const TriangleMetrics& m = e.triangles[t];
    Append(&out, uint8_t{3});
    for (int k = 0; k < 3; ++k) Append(&out, static_cast<int32_t>(mesh.triangles[t][k]));
    const Rgb rgb = GsdColor(m, e.criteria.target_gsd_m);
    for (uint8_t channel : rgb) Append(&out, channel);
    Append(&out, static_cast<int32_t>(m.views));
    Append(&out, m.best_gsd_m);
    Append(&out, m.median_gsd_m);
    Append(&out, static_cast<uint8_t>(m.covered() ? 1 : 0));
    Append(&out, static_cast<uint8_t>(e.target.mask[t]));
    Append(&out, static_cast<uint8_t>(m.reason));
    Append(&out, static_cast<float>(m.CoveredShare()));
  }
  return out;
}

}  // namespace nook::evaluation
