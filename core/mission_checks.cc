#include "core/mission_checks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/mesh_io.h"

namespace nook {
using nlohmann::json;

RunSpec ReadRunSpec(const json& run, const std::string& file) {
  RunSpec spec;
  if (run.is_null()) return spec;
  const JsonReader reader(run, file, "run");
  reader.ExpectOnlyKeys({"preview_width_px", "backend", "outputs", "ortho_views"});
  if (reader.Has("preview_width_px")) {
    reader.InRange("preview_width_px", 64, 16384, false);
    spec.preview_width_px = reader.Integer("preview_width_px");
  }
  spec.backend = reader.String("backend", spec.backend);
  if (spec.backend != "auto" && spec.backend != "egl" && spec.backend != "osmesa") {
    reader.FailAt("backend", "= \"" + spec.backend + "\": must be auto, egl or osmesa");
  }
  spec.outputs = reader.String("outputs", spec.outputs);
  {
    // The same names as `nook render --outputs`.
    std::stringstream stream(spec.outputs);
    std::string item;
    int count = 0;
    while (std::getline(stream, item, ',')) {
      if (item != "color" && item != "depth" && item != "normal" && item != "id") {
        reader.FailAt("outputs", "= \"" + spec.outputs + "\": unknown output \"" + item +
                                     "\" (a comma list of color, depth, normal, id)");
      }
      ++count;
    }
    if (count == 0) reader.FailAt("outputs", "= \"\": must name at least one of color, depth, normal, id");
  }
  if (reader.Has("ortho_views")) {
    const JsonReader views = reader.Child("ortho_views");
    views.ExpectArray();
    spec.ortho_views.clear();
    for (size_t i = 0; i < views.Size(); ++i) {
      const json& view = views.value()[i];
      if (!view.is_string() || view.get<std::string>().empty()) {
        views.Element(i).Fail("= " + ShortJson(view) + ": must be a view such as \"dom\", \"facade:90\" or \"facades\"");
      }
      spec.ortho_views.push_back(view.get<std::string>());
    }
  }
  return spec;
}

double OutsideMarginM(const Mission& mission) {
  return kOutsideStandOffs * mission.StandOffDistanceM() + kOutsideSlackM;
}

double FlightOutsideMarginM(const Mission& mission) {
  return std::max(OutsideMarginM(mission), kFlightOutsideM);
}

namespace {

// Rounds for messages: whole metres from 100 m, else 3 significant digits; never "-0".
std::string Metres(double value) {
  char buffer[48];
  if (std::abs(value) >= 100) std::snprintf(buffer, sizeof buffer, "%.0f", value);
  else std::snprintf(buffer, sizeof buffer, "%.3g", value);
  std::string text = buffer;
  if (text == "-0") text = "0";
  return text;
}

// A value as the user wrote it (up to 12 significant digits).
std::string FormatValue(double value) {
  std::ostringstream out;
  out << std::setprecision(12) << value;
  return out.str();
}

std::string FormatPoint(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out << std::setprecision(12) << "[" << p.x() << ", " << p.y() << ", " << p.z() << "]";
  return out.str();
}

std::string FormatPoint(const Eigen::Vector2d& p) {
  std::ostringstream out;
  out << std::setprecision(12) << "[" << p.x() << ", " << p.y() << "]";
  return out.str();
}

std::string FormatPolygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::string text = "[";
  for (size_t i = 0; i < polygon.size() && i < 2; ++i) text += (i ? ", " : "") + FormatPoint(polygon[i]);
  return text + (polygon.size() > 2 ? ", ...]" : "]");
}

// The model's bounding box and the messages about it.
class ModelBox {
 public:
  ModelBox(const Mission& mission, const Mesh& mesh, double margin_m) : mission_(mission), margin_m_(margin_m) {
    MeshBounds(mesh, &min_m_, &max_m_);
    bounds_ = FormatBounds(min_m_, max_m_);
  }

