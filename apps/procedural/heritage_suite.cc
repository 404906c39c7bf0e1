#include "apps/procedural/heritage_suite.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "apps/procedural/mesh_builder.h"
#include "apps/procedural/shapes.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/obj_writer.h"

namespace nook::procedural {
namespace {

using nlohmann::ordered_json;

// splitmix64: the same numbers on every platform (std distributions are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  double Uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  int Int(int lo, int hi) { return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi - lo + 1)); }

 private:
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t state_;
};

double Mm(double v) { return std::round(v * 1000.0) / 1000.0; }
ordered_json Json2(const Eigen::Vector2d& p) { return {Mm(p.x()), Mm(p.y())}; }

ordered_json Body(const std::string& name, const Polygon2& footprint, double z_min, double z_max) {
  ordered_json corners = ordered_json::array();
  for (const Eigen::Vector2d& p : footprint) corners.push_back(Json2(p));
  return {{"type", "body"}, {"name", name}, {"footprint_m", corners}, {"z_min_m", Mm(z_min)}, {"z_max_m", Mm(z_max)},
          {"top", true}};
}

Polygon2 Square(double half_m) { return Rectangle({-half_m, -half_m}, {half_m, half_m}); }

// A hipped skirt from `outline` (the eave edge) up to the wall `inner` above, or a pyramid roof
// when `inner` is null (closing at the outline's centre at `apex_z`).
void Skirt(MeshBuilder* builder, const Polygon2& outline, const Polygon2& wall_below, double soffit_z, double top_z,
           const Polygon2* inner_wall, double apex_z) {
  RoofSpec spec;
  spec.soffit_z_m = soffit_z;
  spec.fascia_m = 0.4;
  spec.soffit_inner = &wall_below;
  spec.top_material = "stone";
  spec.under_material = "stone";
  spec.segments_per_edge = 2;
  double inradius = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : outline) inradius = std::min({inradius, std::abs(p.x()), std::abs(p.y())});
  if (inner_wall != nullptr) {
    double inner = 0;
    for (const Eigen::Vector2d& p : *inner_wall) inner = std::max({inner, std::abs(p.x()), std::abs(p.y())});
    spec.profile = {{inradius - inner, top_z}};
  } else {
    spec.profile = {{inradius, apex_z}};
  }
  AddRoof(builder, outline, spec);
}

void TieredTower(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int tiers = rng.Int(2, 4);
  double half = rng.Uniform(6, 10), z = 0;
  for (int i = 0; i < tiers; ++i) {
    const double height = rng.Uniform(5, 8), overhang = rng.Uniform(1.0, 2.0);
    const Polygon2 wall = Square(half);
    b->UseGroup("tier" + std::to_string(i + 1));
    AddLoft(b, AtHeight(wall, z), AtHeight(wall, z + height));
    objects->push_back(Body("tier" + std::to_string(i + 1), wall, z, z + height));
    const Polygon2 eave = Square(half + overhang);
    const double next_half = half * rng.Uniform(0.65, 0.8);
    const Polygon2 next = Square(next_half);
    b->UseGroup(i + 1 < tiers ? "eave" + std::to_string(i + 1) : "roof");
    if (i + 1 < tiers) {
      Skirt(b, eave, wall, z + height, z + height + 1.5, &next, 0);
    } else {
      Skirt(b, eave, wall, z + height, 0, nullptr, z + height + 0.6 * (half + overhang));
    }
    z += height + 1.5;
    half = next_half;
  }
}

void GabledHouse(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  GableHouse house;
  house.length_m = rng.Uniform(10, 20);
  house.depth_m = rng.Uniform(6, 10);
  house.wall_height_m = rng.Uniform(4, 7);
  house.rise_m = rng.Uniform(2.0, 4.0);
  house.eave_overhang_m = rng.Uniform(0.4, 1.0);
  b->UseGroup("walls");
  AddGableWalls(b, house);
  b->UseGroup("roof");
  AddGableRoof(b, house);
  // A chimney through the roof and a dormer box on its south slope.
  b->UseGroup("chimney");
  const double ridge = house.RidgeTopZ();
  const double cx = rng.Uniform(-0.3, 0.3) * house.length_m;
  AddBox(b, Frame(), {cx - 0.5, 0.4, house.wall_height_m}, {cx + 0.5, 1.4, ridge + 1.0});
  b->UseGroup("dormer");
  const double dx = rng.Uniform(-0.25, 0.25) * house.length_m;
  AddBox(b, Frame(), {dx - 1.0, -house.depth_m / 4 - 0.8, house.wall_height_m},
         {dx + 1.0, -house.depth_m / 4 + 0.8, house.wall_height_m + 0.55 * house.rise_m + 1.2});
  objects->push_back(Body("house", Rectangle({-house.length_m / 2, -house.depth_m / 2}, {house.length_m / 2, house.depth_m / 2}),
                          0, ridge + 1.0));
}

