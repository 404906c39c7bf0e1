#include "apps/procedural/noise.h"

#include <algorithm>
#include <cmath>

namespace nook::procedural {

uint32_t Hash(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B1u;
  h ^= x * 0x85EBCA77u;
  h = (h << 13) | (h >> 19);
  h ^= y * 0xC2B2AE3Du;
  h ^= h >> 16;
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

float HashUnit(int x, int y, uint32_t seed) {
  return static_cast<float>(Hash(static_cast<uint32_t>(x), static_cast<uint32_t>(y), seed) >> 8) *
         (1.0f / 16777216.0f);
}

namespace {
int Wrap(int i, int period) {
  const int r = i % period;
  return r < 0 ? r + period : r;
}
float Quintic(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
}  // namespace

float PeriodicValueNoise(float x, float y, int period_x, int period_y, uint32_t seed) {
  const float fx = std::floor(x);
  const float fy = std::floor(y);
  const int ix = static_cast<int>(fx);
  const int iy = static_cast<int>(fy);
  const float tx = Quintic(x - fx);
  const float ty = Quintic(y - fy);
  const int x0 = Wrap(ix, period_x), x1 = Wrap(ix + 1, period_x);
  const int y0 = Wrap(iy, period_y), y1 = Wrap(iy + 1, period_y);
  const float a = HashUnit(x0, y0, seed), b = HashUnit(x1, y0, seed);
  const float c = HashUnit(x0, y1, seed), d = HashUnit(x1, y1, seed);
  const float top = a + (b - a) * tx;
  const float bottom = c + (d - c) * tx;
  return top + (bottom - top) * ty;
}

float PeriodicFbm(float x, float y, int period_x, int period_y, int octaves, float gain, uint32_t seed) {
  float sum = 0.0f, amplitude = 1.0f, norm = 0.0f;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * PeriodicValueNoise(x, y, period_x, period_y, seed + 977u * static_cast<uint32_t>(o));
    norm += amplitude;
    amplitude *= gain;
    x *= 2.0f;
    y *= 2.0f;
    period_x *= 2;
    period_y *= 2;
  }
  return sum / norm;
}

float TileNoise(double u_m, double v_m, double tile_u_m, double tile_v_m, double cell_m, int octaves,
                uint32_t seed) {
  const int period_x = std::max(1, static_cast<int>(std::lround(tile_u_m / cell_m)));
  const int period_y = std::max(1, static_cast<int>(std::lround(tile_v_m / cell_m)));
  return PeriodicFbm(static_cast<float>(u_m / tile_u_m * period_x),
                     static_cast<float>(v_m / tile_v_m * period_y), period_x, period_y, octaves, 0.5f, seed);
}

float SmoothStep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

}  // namespace nook::procedural
