// Dodging (radiometric balancing) of ortho images, formats.md "Dodging": the Wallis filter and MASK
// dodging on luminance, and global gain balancing between images.
//
// Both filters work from one statistics grid of the whole image (LuminanceGrid, 16 px cells,
// accumulated tile by tile) and evaluate their coefficients by bilinear interpolation between cell
// centres, so any tile is dodged on its own and tiles meet without seams: a 30000 x 30000 px DOM
// is never held in memory. Luminance is BT.601 luma Y = 0.299 R + 0.587 G + 0.114 B; a pixel's
// RGB moves by Y' - Y, which keeps its chroma (YCbCr). Transparent pixels (alpha 0) are skipped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace nook {

// An RGBA8 image, row-major, top row first (alpha 0 = nothing there).
struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // 4 per pixel

  RgbaImage() = default;
  RgbaImage(int w, int h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4, 0) {}
  uint8_t* Pixel(int x, int y) { return rgba.data() + (static_cast<size_t>(y) * width + x) * 4; }
  const uint8_t* Pixel(int x, int y) const { return rgba.data() + (static_cast<size_t>(y) * width + x) * 4; }
};

enum class DodgeMethod { kNone, kWallis, kMask };
// "none", "wallis", "mask"; ParseDodgeMethod throws nook::InputError naming `what`.
DodgeMethod ParseDodgeMethod(const std::string& name, const std::string& what = "dodge");
const char* DodgeMethodName(DodgeMethod method);

struct DodgeOptions {
  DodgeMethod method = DodgeMethod::kNone;
  // Wallis (the form of photogrammetric dodging, e.g. Zhang et al. 2003):
  //   Y' = r1 (Y - m_l) + b m_t + (1 - b) g m_l,   r1 = min(max_gain, c s_t / (c s_l + (1 - c) s_t)),
  // with m_l, s_l the mean and std of the luminance over the block holding the pixel and g the
  // global balancing gain (it moves the brightness only, never the texture). b evens the block
  // means towards m_t; c bounds the stretch of flat blocks by c / (1 - c) (c = 0.5: never
  // stretched), and max_gain caps it outright. Defaults measured on real photo textures (PLATEAU,
  // Rotterdam, Helsinki, Ingolstadt; docs/ortho.md "Dodging"): the light evens by 45-95 % and the
  // high-frequency energy grows by under 1.25 x, also where the wall was flat before.
  double target_mean = 127.0;  // m_t, luma [0, 255]
  double target_std = 50.0;    // s_t, > 0 (typical 40-60)
  double brightness = 0.75;    // b, [0, 1]: 1 = every block to m_t; 0 = brightness kept
  double contrast = 0.6;       // c, [0, 1]: flat blocks stretched at most c / (1 - c) = 1.5 x
  int window_px = 64;          // Wallis block side, rounded to a multiple of 16, >= 16
  double max_gain = 1.25;      // cap of r1 (and of MASK's k): dark, flat or noisy blocks are not stretched into noise
  // MASK: Y' = k (Y - B) + b m_t + (1 - b) g B, B the Gaussian low-pass background, k the same
  // Wallis contrast law on the residual std s_r = std(Y - B) of the whole image (capped by max_gain).
  double mask_sigma_px = 100.0;  // > 0
  // Global gain balancing between the images of one run (facades): the brightness scaled by
  // mean(all) / mean(image), clamped to [1/2, 2], before dodging. No effect on a single image.
  bool balance = true;
  // Grey-scale, edge-preserving output for line drawings: luma only (R = G = B), then a bilateral
  // filter (sigma grey_sigma_px in space, grey_sigma_luma in luma) that flattens texture noise
  // and keeps the edges. Applied after dodging, tile by tile with a halo (no seams).
  bool grey = false;
  double grey_sigma_px = 2.0;      // [0.5, 20]
  double grey_sigma_luma = 12.0;   // [1, 255]