void DomedDrum(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int sides = rng.Int(12, 16);
  const double radius = rng.Uniform(5, 8), height = rng.Uniform(6, 10);
  const Polygon2 drum = RegularPolygon(sides, Eigen::Vector2d::Zero(), radius, 0);
  b->UseGroup("drum");
  AddLoft(b, AtHeight(drum, 0), AtHeight(drum, height));
  // The dome: rings on a quarter circle, then a small lantern.
  b->UseGroup("dome");
  const int rings = 5;
  Ring previous = AtHeight(drum, height);
  for (int k = 1; k <= rings; ++k) {
    const double angle = 0.5 * 3.14159265358979323846 * k / (rings + 1);
    const double r = radius * std::cos(angle), zk = height + radius * std::sin(angle);
    const Ring ring = AtHeight(RegularPolygon(sides, Eigen::Vector2d::Zero(), r, 0), zk);
    AddLoft(b, previous, ring);
    previous = ring;
  }
  const double lantern_r = radius * std::cos(0.5 * 3.14159265358979323846 * rings / (rings + 1));
  const double top = previous.front().z();
  b->UseGroup("lantern");
  const Polygon2 lantern = RegularPolygon(sides, Eigen::Vector2d::Zero(), lantern_r, 0);
  AddLoft(b, AtHeight(lantern, top), AtHeight(lantern, top + 2.0));
  AddCap(b, AtHeight(lantern, top + 2.0), true);
  objects->push_back(Body("drum_and_dome", drum, 0, top + 2.0));
}

void BellTower(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double half = rng.Uniform(2.5, 4.0), shaft = rng.Uniform(15, 25), overhang = rng.Uniform(0.5, 1.0);
  const Polygon2 wall = Square(half);
  b->UseGroup("shaft");
  AddLoft(b, AtHeight(wall, 0), AtHeight(wall, shaft));
  // The belfry storey stands out over the shaft on a soffit (an overhang to photograph from below).
  const Polygon2 belfry = Square(half + overhang);
  b->UseGroup("belfry");
  AddLoft(b, AtHeight(wall, shaft), AtHeight(belfry, shaft));  // soffit, inner to outer: facing down
  AddLoft(b, AtHeight(belfry, shaft), AtHeight(belfry, shaft + 4.0));
  b->UseGroup("roof");
  Skirt(b, Square(half + overhang + 0.6), belfry, shaft + 4.0, 0, nullptr, shaft + 4.0 + 1.2 * (half + overhang));
  objects->push_back(Body("shaft", wall, 0, shaft));
  objects->push_back(Body("belfry", belfry, shaft, shaft + 4.0 + 1.2 * (half + overhang)));
}

void SteppedTerrace(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const int storeys = rng.Int(2, 4);
  const double width = rng.Uniform(20, 35), depth = rng.Uniform(18, 28);
  double y0 = -depth / 2, z = 0;
  for (int i = 0; i < storeys; ++i) {
    const double height = rng.Uniform(3, 5);
    const Polygon2 footprint = Rectangle({-width / 2, y0}, {width / 2, depth / 2});
    b->UseGroup("storey" + std::to_string(i + 1));
    AddPrism(b, footprint, z, z + height, true, false);
    objects->push_back(Body("storey" + std::to_string(i + 1), footprint, z, z + height));
    z += height;
    y0 += (depth - 6) / storeys;
  }
}

void GateWall(Rng& rng, MeshBuilder* b, ordered_json* objects) {
  const double length = rng.Uniform(40, 70), thickness = rng.Uniform(2, 3), height = rng.Uniform(6, 9);
  const double tower_half = 3.0, tower_height = height + rng.Uniform(4, 8);
  const Polygon2 wall = Rectangle({-length / 2, -thickness / 2}, {length / 2, thickness / 2});
  b->UseGroup("wall");
  AddPrism(b, wall, 0, height, true, false);
  objects->push_back(Body("wall", wall, 0, height));
  for (int side : {-1, 1}) {
    const Polygon2 tower = Rectangle({side * length / 2 - tower_half, -tower_half}, {side * length / 2 + tower_half, tower_half});
    b->UseGroup(side < 0 ? "west_tower" : "east_tower");
    AddPrism(b, tower, 0, tower_height, true, false);
    objects->push_back(Body(side < 0 ? "west_tower" : "east_tower", tower, 0, tower_height));
  }
}