  // Distance from `p` to the box (0 inside).
  double Outside(const Eigen::Vector3d& p) const {
    return (min_m_ - p).cwiseMax(p - max_m_).cwiseMax(0.0).norm();
  }
  double Outside(const Eigen::Vector2d& p) const {
    return (min_m_.head<2>() - p).cwiseMax(p - max_m_.head<2>()).cwiseMax(0.0).norm();
  }
  // Distance from the XY bounding box of `polygon` to the box's XY (0 when they overlap).
  double Outside(const std::vector<Eigen::Vector2d>& polygon) const {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Eigen::Vector2d& p : polygon) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    return (min_m_.head<2>() - hi).cwiseMax(lo - max_m_.head<2>()).cwiseMax(0.0).norm();
  }

  // "<file>: <path> = <value>: 4950 m outside the model (bounds ...); <frame hint>"
  // `side` ("above", "below") replaces "outside"; `hint` follows the bounds.
  std::string Message(const std::string& path, const std::string& value, double outside,
                      const std::string& hint = "", const std::string& side = "outside") const {
    return mission_.file.string() + ": " + path + " = " + value + ": " + Metres(outside) + " m " + side +
           " the model (bounds " + bounds_ + "; allowed margin " + Metres(margin_m_) + " m)" + hint +
           "; *_m coordinates are in the proxy frame, without proxy.offset_m";
  }
  // For a point given in the world (proxy.offset_m added), says so.
  std::string OffsetHint(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d& offset = mission_.proxy.offset_m;
    if (offset.norm() > 0 && Outside(Eigen::Vector3d(p - offset)) <= margin_m_) {
      return "; minus proxy.offset_m it would lie on the model";
    }
    return "";
  }
  std::string OffsetHint(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d offset = mission_.proxy.offset_m.head<2>();
    if (offset.norm() > 0 && Outside(Eigen::Vector2d(p - offset)) <= margin_m_) {
      return "; minus proxy.offset_m it would lie on the model";
    }
    return "";
  }

  void CheckPoint(const std::string& path, const Eigen::Vector3d& p, std::vector<std::string>* errors) const {
    const double outside = Outside(p);
    if (outside > margin_m_) errors->push_back(Message(path, FormatPoint(p), outside, OffsetHint(p)));
  }
  void CheckPoint(const std::string& path, const Eigen::Vector2d& p, std::vector<std::string>* errors) const {
    const double outside = Outside(p);
    if (outside > margin_m_) errors->push_back(Message(path, FormatPoint(p), outside, OffsetHint(p)));
  }
  // Every point; the first one outside is reported.
  template <typename Point>
  void CheckPoints(const std::string& path, const std::vector<Point>& points, std::vector<std::string>* errors) const {
    for (size_t i = 0; i < points.size(); ++i) {
      const size_t before = errors->size();
      CheckPoint(path + "[" + std::to_string(i) + "]", points[i], errors);
      if (errors->size() > before) return;
    }
  }
  // A region may be larger than the model; it must reach it.
  void CheckRegion(const std::string& path, const std::vector<Eigen::Vector2d>& region,
                   std::vector<std::string>* errors) const {
    if (region.empty()) return;
    const double outside = Outside(region);
    if (outside > margin_m_) {
      errors->push_back(Message(path, FormatPolygon(region), outside, OffsetHint(region.front())));
    }
  }
  // A height range [z_min, z_max] (either optional) must reach the model's.
  void CheckHeights(const std::string& path, const std::optional<double>& z_min, const std::optional<double>& z_max,
                    std::vector<std::string>* errors) const {
    if (z_min && *z_min > max_m_.z() + margin_m_) {
      errors->push_back(Message(path + "z_min_m", FormatValue(*z_min), *z_min - max_m_.z(), "", "above"));
    } else if (z_max && *z_max < min_m_.z() - margin_m_) {
      errors->push_back(Message(path + "z_max_m", FormatValue(*z_max), min_m_.z() - *z_max, "", "below"));
    }
  }
  // A ray must start near the model and pass through its bounds (within 1 m).
  void CheckRay(const std::string& path, const RaySpec& ray, std::vector<std::string>* errors) const {
    const size_t before = errors->size();
    CheckPoint(path + ".from_m", ray.from_m, errors);
    if (errors->size() > before) return;
    double t_near = 0, t_far = std::numeric_limits<double>::infinity();
    const double slack = 1.0;
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = min_m_[axis] - slack, hi = max_m_[axis] + slack;
      const double o = ray.from_m[axis], d = ray.direction[axis];
      if (std::abs(d) < 1e-12) {
        if (o < lo || o > hi) t_near = t_far + 1;
        continue;
      }
      double t0 = (lo - o) / d, t1 = (hi - o) / d;
      if (t0 > t1) std::swap(t0, t1);
      t_near = std::max(t_near, t0);
      t_far = std::min(t_far, t1);
    }
    if (t_near > t_far) {
      errors->push_back(mission_.file.string() + ": " + path + ".dir = " + FormatPoint(ray.direction) + ": the ray from " +
                        FormatPoint(ray.from_m) + " misses the model (bounds " + bounds_ + ")");
    }
  }

  const Eigen::Vector3d& min_m() const { return min_m_; }
  const Eigen::Vector3d& max_m() const { return max_m_; }
  const std::string& bounds() const { return bounds_; }
  double margin_m() const { return margin_m_; }

 private:
  const Mission& mission_;
  double margin_m_;
  Eigen::Vector3d min_m_, max_m_;
  std::string bounds_;
};

