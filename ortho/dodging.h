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
  // Wallis: I' = r1 I + r0, r1 = c s_t / (c s_l + (1 - c) s_t), r0 = b m_t + (1 - b - r1) m_l, with
  // m_l, s_l the mean and std of the luminance over the block holding the pixel.
  double target_mean = 127.0;  // m_t, luma [0, 255]
  double target_std = 50.0;    // s_t, > 0 (typical 40-60)
  double brightness = 1.0;     // b, [0, 1]
  double contrast = 0.94;      // c, [0, 1]
  int window_px = 64;          // Wallis block side, rounded to a multiple of 16, >= 16
  double max_gain = 4.0;       // upper bound of r1, so flat blocks (s_l ~ 0) do not amplify noise
  // MASK: I' = (I - B) * k + target_mean, B the Gaussian low-pass background, k = target_std /
  // std(I - B) (the linear stretch).
  double mask_sigma_px = 100.0;  // > 0
  // Global gain balancing between the images of one run (facades): luminance scaled by
  // mean(all) / mean(image), clamped to [1/2, 2], before dodging. No effect on a single image.
  bool balance = true;

  // Throws nook::InputError "dodge.<field> = value: constraint".
  void Validate() const;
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
  // Dodges `tile` in place; its top-left pixel is image pixel (x0, y0).
  void Apply(int x0, int y0, RgbaImage* tile) const;

 private:
  DodgeOptions options_;
  double gain_;
  int width_, height_;
  int cell_px_ = 16;           // coefficient grid spacing
  int cols_ = 0, rows_ = 0;
  std::vector<float> a_, b_;   // Y' = a Y + b at cell centres (a includes the gain)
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

// Whole-image conveniences (tests, benchmarks, images that fit in memory).
RgbaImage DodgeImage(const RgbaImage& image, const DodgeOptions& options);
ImageStatistics ComputeStatistics(const RgbaImage& image);
// Pearson correlation of the Sobel gradient magnitudes of the two images' luma (same size).
double GradientMagnitudeCorrelation(const RgbaImage& a, const RgbaImage& b);

}  // namespace nook
