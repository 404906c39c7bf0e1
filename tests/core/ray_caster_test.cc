// Closed-form tests of RayCaster on an axis-aligned 2 m cube, once near the frame origin and once at
// UTM-sized coordinates (origin_m far away) to show that the relative float BVH keeps precision.
#include "core/ray_caster.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "core/error.h"

namespace nook {
namespace {

constexpr double kTolerance = 1e-5;  // metres

// Outward normal and two tangents (u x v = normal) of face f: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
struct Face {
  Eigen::Vector3d normal, u, v;
};
const std::array<Face, 6> kFaces = {{
    {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()},
    {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()},
    {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX()},
    {-Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()},
    {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
    {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()},
}};

// Cube of half size 1 m around `center_m`, vertices stored relative to `origin_m`; triangles 2f and
// 2f+1 form face f, counter-clockwise seen from outside. `skip_face` leaves one face out (open box).
Mesh MakeCube(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& center_m, int skip_face = -1) {
  Mesh mesh;
  mesh.origin_m = origin_m;
  mesh.materials.emplace_back();
  mesh.groups.push_back("cube");
  for (int f = 0; f < 6; ++f) {
    if (f == skip_face) continue;
    const Face& face = kFaces[f];
    const int first = mesh.NumVertices();
    for (const auto& [su, sv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Eigen::Vector3d corner = center_m + face.normal + su * face.u + sv * face.v;
      mesh.positions.push_back((corner - origin_m).cast<float>());
    }
    mesh.triangles.emplace_back(first, first + 1, first + 2);
    mesh.triangles.emplace_back(first, first + 2, first + 3);
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  return mesh;
}

Ray MakeRay(const Eigen::Vector3d& origin_m, const Eigen::Vector3d& direction, double t_near = 0.0,
            double t_far = std::numeric_limits<double>::infinity()) {
  Ray ray;
  ray.origin_m = origin_m;
  ray.direction = direction;
  ray.t_near = t_near;
  ray.t_far = t_far;
  return ray;
}

// Parameter: the mesh origin. The cube centre is always origin + (10, 20, 5).
class RayCasterTest : public ::testing::TestWithParam<Eigen::Vector3d> {
 protected:
  RayCasterTest()
      : origin_m_(GetParam()), center_m_(origin_m_ + Eigen::Vector3d(10, 20, 5)),
        caster_(MakeCube(origin_m_, center_m_)) {}

  void ExpectHit(const RayHit& hit, double t, const Eigen::Vector3d& point_m, int face) const {
    ASSERT_TRUE(hit.hit);
    EXPECT_NEAR(hit.t, t, kTolerance);
    EXPECT_LT((hit.point_m - point_m).norm(), kTolerance) << hit.point_m.transpose() - center_m_.transpose();
    EXPECT_EQ(hit.triangle / 2, face) << "triangle " << hit.triangle;
    EXPECT_LT((hit.normal - kFaces[face].normal).norm(), 1e-6) << hit.normal.transpose();
    EXPECT_LT((hit.normal - caster_.mesh().FaceNormal(hit.triangle)).norm(), 1e-6);
    // Barycentrics of corners 1 and 2 reconstruct the point.
    Eigen::Vector3d a, b, c;
    caster_.mesh().TriangleCorners(hit.triangle, &a, &b, &c);
    const Eigen::Vector3d reconstructed = (1 - hit.u - hit.v) * a + hit.u * b + hit.v * c;
    EXPECT_LT((reconstructed - point_m).norm(), kTolerance);
  }

  Eigen::Vector3d origin_m_, center_m_;
  RayCaster caster_;
};

TEST_P(RayCasterTest, HitsEachFaceAlongItsAxis) {
  for (int f = 0; f < 6; ++f) {
    const Eigen::Vector3d n = kFaces[f].normal;
    const Eigen::Vector3d offset = 0.3 * kFaces[f].u - 0.45 * kFaces[f].v;  // off the face diagonal
    const Eigen::Vector3d start = center_m_ + 4 * n + offset;
    ExpectHit(caster_.Intersect(MakeRay(start, -n)), 3.0, center_m_ + n + offset, f);
    // t is in units of |direction|.
    ExpectHit(caster_.Intersect(MakeRay(start, -2.5 * n)), 1.2, center_m_ + n + offset, f);
  }
}

TEST_P(RayCasterTest, HitsObliqueRay) {
  const Eigen::Vector3d start = center_m_ + Eigen::Vector3d(3.2, 0.3, -0.2);
  const Eigen::Vector3d target = center_m_ + Eigen::Vector3d(1.0, 0.55, 0.25);
  const Eigen::Vector3d direction = (target - start).normalized();
  ExpectHit(caster_.Intersect(MakeRay(start, direction)), (target - start).norm(), target, 0);
  // From above, onto the top face.
  const Eigen::Vector3d top_start = center_m_ + Eigen::Vector3d(-2.0, 1.5, 7.0);
  const Eigen::Vector3d top_target = center_m_ + Eigen::Vector3d(-0.1, -0.7, 1.0);
  ExpectHit(caster_.Intersect(MakeRay(top_start, top_target - top_start)), 1.0, top_target, 4);
}

TEST_P(RayCasterTest, MissReportsNoTriangle) {
  const RayHit away = caster_.Intersect(MakeRay(center_m_ + Eigen::Vector3d(4, 0, 0), Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(away.hit);
  EXPECT_EQ(away.triangle, -1);
  EXPECT_TRUE(std::isinf(away.t));
  const RayHit beside = caster_.Intersect(MakeRay(center_m_ + Eigen::Vector3d(4, 1.01, 0), -Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(beside.hit);
  EXPECT_EQ(beside.triangle, -1);
}

TEST_P(RayCasterTest, RespectsTNearAndTFar) {
  const Eigen::Vector3d start = center_m_ + Eigen::Vector3d(4, 0.2, 0.1);
  const Eigen::Vector3d dir = -Eigen::Vector3d::UnitX();
  EXPECT_FALSE(caster_.Intersect(MakeRay(start, dir, 0.0, 2.99)).hit);
  ExpectHit(caster_.Intersect(MakeRay(start, dir, 0.0, 3.01)), 3.0, center_m_ + Eigen::Vector3d(1, 0.2, 0.1), 0);
  // Past the front face the back face is hit; its normal keeps its winding (-x, not flipped).
  ExpectHit(caster_.Intersect(MakeRay(start, dir, 3.01)), 5.0, center_m_ + Eigen::Vector3d(-1, 0.2, 0.1), 1);
  EXPECT_FALSE(caster_.Intersect(MakeRay(start, dir, 5.01)).hit);
  EXPECT_FALSE(caster_.Intersect(MakeRay(start, dir, 3.01, 4.99)).hit);
}

TEST_P(RayCasterTest, Occluded) {
  const Eigen::Vector3d start = center_m_ + Eigen::Vector3d(4, 0.2, 0.1);
  const Eigen::Vector3d end = center_m_ + Eigen::Vector3d(-4, 0.2, 0.1);
  // Segment rays: direction = end - start, t in [0, 1].
  EXPECT_TRUE(caster_.Occluded(MakeRay(start, end - start, 0.0, 1.0)));
  EXPECT_FALSE(caster_.Occluded(MakeRay(start, end - start, 0.0, 0.3)));  // stops 0.6 m before the cube
  EXPECT_FALSE(caster_.Occluded(MakeRay(start, end - start, 0.7, 1.0)));  // starts past the cube
  EXPECT_FALSE(caster_.Occluded(MakeRay(start, Eigen::Vector3d::UnitY())));
  // From inside, any direction is blocked.
  EXPECT_TRUE(caster_.Occluded(MakeRay(center_m_, Eigen::Vector3d(0.3, -0.2, 0.9))));
}

TEST_P(RayCasterTest, BatchesMatchSingleRays) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> around(-5.0, 5.0), target(-1.5, 1.5), t_near(0.0, 0.5),
      t_far(0.5, 1.5);
  std::vector<Ray> rays;
  constexpr int kNumRays = 10007;  // not a multiple of 16 nor of the chunk size
  for (int i = 0; i < kNumRays; ++i) {
    const Eigen::Vector3d start = center_m_ + Eigen::Vector3d(around(rng), around(rng), around(rng));
    const Eigen::Vector3d end = center_m_ + Eigen::Vector3d(target(rng), target(rng), target(rng));
    const bool segment = i % 3 == 0;  // some bounded rays, some half-lines
    rays.push_back(MakeRay(start, segment ? Eigen::Vector3d(end - start) : Eigen::Vector3d((end - start).normalized()),
                           t_near(rng), segment ? t_far(rng) : std::numeric_limits<double>::infinity()));
  }
  std::vector<RayHit> hits(rays.size());
  caster_.IntersectBatch(rays, hits);
  std::vector<uint8_t> occluded(rays.size());
  caster_.OccludedBatch(rays, occluded);
  int num_hits = 0, num_occluded = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const RayHit single = caster_.Intersect(rays[i]);
    ASSERT_EQ(hits[i].hit, single.hit) << "ray " << i;
    EXPECT_EQ(occluded[i] != 0, caster_.Occluded(rays[i])) << "ray " << i;
    EXPECT_EQ(occluded[i] != 0, single.hit) << "ray " << i;
    if (!single.hit) {
      EXPECT_EQ(hits[i].triangle, -1);
      continue;
    }
    ++num_hits;
    num_occluded += occluded[i];
    EXPECT_NEAR(hits[i].t, single.t, 1e-6 * (1 + single.t)) << "ray " << i;
    // A ray on a face diagonal may pick either triangle of that face.
    EXPECT_EQ(hits[i].triangle / 2, single.triangle / 2) << "ray " << i;
    EXPECT_LT((hits[i].point_m - single.point_m).norm(), kTolerance) << "ray " << i;
    EXPECT_LT((hits[i].normal - single.normal).norm(), 1e-6) << "ray " << i;
    EXPECT_GE(hits[i].t, rays[i].t_near);
    EXPECT_LE(hits[i].t, rays[i].t_far);
  }
  // Both outcomes are exercised.
  EXPECT_GT(num_hits, kNumRays / 10);
  EXPECT_LT(num_hits, kNumRays * 9 / 10);
  EXPECT_EQ(num_occluded, num_hits);
}

// Rays of a small pinhole camera: packets of neighbouring pixels take Embree's coherent traversal,
// the single rays do not; both must agree. Then the surface points traced back to a second camera.
TEST_P(RayCasterTest, CoherentCameraBatchesMatchSingleRays) {
  const Eigen::Vector3d camera = center_m_ + Eigen::Vector3d(0.7, -6.0, 1.9);
  const Eigen::Vector3d forward = (center_m_ - camera).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  // 16 neighbouring pixels span 0.04 rad, under RayCaster's coherence threshold; 241 x 157 rays
  // leave a partial last packet, and the field of view is wide enough that some rays miss.
  constexpr int kWidth = 241, kHeight = 157;
  constexpr double kFocal_px = 400.0;
  std::vector<Ray> rays;
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      rays.push_back(MakeRay(camera, (kFocal_px * forward + (u - kWidth / 2.0) * right + (v - kHeight / 2.0) * down)
                                         .normalized()));
    }
  }
  std::vector<RayHit> hits(rays.size());
  caster_.IntersectBatch(rays, hits);
  const Eigen::Vector3d second_camera = center_m_ + Eigen::Vector3d(4.0, -5.0, -3.0);  // sees -y, not +z
  std::vector<Ray> back;
  int num_hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const RayHit single = caster_.Intersect(rays[i]);
    ASSERT_EQ(hits[i].hit, single.hit) << "ray " << i;
    if (!single.hit) continue;
    ++num_hits;
    EXPECT_NEAR(hits[i].t, single.t, 1e-6 * (1 + single.t)) << "ray " << i;
    EXPECT_EQ(hits[i].triangle / 2, single.triangle / 2) << "ray " << i;
    EXPECT_LT((hits[i].normal - single.normal).norm(), 1e-6) << "ray " << i;
    back.push_back(MakeRay(hits[i].point_m, second_camera - hits[i].point_m, 1e-4, 1.0));
  }
  EXPECT_GT(num_hits, static_cast<int>(rays.size()) / 4);
  EXPECT_LT(num_hits, static_cast<int>(rays.size()));
  std::vector<uint8_t> occluded(back.size());
  caster_.OccludedBatch(back, occluded);
  int num_occluded = 0;
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(occluded[i] != 0, caster_.Occluded(back[i])) << "ray " << i;
    num_occluded += occluded[i];
  }
  // Points on faces the second camera cannot see are occluded by the cube itself.
  EXPECT_GT(num_occluded, 0);
  EXPECT_LT(num_occluded, static_cast<int>(back.size()));
}

TEST_P(RayCasterTest, BatchSizeMismatchThrows) {
  std::vector<Ray> rays(5);
  std::vector<RayHit> hits(4);
  std::vector<uint8_t> occluded(6);
  EXPECT_THROW(caster_.IntersectBatch(rays, hits), InternalError);
  EXPECT_THROW(caster_.OccludedBatch(rays, occluded), InternalError);
  caster_.IntersectBatch({}, {});  // empty batches are fine
}

// Float rays relative to the mesh origin (structure of arrays) give the results of the same rays in
// double, at UTM coordinates too; a batch larger than one chunk runs in TBB tasks, a negative t_far
// makes a ray inactive, and arrays of the wrong size are refused.
TEST_P(RayCasterTest, LocalFloatBatchesMatchDoubleRays) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> around(-5.0, 5.0), target(-1.5, 1.5), t_far(0.3, 1.2);
  constexpr int kNumRays = 9001;  // more than two chunks of 4096, not a multiple of 16
  std::vector<Ray> rays;
  std::array<std::vector<float>, 7> arrays;
  const Eigen::Vector3d origin_m = caster_.mesh().origin_m;
  for (int i = 0; i < kNumRays; ++i) {
    const Eigen::Vector3d start = center_m_ + Eigen::Vector3d(around(rng), around(rng), around(rng));
    const Eigen::Vector3d end = center_m_ + Eigen::Vector3d(target(rng), target(rng), target(rng));
    const Eigen::Vector3d local = start - origin_m;
    const Eigen::Vector3d direction = end - start;
    const float far = i % 101 == 0 ? -1.0f : static_cast<float>(t_far(rng));  // exact in float
    rays.push_back(MakeRay(start, direction, 0.0, far < 0 ? -1.0 : static_cast<double>(far)));
    const float values[7] = {static_cast<float>(local.x()),     static_cast<float>(local.y()),
                             static_cast<float>(local.z()),     static_cast<float>(direction.x()),
                             static_cast<float>(direction.y()), static_cast<float>(direction.z()), far};
    for (int k = 0; k < 7; ++k) arrays[k].push_back(values[k]);
  }
  const LocalRayBatch batch{arrays[0], arrays[1], arrays[2], arrays[3], arrays[4], arrays[5], arrays[6]};
  std::vector<uint8_t> local_occluded(kNumRays, 7), occluded(kNumRays);
  caster_.OccludedBatch(batch, local_occluded);
  caster_.OccludedBatch(rays, occluded);
  int num_occluded = 0;
  for (int i = 0; i < kNumRays; ++i) {
    if (i % 101 == 0) {
      EXPECT_EQ(local_occluded[i], 0) << "inactive ray " << i;
      continue;
    }
    EXPECT_EQ(local_occluded[i], occluded[i]) << "ray " << i;
    num_occluded += local_occluded[i];
  }
  EXPECT_GT(num_occluded, kNumRays / 10);
  EXPECT_LT(num_occluded, kNumRays * 9 / 10);
  // A small batch (one chunk, on the calling thread) agrees with the large one.
  std::vector<uint8_t> small(100);
  const auto head = [](const std::vector<float>& v) { return std::span<const float>(v.data(), 100); };
  caster_.OccludedBatch({head(arrays[0]), head(arrays[1]), head(arrays[2]), head(arrays[3]), head(arrays[4]),
                         head(arrays[5]), head(arrays[6])},
                        small);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(small[i], local_occluded[i]) << "ray " << i;
  std::vector<uint8_t> wrong(kNumRays - 1);
  EXPECT_THROW(caster_.OccludedBatch(batch, wrong), InternalError);
  LocalRayBatch short_origin = batch;
  short_origin.origin_y = short_origin.origin_y.first(10);
  EXPECT_THROW(caster_.OccludedBatch(short_origin, local_occluded), InternalError);
}

// Surface points traced back to a camera, as the evaluation traces them: tiles of 16 x 16 points 4 mm
// apart suit the coherent traversal. Whether such packets take it (forced either way, or measured)
// changes no occlusion result, for double and for local float rays, on faces the camera sees and
// on faces the cube hides, along the face diagonals (two triangles' shared edge) and its edges.
TEST_P(RayCasterTest, OcclusionDoesNotDependOnTheTraversalMode) {
  const Eigen::Vector3d camera = center_m_ + Eigen::Vector3d(3.0, -8.0, 2.5);
  const Eigen::Vector3d origin_m = caster_.mesh().origin_m;
  std::vector<Ray> rays;
  std::array<std::vector<float>, 7> arrays;
  for (int f = 0; f < 6; ++f) {
    const Face& face = kFaces[f];
    for (int tile_u = 0; tile_u < 4; ++tile_u) {
      for (int tile_v = 0; tile_v < 4; ++tile_v) {
        for (int i = 0; i < 16; ++i) {
          for (int j = 0; j < 16; ++j) {
            // Tiles on the diagonal put points exactly on the shared edge (u = v) and at the border.
            const double u = -1.0 + 0.5 * tile_u + 0.004 * i, v = -1.0 + 0.5 * tile_v + 0.004 * j;
            const Eigen::Vector3d point = center_m_ + face.normal + u * face.u + v * face.v;
            const Eigen::Vector3d start = point + 1e-4 * face.normal;
            const Eigen::Vector3d direction = camera - start;
            rays.push_back(MakeRay(start, direction, 0.0, 1.0));
            const Eigen::Vector3d local = start - origin_m;
            const float values[7] = {static_cast<float>(local.x()),     static_cast<float>(local.y()),
                                     static_cast<float>(local.z()),     static_cast<float>(direction.x()),
                                     static_cast<float>(direction.y()), static_cast<float>(direction.z()),
                                     1.0f};
            for (int k = 0; k < 7; ++k) arrays[k].push_back(values[k]);
          }
        }
      }
    }
  }
  const LocalRayBatch batch{arrays[0], arrays[1], arrays[2], arrays[3], arrays[4], arrays[5], arrays[6]};
  const size_t n = rays.size();
  std::vector<uint8_t> expected(n);
  int num_occluded = 0;
  for (size_t i = 0; i < n; ++i) num_occluded += expected[i] = caster_.Occluded(rays[i]);
  // The camera sees three faces; points on the other three are hidden by the cube.
  EXPECT_GT(num_occluded, static_cast<int>(n) / 3);
  EXPECT_LT(num_occluded, static_cast<int>(n) * 2 / 3);
  for (const CoherentTraversal policy : {CoherentTraversal::kNever, CoherentTraversal::kAlways,
                                         CoherentTraversal::kAuto}) {
    caster_.SetCoherentOcclusion(policy);
    std::vector<uint8_t> occluded(n, 7), local_occluded(n, 7);
    for (int round = 0; round < 8; ++round) {  // kAuto: timed rounds, then the mode it chose
      caster_.OccludedBatch(rays, occluded);
      caster_.OccludedBatch(batch, local_occluded);
      for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(occluded[i], expected[i]) << "ray " << i << ", policy " << static_cast<int>(policy);
        ASSERT_EQ(local_occluded[i], expected[i]) << "ray " << i << ", policy " << static_cast<int>(policy);
      }
    }
  }
}

TEST_P(RayCasterTest, NearestOutsideInFaceEdgeAndCornerRegions) {
  struct Case {
    Eigen::Vector3d offset, closest_offset;
  };
  const Case cases[] = {
      {{3.0, 0.2, -0.3}, {1.0, 0.2, -0.3}},    // face region: distance 2
      {{2.0, 3.0, 0.5}, {1.0, 1.0, 0.5}},      // edge region: sqrt(1 + 4)
      {{2.0, 3.0, 4.0}, {1.0, 1.0, 1.0}},      // corner region: sqrt(1 + 4 + 9)
      {{-1.5, -0.25, -2.5}, {-1.0, -0.25, -1.0}},  // edge region: sqrt(0.25 + 2.25)
  };
  for (const Case& c : cases) {
    const NearestSurface nearest = caster_.Nearest(center_m_ + c.offset);
    ASSERT_TRUE(nearest.found) << c.offset.transpose();
    EXPECT_NEAR(nearest.distance_m, (c.offset - c.closest_offset).norm(), kTolerance) << c.offset.transpose();
    EXPECT_LT((nearest.point_m - (center_m_ + c.closest_offset)).norm(), kTolerance) << c.offset.transpose();
    ASSERT_GE(nearest.triangle, 0);
    ASSERT_LT(nearest.triangle, 12);
  }
  // In the face region the nearest triangle belongs to that face.
  EXPECT_EQ(caster_.Nearest(center_m_ + cases[0].offset).triangle / 2, 0);
}

TEST_P(RayCasterTest, NearestInsideIsDistanceToClosestFace) {
  const NearestSurface nearest = caster_.Nearest(center_m_ + Eigen::Vector3d(0.3, -0.6, 0.1));
  ASSERT_TRUE(nearest.found);
  EXPECT_NEAR(nearest.distance_m, 0.4, kTolerance);
  EXPECT_LT((nearest.point_m - (center_m_ + Eigen::Vector3d(0.3, -1.0, 0.1))).norm(), kTolerance);
  EXPECT_EQ(nearest.triangle / 2, 3);
}

TEST_P(RayCasterTest, NearestRespectsMaxDistance) {
  const Eigen::Vector3d point = center_m_ + Eigen::Vector3d(3.0, 0.2, -0.3);  // 2 m from the +x face
  const NearestSurface cut = caster_.Nearest(point, 1.99);
  EXPECT_FALSE(cut.found);
  EXPECT_EQ(cut.triangle, -1);
  const NearestSurface within = caster_.Nearest(point, 2.01);
  ASSERT_TRUE(within.found);
  EXPECT_NEAR(within.distance_m, 2.0, kTolerance);
  EXPECT_FALSE(caster_.Nearest(point, -1.0).found);
}

TEST_P(RayCasterTest, IsInside) {
  EXPECT_TRUE(caster_.IsInside(center_m_));
  EXPECT_TRUE(caster_.IsInside(center_m_ + Eigen::Vector3d(0.99, -0.99, 0.99)));  // near a corner
  EXPECT_TRUE(caster_.IsInside(center_m_ + Eigen::Vector3d(0.0, 0.5, -0.999)));
  EXPECT_FALSE(caster_.IsInside(center_m_ + Eigen::Vector3d(1.01, 0.0, 0.0)));
  EXPECT_FALSE(caster_.IsInside(center_m_ + Eigen::Vector3d(0.0, 0.0, 3.0)));
  EXPECT_FALSE(caster_.IsInside(center_m_ + Eigen::Vector3d(-20.0, 5.0, -7.0)));
  // On the plane of the top face, beside the cube.
  EXPECT_FALSE(caster_.IsInside(center_m_ + Eigen::Vector3d(3.0, 0.0, 1.0)));
}

TEST_P(RayCasterTest, MeshIsACopyAndMoveKeepsTheScene) {
  RayCaster moved(std::move(caster_));
  EXPECT_EQ(moved.mesh().NumTriangles(), 12);
  EXPECT_EQ(moved.mesh().origin_m, origin_m_);
  const RayHit hit = moved.Intersect(MakeRay(center_m_ + Eigen::Vector3d(0.1, 0.2, 4), -Eigen::Vector3d::UnitZ()));
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t, 3.0, kTolerance);
  EXPECT_EQ(hit.triangle / 2, 4);
}