// The ground around what is built: flat, or rising along +X at `slope`; the building's foot is at
// z = 0 where the ground is lowest under it, so on a slope its uphill walls stand in the ground.
void Ground(MeshBuilder* b, double slope, double margin_m) {
  const Mesh& mesh = b->mesh();
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    lo = lo.cwiseMin(mesh.Vertex(i).head<2>());
    hi = hi.cwiseMax(mesh.Vertex(i).head<2>());
  }
  const double foot_x = lo.x();
  lo -= Eigen::Vector2d::Constant(margin_m);
  hi += Eigen::Vector2d::Constant(margin_m);
  auto z = [&](double x) { return slope * (x - foot_x); };
  b->UseGroup("ground");
  b->AddQuad({lo.x(), lo.y(), z(lo.x())}, {hi.x(), lo.y(), z(hi.x())}, {hi.x(), hi.y(), z(hi.x())},
             {lo.x(), hi.y(), z(lo.x())});
}

const char* const kFamilies[] = {"tiered_tower", "gabled_house", "domed_drum", "bell_tower", "stepped_terrace", "gate_wall"};

}  // namespace

SuiteInstance BuildSuiteInstance(int index, uint64_t seed) {
  Rng rng(seed * 1000003ull + static_cast<uint64_t>(index));
  SuiteInstance instance;
  const int family = index % 6;
  instance.family = kFamilies[family];
  char name[64];
  std::snprintf(name, sizeof name, "%02d_%s", index, instance.family.c_str());
  instance.name = name;
  MeshBuilder builder(6.0);
  builder.AddMaterial({"stone", {0.75f, 0.7f, 0.62f}, "", 4.0});
  instance.objects = ordered_json::array();
  switch (family) {
    case 0: TieredTower(rng, &builder, &instance.objects); break;
    case 1: GabledHouse(rng, &builder, &instance.objects); break;
    case 2: DomedDrum(rng, &builder, &instance.objects); break;
    case 3: BellTower(rng, &builder, &instance.objects); break;
    case 4: SteppedTerrace(rng, &builder, &instance.objects); break;
    default: GateWall(rng, &builder, &instance.objects); break;
  }
  instance.sloping = (index / 6) % 2 == 1;
  const double slope = instance.sloping ? rng.Uniform(0.03, 0.08) : 0.0;
  Ground(&builder, slope, 25.0);
  instance.mesh = builder.TakeMesh();
  Eigen::Vector3d lo, hi;
  MeshBounds(instance.mesh, &lo, &hi);
  // On the ground near its low corner: 20 m west of the building's foot, where z = -20 x slope.
  instance.takeoff_m = {lo.x() + 5, lo.y() + 5, -20.0 * slope};
  return instance;
}

std::vector<std::filesystem::path> WriteSuite(const std::filesystem::path& out_dir, int count, uint64_t seed,
                                              double gsd_m) {
  if (count < 1 || count > 1000) throw InputError("suite: --count must be in [1, 1000]");
  std::vector<std::filesystem::path> dirs;
  for (int i = 0; i < count; ++i) {
    const SuiteInstance instance = BuildSuiteInstance(i, seed);
    const std::filesystem::path dir = out_dir / instance.name;
    CreateDirectories(dir);
    WriteObj(instance.mesh, dir / "model.obj");
    for (const bool automatic : {true, false}) {
      ordered_json mission;
      mission["name"] = instance.name + (automatic ? " (auto)" : " (hand-written objects)");
      mission["proxy"] = {{"path", "model.obj"}};
      mission["camera"] = {{"preset", "dji_p4rtk"}};
      mission["requirements"] = {{"gsd_m", gsd_m}, {"min_clearance_m", 3.0}};
      mission["objects"] = automatic ? ordered_json::array({{{"type", "auto"}}}) : instance.objects;
      mission["flight"] = {{"takeoff_m", {Mm(instance.takeoff_m.x()), Mm(instance.takeoff_m.y()), Mm(instance.takeoff_m.z())}},
                           {"battery_minutes", 30}};
      WriteFileAtomically(dir / (automatic ? "mission_auto.json" : "mission_objects.json"), mission.dump(1) + "\n");
    }
    dirs.push_back(dir);
  }
  return dirs;
}

}  // namespace nook::procedural