  // Throws nook::InputError "dodge.<field> = value: constraint".
  void Validate() const;
  // Pixels of context a tile needs on each side for the grey filter (0 without `grey`).
  int HaloPx() const;
};

// Luminance sums over the 16 px cells of a width x height image, filled tile by tile.
class LuminanceGrid {
 public:
  static constexpr int kCellPx = 16;
  LuminanceGrid(int width_px, int height_px);
  // Adds the opaque pixels of `tile`, whose top-left pixel is image pixel (x0, y0).
  void Add(int x0, int y0, const RgbaImage& tile);

  int width_px() const { return width_; }
  int height_px() const { return height_; }
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  double Sum(int c, int r) const { return sum_[Index(c, r)]; }
  double SumSq(int c, int r) const { return sum_sq_[Index(c, r)]; }
  double Count(int c, int r) const { return count_[Index(c, r)]; }
  double Mean() const;       // of all opaque pixels; 0 when none
  double TotalCount() const;

 private:
  size_t Index(int c, int r) const { return static_cast<size_t>(r) * cols_ + c; }
  int width_, height_, cols_, rows_;
  std::vector<double> sum_, sum_sq_, count_;
};

// The dodging transform of one image, built from its statistics; Apply works on any tile alone.
class Dodger {
 public:
  // `gain` (from BalanceGains) scales the luminance before the filter.
  Dodger(const DodgeOptions& options, const LuminanceGrid& grid, double gain = 1.0);
  // Dodges `tile` in place; its top-left pixel is image pixel (x0, y0). Without `grey` any tile
  // alone gives the same pixels as the whole image; with `grey`, pass a tile read with
  // options.HaloPx() of context on each side (clamped to the image) and crop it afterwards.
  void Apply(int x0, int y0, RgbaImage* tile) const;
  // The range of the luminance multiplier applied (r1 or k, times the gain for `none`).
  double min_multiplier() const { return min_a_; }
  double max_multiplier() const { return max_a_; }

 private:
  DodgeOptions options_;
  double gain_;
  int width_, height_;
  int cell_px_ = 16;           // coefficient grid spacing
  int cols_ = 0, rows_ = 0;
  std::vector<float> a_, b_;   // Y' = a Y + b at cell centres
  double min_a_ = 1.0, max_a_ = 1.0;
  void FinishRange();  // min_a_, max_a_ from a_
  void Transform(int x0, int y0, RgbaImage* tile) const;
};

// Gains that bring every image's mean luminance to the count-weighted mean of all (clamped to
// [1/2, 2]); all 1 for one image or when `options.balance` is false.
std::vector<double> BalanceGains(const std::vector<const LuminanceGrid*>& grids, const DodgeOptions& options);

// The numbers of the dodging sidecar.
struct ImageStatistics {
  double block_mean_std = 0.0;   // std of the mean luma of 64 x 64 blocks (>= 50 % opaque)
  double gradient_energy = 0.0;  // mean of |grad Y|^2 (forward differences, opaque pairs)
  double mean_luminance = 0.0;
  int blocks = 0;
};

// Accumulates ImageStatistics tile by tile (gradients across tile borders are not counted).
class StatisticsAccumulator {
 public:
  static constexpr int kBlockPx = 64;
  StatisticsAccumulator(int width_px, int height_px);
  void Add(int x0, int y0, const RgbaImage& tile);
  ImageStatistics Result() const;

 private:
  int cols_, rows_;
  std::vector<double> sum_, count_;
  double gradient_sum_ = 0, gradient_count_ = 0, luma_sum_ = 0, luma_count_ = 0;
};

// Grey-scale, edge-preserving version of `tile` in place (options.grey_*): R = G = B = bilateral
// filter of the luma over the opaque pixels; transparent pixels stay as they are.
void GreyEdgePreserving(const DodgeOptions& options, RgbaImage* tile);