INSTANTIATE_TEST_SUITE_P(Origins, RayCasterTest,
                         ::testing::Values(Eigen::Vector3d::Zero(), Eigen::Vector3d(678000.0, 5403815.0, 0.0)),
                         [](const auto& info) { return info.index == 0 ? "NearOrigin" : "Utm"; });

TEST(RayCaster, OpenBoxUsesTheMajorityOfDirections) {
  // A box without its top: from the centre, the rays that leave through the hole see no crossing,
  // the rest see one. The vote follows the directions, so only far-outside points are certain.
  const Eigen::Vector3d center(10, 20, 5);
  const RayCaster caster(MakeCube(Eigen::Vector3d::Zero(), center, /*skip_face=*/4));
  EXPECT_EQ(caster.mesh().NumTriangles(), 10);
  EXPECT_FALSE(caster.IsInside(center + Eigen::Vector3d(0, 0, 5)));
  EXPECT_FALSE(caster.IsInside(center + Eigen::Vector3d(6, -3, 0)));
  // The hole is seen by rays: straight down through it hits the bottom face from inside.
  const RayHit hit = caster.Intersect(MakeRay(center + Eigen::Vector3d(0.2, 0.1, 5), -Eigen::Vector3d::UnitZ()));
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t, 6.0, kTolerance);
  EXPECT_EQ(hit.triangle / 2, 4);  // the former face 5 (-z) now holds triangles 8 and 9
  EXPECT_LT((hit.normal + Eigen::Vector3d::UnitZ()).norm(), 1e-6);  // pointing down, away from the ray's side
}

