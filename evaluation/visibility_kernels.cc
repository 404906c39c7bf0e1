#include "evaluation/visibility_kernels.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <array>

// The branch-free loops below also get an AVX2 build, picked at load time where the CPU has it
// (8 floats a step instead of 4). AVX2 alone, not FMA: the same operations with the same rounding,
// so the results are bit-identical on every x86-64 CPU.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define NOOK_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NOOK_AVX2_CLONES
#endif

namespace nook::evaluation::visibility_kernels {

// Barycentric sample tables for every k, built once (k <= 32: 11,440 entries in all).
const std::vector<Eigen::Vector2d>& SampleTable(int k) {
  static const std::array<std::vector<Eigen::Vector2d>, kMaxSamplesPerSide + 1> tables = [] {
    std::array<std::vector<Eigen::Vector2d>, kMaxSamplesPerSide + 1> result;
    for (int side = 1; side <= kMaxSamplesPerSide; ++side) {
      for (int i = 0; i < side * side; ++i) result[side].push_back(SampleBarycentric(side, i));
    }
    return result;
  }();
  return tables[k];
}

const FloatSampleTable& SampleTableFloat(int k) {
  static const std::array<FloatSampleTable, kMaxSamplesPerSide + 1> tables = [] {
    std::array<FloatSampleTable, kMaxSamplesPerSide + 1> result;
    for (int side = 1; side <= kMaxSamplesPerSide; ++side) {
      for (const Eigen::Vector2d& b : SampleTable(side)) {
        result[side].b1.push_back(static_cast<float>(b.x()));
        result[side].b2.push_back(static_cast<float>(b.y()));
      }
    }
    return result;
  }();
  return tables[k];
}

// Facing and the tests of one sample at the centroid of each of `count` triangles, branch-free so
// that it vectorises (a free function with restrict pointers: GCC does not vectorise it as a
// member). state: 0 back-facing, 1 not in the image or out of range, 2 in the image but too
// oblique, 3 passes every test but occlusion. Also n . (C - X), |C - X|^2, the magnification and
// its inverse (A_world / A_px, the squared GSD of a one-sample triangle).
template <bool kSphereTest>
NOOK_AVX2_CLONES void TestCentroids(const PinholeView& view, const CentroidTests& t, int count, const float* __restrict gx_in,
                   const float* __restrict gy_in, const float* __restrict gz_in, const float* __restrict nx,
                   const float* __restrict ny, const float* __restrict nz, const float* __restrict bound_radius,
                   int* __restrict state, float* __restrict n_dots, float* __restrict distances2,
                   float* __restrict magnifications, float* __restrict inverse_magnifications) {
  const float cxw = view.center[0], cyw = view.center[1], czw = view.center[2];
  const float r00 = view.r[0][0], r01 = view.r[0][1], r02 = view.r[0][2];
  const float r10 = view.r[1][0], r11 = view.r[1][1], r12 = view.r[1][2];
  const float r20 = view.r[2][0], r21 = view.r[2][1], r22 = view.r[2][2];
  const float d2_min = t.d2_min, d2_max = t.d2_max, cos2 = t.cos2_max_incidence;
  const float fx = t.fx, fy = t.fy, cx = t.cx, cy = t.cy, width = t.width, height = t.height, fxfy = t.fxfy;
  const float max_range = t.max_range;
  const float(&planes)[4][3] = view.planes;
  for (int j = 0; j < count; ++j) {
    const float gx = gx_in[j] - cxw, gy = gy_in[j] - cyw, gz = gz_in[j] - czw;  // centroid - C
    const float n_dot = -(nx[j] * gx + ny[j] * gy + nz[j] * gz);
    const float xc = r00 * gx + r01 * gy + r02 * gz;
    const float yc = r10 * gx + r11 * gy + r12 * gz;
    const float zc = r20 * gx + r21 * gy + r22 * gz;
    const float distance2 = gx * gx + gy * gy + gz * gz;
    const float inv_z = 1.0f / zc;
    const float u = fx * (xc * inv_z) + cx, v = fy * (yc * inv_z) + cy;
    const int front = static_cast<int>(n_dot > 0);
    const int seen = static_cast<int>(zc > 1e-9f) & static_cast<int>(distance2 >= d2_min) &
                     static_cast<int>(distance2 <= d2_max) & static_cast<int>(u >= 0) & static_cast<int>(v >= 0) &
                     static_cast<int>(u < width) & static_cast<int>(v < height);
    const int steep = static_cast<int>(n_dot * n_dot >= cos2 * distance2);
    int outside = 0;
    if constexpr (kSphereTest) {
      // With a slack of 1e-5 of the distance (as PinholeTriangle's corner tests).
      const float reach = bound_radius[j] + 1e-5f * (std::abs(xc) + std::abs(yc) + std::abs(zc));
      const float far = max_range + reach;
      outside = static_cast<int>(zc < -reach) | static_cast<int>(distance2 > far * far);
      for (int p = 0; p < 4; ++p) {
        outside |= static_cast<int>(planes[p][0] * xc + planes[p][1] * yc + planes[p][2] * zc > reach);
      }
    }
    state[j] = front * (1 + seen + (seen & steep) + kSphereOutside * outside);
    n_dots[j] = n_dot;
    distances2[j] = distance2;
    magnifications[j] = fxfy * n_dot * (inv_z * inv_z * inv_z);
    inverse_magnifications[j] = zc * zc * zc / (fxfy * n_dot);
  }
}

template void TestCentroids<false>(const PinholeView&, const CentroidTests&, int, const float* __restrict,
                                   const float* __restrict, const float* __restrict, const float* __restrict,
                                   const float* __restrict, const float* __restrict, const float* __restrict,
                                   int* __restrict, float* __restrict, float* __restrict, float* __restrict,
                                   float* __restrict);
template void TestCentroids<true>(const PinholeView&, const CentroidTests&, int, const float* __restrict,
                                  const float* __restrict, const float* __restrict, const float* __restrict,
                                  const float* __restrict, const float* __restrict, const float* __restrict,
                                  int* __restrict, float* __restrict, float* __restrict, float* __restrict,
                                  float* __restrict);

// Rays for all `samples` samples of a triangle that lies inside the image and the range and incidence
// limits as a whole (vectorised). Sample j is p + b1[j] edge1 + b2[j] edge2 relative to the camera
// centre (p: corner 0 + the surface offset); its depth zc0 + b1[j] ze1 + b2[j] ze2; magnification
// scale / z^3. The arrays are those of Scratch from the first free ray on.
NOOK_AVX2_CLONES void EmitAllSamples(int samples, const float* __restrict b1s, const float* __restrict b2s, const float p[3],
                    const float edge1[3], const float edge2[3], const float center[3], float zc0, float ze1, float ze2,
                    float scale, float ray_end, float* __restrict ox, float* __restrict oy, float* __restrict oz,
                    float* __restrict dx, float* __restrict dy, float* __restrict dz, float* __restrict tf,
                    float* __restrict magnification) {
  const float px = p[0], py = p[1], pz = p[2];
  const float e1x = edge1[0], e1y = edge1[1], e1z = edge1[2], e2x = edge2[0], e2y = edge2[1], e2z = edge2[2];
  const float cx = center[0], cy = center[1], cz = center[2];
  for (int j = 0; j < samples; ++j) {
    const float b1 = b1s[j], b2 = b2s[j];
    const float inv_z = 1.0f / (zc0 + b1 * ze1 + b2 * ze2);
    const float wx = px + b1 * e1x + b2 * e2x, wy = py + b1 * e1y + b2 * e2y, wz = pz + b1 * e1z + b2 * e2z;
    ox[j] = cx + wx;
    oy[j] = cy + wy;
    oz[j] = cz + wz;
    dx[j] = -wx;
    dy[j] = -wy;
    dz[j] = -wz;
    tf[j] = ray_end;
    magnification[j] = scale * (inv_z * inv_z * inv_z);
  }
}

bool OutsideIncidenceDisc(const TriangleRecord& r, float ax, float ay, float az, float n_dot, double tan_max_incidence) {
  const float radius = ToFloatBound(n_dot * tan_max_incidence);  // +inf at 90 deg
  const float margin = 1e-4f * (std::abs(ax) + std::abs(ay) + std::abs(az) + radius);
  const float foot[3] = {-n_dot * r.normal[0], -n_dot * r.normal[1], -n_dot * r.normal[2]};  // F - C
  const float corners[3][3] = {{ax, ay, az},
                               {ax + r.edge1[0], ay + r.edge1[1], az + r.edge1[2]},
                               {ax + r.edge2[0], ay + r.edge2[1], az + r.edge2[2]}};
  for (int e = 0; e < 3; ++e) {
    const float* p = corners[e];
    const float* q = corners[(e + 1) % 3];
    const float* opposite = corners[(e + 2) % 3];
    const float edge[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    // In-plane normal of the edge, (q - p) x n, turned away from the opposite corner.
    float m[3] = {edge[1] * r.normal[2] - edge[2] * r.normal[1], edge[2] * r.normal[0] - edge[0] * r.normal[2],
                  edge[0] * r.normal[1] - edge[1] * r.normal[0]};
    if (m[0] * (opposite[0] - p[0]) + m[1] * (opposite[1] - p[1]) + m[2] * (opposite[2] - p[2]) > 0) {
      for (float& c : m) c = -c;
    }
    const float side = m[0] * (foot[0] - p[0]) + m[1] * (foot[1] - p[1]) + m[2] * (foot[2] - p[2]);
    const float reach = radius + margin;
    if (side > 0 && side * side > reach * reach * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2])) return true;
  }
  return false;
}

// Square roots of v[0, n) in place, four at a time where SSE2 is available (sqrtps and sqrtss are
// both correctly rounded, so every path gives the same bits; std::sqrt alone does not vectorise
// while it may set errno).
void SqrtInPlace(float* v, int n) {
  int j = 0;
#if defined(__SSE2__)
  for (; j + 4 <= n; j += 4) _mm_storeu_ps(v + j, _mm_sqrt_ps(_mm_loadu_ps(v + j)));
#endif
  for (; j < n; ++j) v[j] = std::sqrt(v[j]);
}

}  // namespace nook::evaluation::visibility_kernels
