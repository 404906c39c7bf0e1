// Roof tile, wood and lattice-wall textures.
#include <algorithm>
#include <cmath>

#include "apps/procedural/noise.h"
#include "apps/procedural/textures.h"

namespace nook::procedural {

namespace {

constexpr double kPi = 3.14159265358979323846;

int WrapIndex(int i, int period) {
  const int r = i % period;
  return r < 0 ? r + period : r;
}

float Fraction(double x) { return static_cast<float>(x - std::floor(x)); }

// Fine painted-timber grain used by the lattice frames.
float TimberGrain(double u, double v, double tile, uint32_t seed) {
  const float warp = TileNoise(u, v, tile, tile, 0.3, 3, seed);
  return 0.5f + 0.5f * static_cast<float>(std::sin(2.0 * kPi * (v * 55.0 + 4.0 * warp)));
}

}  // namespace

RgbImage MakeRoofTileTexture(const RoofTileStyle& style, int size_px) {
  const double tile = style.tile_m;
  const double column_w = tile / style.columns;
  const double course_l = tile / style.courses;
  const uint32_t seed = style.seed;
  constexpr double kCoverHalf = 0.22;  // cover tile half-width, fraction of a column
  return RenderTexture(size_px, tile, [&](double u, double v) -> Eigen::Vector3f {
    const int column = WrapIndex(static_cast<int>(std::floor(u / column_w)), style.columns);
    const double lu = u / column_w - std::floor(u / column_w);
    const double d_cover = std::min(lu, 1.0 - lu);
    const bool cover = d_cover < kCoverHalf;
    // Pan tiles are laid half a course out of step with the cover tiles.
    const double course_pos = v / course_l + (cover ? 0.0 : 0.5);
    const int course = WrapIndex(static_cast<int>(std::floor(course_pos)), style.courses);
    const float t = Fraction(course_pos);  // 0: lower (downslope) end of a tile, 1: under the next lip
    float shade;
    float highlight = 0.0f;
    if (cover) {
      const double x = (lu < 0.5 ? lu : lu - 1.0) / kCoverHalf;  // -1 .. 1 across the cylinder
      const double height = std::sqrt(std::max(0.0, 1.0 - x * x));
      shade = static_cast<float>(0.42 + 0.42 * height - 0.22 * x);
      highlight =
          style.glaze * std::pow(std::max(0.0f, 1.0f - static_cast<float>(std::abs(x + 0.35)) / 0.18f), 2.0f);
      shade *= 1.0f + 0.25f * (1.0f - SmoothStep(0.0f, 0.06f, t));  // rounded, lit tile end
    } else {
      const double x = (lu - 0.5) / (0.5 - kCoverHalf);  // -1 .. 1 across the trough
      shade = static_cast<float>(0.38 + 0.30 * (1.0 - x * x) + 0.10 * x);
      shade *= 1.0f - 0.45f * SmoothStep(0.65f, 1.0f, static_cast<float>(std::abs(x)));  // shadow of covers
      highlight = 0.4f * style.glaze *
                  std::pow(std::max(0.0f, 1.0f - static_cast<float>(std::abs(x - 0.2)) / 0.25f), 3.0f);
    }
    shade *= 1.0f - 0.55f * SmoothStep(0.88f, 1.0f, t);  // shadow cast by the next course's lip
    const int element = column * 2 + (cover ? 0 : 1);
    const float h1 = HashUnit(element, course, seed + 1);
    const float h2 = HashUnit(element, course, seed + 2);
    Eigen::Vector3f colour = style.base_rgb * (0.86f + 0.28f * h1);
    if (h2 > 0.95f) colour *= 0.7f;  // an old, darker tile
    if (h2 < 0.03f) colour = colour * 0.6f + Eigen::Vector3f(0.5f, 0.45f, 0.3f) * 0.4f;  // replaced tile
    const float grain = TileNoise(u, v, tile, tile, 0.012, 2, seed + 3);
    colour *= 0.9f + 0.2f * grain;
    // Dirt running down the slope and lichen patches.
    const float streak =
        TileNoise(u, v, tile, tile, 0.06, 2, seed + 4) * TileNoise(u, v, tile, tile, 0.9, 2, seed + 5);
    colour *= 1.0f - 0.35f * SmoothStep(0.3f, 0.6f, streak);
    const float lichen = TileNoise(u, v, tile, tile, 0.05, 3, seed + 6);
    if (lichen > 0.74f) colour = colour * 0.6f + Eigen::Vector3f(0.55f, 0.56f, 0.45f) * 0.4f;
    return colour * shade + Eigen::Vector3f::Constant(highlight);
  });
}

RgbImage MakeWoodTexture(const WoodStyle& style, int size_px) {
  const double tile = style.tile_m;
  const double row_h = tile / style.plank_rows;
  const double plank_l = tile / style.planks_per_row;
  const uint32_t seed = style.seed;
  return RenderTexture(size_px, tile, [&](double u, double v) -> Eigen::Vector3f {
    const int row = std::clamp(static_cast<int>(std::floor(v / row_h)), 0, style.plank_rows - 1);
    const double lv = v - row * row_h;
    const double su = u + HashUnit(row, 0, seed) * plank_l;
    const int index = static_cast<int>(std::floor(su / plank_l));
    const int plank = WrapIndex(index, style.planks_per_row);
    const double lu = su - index * plank_l;
    const double gap = std::min({lv, row_h - lv, lu, plank_l - lu});
    const float inside = SmoothStep(0.0012f, 0.0032f, static_cast<float>(gap));
    const int id = plank * 977 + row;
    const float h1 = HashUnit(id, 1, seed + 1);
    // Grain: growth rings stretched along the board, bent by noise and around a knot.
    const float warp = TileNoise(u, v, tile, tile, 0.35, 3, seed + 2);
    double ring = lv * 65.0 + 5.0 * warp + h1 * 10.0;
    const double knot_u = plank_l * (0.15 + 0.7 * HashUnit(id, 2, seed + 3));
    const double knot_v = row_h * (0.3 + 0.4 * HashUnit(id, 3, seed + 3));
    const double knot_r = 0.012 + 0.02 * HashUnit(id, 4, seed + 3);
    const double dk = std::hypot((lu - knot_u) * 0.45, lv - knot_v);
    const bool has_knot = HashUnit(id, 5, seed + 3) < 0.6f;
    if (has_knot) ring += 2.5 * knot_r / (dk + knot_r);
    const float grain = 0.5f + 0.5f * static_cast<float>(std::sin(2.0 * kPi * ring));
    const float fibre = TileNoise(u, v, tile, tile, 0.01, 2, seed + 4);
    Eigen::Vector3f bare = style.bare_rgb * (0.75f + 0.3f * grain) * (0.9f + 0.2f * fibre);
    if (has_knot && dk < knot_r) bare *= 0.55f;
    Eigen::Vector3f lacquer = style.lacquer_rgb * (0.88f + 0.12f * grain) * (0.92f + 0.16f * h1);
    lacquer *= 0.93f + 0.14f * fibre;
    // Worn lacquer: patches and the board edges show the bare wood.
    const float wear = TileNoise(u, v, tile, tile, 0.22, 4, seed + 5) +
                       0.25f * (1.0f - SmoothStep(0.0f, 0.015f, static_cast<float>(gap)));
    const float worn = SmoothStep(0.66f, 0.72f, wear);
    Eigen::Vector3f colour = lacquer + (bare - lacquer) * worn;
    const float flecks = TileNoise(u, v, tile, tile, 0.01, 1, seed + 6);
    if (flecks > 0.88f) colour *= 0.75f;
    const Eigen::Vector3f gap_colour(0.08f, 0.04f, 0.03f);
    Eigen::Vector3f result = gap_colour + (colour - gap_colour) * inside;
    result *=
        1.0f + 0.12f * (1.0f - SmoothStep(0.0f, 0.01f, static_cast<float>(row_h - lv)));  // lit top edge
    const float grime = TileNoise(u, v, tile, tile, 1.0, 3, seed + 7);
    return result * (0.82f + 0.3f * grime);
  });
}

namespace {

// The painted beam band (caihua): one cartouche per bay with rosettes and stripes at its ends.
Eigen::Vector3f BeamColour(const LatticeStyle& style, double lu, double lv, double bay_w, double band_h,
                           int bay) {
  const Eigen::Vector3f gold(0.80f, 0.64f, 0.24f);
  const Eigen::Vector3f white(0.88f, 0.88f, 0.84f);
  const Eigen::Vector3f red(0.62f, 0.14f, 0.10f);
  const double x = lu / bay_w;                   // 0..1 along the bay
  const double y = lv / band_h;                  // 0..1 up the band
  if (y < 0.08 || y > 0.92) return gold * 0.9f;  // gilded border lines
  // End stripes.
  const double end = std::min(x, 1.0 - x);
  if (end < 0.12) {
    const int stripe = static_cast<int>(end / 0.03);
    return stripe % 2 == 0 ? style.accent_rgb : style.beam_rgb * 1.2f;
  }
  // Rosettes between the stripes and the cartouche.
  const double rosette_x = x < 0.5 ? 0.2 : 0.8;
  const double ring = std::hypot((x - rosette_x) * bay_w, (y - 0.5) * band_h) / (0.3 * band_h);
  if (ring < 1.0) {
    if (ring < 0.25) return gold;
    if (ring < 0.5) return red;
    if (ring < 0.62) return white;
    if (ring < 0.85) return style.accent_rgb;
    return gold;
  }
  // Cartouche: an elongated hexagon with a gold outline; its body carries a lozenge pattern.
  const double cx = std::abs(x - 0.5) / 0.2, cy = std::abs(y - 0.5) / 0.34;
  const double hex = cx + 0.45 * cy;
  if (cy < 1.0 && hex < 1.0) {
    if (hex > 0.88 || cy > 0.86) return gold;
    const int lozenge = (static_cast<int>(std::floor((x * bay_w + y * band_h) / 0.05)) +
                         static_cast<int>(std::floor((x * bay_w - y * band_h) / 0.05))) &
                        1;
    return lozenge ? white * 0.9f : style.beam_rgb * (1.1f + 0.1f * static_cast<float>(bay % 2));
  }
  return (static_cast<int>(std::floor(x * 18.0)) % 2 == 0) ? style.beam_rgb : style.beam_rgb * 0.8f;
}

}  // namespace

RgbImage MakeLatticeTexture(const LatticeStyle& style, int size_px) {
  const double tile = style.tile_m;
  const double bay_w = tile / style.panels;
  const uint32_t seed = style.seed;
  // Heights (fractions of the tile): dado, lower panel, window, transom, painted beam.
  const double dado_top = 0.11 * tile, panel_top = 0.39 * tile, window_top = 0.81 * tile,
               beam_bottom = 0.86 * tile;
  constexpr double kFrame = 0.07, kMullion = 0.05, kPost = 0.14;
  return RenderTexture(size_px, tile, [&](double u, double v) -> Eigen::Vector3f {
    const int bay = WrapIndex(static_cast<int>(std::floor(u / bay_w)), style.panels);
    const double lu = u - std::floor(u / bay_w) * bay_w;
    const float grain = TimberGrain(u, v, tile, seed);
    const float grime = TileNoise(u, v, tile, tile, 0.8, 3, seed + 1);
    const float speck = TileNoise(u, v, tile, tile, 0.012, 2, seed + 2);
    const Eigen::Vector3f frame = style.frame_rgb * (0.9f + 0.12f * grain) * (0.9f + 0.2f * speck);
    Eigen::Vector3f colour;
    const bool is_post =
        (bay == 0 && lu < kPost * 0.5) || (bay == style.panels - 1 && bay_w - lu < kPost * 0.5);
    if (v >= beam_bottom) {
      colour = BeamColour(style, lu, v - beam_bottom, bay_w, tile - beam_bottom, bay);
      colour *= 0.9f + 0.2f * speck;
    } else if (is_post) {
      const double edge = std::min(lu, bay_w - lu);
      colour =
          frame * (0.85f + 0.3f * static_cast<float>(std::sin(kPi * (edge / (kPost * 0.5) * 0.5 + 0.5))));
    } else if (v < dado_top) {
      // Dado: vertical boards with dark joints.
      const double board = u / 0.16 - std::floor(u / 0.16);
      const float bevel = 1.0f - 0.3f * SmoothStep(0.85f, 1.0f, static_cast<float>(v / dado_top));
      colour = style.frame_rgb * 0.7f * (0.85f + 0.25f * grain) * bevel;
      if (board < 0.04) colour *= 0.5f;
    } else if (std::min(lu, bay_w - lu) < kMullion * 0.5 + 0.002) {
      colour = frame * 0.85f;  // mullion between leaves
    } else if (v < panel_top) {
      // Raised lower panel: frame, bevel (lit from the top left), field with a carved ring.
      const double left = lu - kMullion * 0.5, right = bay_w - kMullion * 0.5 - lu;
      const double bottom = v - dado_top, top = panel_top - v;
      const double d = std::min({left, right, bottom, top});
      if (d < kFrame) {
        colour = frame;
      } else if (d < kFrame + 0.04) {
        colour = frame * ((d == top || d == left) ? 1.18f : 0.68f);
      } else {
        colour = frame * 0.95f * (0.92f + 0.16f * HashUnit(bay, 1, seed + 3));
        const double ring = std::hypot(lu - 0.5 * bay_w, v - 0.5 * (dado_top + panel_top));
        const double radius = 0.16 + 0.06 * HashUnit(bay, 7, seed + 3);
        if (std::abs(ring - radius) < 0.012) colour *= 0.6f;
        if (std::abs(ring - radius * 0.55) < 0.008) colour *= 1.2f;
      }
    } else if (v < window_top) {
      const double d =
          std::min({lu - kMullion * 0.5, bay_w - kMullion * 0.5 - lu, v - panel_top, window_top - v});
      if (d < kFrame) {
        colour = frame;
      } else {
        // Lattice: square, diagonal or offset ("step") grids chosen per leaf.
        const int pattern = static_cast<int>(Hash(bay, 2, seed + 4) % 3);
        double a = lu, b = v - panel_top;
        if (pattern == 1) {
          const double s = std::sqrt(0.5);
          const double ra = (a - b) * s, rb = (a + b) * s;
          a = ra;
          b = rb;
        }
        const double cell = pattern == 1 ? 0.11 : 0.13;
        double ca = a / cell;
        const double cb = b / cell;
        if (pattern == 2 && (static_cast<int>(std::floor(cb)) & 1)) ca += 0.5;
        const double fa = ca - std::floor(ca), fb = cb - std::floor(cb);
        const double bar = std::min({fa, 1.0 - fa, fb, 1.0 - fb}) * cell;
        if (bar < 0.014) {
          colour = frame * (bar < 0.006 ? 1.1f : 0.85f);
        } else {
          const int cell_id = static_cast<int>(std::floor(ca)) * 31 + static_cast<int>(std::floor(cb));
          const float paper_noise = TileNoise(u, v, tile, tile, 0.03, 2, seed + 5);
          colour = style.paper_rgb * (0.86f + 0.18f * paper_noise) * (0.9f + 0.1f * static_cast<float>(fb));
          if (HashUnit(cell_id, bay, seed + 6) < 0.04f)
            colour = Eigen::Vector3f(0.12f, 0.10f, 0.08f);                                       // torn
          colour *= 1.0f - 0.35f * (1.0f - SmoothStep(0.014f, 0.03f, static_cast<float>(bar)));  // bar shadow
        }
      }
    } else {
      colour = frame * (v < window_top + 0.02 ? 0.7f : 1.0f);  // transom rail
    }
    return colour * (0.8f + 0.3f * grime);
  });
}

}  // namespace nook::procedural
