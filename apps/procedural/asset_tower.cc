// `tower`: a five-storey octagonal pavilion tower in the spirit of the Yellow Crane Tower (Wuhan):
// a 40 x 40 x 4 m stone terrace with stairs, five timber storeys stepping back, four flared eave
// skirts with upturned corners, an octagonal pyramid roof and a finial, about 55 m tall.
#include <cmath>
#include <string>

#include "apps/procedural/asset_model.h"

namespace nook::procedural {

namespace {

constexpr int kSides = 8;
constexpr double kRotationDeg = 22.5;  // first corner at bearing 22.5 deg: faces look N, E, S, W
constexpr double kTerraceHalf_m = 20.0;
constexpr double kTerraceHeight_m = 4.0;
constexpr int kStoreys = 5;
// Per storey: wall apothem (centre to wall face), floor height, wall top (= eave soffit) height, and
// how far its eave sticks out beyond the wall.
constexpr double kApothem_m[kStoreys] = {12.5, 11.0, 9.5, 8.0, 6.5};
constexpr double kFloor_m[kStoreys] = {4.0, 14.5, 23.0, 31.0, 38.5};
constexpr double kWallTop_m[kStoreys] = {12.0, 21.0, 29.0, 36.5, 43.5};
constexpr double kOverhang_m[kStoreys] = {3.0, 2.8, 2.6, 2.5, 2.6};
constexpr double kFascia_m = 0.45;
constexpr double kCornerLift_m = 0.8;
// Top roof: (inset from the eave edge, height) of its flare rings; the apex closes it at 51 m.
constexpr double kTopRing1[2] = {2.2, 44.9};
constexpr double kTopRing2[2] = {5.2, 47.2};
constexpr double kApex_m = 51.0;

double TopRoofApothem() { return kApothem_m[kStoreys - 1] + kOverhang_m[kStoreys - 1]; }

Polygon2 Octagon(double apothem_m) {
  return RegularPolygon(kSides, Eigen::Vector2d::Zero(), RadiusFromApothem(kSides, apothem_m), kRotationDeg);
}

// Eave skirt above storey i (i < kStoreys - 1): from the eave edge up to storey i+1's wall foot.
RoofSpec EaveSpec(int i, const Polygon2* wall) {
  RoofSpec spec;
  spec.soffit_z_m = kWallTop_m[i];
  spec.fascia_m = kFascia_m;
  const double top_inset = kApothem_m[i] + kOverhang_m[i] - kApothem_m[i + 1];
  const double edge_z = kWallTop_m[i] + kFascia_m;
  // Flared: shallow at the edge, steeper towards the wall.
  spec.profile = {{0.45 * top_inset, edge_z + 0.3 * (kFloor_m[i + 1] - edge_z)},
                  {top_inset, kFloor_m[i + 1]}};
  spec.corner_lift_m = kCornerLift_m;
  spec.soffit_inner = wall;
  spec.top_material = "roof_tiles";
  spec.under_material = "wood";
  return spec;
}

RoofSpec TopRoofSpec(const Polygon2* wall) {
  RoofSpec spec;
  spec.soffit_z_m = kWallTop_m[kStoreys - 1];
  spec.fascia_m = kFascia_m;
  spec.profile = {{kTopRing1[0], kTopRing1[1]}, {kTopRing2[0], kTopRing2[1]}, {TopRoofApothem(), kApex_m}};
  spec.corner_lift_m = kCornerLift_m;
  spec.soffit_inner = wall;
  spec.top_material = "roof_tiles";
  spec.under_material = "wood";
  return spec;
}

void AddTerrace(MeshBuilder* builder) {
  const double h = kTerraceHalf_m;
  builder->UseGroup("terrace");
  builder->UseMaterial("stone");
  const Polygon2 square = Rectangle({-h, -h}, {h, h});
  AddLoft(builder, AtHeight(square, 0.0), AtHeight(square, kTerraceHeight_m));
  builder->UseMaterial("pavement");
  builder->AddQuad({-h, -h, kTerraceHeight_m}, {h, -h, kTerraceHeight_m}, {h, h, kTerraceHeight_m},
                   {-h, h, kTerraceHeight_m});

  // Balustrade along the terrace edge, open where the stairs arrive (|x| < 5 on the south side).
  builder->UseGroup("terrace_balustrade");
  builder->UseMaterial("stone");
  const double t = 0.35, z0 = kTerraceHeight_m, z1 = kTerraceHeight_m + 0.9;
  const Frame world;
  AddBox(builder, world, {-h, h - t, z0}, {h, h, z1});
  AddBox(builder, world, {-h, -h + t, z0}, {-h + t, h - t, z1});
  AddBox(builder, world, {h - t, -h + t, z0}, {h, h - t, z1});
  AddBox(builder, world, {-h, -h, z0}, {-5.0, -h + t, z1});
  AddBox(builder, world, {5.0, -h, z0}, {h, -h + t, z1});

  // Stairs up the south face: 8 steps of 0.5 m x 0.7 m, 10 m wide.
  builder->UseGroup("stairs");
  Frame stairs;
  stairs.origin_m = {0.0, -h - 8 * 0.7, 0.0};
  stairs.along = Eigen::Vector3d::UnitY();
  AddStairs(builder, stairs, 8, kTerraceHeight_m / 8, 0.7, 10.0);
}

void AddStorey(MeshBuilder* builder, int i) {
  const std::string storey = "storey" + std::to_string(i + 1);
  const Polygon2 wall = Octagon(kApothem_m[i]);
  builder->UseGroup(storey + "_wall");
  builder->UseMaterial("wood_lattice");
  builder->SetUvOrigin({0.0, 0.0, kFloor_m[i]});  // the lattice pattern's dado at the floor
  AddLoft(builder, AtHeight(wall, kFloor_m[i]), AtHeight(wall, kWallTop_m[i]));
  builder->SetUvOrigin(Eigen::Vector3d::Zero());

  // A lacquered column at every corner, standing a little proud of the wall.
  builder->UseGroup(storey + "_columns");
  builder->UseMaterial("wood");
  for (const Eigen::Vector2d& corner : wall) {
    const Eigen::Vector2d center = corner * (1.0 + 0.2 / corner.norm());
    const double bearing = std::atan2(center.x(), center.y()) * 180.0 / 3.14159265358979323846;
    // Upper storeys' columns start inside the eave below, whose slope drops away from the wall.
    const double foot = i == 0 ? kFloor_m[i] : kFloor_m[i] - 1.0;
    AddPrism(builder, RegularPolygon(4, center, 0.5, bearing), foot, kWallTop_m[i], false, false);
  }

  if (i + 1 < kStoreys) {
    builder->UseGroup("eave" + std::to_string(i + 1));
    const Polygon2 outline = Octagon(kApothem_m[i] + kOverhang_m[i]);
    AddRoof(builder, outline, EaveSpec(i, &wall));
  } else {
    builder->UseGroup("roof");
    AddRoof(builder, Octagon(TopRoofApothem()), TopRoofSpec(&wall));
  }
}

void AddFinial(MeshBuilder* builder) {
  builder->UseGroup("finial");
  builder->UseMaterial("roof_tiles");
  // (radius, height) of a gourd-shaped finial on the apex.
  const double profile[][2] = {{0.7, 50.2}, {0.7, 51.8},  {1.1, 52.3}, {1.1, 52.9},
                               {0.6, 53.4}, {0.25, 53.8}, {0.1, 55.0}};
  Ring previous;
  for (const auto& [radius, z] : profile) {
    const Ring ring = AtHeight(RegularPolygon(kSides, Eigen::Vector2d::Zero(), radius, kRotationDeg), z);
    if (!previous.empty()) AddLoft(builder, previous, ring);
    previous = ring;
  }
  AddCap(builder, previous, true);
}

nlohmann::ordered_json TowerObjects() {
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  const double h = kTerraceHalf_m;
  objects.push_back(
      FootprintBodyObject("terrace", Rectangle({-h, -h}, {h, h}), 0.0, kTerraceHeight_m, false));
  for (int i = 0; i < kStoreys; ++i) {
    objects.push_back(RegularBodyObject("storey" + std::to_string(i + 1), kSides, Eigen::Vector2d::Zero(),
                                        RadiusFromApothem(kSides, kApothem_m[i]), kRotationDeg, kFloor_m[i],
                                        kWallTop_m[i], i + 1 == kStoreys));
  }
  // Four of the top roof's eight hips, from the lower flare ring up to 1 m (in plan) below the apex.
  const Polygon2 outline = Octagon(TopRoofApothem());
  const double upper_inset = TopRoofApothem() - 1.0;
  const Polygon2 lower = OffsetConvex(outline, kTopRing1[0]), upper = OffsetConvex(outline, upper_inset);
  const double lower_z = kTopRing1[1] + kCornerLift_m * std::exp(-kTopRing1[0] / 1.5);  // AddRoof's lift
  const double upper_z = kTopRing2[1] + (upper_inset - kTopRing2[0]) / (TopRoofApothem() - kTopRing2[0]) *
                                            (kApex_m - kTopRing2[1]);
  for (int k = 0; k < kSides; k += 2) {
    objects.push_back(LineObject("roof_hip_" + std::to_string(k / 2 + 1),
                                 {lower[k].x(), lower[k].y(), lower_z},
                                 {upper[k].x(), upper[k].y(), upper_z}));
  }
  return objects;
}

}  // namespace

AssetModel BuildTower() {
  AssetModel model;
  model.name = "tower";
  MeshBuilder builder;
  AddTexturedMaterial(&builder, &model.textures, "wood_lattice", 4.0, [] {
    LatticeStyle style;
    style.seed = 101;
    return MakeLatticeTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "wood", 4.0, [] {
    WoodStyle style;
    style.seed = 102;
    return MakeWoodTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "roof_tiles", 4.0, [] {
    RoofTileStyle style;
    style.base_rgb = {0.86f, 0.62f, 0.16f};  // yellow glazed tiles
    style.glaze = 0.35f;
    style.seed = 103;
    return MakeRoofTileTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "stone", 4.0, [] {
    BlockStyle style;
    style.rows = 8;
    style.base_rgb = {0.66f, 0.64f, 0.60f};
    style.seed = 104;
    return MakeBlockTexture(style, kTextureSizePx);
  });
  AddTexturedMaterial(&builder, &model.textures, "pavement", 6.0, [] {
    BlockStyle style;
    style.tile_m = 6.0;
    style.rows = 10;
    style.min_blocks_per_row = 7;
    style.max_blocks_per_row = 10;
    style.joint_m = 0.02;
    style.base_rgb = {0.58f, 0.56f, 0.52f};
    style.moss = 0.25f;
    style.seed = 105;
    return MakeBlockTexture(style, kTextureSizePx);
  });

  AddTerrace(&builder);
  for (int i = 0; i < kStoreys; ++i) AddStorey(&builder, i);
  AddFinial(&builder);
  AddGround(&builder, 20.0, "pavement");
  model.mesh = builder.TakeMesh();
  model.mission = MissionFile("tower", {239300.0, 3380900.0, 20.0}, "EPSG:32650", 0.008, TowerObjects(),
                              {0.0, -35.0, 0.0});
  return model;
}

}  // namespace nook::procedural
