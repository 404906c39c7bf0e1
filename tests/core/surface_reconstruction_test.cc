#include "core/surface_reconstruction.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <filesystem>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/orientation.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// Uniform and Gaussian draws written out (the standard distributions differ between libraries),
// so the clouds below are the same everywhere.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Gaussian() {
    const double u = 1.0 - Uniform(), v = Uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2 * kPi * v);
  }

 private:
  std::mt19937_64 engine_;
};

// `count` points spread uniformly by area over the mesh (proxy frame), each moved by a Gaussian of
// `sigma_m` along every axis.
std::vector<Eigen::Vector3d> SurfaceSamples(const Mesh& mesh, int count, std::uint64_t seed, double sigma_m = 0.0) {
  std::vector<double> cumulative_area(mesh.NumTriangles());
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) cumulative_area[t] = area += mesh.TriangleArea(t);
  Draw draw(seed);
  std::vector<Eigen::Vector3d> points;
  points.reserve(count);
  for (int i = 0; i < count; ++i) {
    const double pick = draw.Uniform() * area;
    const int t = std::min<int>(std::upper_bound(cumulative_area.begin(), cumulative_area.end(), pick) - cumulative_area.begin(),
                                mesh.NumTriangles() - 1);
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    const double s = std::sqrt(draw.Uniform()), u = draw.Uniform();
    Eigen::Vector3d p = (1 - s) * a + s * (1 - u) * b + s * u * c;
    if (sigma_m > 0) p += sigma_m * Eigen::Vector3d(draw.Gaussian(), draw.Gaussian(), draw.Gaussian());
    points.push_back(p);
  }
  return points;
}

PointCloud CloudOf(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin_m) {
  PointCloud cloud;
  cloud.origin_m = origin_m;
  for (const Eigen::Vector3d& p : points) cloud.positions.push_back((p - origin_m).cast<float>());
  return cloud;
}

double Diagonal(const Mesh& mesh) {
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  return (hi - lo).norm();
}

double Area(const Mesh& mesh) {
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) area += mesh.TriangleArea(t);
  return area;
}

// Enclosed volume by the divergence theorem (positive when wound outwards).
double Volume(const Mesh& mesh) {
  double volume = 0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6;
  }
  return volume;
}

// Both one-sided distances between a source surface and a reconstruction, relative to `scale`.
struct TwoSided {
  DistanceSummary source_to_result, result_to_source;
};
TwoSided TwoSidedDistance(const Mesh& source, const Mesh& result, int samples) {
  return {DistanceToSurface(SurfaceSamples(source, samples, 11), result),
          DistanceToSurface(SurfaceSamples(result, samples, 12), source)};
}

void ExpectReconstructionMesh(const Mesh& mesh) {
  ASSERT_EQ(mesh.groups, std::vector<std::string>{"reconstructed"});
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].name, "reconstructed");
  EXPECT_TRUE(std::all_of(mesh.triangle_group.begin(), mesh.triangle_group.end(), [](int g) { return g == 0; }));
  mesh.Validate();
}

TEST(SurfaceReconstructionTest, MethodNamesRoundTrip) {
  for (ReconstructionMethod method :
       {ReconstructionMethod::kAlphaWrap, ReconstructionMethod::kPoisson, ReconstructionMethod::kAdvancingFront}) {
    EXPECT_EQ(ReconstructionMethodFromName(ReconstructionMethodName(method)), method);
  }
  EXPECT_STREQ(ReconstructionMethodName(ReconstructionMethod::kAdvancingFront), "advancing_front");
  EXPECT_EQ(ReconstructionMethodFromName("alpha_wrap"), ReconstructionMethod::kAlphaWrap);
  EXPECT_EQ(ReconstructionMethodFromName("poisson"), ReconstructionMethod::kPoisson);
  EXPECT_EQ(ReconstructionMethodFromName("Poisson"), std::nullopt);
  EXPECT_EQ(ReconstructionMethodFromName(""), std::nullopt);
}