// Whole-image conveniences (tests, benchmarks, images that fit in memory).
RgbaImage DodgeImage(const RgbaImage& image, const DodgeOptions& options);
// The images of one run dodged as RunOrtho dodges them: balancing gains across all, then each
// image's own Dodger (the grey filter included).
std::vector<RgbaImage> DodgeImages(const std::vector<RgbaImage>& images, const DodgeOptions& options);
ImageStatistics ComputeStatistics(const RgbaImage& image);
// Pearson correlation of the Sobel gradient magnitudes of the two images' luma (same size).
double GradientMagnitudeCorrelation(const RgbaImage& a, const RgbaImage& b);

// What dodging did to an image (issue #20), pooled over any number of images with Add:
// - block-mean std: std of the mean luma of the 64 x 64 blocks at least half opaque (uneven light);
// - mean |Laplacian| of the luma (3 x 3 kernel, pixels whose 3 x 3 neighbourhood is opaque): the
//   high-frequency energy, texture and noise, that dodging must not invent;
// - the same over the flat quarter: the textured pixels (15 x 15 luma std before dodging at least
//   0.5) whose std is in the lowest quarter of the image's; and over the untextured pixels (std
//   under 0.5: constant-colour materials), where only 8-bit rounding can add anything;
// - edge correlation: Pearson correlation of the Sobel gradient magnitudes before and after, over
//   the same opaque interior (edges stay where they were).
class DodgeMeasures {
 public:
  // Adds one image before and after dodging (same size, same alpha).
  void Add(const RgbaImage& before, const RgbaImage& after);
  double BlockMeanStdBefore() const { return BlockStd(blocks_before_); }
  double BlockMeanStdAfter() const { return BlockStd(blocks_after_); }
  double LaplacianBefore() const { return lap_n_ > 0 ? lap_before_ / lap_n_ : 0; }
  double LaplacianAfter() const { return lap_n_ > 0 ? lap_after_ / lap_n_ : 0; }
  double FlatLaplacianBefore() const { return flat_n_ > 0 ? flat_before_ / flat_n_ : 0; }
  double FlatLaplacianAfter() const { return flat_n_ > 0 ? flat_after_ / flat_n_ : 0; }
  double UntexturedLaplacianBefore() const { return untextured_n_ > 0 ? untextured_before_ / untextured_n_ : 0; }
  double UntexturedLaplacianAfter() const { return untextured_n_ > 0 ? untextured_after_ / untextured_n_ : 0; }
  double UntexturedShare() const { return lap_n_ > 0 ? untextured_n_ / lap_n_ : 0; }
  double MeanBefore() const { return lap_n_ > 0 ? luma_before_ / lap_n_ : 0; }
  double MeanAfter() const { return lap_n_ > 0 ? luma_after_ / lap_n_ : 0; }
  // Pooled Pearson correlation of the gradient magnitudes (all images' pixels together).
  double EdgeCorrelation() const;
  int Blocks() const { return static_cast<int>(blocks_before_[0]); }
  double Pixels() const { return lap_n_; }
  // "block-mean std 12.3 -> 5.1 (-58 %), |lap| 3.1 -> 3.4 (x1.10), flat 0.8 -> 0.9 (x1.12), edges r 0.991"
  std::string Brief() const;

 private:
  static double BlockStd(const double (&b)[3]);
  double blocks_before_[3] = {0, 0, 0}, blocks_after_[3] = {0, 0, 0};  // n, sum, sum of squares
  double lap_before_ = 0, lap_after_ = 0, lap_n_ = 0, luma_before_ = 0, luma_after_ = 0;
  double flat_before_ = 0, flat_after_ = 0, flat_n_ = 0;
  double untextured_before_ = 0, untextured_after_ = 0, untextured_n_ = 0;
  double g_[5] = {0, 0, 0, 0, 0};  // sum a, sum b, sum a^2, sum b^2, sum ab (gradient magnitudes)
  double g_n_ = 0;
};

}  // namespace nook
