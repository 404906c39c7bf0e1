#include "core/plan.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/json_file.h"
#include "core/file_util.h"
#include "core/json_reader.h"
#include "core/limits.h"

namespace nook {
namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

int Plan::NumViewpoints() const {
  int count = 0;
  for (const Strip& strip : strips) count += static_cast<int>(strip.viewpoints.size());
  return count;
}

std::vector<const Viewpoint*> Plan::Viewpoints() const {
  std::vector<const Viewpoint*> all;
  for (const Strip& strip : strips) {
    for (const Viewpoint& viewpoint : strip.viewpoints) all.push_back(&viewpoint);
  }
  return all;
}

namespace {

ordered_json Vec(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

ordered_json CameraToJson(const Camera& camera) {
  ordered_json c;
  c["name"] = camera.name;
  c["width_px"] = camera.width_px;
  c["height_px"] = camera.height_px;
  c["focal_px"] = camera.FocalPx();
  c["fx_px"] = camera.FxPx();
  c["fy_px"] = camera.FyPx();
  c["cx_px"] = camera.cx_px;
  c["cy_px"] = camera.cy_px;
  c["sensor_width_mm"] = camera.sensor_width_mm;
  c["sensor_height_mm"] = camera.sensor_height_mm;
  c["focal_length_mm"] = camera.focal_length_mm;
  const BrownDistortion& d = camera.distortion;
  c["distortion"] = ordered_json{{"k1", d.k1}, {"k2", d.k2}, {"p1", d.p1}, {"p2", d.p2}, {"k3", d.k3}};
  return c;
}

Camera CameraFromJson(const JsonReader& c) {
  Camera camera = Camera::FromSensor(c.String("name", "custom"), c.Positive("sensor_width_mm"),
                                     c.Positive("sensor_height_mm"), c.Positive("focal_length_mm"),
                                     c.Integer("width_px"), c.Integer("height_px"));
  camera.cx_px = c.Number("cx_px", camera.cx_px);
  camera.cy_px = c.Number("cy_px", camera.cy_px);
  if (c.Has("distortion")) {
    const JsonReader d = c.Child("distortion");
    camera.distortion = {d.Number("k1", 0), d.Number("k2", 0), d.Number("p1", 0), d.Number("p2", 0),
                         d.Number("k3", 0)};
  }
  camera.Validate();
  return camera;
}

}  // namespace

double Round6(double value) {
  const double rounded = std::round(value * 1e6) / 1e6;
  return rounded == 0.0 ? 0.0 : rounded;
}

Eigen::Vector3d Round6(const Eigen::Vector3d& v) { return {Round6(v.x()), Round6(v.y()), Round6(v.z())}; }

void RoundForPlan(Viewpoint* viewpoint) {
  viewpoint->position_m = Round6(viewpoint->position_m);
  viewpoint->target_m = Round6(viewpoint->target_m);
  viewpoint->heading_deg = Round6(viewpoint->heading_deg);
  if (viewpoint->heading_deg >= 360.0) viewpoint->heading_deg = 0.0;
  viewpoint->pitch_deg = Round6(viewpoint->pitch_deg);
  viewpoint->distance_m = Round6(viewpoint->distance_m);
}

ordered_json PlanToJson(const Plan& plan) {
  ordered_json out;
  out["schema"] = "nook.plan";
  out["version"] = kPlanSchemaVersion;
  out["generator"] = plan.generator;
  out["mission_file"] = plan.mission_file.string();
  out["mission"] = plan.mission;
  out["proxy"] = ordered_json{{"path", plan.proxy.path.string()},
                              {"up", std::string(1, plan.proxy.up)},
                              {"unit_scale", plan.proxy.unit_scale},
                              {"offset_m", Vec(plan.proxy.offset_m)},
                              {"crs", plan.proxy.crs}};
  if (plan.proxy.allow_outside_files) out["proxy"]["allow_outside_files"] = true;
  // Only for the readers other than assimp, so plans of other proxies read as before.
  if (plan.proxy.format != MeshFormat::kAssimp && plan.proxy.format != MeshFormat::kAuto) {
    out["proxy"]["format"] = MeshFormatName(plan.proxy.format);
    if (!plan.proxy.lod.empty()) out["proxy"]["lod"] = plan.proxy.lod;
    if (plan.proxy.lod_error_m) out["proxy"]["lod_error_m"] = *plan.proxy.lod_error_m;
    if (plan.proxy.resolution_m > 0) out["proxy"]["resolution_m"] = plan.proxy.resolution_m;
    if (plan.proxy.extent) out["proxy"]["extent"] = *plan.proxy.extent;
    if (plan.proxy.format == MeshFormat::kPointCloud) {
      const ReconstructionSpec& r = plan.proxy.reconstruction;
      out["proxy"]["reconstruction"] = ordered_json{{"method", r.method}, {"resolution_m", r.resolution_m},
                                                    {"drop_classes", r.drop_classes}};
    }
  }
  if (plan.proxy.terrain) {
    out["proxy"]["terrain"] = ordered_json{{"path", plan.proxy.terrain->path.string()},
                                           {"resolution_m", plan.proxy.terrain->resolution_m},
                                           {"margin_m", plan.proxy.terrain->margin_m}};
  }
  out["camera"] = CameraToJson(plan.camera);
  const Requirements& r = plan.requirements;
  out["requirements"] = ordered_json{{"gsd_m", r.gsd_m}, {"side_overlap", r.side_overlap},
                                     {"forward_overlap", r.forward_overlap},
                                     {"min_clearance_m", r.min_clearance_m}};
  out["stand_off_m"] = plan.stand_off_m;
  out["objects"] = plan.objects;
  ordered_json strips = ordered_json::array();
  for (const Strip& strip : plan.strips) {
    ordered_json s;
    s["id"] = strip.id;
    s["object"] = strip.object;
    s["kind"] = strip.kind;
    s["face"] = strip.face;
    ordered_json viewpoints = ordered_json::array();
    for (const Viewpoint& v : strip.viewpoints) {
      viewpoints.push_back(ordered_json{{"id", v.id}, {"position_m", Vec(v.position_m)},
                                        {"heading_deg", v.heading_deg}, {"pitch_deg", v.pitch_deg},
                                        {"target_m", Vec(v.target_m)}, {"distance_m", v.distance_m}});
    }
    s["viewpoints"] = std::move(viewpoints);
    strips.push_back(std::move(s));
  }
  out["strips"] = std::move(strips);
  if (!plan.path.empty()) {
    ordered_json waypoints = ordered_json::array();
    for (const Waypoint& w : plan.path) {
      waypoints.push_back(ordered_json{{"position_m", Vec(w.position_m)}, {"heading_deg", w.heading_deg},
                                       {"pitch_deg", w.pitch_deg}, {"photo", w.photo},
                                       {"strip", w.strip}, {"viewpoint", w.viewpoint}});
    }
    out["path"] = ordered_json{{"waypoints", std::move(waypoints)}};
  }
  ordered_json warnings = ordered_json::array();
  for (const PlanWarning& w : plan.warnings) {
    warnings.push_back(ordered_json{{"object", w.object}, {"message", w.message}});
  }
  out["warnings"] = std::move(warnings);
  ordered_json stats = plan.stats;
  stats["strips"] = plan.strips.size();
  stats["viewpoints"] = plan.NumViewpoints();
  out["stats"] = std::move(stats);
  return out;
}

Plan PlanFromJson(const json& document, const std::string& source) {
  const JsonReader root(document, source);
  root.ExpectObject();
  if (root.String("schema") != "nook.plan") root.FailAt("schema", "must be \"nook.plan\"");
  const int version = root.Integer("version");
  if (version != kPlanSchemaVersion) {
    root.FailAt("version", "= " + std::to_string(version) + ": this nook reads version " +
                               std::to_string(kPlanSchemaVersion));
  }
  Plan plan;
  plan.generator = root.String("generator", "nook");
  plan.mission_file = root.String("mission_file", "");
  if (root.Has("mission")) plan.mission = document["mission"];
  const JsonReader proxy = root.Child("proxy");
  plan.proxy.path = proxy.String("path");
  plan.proxy.up = proxy.String("up", "z") == "y" ? 'y' : 'z';
  plan.proxy.unit_scale = proxy.Number("unit_scale", 1.0);
  if (proxy.Has("offset_m")) plan.proxy.offset_m = proxy.Vector3("offset_m");
  plan.proxy.crs = proxy.String("crs", "");
  plan.proxy.allow_outside_files = proxy.Bool("allow_outside_files", false);
  const std::string format = proxy.String("format", "auto");
  const std::optional<MeshFormat> read_format = MeshFormatFromName(format);
  if (!read_format) {
    proxy.FailAt("format", "= \"" + format + "\": must be \"auto\", \"assimp\", \"cityjson\", \"3dtiles\", \"osgb\", \"dem\" or \"points\"");
  }
  plan.proxy.format = *read_format;
  plan.proxy.lod = proxy.String("lod", "");
  plan.proxy.lod_error_m = proxy.OptionalNumber("lod_error_m");
  plan.proxy.resolution_m = proxy.Number("resolution_m", 0.0);
  if (proxy.Has("extent")) {
    const std::vector<double> e = proxy.NumberList("extent");
    if (e.size() != 4) proxy.FailAt("extent", "must be [min_x, min_y, max_x, max_y]");
    plan.proxy.extent = std::array<double, 4>{e[0], e[1], e[2], e[3]};
  }
  if (proxy.Has("reconstruction")) {
    const JsonReader reconstruction = proxy.Child("reconstruction");
    ReconstructionSpec& r = plan.proxy.reconstruction;
    r.method = reconstruction.String("method", r.method);
    r.resolution_m = reconstruction.Number("resolution_m", r.resolution_m);
    if (reconstruction.Has("drop_classes")) {
      r.drop_classes.clear();
      for (double c : reconstruction.NumberList("drop_classes")) r.drop_classes.push_back(static_cast<int>(c));
    }
  }
  if (proxy.Has("terrain")) {
    const JsonReader terrain = proxy.Child("terrain");
    TerrainSource source;
    source.path = terrain.String("path");
    source.resolution_m = terrain.Number("resolution_m", 0.0);
    source.margin_m = terrain.Number("margin_m", source.margin_m);
    plan.proxy.terrain = source;
  }
  plan.camera = CameraFromJson(root.Child("camera"));
  const JsonReader requirements = root.Child("requirements");
  plan.requirements.gsd_m = requirements.Positive("gsd_m");
  plan.requirements.side_overlap = requirements.Number("side_overlap", 0.5);
  plan.requirements.forward_overlap = requirements.Number("forward_overlap", 0.7);
  plan.requirements.min_clearance_m = requirements.Number("min_clearance_m", 3.0);
  plan.stand_off_m = root.Number("stand_off_m", plan.camera.DistanceForGsd(plan.requirements.gsd_m));
  if (root.Has("objects")) plan.objects = document["objects"];
  const JsonReader strips = root.Child("strips");
  for (size_t i = 0; i < strips.Size(); ++i) {
    const JsonReader s = strips.Element(i);
    Strip strip;
    strip.id = s.String("id");
    strip.object = s.Integer("object", -1);
    strip.kind = s.String("kind", "");
    strip.face = s.Integer("face", -1);
    const JsonReader viewpoints = s.Child("viewpoints");
    for (size_t k = 0; k < viewpoints.Size(); ++k) {
      const JsonReader v = viewpoints.Element(k);
      Viewpoint viewpoint;
      viewpoint.id = v.String("id", strip.id + "_v" + std::to_string(k));
      viewpoint.position_m = v.Vector3("position_m");
      viewpoint.heading_deg = v.Number("heading_deg");
      viewpoint.pitch_deg = v.InRange("pitch_deg", -90, 90, false);
      viewpoint.target_m = v.Has("target_m") ? v.Vector3("target_m")
                                             : Eigen::Vector3d(viewpoint.position_m +
                                                               ViewDirection(viewpoint.heading_deg, viewpoint.pitch_deg));
      viewpoint.distance_m = v.Number("distance_m", (viewpoint.target_m - viewpoint.position_m).norm());
      strip.viewpoints.push_back(viewpoint);
    }
    plan.strips.push_back(std::move(strip));
  }
  if (root.Has("path")) {
    const JsonReader waypoints = root.Child("path").Child("waypoints");
    for (size_t i = 0; i < waypoints.Size(); ++i) {
      const JsonReader w = waypoints.Element(i);
      Waypoint waypoint;
      waypoint.position_m = w.Vector3("position_m");
      waypoint.heading_deg = w.Number("heading_deg", 0);
      waypoint.pitch_deg = w.Number("pitch_deg", 0);
      waypoint.photo = w.Bool("photo", false);
      waypoint.strip = w.String("strip", "");
      waypoint.viewpoint = w.String("viewpoint", "");
      // A leg longer than kMaxLegM is a frame mistake (core/limits.h), and the preflight's segment
      // checks step along every leg.
      if (!plan.path.empty() && (waypoint.position_m - plan.path.back().position_m).norm() > kMaxLegM) {
        std::ostringstream message;
        message << "is " << (waypoint.position_m - plan.path.back().position_m).norm()
                << " m from the previous waypoint; a leg is at most " << kMaxLegM << " m (docs/limits.md)";
        w.FailAt("position_m", message.str());
      }
      plan.path.push_back(waypoint);
    }
  }
  if (root.Has("warnings")) {
    const JsonReader warnings = root.Child("warnings");
    for (size_t i = 0; i < warnings.Size(); ++i) {
      const JsonReader w = warnings.Element(i);
      plan.warnings.push_back({w.Integer("object", -1), w.String("message", "")});
    }
  }
  if (root.Has("stats")) plan.stats = document["stats"];
  return plan;
}

void WritePlan(const Plan& plan, const fs::path& path) {
  WriteFileAtomically(path, PlanToJson(plan).dump(1) + "\n");
}

Plan ReadPlan(const fs::path& path) {
  const json document = ReadJsonFile(path, "plan file", kMaxPlanBytes);
  Plan plan = PlanFromJson(document, path.string());
  // A relative proxy path is relative to the plan file (hand-edited plans).
  if (plan.proxy.path.is_relative()) plan.proxy.path = (path.parent_path() / plan.proxy.path).lexically_normal();
  if (plan.proxy.terrain && plan.proxy.terrain->path.is_relative()) {
    plan.proxy.terrain->path = (path.parent_path() / plan.proxy.terrain->path).lexically_normal();
  }
  return plan;
}

Mission MissionOfPlan(const Plan& plan, std::string* problem) {
  if (problem) problem->clear();
  if (plan.mission.is_object() && !plan.mission.empty()) {
    json document = plan.mission;
    if (document.contains("proxy") && document["proxy"].is_object()) document["proxy"]["path"] = plan.proxy.path.string();
    try {
      return ParseMission(document, plan.mission_file.empty() ? fs::path("plan.mission") : plan.mission_file);
    } catch (const Error& error) {
      if (problem) *problem = std::string("the plan's mission does not parse: ") + error.what();
    }
  } else if (problem) {
    *problem = "the plan holds no mission";
  }
  Mission mission;
  mission.file = plan.mission_file;
  mission.proxy = plan.proxy;
  mission.camera = plan.camera;
  mission.requirements = plan.requirements;
  return mission;
}

}  // namespace nook