TEST(SurfaceReconstructionTest, DistanceToSurfaceOfASquare) {
  // The unit square at z = 2 (origin 100, 200, 0): points above its middle are their height away,
  // one beside it its distance to the edge.
  Mesh square;
  square.origin_m = {100, 200, 0};
  square.positions = {{0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 19; ++i) points.push_back(square.origin_m + Eigen::Vector3d(0.5, 0.5, 2 + 0.1 * i));
  points.push_back(square.origin_m + Eigen::Vector3d(4, 0.5, 2));  // 3 m beside the edge x = 1
  const DistanceSummary d = DistanceToSurface(points, square);
  EXPECT_EQ(d.points, 20);
  EXPECT_NEAR(d.mean_m, (0.1 * 18 * 19 / 2 + 3) / 20, 1e-5);
  EXPECT_NEAR(d.max_m, 3.0, 1e-5);
  EXPECT_NEAR(d.p95_m, 1.8, 1e-5);  // the 19th of 20 sorted: floor(0.95 x 19) = 18
  EXPECT_EQ(DistanceToSurface({}, square).points, 0);
}

// Points on a sphere of radius 2 m around (1000.3, 2000.7, 50.2) (a proxy frame far from 0).
const Eigen::Vector3d kSphereCentre(1000.3, 2000.7, 50.2);
constexpr double kSphereRadius = 2.0;
PointCloud SphereCloud(int count, std::uint64_t seed, const Eigen::Vector3d& centre = kSphereCentre) {
  Draw draw(seed);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d direction = Eigen::Vector3d(draw.Gaussian(), draw.Gaussian(), draw.Gaussian()).normalized();
    points.push_back(centre + kSphereRadius * direction);
  }
  return CloudOf(points, Eigen::Vector3d(1000, 2000, 50));
}

// `count` points spread evenly over the sphere (a golden-angle spiral).
PointCloud EvenSphereCloud(int count) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& direction : FibonacciSphereDirections(count)) points.push_back(kSphereCentre + kSphereRadius * direction);
  return CloudOf(points, Eigen::Vector3d(1000, 2000, 50));
}

TEST(SurfaceReconstructionTest, AlphaWrapOfASphereIsClosedAndOutward) {
  const PointCloud cloud = EvenSphereCloud(40000);
  ReconstructionReport report;
  const Mesh mesh = ReconstructSurface(cloud, {ReconstructionMethod::kAlphaWrap, 0.12}, &report);
  ExpectReconstructionMesh(mesh);
  // The wrap lies offset = 0.012 m outside the points (+1.8 % volume, +1.2 % area) less the chords.
  const double r = kSphereRadius;
  const double volume = Volume(mesh), area = Area(mesh);
  EXPECT_NEAR(volume / (4.0 / 3 * kPi * r * r * r), 1.0, 0.03) << volume;
  EXPECT_NEAR(area / (4 * kPi * r * r), 1.0, 0.03) << area;
  int inward = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) inward += mesh.FaceNormal(t).dot(mesh.TriangleCentroid(t) - kSphereCentre) <= 0;
  EXPECT_EQ(inward, 0);
  const MeshStatistics statistics = ComputeMeshStatistics(mesh);
  EXPECT_EQ(statistics.boundary_edges, 0);
  EXPECT_EQ(statistics.non_manifold_edges, 0);
  EXPECT_EQ(report.points_in, 40000);
  EXPECT_EQ(report.points_thinned, 40000);
  EXPECT_EQ(report.triangles, mesh.NumTriangles());
  EXPECT_GT(report.distance.mean_m, 0.006);  // the offset, 0.012 m, less the chords' sag
  EXPECT_LT(report.distance.max_m, 0.0121);
  EXPECT_NE(report.BriefReport().find("alpha_wrap at 0.12 m: 40000 points -> "), std::string::npos) << report.BriefReport();
  std::cout << report.BriefReport() << ", volume " << volume << ", area " << area << "\n";
}

TEST(SurfaceReconstructionTest, SameCloudSameMesh) {
  const PointCloud cloud = SphereCloud(4000, 2);
  for (ReconstructionMethod method :
       {ReconstructionMethod::kAlphaWrap, ReconstructionMethod::kPoisson, ReconstructionMethod::kAdvancingFront}) {
    const Mesh a = ReconstructSurface(cloud, {method, 0.2});
    const Mesh b = ReconstructSurface(cloud, {method, 0.2});
    EXPECT_GT(a.NumTriangles(), 100) << ReconstructionMethodName(method);
    EXPECT_EQ(a.origin_m, b.origin_m);
    EXPECT_EQ(a.positions, b.positions) << ReconstructionMethodName(method);
    EXPECT_EQ(a.triangles, b.triangles) << ReconstructionMethodName(method);
  }
}