void CheckObject(const ModelBox& box, const PhotographicObjectSpec& object, std::vector<std::string>* errors) {
  const std::string& path = object.json_path;
  switch (object.type) {
    case ObjectType::kPoint:
      if (object.at_m) box.CheckPoint(path + ".at_m", *object.at_m, errors);
      if (object.ray) box.CheckRay(path + ".ray", *object.ray, errors);
      break;
    case ObjectType::kLine: {
      const size_t before = errors->size();
      box.CheckPoint(path + ".from_m", object.from_m, errors);
      if (errors->size() == before) box.CheckPoint(path + ".to_m", object.to_m, errors);
      break;
    }
    case ObjectType::kPlane: box.CheckPoints(path + ".polygon_m", object.polygon_m, errors); break;
    case ObjectType::kBody: {
      const size_t before = errors->size();
      if (object.regular) {
        box.CheckPoint(path + ".regular.center_m", object.regular->center_m, errors);
        if (errors->size() == before) {
          // A centre on the model with a radius of kilometres.
          double outside = 0;
          for (const Eigen::Vector2d& corner : object.footprint_m) outside = std::max(outside, box.Outside(corner));
          if (outside > box.margin_m()) {
            errors->push_back(box.Message(path + ".regular.radius_m", FormatValue(object.regular->radius_m), outside,
                                          "; a corner of the footprint lies there"));
          }
        }
      } else if (!object.footprint_auto) {
        box.CheckPoints(path + ".footprint_m", object.footprint_m, errors);
      }
      if (errors->size() == before) box.CheckRegion(path + ".region_m", object.region_m, errors);
      if (errors->size() == before) box.CheckHeights(path + ".", object.z_min_m, object.z_max_m, errors);
      break;
    }
    case ObjectType::kAuto: {
      const size_t before = errors->size();
      box.CheckRegion(path + ".region_m", object.region_m, errors);
      if (errors->size() == before) box.CheckHeights(path + ".", object.z_min_m, object.z_max_m, errors);
      break;
    }
  }
}