TEST(RayCaster, EmptyMeshMissesEverything) {
  Mesh empty;
  empty.materials.emplace_back();
  empty.groups.push_back("empty");
  const RayCaster caster(empty);
  const Ray ray = MakeRay(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d::UnitZ());
  EXPECT_FALSE(caster.Intersect(ray).hit);
  EXPECT_EQ(caster.Intersect(ray).triangle, -1);
  EXPECT_FALSE(caster.Occluded(ray));
  std::vector<Ray> rays(33, ray);
  std::vector<RayHit> hits(rays.size());
  std::vector<uint8_t> occluded(rays.size(), 1);
  caster.IntersectBatch(rays, hits);
  caster.OccludedBatch(rays, occluded);
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_FALSE(hits[i].hit);
    EXPECT_EQ(occluded[i], 0);
  }
  EXPECT_FALSE(caster.Nearest(Eigen::Vector3d::Zero()).found);
  EXPECT_FALSE(caster.IsInside(Eigen::Vector3d::Zero()));
  EXPECT_EQ(caster.mesh().NumTriangles(), 0);
}

TEST(RayCaster, NearestOnDegenerateTriangleIsOnItsLongestEdge) {
  // Collinear corners (zero area): no ray hits it, but it still has a closest point.
  Mesh mesh;
  mesh.materials.emplace_back();
  mesh.groups.push_back("sliver");
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {3, 0, 0}};
  mesh.triangles = {{0, 1, 2}};
  mesh.triangle_material = {0};
  mesh.triangle_group = {0};
  const RayCaster caster(mesh);
  const NearestSurface nearest = caster.Nearest(Eigen::Vector3d(2.5, 1.5, -2.0));
  ASSERT_TRUE(nearest.found);
  EXPECT_NEAR(nearest.distance_m, 2.5, kTolerance);
  EXPECT_LT((nearest.point_m - Eigen::Vector3d(2.5, 0, 0)).norm(), kTolerance);
  const NearestSurface beyond = caster.Nearest(Eigen::Vector3d(-1.0, 0.0, 0.0));
  ASSERT_TRUE(beyond.found);
  EXPECT_NEAR(beyond.distance_m, 1.0, kTolerance);
}

TEST(RayCaster, BadVertexIndexThrows) {
  Mesh mesh = MakeCube(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  mesh.triangles[3][1] = mesh.NumVertices();
  EXPECT_THROW(RayCaster caster(mesh), InternalError);
}

}  // namespace
}  // namespace nook