// FNV-1a over the vertex coordinates' bits and the triangles.
std::uint64_t MeshHash(const Mesh& mesh) {
  std::uint64_t hash = 1469598103934665603ull;
  const auto add = [&](std::uint32_t value) { hash = (hash ^ value) * 1099511628211ull; };
  for (const Eigen::Vector3f& p : mesh.positions) {
    for (int k = 0; k < 3; ++k) {
      std::uint32_t bits;
      std::memcpy(&bits, &p[k], 4);
      add(bits);
    }
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) add(static_cast<std::uint32_t>(t[k]));
  }
  return hash;
}

// "alpha_wrap 1a2b... poisson ... " for 20,000 noisy points on the Demosthenes bust. Advancing
// front is left out: CGAL's front orders equal candidates by heap address (a std::set of
// (priority, pointer) pairs), so across processes, whose heaps differ, a few of its triangles
// differ (1 run in 3 here); within one process it repeats (SameCloudSameMesh).
std::string DemosthenesHashes() {
  const Mesh source =
      LoadMesh(testing::SharedDataDir() / "odedstein_meshes/demosthenes/demosthenes-low-res.obj", {'y', 1.0});
  const double diagonal = Diagonal(source);
  const PointCloud cloud = CloudOf(SurfaceSamples(source, 20000, 8, 0.002 * diagonal), source.origin_m);
  std::ostringstream out;
  for (ReconstructionMethod method : {ReconstructionMethod::kAlphaWrap, ReconstructionMethod::kPoisson}) {
    out << ReconstructionMethodName(method) << " " << std::hex << MeshHash(ReconstructSurface(cloud, {method, 0.01 * diagonal}))
        << std::dec << " ";
  }
  return out.str();
}

TEST(SurfaceReconstructionTest, SameMeshInEveryProcess) {
  // Memory addresses differ between processes; CGAL orders unstamped handles by them (the
  // triangulations are stamped for that, see surface_reconstruction.cc).
  NOOK_REQUIRE_SHARED_DATA();
  // In the child processes this test starts, it only prints the hashes.
  if (std::getenv("NOOK_PRINT_RECONSTRUCTION_HASHES") != nullptr) {
    std::cout << "hashes: " << DemosthenesHashes() << "\n";
    return;
  }
  const std::string expected = "hashes: " + DemosthenesHashes();
  for (int run = 0; run < 2; ++run) {
    std::string output;
    ASSERT_EQ(testing::RunCommand("NOOK_PRINT_RECONSTRUCTION_HASHES=1 " + fs::read_symlink("/proc/self/exe").string() +
                                      " --gtest_filter=SurfaceReconstructionTest.SameMeshInEveryProcess",
                                  &output),
              0)
        << output;
    EXPECT_NE(output.find(expected), std::string::npos) << expected << "\n" << output;
  }
}

TEST(SurfaceReconstructionTest, PoissonAndAdvancingFrontOfASphere) {
  const PointCloud cloud = SphereCloud(10000, 3);
  for (ReconstructionMethod method : {ReconstructionMethod::kPoisson, ReconstructionMethod::kAdvancingFront}) {
    ReconstructionReport report;
    const Mesh mesh = ReconstructSurface(cloud, {method, 0.1}, &report);
    ExpectReconstructionMesh(mesh);
    const double r = kSphereRadius;
    EXPECT_NEAR(Area(mesh) / (4 * kPi * r * r), 1.0, 0.03) << report.BriefReport();
    EXPECT_NEAR(Volume(mesh) / (4.0 / 3 * kPi * r * r * r), 1.0, 0.03) << report.BriefReport();
    int inward = 0;
    for (int t = 0; t < mesh.NumTriangles(); ++t) inward += mesh.FaceNormal(t).dot(mesh.TriangleCentroid(t) - kSphereCentre) <= 0;
    EXPECT_EQ(inward, 0) << report.BriefReport();
    EXPECT_EQ(report.normals.estimated, report.points_thinned);
    EXPECT_LT(report.distance.p95_m, 0.02) << report.BriefReport();
    std::cout << report.BriefReport() << "\n";
  }
}

