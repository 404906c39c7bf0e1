// `courtyard`: a 60 x 40 m block of four courtyard houses (siheyuan) in the spirit of old Beijing:
// per courtyard a main hall on the north, east and west side halls, a south house on the street, a
// gate in the south-east corner and walls closing the corners; single storey, gable roofs, alleys
// (hutong) 3 m wide between the courtyards.
#include <algorithm>
#include <cmath>
#include <string>

#include "apps/procedural/asset_model.h"

namespace nook::procedural {

namespace {

constexpr double kCourtWidth_m = 28.5;  // x
constexpr double kCourtDepth_m = 18.5;  // y
constexpr double kAlley_m = 3.0;
constexpr double kWallHeight_m = 3.2;
constexpr double kWallThickness_m = 0.5;
constexpr double kGate0_m = 24.0, kGate1_m = 26.4;  // gate opening in the south wall (local x)

// South-west corner of courtyard i (0..3) in the proxy frame.
Eigen::Vector2d CourtOrigin(int i) {
  const double x = (i % 2 == 0) ? -kCourtWidth_m - kAlley_m / 2 : kAlley_m / 2;
  const double y = (i < 2) ? -kCourtDepth_m - kAlley_m / 2 : kAlley_m / 2;
  return {x, y};
}

struct Hall {
  std::string name;  // "main_hall", "south_house", "west_hall", "east_hall"
  GableHouse house;
  double facade_side;  // +1 / -1: the across side that faces the courtyard
};

// The four halls of a courtyard whose south-west corner is `o`.
std::vector<Hall> Halls(const Eigen::Vector2d& o) {
  auto make = [&](double cx, double cy, bool along_x, double length, double depth, double wall, double rise,
                  double overhang) {
    GableHouse h;
    h.frame.origin_m = {o.x() + cx, o.y() + cy, 0.0};
    h.frame.along = along_x ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    h.length_m = length;
    h.depth_m = depth;
    h.wall_height_m = wall;
    h.rise_m = rise;
    h.eave_overhang_m = overhang;
    return h;
  };
  const double w = kCourtWidth_m, d = kCourtDepth_m;
  return {
      {"main_hall", make(14.25, d - 3.2, true, 16.5, 6.4, 4.6, 2.8, 1.0), -1.0},
      {"south_house", make(11.5, 2.3, true, 23.0, 4.6, 3.8, 2.0, 0.8), 1.0},
      {"west_hall", make(2.3, 9.1, false, 5.4, 4.6, 4.0, 2.2, 0.8), -1.0},  // across = -X
      {"east_hall", make(w - 2.3, 9.1, false, 5.4, 4.6, 4.0, 2.2, 0.8), 1.0},
  };
}

// Lattice front towards the courtyard and lacquered posts before it.
void AddFacade(MeshBuilder* builder, const Hall& hall, const std::string& columns_group) {
  const GableHouse& h = hall.house;
  const double a = h.length_m / 2 - 0.4, c0 = hall.facade_side * h.depth_m / 2;
  const double c1 = c0 + hall.facade_side * 0.12;
  builder->UseMaterial("wood_lattice");
  builder->AddQuadFacing(
      h.frame.ToWorld(-a, c1, 0), h.frame.ToWorld(a, c1, 0), h.frame.ToWorld(a, c1, h.wall_height_m - 0.1),
      h.frame.ToWorld(-a, c1, h.wall_height_m - 0.1), h.frame.Direction(0, hall.facade_side, 0));
  AddBox(builder, h.frame, {-a, std::min(c0, c1), 0}, {a, std::max(c0, c1), h.wall_height_m - 0.1},
         kBoxTop | kBoxMinA | kBoxMaxA);
  builder->UseGroup(columns_group);
  builder->UseMaterial("wood");
  const int posts = std::max(2, static_cast<int>(h.length_m / 3.3) + 1);
  const double pc = c1 + hall.facade_side * 0.25;
  // Up into the roof slab, which slopes below the wall top beyond the walls.
  const double top =
      h.wall_height_m - h.rise_m * (std::abs(pc) - h.depth_m / 2) / (h.depth_m / 2) + 0.5 * h.thickness_m;
  for (int k = 0; k < posts; ++k) {
    const double pa = -a + 0.15 + (2 * a - 0.3) * k / (posts - 1);
    AddBox(builder, h.frame, {pa - 0.16, std::min(c1, pc), 0}, {pa + 0.16, std::max(c1, pc), top}, kBoxSides);
  }
}

void AddCourtyard(MeshBuilder* builder, int index) {
  const std::string prefix = "courtyard" + std::to_string(index + 1) + "_";
  const Eigen::Vector2d o = CourtOrigin(index);
  for (const Hall& hall : Halls(o)) {
    builder->UseGroup(prefix + hall.name + "_wall");
    builder->UseMaterial("brick");
    AddGableWalls(builder, hall.house);
    AddFacade(builder, hall, prefix + "columns");
    builder->UseGroup(prefix + hall.name + "_roof");
    builder->UseMaterial("roof_tiles");
    AddGableRoof(builder, hall.house);
  }
  // Walls closing the corners between the halls, and the gate.
  builder->UseGroup(prefix + "enclosure");
  builder->UseMaterial("brick");
  const double w = kCourtWidth_m, d = kCourtDepth_m, t = kWallThickness_m, h = kWallHeight_m;
  Frame local;
  local.origin_m = {o.x(), o.y(), 0.0};
  // (x0, y0, x1, y1) in the courtyard's frame, and the faces to draw: a face against a hall or
  // another wall box is left out (it would be hidden, or coplanar with the hall's wall).
  struct WallBox {
    double x0, y0, x1, y1;
    unsigned faces;
  };
  const WallBox boxes[] = {
      {23.0, 0.0, kGate0_m, t, kBoxNoBottom & ~kBoxMinA},         // south, west of the gate
      {kGate1_m, 0.0, w, t, kBoxNoBottom},                        // south, east of the gate
      {0.0, 4.6, t, 6.4, kBoxNoBottom & ~(kBoxMinC | kBoxMaxC)},  // west, between the houses
      {0.0, 11.8, t, d, kBoxNoBottom & ~kBoxMinC},                // west, north of the west hall
      {w - t, t, w, 6.4, kBoxNoBottom & ~(kBoxMinC | kBoxMaxC)},  // east, south of the east hall
      {w - t, 11.8, w, d, kBoxNoBottom & ~kBoxMinC},              // east, north of the east hall
      {t, d - t, 6.0, d, kBoxNoBottom & ~(kBoxMinA | kBoxMaxA)},  // north, west of the main hall
      {22.5, d - t, w - t, d, kBoxNoBottom & ~(kBoxMinA | kBoxMaxA)},
  };
  for (const WallBox& b : boxes) AddBox(builder, local, {b.x0, b.y0, 0.0}, {b.x1, b.y1, h}, b.faces);
  builder->UseGroup(prefix + "gate");
  builder->UseMaterial("wood");
  AddBox(builder, local, {kGate0_m, 0.15, 0.0}, {kGate1_m, 0.3, 2.9}, kBoxNoBottom);  // closed gate leaves
  GableHouse gate;
  gate.frame.origin_m = {o.x() + 0.5 * (kGate0_m + kGate1_m), o.y() + t / 2, 0.0};
  gate.length_m = kGate1_m - kGate0_m + 0.6;
  gate.depth_m = 1.4;
  gate.wall_height_m = h + 0.3;
  gate.rise_m = 0.7;
  gate.eave_overhang_m = 0.4;
  gate.gable_overhang_m = 0.0;
  gate.thickness_m = 0.2;
  builder->UseMaterial("roof_tiles");
  AddGableRoof(builder, gate);
}

nlohmann::ordered_json CourtyardObjects() {
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  const double half_x = kCourtWidth_m + kAlley_m / 2, half_y = kCourtDepth_m + kAlley_m / 2;
  // Up to the main halls' ridges: the facade strips then fly above the 3 m clearance, and the top
  // strips cover every roof from above.
  const double block_top_z = Halls(CourtOrigin(0))[0].house.RidgeTopZ() + 0.3;
  objects.push_back(
      FootprintBodyObject("block", Rectangle({-half_x, -half_y}, {half_x, half_y}), 0.0, block_top_z, true));
  for (int i = 0; i < 4; ++i) {
    const GableHouse main = Halls(CourtOrigin(i))[0].house;
    const double ridge_z = main.RidgeTopZ() + 0.3;  // top of the ridge beam
    const double a = main.length_m / 2;
    const std::string prefix = "courtyard" + std::to_string(i + 1) + "_";
    objects.push_back(LineObject(prefix + "main_hall_ridge", main.frame.ToWorld(-a, 0, ridge_z),
                                 main.frame.ToWorld(a, 0, ridge_z)));
    // The main hall's lattice front, photographed obliquely from above the courtyard.
    nlohmann::ordered_json facade =
        LineObject(prefix + "main_hall_facade", main.frame.ToWorld(-a + 1.0, -main.depth_m / 2 - 0.12, 2.3),
                   main.frame.ToWorld(a - 1.0, -main.depth_m / 2 - 0.12, 2.3));
    facade["pitch_deg"] = -35.0;
    objects.push_back(facade);
  }
  return objects;
}

}  // namespace

AssetModel BuildCourtyard() {
  AssetModel model;
  model.name = "courtyard";
  MeshBuilder builder;
  AddTexturedMaterial(&builder, &model.textures, "brick", 4.0, [] {
    BrickStyle style;  // grey 0.25 x 0.0625 m bricks
    style.seed = 301;
    return MakeBrickTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "roof_tiles", 4.0, [] {
    RoofTileStyle style;
    style.base_rgb = {0.30f, 0.31f, 0.33f};
    style.seed = 302;
    return MakeRoofTileTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "wood_lattice", 4.0, [] {
    LatticeStyle style;
    style.frame_rgb = {0.50f, 0.13f, 0.09f};
    style.beam_rgb = {0.14f, 0.27f, 0.44f};
    style.seed = 303;
    return MakeLatticeTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "wood", 4.0, [] {
    WoodStyle style;
    style.seed = 304;
    return MakeWoodTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "pavement", 6.0, [] {
    BlockStyle style;
    style.tile_m = 6.0;
    style.rows = 12;
    style.min_blocks_per_row = 8;
    style.max_blocks_per_row = 12;
    style.joint_m = 0.018;
    style.base_rgb = {0.52f, 0.51f, 0.49f};
    style.moss = 0.3f;
    style.seed = 305;
    return MakeBlockTexture(style, kTextureSizePx);
  });
  for (int i = 0; i < 4; ++i) AddCourtyard(&builder, i);
  AddGround(&builder, 20.0, "pavement");
  model.mesh = builder.TakeMesh();
  model.mission = MissionFile("courtyard", {448000.0, 4418000.0, 45.0}, "EPSG:32650", 0.005,
                              CourtyardObjects(), {0.0, -32.0, 0.0});
  return model;
}

}  // namespace nook::procedural
