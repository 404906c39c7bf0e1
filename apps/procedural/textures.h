// Procedural, tileable textures for the demo proxies: brick, roof tiles, wood, lattice walls, stone
// blocks and pavement.
//
// Each texture covers a square of `tile_m` metres and tiles seamlessly (layouts use whole numbers of
// bricks/tiles per tile and the noise is periodic), so a mesh UV of (metres / tile_m) gives real-size
// bricks. Rich in detail at several scales (per-element colour, joints, bevels, grain, stains), so that
// SIFT finds many distinctive features in rendered photos. Deterministic: fixed seeds, own hashing
// (noise.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace nook::procedural {

// An RGB image in [0, 1] (sRGB-encoded values), row 0 at the top (v = 1 in OpenGL UV convention).
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // width * height * 3
};

// Renders a size_px x size_px texture of a tile_m x tile_m square: `shade(u_m, v_m)` gives the
// colour at the pixel centre, u to the right and v up (metres from the tile's bottom-left corner).
RgbImage RenderTexture(int size_px, double tile_m,
                       const std::function<Eigen::Vector3f(double u_m, double v_m)>& shade);

// JPEG bytes (libjpeg through OpenCV; deterministic for equal input). quality in [1, 100]. A
// non-empty `comment` (at most 65533 bytes) is written as a COM segment after the JFIF header
// (renderer/world_detail.h reads one).
std::string EncodeJpeg(const RgbImage& image, int quality, const std::string& comment = "");

// Running-bond brickwork: `bricks_per_row` bricks across and `courses` courses up the tile.
struct BrickStyle {
  double tile_m = 4.0;
  int bricks_per_row = 16;  // 0.25 m bricks on a 4 m tile
  int courses = 64;         // 62.5 mm courses
  double mortar_m = 0.010;
  Eigen::Vector3f brick_rgb{0.42f, 0.42f, 0.43f};
  Eigen::Vector3f brick_alt_rgb{0.34f, 0.35f, 0.37f};  // some bricks drift towards this
  Eigen::Vector3f mortar_rgb{0.68f, 0.66f, 0.62f};
  float variation = 0.22f;  // per-brick brightness spread
  uint32_t seed = 1;
};
RgbImage MakeBrickTexture(const BrickStyle& style, int size_px);

// Blocks laid in rows (ashlar walls, flagstone pavement): each row split into blocks of random
// lengths, dark joints, per-block colour, speckle, worn edges and occasional moss in the joints.
struct BlockStyle {
  double tile_m = 4.0;
  int rows = 8;
  int min_blocks_per_row = 3;
  int max_blocks_per_row = 5;
  double joint_m = 0.015;
  Eigen::Vector3f base_rgb{0.62f, 0.60f, 0.56f};
  Eigen::Vector3f joint_rgb{0.22f, 0.21f, 0.20f};
  float variation = 0.16f;
  float speckle = 0.10f;  // granite grain amplitude
  float moss = 0.0f;      // fraction of joints with green moss
  uint32_t seed = 2;
};
RgbImage MakeBlockTexture(const BlockStyle& style, int size_px);

// Chinese roof tiling: columns of convex cover tiles over concave pan tiles, running down the slope
// (v up the slope), in courses with a shadowed lip.
struct RoofTileStyle {
  double tile_m = 4.0;
  int columns = 16;  // 0.25 m per cover + pan tile pair
  int courses = 14;  // ~0.29 m courses
  Eigen::Vector3f base_rgb{0.33f, 0.34f, 0.36f};
  float glaze = 0.0f;  // 0: matt fired clay; 1: glossy glazed highlights
  uint32_t seed = 3;
};
RgbImage MakeRoofTileTexture(const RoofTileStyle& style, int size_px);

// Lacquered timber boards (horizontal planks with grain, knots, worn patches).
struct WoodStyle {
  double tile_m = 4.0;
  int plank_rows = 20;     // 0.2 m boards
  int planks_per_row = 2;  // 2 m long boards, staggered
  Eigen::Vector3f lacquer_rgb{0.55f, 0.11f, 0.07f};
  Eigen::Vector3f bare_rgb{0.46f, 0.30f, 0.17f};  // wood showing through the worn lacquer
  uint32_t seed = 4;
};
RgbImage MakeWoodTexture(const WoodStyle& style, int size_px);

// A timber-framed wall bay pattern: painted beam band at the top, lattice windows with paper behind,
// solid lower panels, posts and a dado; `panels` door/window leaves across the tile.
struct LatticeStyle {
  double tile_m = 4.0;
  int panels = 4;
  Eigen::Vector3f frame_rgb{0.56f, 0.12f, 0.08f};
  Eigen::Vector3f paper_rgb{0.86f, 0.80f, 0.64f};
  Eigen::Vector3f beam_rgb{0.12f, 0.30f, 0.42f};    // painted beam (caihua) ground colour
  Eigen::Vector3f accent_rgb{0.16f, 0.48f, 0.30f};  // second beam colour
  uint32_t seed = 5;
};
RgbImage MakeLatticeTexture(const LatticeStyle& style, int size_px);

}  // namespace nook::procedural