TEST(SurfaceReconstructionTest, AdvancingFrontOfAPlaneIsPlanar) {
  // 5000 points on 10 x 10 m of the plane z = 0.3 x - 0.2 y + 12, no noise.
  Draw draw(4);
  const Eigen::Vector3d normal = Eigen::Vector3d(-0.3, 0.2, 1).normalized();
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 5000; ++i) {
    const double x = 10 * draw.Uniform(), y = 10 * draw.Uniform();
    points.emplace_back(x, y, 0.3 * x - 0.2 * y + 12);
  }
  const PointCloud cloud = CloudOf(points, Eigen::Vector3d(5, 5, 12));
  ReconstructionReport report;
  const Mesh mesh = ReconstructSurface(cloud, {ReconstructionMethod::kAdvancingFront, 0.2}, &report);
  ExpectReconstructionMesh(mesh);
  double off_plane = 0, worst_cos = 1;
  for (int v = 0; v < mesh.NumVertices(); ++v) {
    const Eigen::Vector3d p = mesh.Vertex(v);
    off_plane = std::max(off_plane, std::abs(p.z() - (0.3 * p.x() - 0.2 * p.y() + 12)) / std::sqrt(1.13));
  }
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.TriangleArea(t) > 1e-6) worst_cos = std::min(worst_cos, mesh.FaceNormal(t).dot(normal));
  }
  EXPECT_LT(off_plane, 1e-5);
  EXPECT_GT(worst_cos, 0.9999);  // every face in the plane, front up (+Z, the orientation rule)
  EXPECT_NEAR(Area(mesh) / (10.0 * 10.0 * std::sqrt(1.13)), 1.0, 0.03);
  // The points thinning left beyond the kept ones' outline lie at most a voxel from the surface.
  EXPECT_LT(report.distance.p95_m, 1e-5);
  EXPECT_LT(report.distance.max_m, 0.2);
  std::cout << report.BriefReport() << "\n";
}

TEST(SurfaceReconstructionTest, AdvancingFrontOfAHorizontalPlane) {
  // Exactly coplanar points (z = 3 in float): CGAL's 3D Delaunay triangulation is flat.
  Draw draw(5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(8 * draw.Uniform(), 8 * draw.Uniform(), 3);
  const PointCloud cloud = CloudOf(points, Eigen::Vector3d::Zero());
  ReconstructionReport report;
  const Mesh mesh = ReconstructSurface(cloud, {ReconstructionMethod::kAdvancingFront, 0.2}, &report);
  for (int v = 0; v < mesh.NumVertices(); ++v) EXPECT_EQ(mesh.Vertex(v).z(), 3.0);
  int facing_down = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) facing_down += mesh.FaceNormal(t).z() < 0.999;
  EXPECT_EQ(facing_down, 0);
  EXPECT_NEAR(Area(mesh) / 64.0, 1.0, 0.05);
  std::cout << report.BriefReport() << "\n";
}

TEST(SurfaceReconstructionTest, EstimatedNormalsOfSpheresPointOutward) {
  // Two spheres 10 m apart: the neighbour graph has two parts, the second pass orients the lower one.
  PointCloud cloud = SphereCloud(3000, 6);
  const PointCloud other = SphereCloud(3000, 7, kSphereCentre + Eigen::Vector3d(10, 0, -3));
  cloud.positions.insert(cloud.positions.end(), other.positions.begin(), other.positions.end());
  for (int i = 0; i < cloud.NumPoints(); ++i) cloud.colors.emplace_back(i % 2, 0, 0);
  const std::vector<Eigen::Vector3f> positions = cloud.positions;
  const NormalReport report = EstimateNormals(&cloud);
  EXPECT_EQ(report.estimated, 6000);
  EXPECT_EQ(report.dropped_unoriented, 0);
  EXPECT_EQ(report.orientation_passes, 2);
  ASSERT_EQ(cloud.normals.size(), 6000u);
  EXPECT_EQ(cloud.positions, positions);  // kept in order
  int inward = 0;
  double worst = 1;
  for (int i = 0; i < 6000; ++i) {
    const Eigen::Vector3d centre = i < 3000 ? kSphereCentre : kSphereCentre + Eigen::Vector3d(10, 0, -3);
    const double cos = cloud.normals[i].cast<double>().dot((cloud.Point(i) - centre).normalized());
    inward += cos < 0;
    worst = std::min(worst, cos);
    EXPECT_NEAR(cloud.normals[i].norm(), 1.0f, 1e-5f);
  }
  EXPECT_EQ(inward, 0);
  EXPECT_GT(worst, 0.95);  // jet fit over 18 neighbours of a noise-free sphere
  // A cloud with normals is left alone.
  EXPECT_EQ(EstimateNormals(&cloud).estimated, 0);
}