// Bounding-box area of the lowest `slice` fraction of the model along `up_axis` (direction
// `up_sign`), over the bounding-box area of all of it, both across the up axis.
double BaseSupport(const std::vector<Eigen::Vector3d>& points, int up_axis, double up_sign) {
  const int a = (up_axis + 1) % 3, b = (up_axis + 2) % 3;
  double h_min = std::numeric_limits<double>::infinity(), h_max = -h_min;
  for (const Eigen::Vector3d& p : points) {
    h_min = std::min(h_min, up_sign * p[up_axis]);
    h_max = std::max(h_max, up_sign * p[up_axis]);
  }
  const double limit = h_min + kBaseSliceFraction * (h_max - h_min);
  Eigen::Vector2d all_lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), all_hi = -all_lo;
  Eigen::Vector2d base_lo = all_lo, base_hi = all_hi;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector2d q(p[a], p[b]);
    all_lo = all_lo.cwiseMin(q);
    all_hi = all_hi.cwiseMax(q);
    if (up_sign * p[up_axis] <= limit) {
      base_lo = base_lo.cwiseMin(q);
      base_hi = base_hi.cwiseMax(q);
    }
  }
  const double all = (all_hi - all_lo).prod();
  if (!(all > 0)) return 1.0;  // flat across the up axis: nothing to stand on or fall over
  return (base_hi - base_lo).prod() / all;
}

}  // namespace

std::string FormatBounds(const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m) {
  const double extent = (max_m - min_m).maxCoeff();
  const int decimals = extent >= 10 ? 0 : extent >= 1 ? 1 : extent >= 0.1 ? 2 : 3;
  auto number = [&](double value) {
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
    std::string text = buffer;
    if (text.find_first_not_of("-0.") == std::string::npos && text[0] == '-') text = text.substr(1);
    return text;
  };
  std::string text;
  const char* names = "xyz";
  for (int axis = 0; axis < 3; ++axis) {
    text += std::string(axis ? ", " : "") + names[axis] + " " + number(min_m[axis]) + ".." + number(max_m[axis]);
  }
  return text;
}

UprightReport CheckUpright(const Mesh& mesh, char up) {
  UprightReport report;
  std::vector<bool> used(mesh.positions.size(), false);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) used[t[k]] = true;
  }
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < used.size(); ++i) {
    if (used[i]) points.push_back(mesh.positions[i].cast<double>());  // relative to origin_m: ratios only
  }
  if (points.empty()) return report;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  report.compact = (hi - lo).maxCoeff() < kCompactExtentM;
  double area = 0, projected = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    const Eigen::Vector3d twice_area = (b - a).cross(c - a);
    area += twice_area.norm();
    projected += twice_area.z();
  }
  report.facing_up = area > 0 ? std::abs(projected) / area : 0.0;
  report.base_support = BaseSupport(points, 2, 1.0);
  // The other reading: loaded Z-up, a Y-up file's up is +Y; loaded Y-up ((x, y, z) -> (x, -z, y)),
  // a Z-up file's up is -Y.
  report.other_base_support = BaseSupport(points, 1, up == 'y' ? -1.0 : 1.0);
  report.lying = report.compact && report.facing_up < kMaxFacingUp && report.base_support < kMaxBaseSupport &&
                 report.other_base_support >= kBaseSupportGain * report.base_support &&
                 report.other_base_support >= kMinOtherBaseSupport;
  return report;
}

void MissionChecks::ThrowIfErrors() const {
  if (errors.empty()) return;
  std::string message = errors.front();
  if (errors.size() > 1) {
    message += " (and " + std::to_string(errors.size() - 1) + " more; `nook validate` lists them all)";
  }
  throw InputError(message);
}

