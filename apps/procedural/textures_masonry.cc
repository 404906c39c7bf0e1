// Brick and block (ashlar stone, flagstone pavement) textures.
#include <algorithm>
#include <cmath>

#include "apps/procedural/noise.h"
#include "apps/procedural/textures.h"

namespace nook::procedural {

namespace {

int WrapIndex(int i, int period) {
  const int r = i % period;
  return r < 0 ? r + period : r;
}

// Light from above: the top edge of a raised element is brighter, the bottom edge darker.
float Bevel(double distance_to_top_m, double distance_to_bottom_m, double width_m) {
  const float top =
      1.0f - SmoothStep(0.0f, static_cast<float>(width_m), static_cast<float>(distance_to_top_m));
  const float bottom =
      1.0f - SmoothStep(0.0f, static_cast<float>(width_m), static_cast<float>(distance_to_bottom_m));
  return 1.0f + 0.14f * top - 0.20f * bottom;
}

}  // namespace

RgbImage MakeBrickTexture(const BrickStyle& style, int size_px) {
  const double tile = style.tile_m;
  const double course_h = tile / style.courses;
  const double brick_l = tile / style.bricks_per_row;
  const uint32_t seed = style.seed;
  return RenderTexture(size_px, tile, [&](double u, double v) -> Eigen::Vector3f {
    const int course = std::clamp(static_cast<int>(std::floor(v / course_h)), 0, style.courses - 1);
    // Running bond with a little per-course irregularity (the offset keeps the tile periodic).
    const double offset = (course % 2) * 0.5 * brick_l + (HashUnit(course, 0, seed) - 0.5) * 0.16 * brick_l;
    const double su = u + offset;
    const int index = static_cast<int>(std::floor(su / brick_l));
    const int brick = WrapIndex(index, style.bricks_per_row);
    const double lu = su - index * brick_l;
    const double lv = v - course * course_h;
    // Ragged brick outlines: the mortar half-width wobbles with a 2 cm noise.
    const float ragged = TileNoise(u, v, tile, tile, 0.02, 2, seed + 11);
    const double half_mortar = 0.5 * style.mortar_m * (0.55 + 0.9 * ragged);
    const double du = std::min(lu, brick_l - lu);
    const double d_top = course_h - lv - half_mortar;
    const double d_bottom = lv - half_mortar;
    const double inside_m = std::min({du - half_mortar, d_top, d_bottom});
    const float inside = SmoothStep(-0.0012f, 0.0012f, static_cast<float>(inside_m));

    // Per-brick colour: brightness, a drift to the alternative colour, a few burnt dark bricks.
    const float h1 = HashUnit(brick, course, seed + 1);
    const float h2 = HashUnit(brick, course, seed + 2);
    const float h3 = HashUnit(brick, course, seed + 3);
    Eigen::Vector3f colour = style.brick_rgb + (style.brick_alt_rgb - style.brick_rgb) * (h2 * h2);
    colour *= 1.0f + style.variation * (2.0f * h1 - 1.0f);
    if (h3 > 0.93f) colour *= 0.62f;
    if (h3 < 0.04f) colour = colour * 0.7f + Eigen::Vector3f(0.5f, 0.5f, 0.48f) * 0.3f;  // limed brick
    // Surface: fine grain, small pits, a gentle per-brick gradient.
    const float grain = TileNoise(u, v, tile, tile, 0.012, 3, seed + 4);
    colour *= 0.86f + 0.28f * grain;
    const float pits = TileNoise(u, v, tile, tile, 0.016, 1, seed + 5);
    if (pits > 0.86f) colour *= 0.78f;
    colour *= 1.0f + 0.08f * static_cast<float>((lu / brick_l - 0.5) * (2.0 * h2 - 1.0));
    colour *= Bevel(d_top, d_bottom, 0.006);

    // Mortar: light, grainy, shadowed next to the bricks' bottom edges.
    const float mortar_grain = TileNoise(u, v, tile, tile, 0.01, 2, seed + 6);
    Eigen::Vector3f mortar = style.mortar_rgb * (0.82f + 0.3f * mortar_grain);
    mortar *= 0.8f + 0.2f * SmoothStep(0.0f, static_cast<float>(style.mortar_m), static_cast<float>(lv));

    Eigen::Vector3f result = mortar + (colour - mortar) * inside;
    // Weathering: large soft stains and vertical rain streaks.
    const float stain = TileNoise(u, v, tile, tile, 0.9, 4, seed + 7);
    const float streak =
        TileNoise(u, v, tile, tile * 1.0, 0.12, 2, seed + 8) * TileNoise(u, v, tile, tile, 1.0, 1, seed + 9);
    result *= 0.78f + 0.4f * stain;
    result *= 1.0f - 0.25f * SmoothStep(0.35f, 0.7f, streak);
    return result;
  });
}

RgbImage MakeBlockTexture(const BlockStyle& style, int size_px) {
  const double tile = style.tile_m;
  const double row_h = tile / style.rows;
  const uint32_t seed = style.seed;
  const int span = std::max(1, style.max_blocks_per_row - style.min_blocks_per_row + 1);
  // Per row: a phase and block boundaries (b_0 = 0 < b_1 < ... < b_n = tile).
  std::vector<std::vector<double>> boundaries(style.rows);
  std::vector<double> phases(style.rows);
  for (int r = 0; r < style.rows; ++r) {
    const int n = style.min_blocks_per_row + static_cast<int>(Hash(r, 7, seed) % span);
    boundaries[r].push_back(0.0);
    for (int j = 1; j < n; ++j) {
      boundaries[r].push_back((j + 0.4 * (HashUnit(r, j, seed + 1) - 0.5)) * tile / n);
    }
    boundaries[r].push_back(tile);
    phases[r] = HashUnit(r, 99, seed + 2) * tile;
  }
  return RenderTexture(size_px, tile, [&](double u, double v) -> Eigen::Vector3f {
    const int row = std::clamp(static_cast<int>(std::floor(v / row_h)), 0, style.rows - 1);
    const std::vector<double>& b = boundaries[row];
    const double su = std::fmod(u + phases[row], tile);
    const int block = static_cast<int>(std::upper_bound(b.begin(), b.end(), su) - b.begin()) - 1;
    const int j = std::clamp(block, 0, static_cast<int>(b.size()) - 2);
    const double lu = su - b[j];
    const double length = b[j + 1] - b[j];
    const double lv = v - row * row_h;
    const float ragged = TileNoise(u, v, tile, tile, 0.03, 2, seed + 3);
    const double half_joint = 0.5 * style.joint_m * (0.5 + ragged);
    const double d_top = row_h - lv - half_joint;
    const double d_bottom = lv - half_joint;
    const double inside_m = std::min({lu - half_joint, length - lu - half_joint, d_top, d_bottom});
    const float inside = SmoothStep(-0.0015f, 0.0015f, static_cast<float>(inside_m));

    const int id = j * 131 + row;
    const float h1 = HashUnit(id, row, seed + 4);
    const float h2 = HashUnit(id, row, seed + 5);
    Eigen::Vector3f colour = style.base_rgb * (1.0f + style.variation * (2.0f * h1 - 1.0f));
    colour += Eigen::Vector3f(0.04f, 0.02f, -0.02f) * (2.0f * h2 - 1.0f);  // warm/cool block tint
    // Speckled grain, per-block relief, worn darker edges.
    const float speckle = TileNoise(u, v, tile, tile, 0.011, 2, seed + 6);
    colour *= 1.0f - style.speckle + 2.0f * style.speckle * speckle;
    const float relief = TileNoise(u + 17.0 * h1, v, tile, tile, 0.18, 3, seed + 7);
    colour *= 0.9f + 0.2f * relief;
    // Pits and pale mineral spots, 1-3 cm blobs: distinctive features inside the plain faces.
    const float spots = TileNoise(u, v, tile, tile, 0.03, 2, seed + 12);
    colour *=
        1.0f - 0.25f * SmoothStep(0.72f, 0.78f, spots) + 0.12f * (1.0f - SmoothStep(0.22f, 0.28f, spots));
    colour *= 0.82f + 0.18f * SmoothStep(0.0f, 0.035f, static_cast<float>(inside_m));
    colour *= Bevel(d_top, d_bottom, 0.01);
    // A crack across some blocks: a wobbly line through a hashed point.
    if (HashUnit(id, 3, seed + 8) < 0.3f) {
      const double angle = HashUnit(id, 4, seed + 8) * 3.14159265;
      const double cu = length * (0.3 + 0.4 * HashUnit(id, 5, seed + 8));
      const double cv = row_h * (0.3 + 0.4 * HashUnit(id, 6, seed + 8));
      const double wobble = 0.02 * (TileNoise(u, v, tile, tile, 0.05, 2, seed + 9) - 0.5);
      const double distance = std::abs((lu - cu) * std::sin(angle) - (lv - cv) * std::cos(angle) + wobble);
      if (distance < 0.0018) colour *= 0.55f;
    }
    Eigen::Vector3f joint = style.joint_rgb * (0.8f + 0.4f * speckle);
    if (style.moss > 0 && TileNoise(u, v, tile, tile, 0.35, 2, seed + 10) > 1.0f - style.moss) {
      joint = Eigen::Vector3f(0.22f, 0.30f, 0.12f) * (0.7f + 0.6f * speckle);
    }
    Eigen::Vector3f result = joint + (colour - joint) * inside;
    const float stain = TileNoise(u, v, tile, tile, 1.2, 3, seed + 11);
    result *= 0.82f + 0.32f * stain;
    return result;
  });
}

}  // namespace nook::procedural