TEST(SurfaceReconstructionTest, UnorientedPartsAreDropped) {
  // Three separate clusters, two passes allowed: the lowest cluster's 500 points are dropped,
  // their colours with them.
  PointCloud cloud;
  for (int part = 0; part < 3; ++part) {
    const PointCloud sphere = SphereCloud(500, 10 + part, kSphereCentre + Eigen::Vector3d(20.0 * part, 0, -5.0 * part));
    cloud.origin_m = sphere.origin_m;
    cloud.positions.insert(cloud.positions.end(), sphere.positions.begin(), sphere.positions.end());
  }
  for (int i = 0; i < cloud.NumPoints(); ++i) cloud.colors.emplace_back(float(i / 500), 0, 0);
  NormalOptions options;
  options.max_orientation_passes = 2;
  const NormalReport report = EstimateNormals(&cloud, options);
  EXPECT_EQ(report.orientation_passes, 2);
  EXPECT_EQ(report.dropped_unoriented, 500);
  EXPECT_EQ(report.estimated, 1000);
  ASSERT_EQ(cloud.NumPoints(), 1000);
  ASSERT_EQ(cloud.colors.size(), 1000u);
  EXPECT_EQ(cloud.colors.back().x(), 1.0f);  // parts 0 and 1 kept
}

TEST(SurfaceReconstructionTest, ThinningKeepsOnePointAVoxel) {
  // A 100 x 100 grid of 1 cm steps (cell centres) thinned to 10 cm: 10 x 10 voxels.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 100; ++j) points.emplace_back(0.005 + 0.01 * i, 0.005 + 0.01 * j, 0.05 + 0.002 * std::sin(i + j));
  }
  ReconstructionReport report;
  ReconstructSurface(CloudOf(points, Eigen::Vector3d::Zero()), {ReconstructionMethod::kAdvancingFront, 0.1}, &report);
  EXPECT_EQ(report.points_in, 10000);
  EXPECT_EQ(report.points_thinned, 100);
}

std::string ReconstructionErrorOf(const PointCloud& cloud, const ReconstructionOptions& options) {
  return testing::LoadErrorOf([&] { ReconstructSurface(cloud, options); });
}

