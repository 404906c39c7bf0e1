// `city_wall`: a segment of a Ming city wall in the spirit of Ping Yao: 12 m high, 10 m thick at the
// base with battered faces, running 125 m west-east and turning 90 degrees north at a corner watch
// tower; crenellated parapet on the outer (south and east) edge, a low parapet on the inner edge, an
// arched gate passage with a two-storey gate tower above it.
#include <cmath>
#include <string>

#include "apps/procedural/asset_model.h"

namespace nook::procedural {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHeight_m = 12.0;
constexpr double kHalfBase_m = 5.0;  // half thickness at the foot
constexpr double kHalfTop_m = 4.0;   // half thickness at the top: a 1 m batter on each face
// Centreline: from the west end along +X to the corner, then north along +Y to the north end.
const Eigen::Vector2d kCorner_m(57.5, -15.0);
constexpr double kWestEnd_m = -62.5;
constexpr double kNorthEnd_m = 25.0;
// Gate passage through the west-east run: centre, half width, springing height (semicircular arch).
constexpr double kGateX_m = -10.0;
constexpr double kGateHalfWidth_m = 3.0;
constexpr double kGateSpring_m = 5.0;
constexpr int kArchSegments = 12;

double HalfWidth(double z) { return kHalfBase_m - (kHalfBase_m - kHalfTop_m) * z / kHeight_m; }
// Face positions at height z: outer faces look south (-Y) and east (+X), inner faces north and west.
double SouthFaceY(double z) { return kCorner_m.y() - HalfWidth(z); }
double NorthFaceY(double z) { return kCorner_m.y() + HalfWidth(z); }
double EastFaceX(double z) { return kCorner_m.x() + HalfWidth(z); }
double WestFaceX(double z) { return kCorner_m.x() - HalfWidth(z); }

// One long face of the west-east run (outer: y = SouthFaceY, else NorthFaceY) with the gate opening.
void AddRunFace(MeshBuilder* builder, bool outer) {
  const Eigen::Vector3d outward(0, outer ? -1 : 1, 0);
  auto p = [&](double x, double z) { return Eigen::Vector3d(x, outer ? SouthFaceY(z) : NorthFaceY(z), z); };
  auto corner_x = [&](double z) { return outer ? EastFaceX(z) : WestFaceX(z); };
  const double g0 = kGateX_m - kGateHalfWidth_m, g1 = kGateX_m + kGateHalfWidth_m, h = kHeight_m;
  builder->AddQuadFacing(p(kWestEnd_m, 0), p(g0, 0), p(g0, h), p(kWestEnd_m, h), outward);
  builder->AddQuadFacing(p(g1, 0), p(corner_x(0), 0), p(corner_x(h), h), p(g1, h), outward);
  for (int k = 0; k < kArchSegments; ++k) {
    const double t0 = kPi * (1.0 - static_cast<double>(k) / kArchSegments);
    const double t1 = kPi * (1.0 - static_cast<double>(k + 1) / kArchSegments);
    const double x0 = kGateX_m + kGateHalfWidth_m * std::cos(t0),
                 z0 = kGateSpring_m + kGateHalfWidth_m * std::sin(t0);
    const double x1 = kGateX_m + kGateHalfWidth_m * std::cos(t1),
                 z1 = kGateSpring_m + kGateHalfWidth_m * std::sin(t1);
    builder->AddQuadFacing(p(x0, z0), p(x1, z1), p(x1, h), p(x0, h), outward);
  }
}

void AddGatePassage(MeshBuilder* builder) {
  builder->UseGroup("gate_passage");
  builder->UseMaterial("stone");
  auto p = [](double x, double z, bool south) {
    return Eigen::Vector3d(x, south ? SouthFaceY(z) : NorthFaceY(z), z);
  };
  for (const double side : {-1.0, 1.0}) {
    const double x = kGateX_m + side * kGateHalfWidth_m;
    builder->AddQuadFacing(p(x, 0, true), p(x, 0, false), p(x, kGateSpring_m, false),
                           p(x, kGateSpring_m, true), {-side, 0, 0});
  }
  for (int k = 0; k < kArchSegments; ++k) {
    const double t0 = kPi * k / kArchSegments, t1 = kPi * (k + 1) / kArchSegments;
    const double x0 = kGateX_m + kGateHalfWidth_m * std::cos(t0),
                 z0 = kGateSpring_m + kGateHalfWidth_m * std::sin(t0);
    const double x1 = kGateX_m + kGateHalfWidth_m * std::cos(t1),
                 z1 = kGateSpring_m + kGateHalfWidth_m * std::sin(t1);
    const Eigen::Vector3d inward(kGateX_m - 0.5 * (x0 + x1), 0, kGateSpring_m - 0.5 * (z0 + z1));
    builder->AddQuadFacing(p(x0, z0, true), p(x1, z1, true), p(x1, z1, false), p(x0, z0, false), inward);
  }
}

void AddWallBody(MeshBuilder* builder) {
  const double h = kHeight_m;
  builder->UseMaterial("brick");
  builder->UseGroup("wall_outer");
  AddRunFace(builder, true);
  builder->AddQuadFacing({EastFaceX(0), SouthFaceY(0), 0}, {EastFaceX(0), kNorthEnd_m, 0},
                         {EastFaceX(h), kNorthEnd_m, h}, {EastFaceX(h), SouthFaceY(h), h}, {1, 0, 0});
  builder->UseGroup("wall_inner");
  AddRunFace(builder, false);
  builder->AddQuadFacing({WestFaceX(0), NorthFaceY(0), 0}, {WestFaceX(0), kNorthEnd_m, 0},
                         {WestFaceX(h), kNorthEnd_m, h}, {WestFaceX(h), NorthFaceY(h), h}, {-1, 0, 0});
  // The segment's cut ends.
  builder->UseGroup("wall_ends");
  builder->AddQuadFacing({kWestEnd_m, SouthFaceY(0), 0}, {kWestEnd_m, NorthFaceY(0), 0},
                         {kWestEnd_m, NorthFaceY(h), h}, {kWestEnd_m, SouthFaceY(h), h}, {-1, 0, 0});
  builder->AddQuadFacing({EastFaceX(0), kNorthEnd_m, 0}, {WestFaceX(0), kNorthEnd_m, 0},
                         {WestFaceX(h), kNorthEnd_m, h}, {EastFaceX(h), kNorthEnd_m, h}, {0, 1, 0});
  // Walkway: the west-east strip (with the corner square) and the northward strip.
  builder->UseGroup("walkway");
  builder->UseMaterial("pavement");
  builder->AddQuad({kWestEnd_m, SouthFaceY(h), h}, {EastFaceX(h), SouthFaceY(h), h},
                   {EastFaceX(h), NorthFaceY(h), h}, {kWestEnd_m, NorthFaceY(h), h});
  builder->AddQuad({WestFaceX(h), NorthFaceY(h), h}, {EastFaceX(h), NorthFaceY(h), h},
                   {EastFaceX(h), kNorthEnd_m, h}, {WestFaceX(h), kNorthEnd_m, h});
}

constexpr double kTowerHalf_m = 3.8;  // corner tower: 7.6 m square on the corner of the walkway

void AddParapets(MeshBuilder* builder) {
  const double h = kHeight_m;
  builder->UseMaterial("brick");
  builder->UseGroup("crenellation");
  Parapet parapet;
  Frame south;
  south.origin_m = {kWestEnd_m, SouthFaceY(h), h};
  parapet.length_m = kCorner_m.x() - kTowerHalf_m - kWestEnd_m;
  AddCrenellatedParapet(builder, south, parapet);
  Frame east;
  east.origin_m = {EastFaceX(h), kCorner_m.y() + kTowerHalf_m, h};
  east.along = Eigen::Vector3d::UnitY();  // across = Z x Y = -X: inward
  parapet.length_m = kNorthEnd_m - (kCorner_m.y() + kTowerHalf_m);
  AddCrenellatedParapet(builder, east, parapet);
  // Low parapet along the inner edge.
  builder->UseGroup("parapet_inner");
  const Frame world;
  AddBox(builder, world, {kWestEnd_m, NorthFaceY(h) - 0.4, h}, {WestFaceX(h), NorthFaceY(h), h + 1.0});
  AddBox(builder, world, {WestFaceX(h), NorthFaceY(h), h}, {WestFaceX(h) + 0.4, kNorthEnd_m, h + 1.0});
}

// Gate tower: two timber storeys over the gate, a skirt eave between them and a hip roof.
const Polygon2& GateTowerFootprint() {
  static const Polygon2 footprint =
      Rectangle({kGateX_m - 9.0, kCorner_m.y() - 3.25}, {kGateX_m + 9.0, kCorner_m.y() + 3.25});
  return footprint;
}
constexpr double kGateLowerTop_m = kHeight_m + 5.5;
constexpr double kGateUpperFloor_m = kHeight_m + 7.0;
constexpr double kGateUpperTop_m = kHeight_m + 10.5;
constexpr double kGateRidge_m = kHeight_m + 14.0;

void AddGateTower(MeshBuilder* builder) {
  const Polygon2& lower = GateTowerFootprint();
  const Polygon2 upper = OffsetConvex(lower, 1.0);
  builder->UseGroup("gate_tower_wall");
  builder->UseMaterial("wood_lattice");
  builder->SetUvOrigin({0, 0, kHeight_m});
  AddLoft(builder, AtHeight(lower, kHeight_m), AtHeight(lower, kGateLowerTop_m));
  builder->SetUvOrigin({0, 0, kGateUpperFloor_m});
  AddLoft(builder, AtHeight(upper, kGateUpperFloor_m), AtHeight(upper, kGateUpperTop_m));
  builder->SetUvOrigin(Eigen::Vector3d::Zero());

  builder->UseGroup("gate_tower_eave");
  RoofSpec eave;
  eave.soffit_z_m = kGateLowerTop_m;
  eave.fascia_m = 0.35;
  eave.profile = {{1.1, kGateLowerTop_m + 0.7}, {2.5, kGateUpperFloor_m}};
  eave.corner_lift_m = 0.5;
  eave.soffit_inner = &lower;
  eave.top_material = "roof_tiles";
  eave.under_material = "wood";
  AddRoof(builder, OffsetConvex(lower, -1.5), eave);

  builder->UseGroup("gate_tower_roof");
  RoofSpec roof = eave;
  roof.soffit_z_m = kGateUpperTop_m;
  const Polygon2 outline = OffsetConvex(upper, -1.5);
  const double half_depth = 0.5 * (outline[3].y() - outline[0].y());
  roof.profile = {{1.2, kGateUpperTop_m + 0.8}, {half_depth, kGateRidge_m}};  // closes at the ridge
  roof.soffit_inner = &upper;
  AddRoof(builder, outline, roof);
}

GableHouse CornerTower() {
  GableHouse tower;
  tower.frame.origin_m = {kCorner_m.x(), kCorner_m.y(), kHeight_m};
  tower.length_m = 2 * kTowerHalf_m;
  tower.depth_m = 2 * kTowerHalf_m;
  tower.wall_height_m = 6.0;
  tower.rise_m = 2.8;
  tower.eave_overhang_m = 0.9;
  tower.gable_overhang_m = 0.4;
  return tower;
}

nlohmann::ordered_json CityWallObjects() {
  const double h = kHeight_m;
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  // The four battered faces as planes, counter-clockwise seen from the side they face.
  objects.push_back(PlaneObject("outer_face_south", {{kWestEnd_m, SouthFaceY(0), 0},
                                                     {EastFaceX(0), SouthFaceY(0), 0},
                                                     {EastFaceX(h), SouthFaceY(h), h},
                                                     {kWestEnd_m, SouthFaceY(h), h}}));
  objects.push_back(PlaneObject("outer_face_east", {{EastFaceX(0), SouthFaceY(0), 0},
                                                    {EastFaceX(0), kNorthEnd_m, 0},
                                                    {EastFaceX(h), kNorthEnd_m, h},
                                                    {EastFaceX(h), SouthFaceY(h), h}}));
  objects.push_back(PlaneObject("inner_face_north", {{WestFaceX(0), NorthFaceY(0), 0},
                                                     {kWestEnd_m, NorthFaceY(0), 0},
                                                     {kWestEnd_m, NorthFaceY(h), h},
                                                     {WestFaceX(h), NorthFaceY(h), h}}));
  objects.push_back(PlaneObject("inner_face_west", {{WestFaceX(0), kNorthEnd_m, 0},
                                                    {WestFaceX(0), NorthFaceY(0), 0},
                                                    {WestFaceX(h), NorthFaceY(h), h},
                                                    {WestFaceX(h), kNorthEnd_m, h}}));
  objects.push_back(FootprintBodyObject("gate_tower", GateTowerFootprint(), h, kGateUpperTop_m, true));
  const double t = kTowerHalf_m;
  objects.push_back(FootprintBodyObject(
      "corner_tower",
      Rectangle({kCorner_m.x() - t, kCorner_m.y() - t}, {kCorner_m.x() + t, kCorner_m.y() + t}), h,
      h + CornerTower().wall_height_m, true));
  // The crenellations: along the merlons' outer faces at merlon height.
  const double zc = h + 1.2 + 0.45;
  objects.push_back(LineObject("crenellation_south", {kWestEnd_m + 1.0, SouthFaceY(h), zc},
                               {kCorner_m.x() - t - 1.0, SouthFaceY(h), zc}));
  objects.push_back(LineObject("crenellation_east", {EastFaceX(h), kCorner_m.y() + t + 1.0, zc},
                               {EastFaceX(h), kNorthEnd_m - 1.0, zc}));
  const Polygon2 outline = OffsetConvex(OffsetConvex(GateTowerFootprint(), 1.0), -1.5);
  const double ridge_half = 0.5 * (outline[1].x() - outline[0].x()) - 0.5 * (outline[3].y() - outline[0].y());
  objects.push_back(LineObject("gate_tower_ridge", {kGateX_m - ridge_half, kCorner_m.y(), kGateRidge_m},
                               {kGateX_m + ridge_half, kCorner_m.y(), kGateRidge_m}));
  return objects;
}

}  // namespace

