// The per-sample kernels of the visibility loop (visibility.cc): barycentric sample tables, the
// float pinhole view of one camera, and the branch-free loops over a cluster's centroids and a
// triangle's samples that the compiler vectorises. Internal to nook::evaluation.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "evaluation/surface_samples.h"

namespace nook::evaluation::visibility_kernels {

// Barycentric sample tables for every k, built once (k <= 32: 11,440 entries in all).
const std::vector<Eigen::Vector2d>& SampleTable(int k);

// The same tables in float, structure of arrays, for the pinhole loop: barycentrics (b1, b2).
struct FloatSampleTable {
  std::vector<float> b1, b2;
};
const FloatSampleTable& SampleTableFloat(int k);

// Per-view constants of the pinhole loop, in float: the camera's rotation and its centre relative to
// the mesh origin (rounded once per view; samples are then formed relative to it, so the float
// maths never sees UTM-sized numbers).
struct PinholeView {
  float r[3][3];        // camera_from_world
  float center[3];      // camera centre - mesh origin
  float planes[4][3];   // frustum side planes (camera frame), unit normals
};

// A non-negative double bound in float, +inf beyond float's range (a plain cast would be undefined).
inline float ToFloatBound(double value) {
  return value < std::numeric_limits<float>::max() ? static_cast<float>(value) : std::numeric_limits<float>::infinity();
}

// The camera's limits for TestCentroids, in float.
struct CentroidTests {
  float d2_min, d2_max;  // squared range limits
  float cos2_max_incidence;
  float fx, fy, cx, cy, width, height;  // pinhole intrinsics, pixels
  float fxfy;
  float max_range;  // metres, +inf when unlimited
};

// TestCentroids' state bit for a triangle wholly outside the view: its bounding sphere lies beyond a
// frustum side plane, behind the camera or out of range, with a margin far above float rounding.
constexpr int kSphereOutside = 4;

// Facing and the tests of one sample at the centroid of each of `count` triangles, branch-free so
// that it vectorises (a free function with restrict pointers: GCC does not vectorise it as a
// member). state: 0 back-facing, 1 not in the image or out of range, 2 in the image but too
// oblique, 3 passes every test but occlusion; plus kSphereOutside for a front-facing triangle whose
// sphere of `bound_radius` around the centroid lies outside the view. Also n . (C - X), |C - X|^2,
// the magnification and its inverse (A_world / A_px, the squared GSD of a one-sample triangle).
// kSphereTest false leaves the sphere test out (a cluster of one-sample triangles, which the
// centroid decides; bound_radius is not read).
template <bool kSphereTest>
void TestCentroids(const PinholeView& view, const CentroidTests& t, int count, const float* __restrict gx_in,
                   const float* __restrict gy_in, const float* __restrict gz_in, const float* __restrict nx,
                   const float* __restrict ny, const float* __restrict nz, const float* __restrict bound_radius,
                   int* __restrict state,
                   float* __restrict n_dots, float* __restrict distances2, float* __restrict magnifications,
                   float* __restrict inverse_magnifications);

// Rays for all `samples` samples of a triangle that lies inside the image and the range and incidence
// limits as a whole (vectorised). Sample j is p + b1[j] edge1 + b2[j] edge2 relative to the camera
// centre (p: corner 0 + the surface offset); its depth zc0 + b1[j] ze1 + b2[j] ze2; magnification
// scale / z^3. The arrays are those of Scratch from the first free ray on.
void EmitAllSamples(int samples, const float* __restrict b1s, const float* __restrict b2s, const float p[3],
                    const float edge1[3], const float edge2[3], const float center[3], float zc0, float ze1, float ze2,
                    float scale, float ray_end, float* __restrict ox, float* __restrict oy, float* __restrict oz,
                    float* __restrict dx, float* __restrict dy, float* __restrict dz, float* __restrict tf,
                    float* __restrict magnification);

// True when no point of triangle `r` lies within the incidence limit: those points form a disc on
// its plane around the foot F of the perpendicular from the camera centre C, of radius
// n_dot tan(max incidence), and the disc lies beyond the line of one of the triangle's edges.
// Corner 0 at (ax, ay, az) from C, n_dot = n . (C - X) > 0. Only rejects for sure: the margin (1e-4
// of the distance) is far above float rounding, and a disc beyond no single edge line is kept even
// where it misses the triangle near a corner.
bool OutsideIncidenceDisc(const TriangleRecord& r, float ax, float ay, float az, float n_dot, double tan_max_incidence);

// Square roots of v[0, n) in place, four at a time where SSE2 is available (sqrtps and sqrtss are
// both correctly rounded, so every path gives the same bits; std::sqrt alone does not vectorise
// while it may set errno).
void SqrtInPlace(float* v, int n);

// Occlusion rays end at this fraction of the way to the camera centre (1e-4 x 100 m = 1 cm short).
constexpr double kRayEndFraction = 1.0 - 1e-4;

// The float ray end the BVH sees: kRayEndFraction rounded down, so a ray never reaches past it.
inline float RayEndFloat() {
  const float f = static_cast<float>(kRayEndFraction);
  return static_cast<double>(f) > kRayEndFraction ? std::nextafter(f, 0.0f) : f;
}

}  // namespace nook::evaluation::visibility_kernels