TEST(SurfaceReconstructionTest, RefusesBadInput) {
  ReconstructionOptions options{ReconstructionMethod::kAlphaWrap, 0.1};
  options.source = "scan.las";
  EXPECT_EQ(ReconstructionErrorOf(PointCloud{}, options), "scan.las: 0 points; a surface needs at least 16");
  const PointCloud ten = SphereCloud(10, 20);
  EXPECT_EQ(ReconstructionErrorOf(ten, options), "scan.las: 10 points; a surface needs at least 16");

  PointCloud cloud = SphereCloud(2000, 21);
  for (double resolution : {0.0, -1.0, std::nan(""), HUGE_VAL, 1e-5}) {
    options.resolution_m = resolution;
    const std::string message = ReconstructionErrorOf(cloud, options);
    EXPECT_NE(message.find("scan.las: proxy.reconstruction.resolution_m = "), std::string::npos) << message;
    EXPECT_NE(message.find("must be a length of at least 0.0001 m"), std::string::npos) << message;
  }
  options.resolution_m = 10.0;  // the whole sphere in one voxel (or a few)
  EXPECT_NE(ReconstructionErrorOf(cloud, options).find(" m leaves "), std::string::npos) << ReconstructionErrorOf(cloud, options);

  cloud.positions[7].y() = NAN;
  options.resolution_m = 0.1;
  const std::string not_finite = ReconstructionErrorOf(cloud, options);
  EXPECT_EQ(not_finite.substr(0, 21), "scan.las: point 7 = (") << not_finite;
  EXPECT_NE(not_finite.find(", nan, "), std::string::npos) << not_finite;
  EXPECT_NE(not_finite.find(") is not finite"), std::string::npos) << not_finite;

  PointCloud with_normals = SphereCloud(2000, 21);
  with_normals.normals.assign(2000, Eigen::Vector3f(0, 0, 1));
  with_normals.normals[9].setZero();
  EXPECT_EQ(ReconstructionErrorOf(with_normals, options), "scan.las: normal 9 = (0, 0, 0) is zero or not finite");

  options.method = ReconstructionMethod::kPoisson;
  options.normals.neighbours = 3;
  EXPECT_EQ(ReconstructionErrorOf(SphereCloud(2000, 21), options),
            "proxy.reconstruction.normal_neighbours: 3 must be in [6, 100]");

  // Collinear points: no surface.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 100; ++i) line.emplace_back(0.05 * i, 0, 0);
  options.normals.neighbours = 18;
  options.method = ReconstructionMethod::kAdvancingFront;
  EXPECT_EQ(ReconstructionErrorOf(CloudOf(line, Eigen::Vector3d::Zero()), options),
            "scan.las: the points lie on a line; they describe no surface");
}

TEST(SurfaceReconstructionTest, RefusesAResolutionBeyondThePointBound) {
  // 2.1 million points 1 mm apart on a line, voxels of 0.1 mm: one a point, more than the bound.
  PointCloud cloud;
  cloud.positions.reserve(2'100'000);
  for (int i = 0; i < 2'100'000; ++i) cloud.positions.emplace_back(-1000 + 0.001f * (i % 2000), 0.001f * (i / 2000), 0);
  ReconstructionOptions options{ReconstructionMethod::kPoisson, 1e-4};
  const std::string message = ReconstructionErrorOf(cloud, options);
  EXPECT_EQ(message.substr(0, 115),
            "point cloud: proxy.reconstruction.resolution_m = 0.0001 m: the cloud occupies more than 2000000 voxels of that side")
      << message;
}

// Samples `count` noisy points on a real model, reconstructs with every method and measures both
// one-sided distances to the model, relative to its bounding-box diagonal.
struct RealCase {
  const char* path;
  char up;
  int count;
  double resolution_ratio;  // of the diagonal
  bool terrain;             // seen from above: open surfaces should face up
};