AssetModel BuildCityWall() {
  AssetModel model;
  model.name = "city_wall";
  MeshBuilder builder;
  AddTexturedMaterial(&builder, &model.textures, "brick", 4.0, [] {
    BrickStyle style;  // large grey Ming bricks, 0.4 x 0.1 m
    style.bricks_per_row = 10;
    style.courses = 40;
    style.mortar_m = 0.012;
    style.brick_rgb = {0.45f, 0.44f, 0.42f};
    style.brick_alt_rgb = {0.38f, 0.36f, 0.33f};
    style.seed = 201;
    return MakeBrickTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "stone", 4.0, [] {
    BlockStyle style;
    style.base_rgb = {0.60f, 0.58f, 0.54f};
    style.seed = 202;
    return MakeBlockTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "pavement", 6.0, [] {
    BlockStyle style;  // brick-and-flag paving
    style.tile_m = 6.0;
    style.rows = 12;
    style.min_blocks_per_row = 8;
    style.max_blocks_per_row = 12;
    style.joint_m = 0.018;
    style.base_rgb = {0.50f, 0.49f, 0.47f};
    style.moss = 0.3f;
    style.seed = 203;
    return MakeBlockTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "roof_tiles", 4.0, [] {
    RoofTileStyle style;  // grey fired clay
    style.seed = 204;
    return MakeRoofTileTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "wood_lattice", 4.0, [] {
    LatticeStyle style;
    style.seed = 205;
    return MakeLatticeTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "wood", 4.0, [] {
    WoodStyle style;
    style.seed = 206;
    return MakeWoodTexture(style, kTextureSizePx);
  });

  AddWallBody(&builder);
  AddGatePassage(&builder);
  AddParapets(&builder);
  AddGateTower(&builder);
  const GableHouse corner = CornerTower();
  builder.UseGroup("corner_tower_wall");
  builder.UseMaterial("brick");
  AddGableWalls(&builder, corner);
  builder.UseGroup("corner_tower_roof");
  builder.UseMaterial("roof_tiles");
  AddGableRoof(&builder, corner);
  AddGround(&builder, 20.0, "pavement");
  model.mesh = builder.TakeMesh();
  model.mission = MissionFile("city_wall", {676000.0, 4120000.0, 740.0}, "EPSG:32649", 0.005,
                              CityWallObjects(), {-30.0, -32.0, 0.0});
  return model;
}

}  // namespace nook::procedural