MissionChecks CheckMissionAgainstModel(const Mission& mission, const Mesh& mesh) {
  MissionChecks checks;
  const ModelBox box(mission, mesh, OutsideMarginM(mission));
  const ModelBox flight_box(mission, mesh, FlightOutsideMarginM(mission));
  for (const PhotographicObjectSpec& object : mission.objects) CheckObject(box, object, &checks.errors);
  box.CheckRegion("evaluation.target.region_m", mission.evaluation.target.region_m, &checks.errors);
  // flight.takeoff_m: one [x, y, z] or a list of them.
  const json* takeoff = nullptr;
  if (mission.raw.contains("flight") && mission.raw["flight"].is_object() && mission.raw["flight"].contains("takeoff_m")) {
    takeoff = &mission.raw["flight"]["takeoff_m"];
  }
  const bool takeoff_list = takeoff && takeoff->is_array() && !takeoff->empty() && takeoff->front().is_array();
  for (size_t i = 0; i < mission.flight.takeoff_sites_m.size(); ++i) {
    flight_box.CheckPoint(takeoff_list ? "flight.takeoff_m[" + std::to_string(i) + "]" : "flight.takeoff_m",
                   mission.flight.takeoff_sites_m[i], &checks.errors);
  }
  for (size_t i = 0; i < mission.flight.no_fly.size(); ++i) {
    const NoFlyVolume& volume = mission.flight.no_fly[i];
    const std::string path = "flight.no_fly[" + std::to_string(i) + "]";
    const size_t before = checks.errors.size();
    flight_box.CheckRegion(path + ".polygon_m", volume.polygon_m, &checks.errors);
    if (checks.errors.size() == before) flight_box.CheckHeights(path + ".", volume.z_min_m, volume.z_max_m, &checks.errors);
  }

  const std::string file = mission.file.string();
  {
    // The evaluation's sample budget (docs/limits.md): k x k samples per triangle, k =
    // ceil(sqrt(area x samples_per_m2)) in [1, 64] (evaluation/surface_samples.h kMaxSamplesPerSide).
    const double density = mission.evaluation.samples_per_m2;
    double samples = 0, area_m2 = 0;
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      const double area = mesh.TriangleArea(t);
      area_m2 += area;
      const double k = std::clamp(std::ceil(std::sqrt(area * density) - 1e-9), 1.0, 64.0);
      samples += k * k;
    }
    if (samples > kMaxEvaluationSamples) {
      std::ostringstream message;
      message << std::setprecision(3) << file << ": evaluation.samples_per_m2 = " << density << " gives " << samples
              << " samples on the model's " << area_m2 << " m2; at most " << kMaxEvaluationSamples
              << ": lower evaluation.samples_per_m2 (docs/limits.md)";
      checks.errors.push_back(message.str());
    }
  }
  const Eigen::Vector3d extent = box.max_m() - box.min_m();
  const double largest = extent.maxCoeff();
  std::ostringstream size;
  size << file << ": proxy: the model is " << Metres(largest) << " m in its largest extent (bounds " << box.bounds()
       << ", proxy.unit_scale " << mission.proxy.unit_scale << ")";
  if (largest < kMinModelExtentM) {
    checks.warnings.push_back(size.str() + ": under " + Metres(kMinModelExtentM) +
                              " m; if the file is not in metres set proxy.unit_scale to the metres of one file unit "
                              "(e.g. 1000 for kilometres)");
  } else if (largest > kMaxModelExtentM) {
    checks.warnings.push_back(size.str() + ": over " + Metres(kMaxModelExtentM / 1000) +
                              " km; if the file is not in metres set proxy.unit_scale (0.01 for centimetres, 0.001 "
                              "for millimetres)");
  }

  const UprightReport upright = CheckUpright(mesh, mission.proxy.up);
  NOOK_LOG(kDebug) << "upright check: compact " << upright.compact << ", facing up " << upright.facing_up
                   << ", base support " << upright.base_support
                   << ", with the other proxy.up " << upright.other_base_support << ", lying " << upright.lying;
  if (upright.lying) {
    const char other = mission.proxy.up == 'y' ? 'z' : 'y';
    char numbers[200];
    std::snprintf(numbers, sizeof numbers,
                  "its lowest %.0f %% of height spans %.0f %% of its footprint, read with proxy.up \"%c\" %.0f %%",
                  100 * kBaseSliceFraction, 100 * upright.base_support, other, 100 * upright.other_base_support);
    checks.warnings.push_back(file + ": proxy.up = \"" + std::string(1, mission.proxy.up) +
                              "\": the model seems to lie on its side (" + numbers + "; extent x " +
                              Metres(extent.x()) + ", y " + Metres(extent.y()) + ", z " + Metres(extent.z()) +
                              " m); if the file is " + static_cast<char>(std::toupper(other)) +
                              "-up set proxy.up: \"" + std::string(1, other) + "\"");
  }
  return checks;
}

}  // namespace nook