void ReconstructRealModel(const RealCase& real, const std::vector<std::array<double, 4>>& bounds) {
  const Mesh source = LoadMesh(testing::SharedDataDir() / real.path, {real.up, 1.0});
  const double diagonal = Diagonal(source);
  const PointCloud cloud = CloudOf(SurfaceSamples(source, real.count, 7, 0.002 * diagonal), source.origin_m);
  int i = 0;
  for (ReconstructionMethod method :
       {ReconstructionMethod::kAlphaWrap, ReconstructionMethod::kPoisson, ReconstructionMethod::kAdvancingFront}) {
    ReconstructionReport report;
    const Mesh result = ReconstructSurface(cloud, {method, real.resolution_ratio * diagonal}, &report);
    ExpectReconstructionMesh(result);
    const TwoSided d = TwoSidedDistance(source, result, 20000);
    const MeshStatistics statistics = ComputeMeshStatistics(result);
    double facing_down_m2 = 0;
    for (int t = 0; t < result.NumTriangles(); ++t) facing_down_m2 += result.FaceNormal(t).z() < -0.5 ? result.TriangleArea(t) : 0;
    std::cout << "  boundary edges " << statistics.boundary_edges << ", non-manifold " << statistics.non_manifold_edges
              << ", volume " << Volume(result) << ", area " << Area(result) << " (source " << Area(source) << "), facing down "
              << facing_down_m2 / Area(result) << "\n";
    if (method == ReconstructionMethod::kAlphaWrap) {
      EXPECT_EQ(statistics.boundary_edges, 0);
      EXPECT_EQ(statistics.non_manifold_edges, 0);
      EXPECT_GT(Volume(result), 0);
    }
    if (real.terrain && method != ReconstructionMethod::kAlphaWrap) {
      // Seen from above, the open surface faces up: under 1 % (Poisson) and 6 % (advancing front:
      // facets of the walls' noise) of its area faces down.
      EXPECT_LT(facing_down_m2 / Area(result), method == ReconstructionMethod::kPoisson ? 0.01 : 0.06);
    }
    std::cout << real.path << ": " << report.BriefReport() << "\n  relative to the diagonal " << diagonal
              << ": source->result mean " << d.source_to_result.mean_m / diagonal << " p95 "
              << d.source_to_result.p95_m / diagonal << ", result->source mean " << d.result_to_source.mean_m / diagonal
              << " p95 " << d.result_to_source.p95_m / diagonal << "\n";
    const auto& [s_mean, s_p95, r_mean, r_p95] = bounds[i++];
    EXPECT_LT(d.source_to_result.mean_m / diagonal, s_mean) << report.BriefReport();
    EXPECT_LT(d.source_to_result.p95_m / diagonal, s_p95) << report.BriefReport();
    EXPECT_LT(d.result_to_source.mean_m / diagonal, r_mean) << report.BriefReport();
    EXPECT_LT(d.result_to_source.p95_m / diagonal, r_p95) << report.BriefReport();
  }
}

// Noise sigma = 0.2 % of the diagonal on every axis: the points lie on average ~0.16 % of the
// diagonal off the source surface. Bounds are ~1.4 x the figures measured (CGAL 5.5.1, gcc 12),
// given per method (alpha wrap, Poisson, advancing front) as source->result mean, p95,
// result->source mean, p95, relative to the diagonal.
TEST(SurfaceReconstructionTest, DemosthenesPhotoscan) {
  NOOK_REQUIRE_SHARED_DATA();
  // Diagonal 3.56 m, resolution 0.036 m, 30,000 points (11,583 thinned). Measured:
  //   alpha wrap (alpha 0.055 m: the noisy points are sparser), 12,270 triangles, closed:
  //     0.0036 0.0053 0.0045 0.0073 (the wrap lies outside the noise)
  //   Poisson, 3,314 triangles (70 trimmed): 0.0013 0.0040 0.0013 0.0037
  //   advancing front, 22,627 triangles: 0.0012 0.0030 0.0013 0.0032
  ReconstructRealModel({"odedstein_meshes/demosthenes/demosthenes-low-res.obj", 'y', 30000, 0.01, false},
                       {{{0.005, 0.0075, 0.0063, 0.010}, {0.0019, 0.0056, 0.0018, 0.0052}, {0.0017, 0.0042, 0.0018, 0.0045}}});
}

TEST(SurfaceReconstructionTest, HelsinkiPhotogrammetricTile) {
  NOOK_REQUIRE_SHARED_DATA();
  // Diagonal 43.3 m (34 x 23 x 14 m of roofs, walls and ground, open at the tile's edges),
  // resolution 0.43 m, 30,000 points (6,034 thinned). Measured:
  //   alpha wrap (alpha 0.48 m), 10,528 triangles, a closed shell round the open tile:
  //     0.0033 0.0047 0.0041 0.0061
  //   Poisson, 1,730 triangles (6,796 of the balloon under the tile trimmed), 0.2 % facing down:
  //     0.0015 0.0039 0.0027 0.0126 (the implicit surface curls down at the open edges, within 2 h)
  //   advancing front, 11,673 triangles, 4.1 % facing down: 0.0012 0.0029 0.0014 0.0034
  ReconstructRealModel({"helsinki_sum_tile/tiny_test_c.ply", 'z', 30000, 0.01, true},
                       {{{0.0047, 0.0066, 0.0057, 0.0086}, {0.0021, 0.0055, 0.0038, 0.0177}, {0.0017, 0.0041, 0.0020, 0.0048}}});
}

}  // namespace
}  // namespace nook
