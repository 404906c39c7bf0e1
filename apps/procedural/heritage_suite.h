// A seeded generator of heritage-like buildings for the generalisation suite (issue #13): shapes
// the planner was not tuned on, each with the hand-written objects a user would define for it.
//
// Families (instance i is family i mod 9, its dimensions drawn from the seed):
//   tiered_tower   2-4 square tiers, each with a hipped eave skirt, a pyramid roof on top;
//   gabled_house   a gable-roofed hall with a chimney and a dormer box on the roof;
//   domed_drum     a polygonal drum with a stepped dome (rings) and a lantern;
//   bell_tower     a square shaft with an overhanging belfry storey and a pyramid roof;
//   stepped_terrace 2-4 storeys stepping back, flat roofs (terraces) at every level;
//   gate_wall      a long wall with two square gate towers, crenel-free parapet tops;
//   hipped_house   a hipped roof (short ridge or pyramid) with 1-2 gabled or shed dormers and
//                  1-2 chimneys through it;
//   open_belfry    a square shaft under an open belfry: corner piers, arched or square openings
//                  through all four sides (reveals modelled), a floor inside, a cornice (soffit)
//                  and a pyramid roof;
//   arcaded_courtyard four wings round an open court, flat or low-pitched roofs, an arcade on
//                  the court's ground floor (piers, a walkway with its ceiling and back wall).
// Ground: a slab around the building, flat or sloping (the second nine of every eighteen
// instances slope, 3-8 %).
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace nook::procedural {

struct SuiteInstance {
  std::string name;    // "NN_family"
  std::string family;
  Mesh mesh;
  nlohmann::ordered_json objects;  // hand-written objects (bodies with top) for the instance
  Eigen::Vector3d takeoff_m = Eigen::Vector3d::Zero();
  bool sloping = false;
};

// Instance `index` of the suite drawn from `seed` (deterministic).
SuiteInstance BuildSuiteInstance(int index, uint64_t seed);

// Writes `count` instances into `out_dir`/NAME/ (model.obj, mission_auto.json, mission_objects.json:
// dji_p4rtk, `gsd_m`, clearance 3 m) and returns their folders.
std::vector<std::filesystem::path> WriteSuite(const std::filesystem::path& out_dir, int count, uint64_t seed,
                                              double gsd_m);

}  // namespace nook::procedural
