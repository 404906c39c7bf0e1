// Deterministic hashing and tileable value noise for the procedural textures.
//
// Everything here is integer hashing plus float arithmetic, so a seed gives the same texture on every
// platform and standard library (std::*_distribution output is implementation-defined; not used).
#pragma once

#include <cstdint>

namespace nook::procedural {

// 32-bit hash of (x, y, seed) with good avalanche (murmur3-style finaliser).
uint32_t Hash(uint32_t x, uint32_t y, uint32_t seed);
// Hash mapped to [0, 1).
float HashUnit(int x, int y, uint32_t seed);

// Value noise in [0, 1) with smooth (quintic) interpolation, periodic: the lattice wraps every
// `period` cells in x and y, so a texture spanning exactly `period` cells tiles without seams.
// (x, y) are in lattice cells.
float PeriodicValueNoise(float x, float y, int period_x, int period_y, uint32_t seed);

// Fractal sum of PeriodicValueNoise over `octaves` (each twice the frequency, `gain` the amplitude),
// normalised to [0, 1). Periods double with the frequency, so the sum stays tileable.
float PeriodicFbm(float x, float y, int period_x, int period_y, int octaves, float gain, uint32_t seed);

// Noise sampled in metres on a tile `tile_u_m` x `tile_v_m`, with lattice cells of about `cell_m`
// (rounded so a whole number of cells spans the tile).
float TileNoise(double u_m, double v_m, double tile_u_m, double tile_v_m, double cell_m, int octaves,
                uint32_t seed);

float SmoothStep(float edge0, float edge1, float x);

}  // namespace nook::procedural
