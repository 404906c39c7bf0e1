// The plan: the one artifact every stage after planning reads (plan.json). Renderer, evaluation
// and ortho depend on this model, not on the planner, so a baseline or a hand-edited plan.json
// runs through them the same way. README.md "plan.json" documents the schema.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/mission.h"
#include "core/pose.h"

namespace nook {

constexpr int kPlanSchemaVersion = 1;

// One planned photo (paper Eq. 2: position p + IN * d, looking along -IN at the target).
struct Viewpoint {
  std::string id;  // "o1_s03_v007": object 1, strip 3, shot 7
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // proxy frame
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();  // the surface point it photographs
  double distance_m = 0.0;                              // |target - position|

  CameraPose Pose() const { return {position_m, heading_deg, pitch_deg}; }
};

// An elementary strip unit: viewpoints flown at one altitude along one structure line.
struct Strip {
  std::string id;       // "o1_s03"
  int object = -1;      // index into Plan::objects (and Mission::objects); -1 for baselines
  std::string kind;     // "facade", "top", "line", "point", "convergent", "orbit", "grid", ...
  int face = -1;        // body face index, -1 when not a body face
  std::vector<Viewpoint> viewpoints;
};

// A waypoint of the flown path (the path stage adds them; empty in a plan without a path).
struct Waypoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double heading_deg = 0.0;
  double pitch_deg = 0.0;
  bool photo = false;
  std::string strip;      // strip id, "" for transition points
  std::string viewpoint;  // viewpoint id when photo
};

struct PlanWarning {
  int object = -1;  // -1 when mission-wide
  std::string message;
};

struct Plan {
  std::filesystem::path mission_file;  // absolute
  nlohmann::json mission;              // the mission document, so later stages need nothing else
  ProxySpec proxy;
  Camera camera;
  Requirements requirements;
  double stand_off_m = 0.0;            // 0 when unknown (a hand-made plan): see StandOffM()
  std::string generator = "nook";    // "nook" or a baseline name ("orbit", ...)
  nlohmann::json objects = nlohmann::json::array();  // per object: what it resolved to
  std::vector<Strip> strips;
  std::vector<Waypoint> path;
  std::vector<PlanWarning> warnings;
  nlohmann::json stats = nlohmann::json::object();   // flight statistics (path stage)

  // The stand-off the plan is flown at: its own, or d = f_px x GSD when it states none. The one
  // fallback every stage uses.
  double StandOffM() const { return stand_off_m > 0 ? stand_off_m : camera.DistanceForGsd(requirements.gsd_m); }

  int NumViewpoints() const;
  // All viewpoints in strip order.
  std::vector<const Viewpoint*> Viewpoints() const;
};

// Serialises deterministically (fixed key order, shortest round-trip numbers): the same plan gives
// byte-identical text.
// plan.json keeps micrometres and micro-degrees: short, stable text (-0 written as 0).
double Round6(double value);
Eigen::Vector3d Round6(const Eigen::Vector3d& v);
// A viewpoint as plan.json stores it: position, target, angles and distance rounded by Round6,
// heading in [0, 360).
void RoundForPlan(Viewpoint* viewpoint);

nlohmann::ordered_json PlanToJson(const Plan& plan);
Plan PlanFromJson(const nlohmann::json& json, const std::string& source);

// plan.json on disk; WritePlan writes atomically. ReadPlan throws nook::InputError naming the file
// and the field.
void WritePlan(const Plan& plan, const std::filesystem::path& path);

// The mission a plan was made for, as stored in plan.mission (its proxy path replaced by
// plan.proxy's, resolved when the plan was written, so a moved mission file does not matter).
// When the plan holds no mission or it does not parse (`problem` says which, else it is
// cleared), a mission of the plan's own camera, requirements and proxy, default limits, no objects.
Mission MissionOfPlan(const Plan& plan, std::string* problem = nullptr);
Plan ReadPlan(const std::filesystem::path& path);

}  // namespace nook
