#include "ortho/dodging.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace nook {
namespace {

inline float Luma(const uint8_t* p) { return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]; }

inline uint8_t Clamp8(float value) {
  return static_cast<uint8_t>(std::clamp(value + 0.5f, 0.0f, 255.0f));
}

// Bilinear position of pixel centre `x` on a grid of cell centres spaced `cell` apart.
inline void GridPosition(int x, int cell, int cells, int* i0, float* t) {
  const float f = (x + 0.5f) / cell - 0.5f;
  int i = static_cast<int>(std::floor(f));
  float w = f - i;
  if (i < 0) i = 0, w = 0;
  if (i >= cells - 1) i = std::max(0, cells - 2), w = cells > 1 ? 1.0f : 0.0f;
  *i0 = i;
  *t = std::clamp(w, 0.0f, 1.0f);
}

cv::Mat LumaMat(const RgbaImage& image) {
  cv::Mat luma(image.height, image.width, CV_32F);
  for (int y = 0; y < image.height; ++y) {
    float* row = luma.ptr<float>(y);
    for (int x = 0; x < image.width; ++x) row[x] = Luma(image.Pixel(x, y));
  }
  return luma;
}

}  // namespace

DodgeMethod ParseDodgeMethod(const std::string& name, const std::string& what) {
  if (name == "none") return DodgeMethod::kNone;
  if (name == "wallis") return DodgeMethod::kWallis;
  if (name == "mask") return DodgeMethod::kMask;
  throw InputError(what + " = \"" + name + "\": must be none, wallis or mask");
}

const char* DodgeMethodName(DodgeMethod method) {
  switch (method) {
    case DodgeMethod::kNone: return "none";
    case DodgeMethod::kWallis: return "wallis";
    case DodgeMethod::kMask: return "mask";
  }
  return "none";
}

void DodgeOptions::Validate() const {
  auto fail = [](const std::string& field, double value, const std::string& constraint) {
    throw InputError("dodge." + field + " = " + std::to_string(value) + ": " + constraint);
  };
  if (!(target_mean >= 0 && target_mean <= 255)) fail("target_mean", target_mean, "must be in [0, 255]");
  if (!(target_std > 0 && target_std <= 128)) fail("target_std", target_std, "must be in (0, 128]");
  if (!(brightness >= 0 && brightness <= 1)) fail("brightness", brightness, "must be in [0, 1]");
  if (!(contrast >= 0 && contrast <= 1)) fail("contrast", contrast, "must be in [0, 1]");
  if (window_px < 16 || window_px > 4096) fail("window_px", window_px, "must be in [16, 4096]");
  if (!(max_gain >= 1 && max_gain <= 100)) fail("max_gain", max_gain, "must be in [1, 100]");
  if (!(mask_sigma_px >= 4 && mask_sigma_px <= 1e5)) fail("mask_sigma_px", mask_sigma_px, "must be in [4, 100000]");
  if (!(grey_sigma_px >= 0.5 && grey_sigma_px <= 20)) fail("grey_sigma_px", grey_sigma_px, "must be in [0.5, 20]");
  if (!(grey_sigma_luma >= 1 && grey_sigma_luma <= 255)) fail("grey_sigma_luma", grey_sigma_luma, "must be in [1, 255]");
}

int DodgeOptions::HaloPx() const { return grey ? static_cast<int>(std::ceil(2 * grey_sigma_px)) : 0; }

LuminanceGrid::LuminanceGrid(int width_px, int height_px)
    : width_(width_px),
      height_(height_px),
      cols_((width_px + kCellPx - 1) / kCellPx),
      rows_((height_px + kCellPx - 1) / kCellPx) {
  NOOK_CHECK(width_px > 0 && height_px > 0) << width_px << " x " << height_px;
  const size_t cells = static_cast<size_t>(cols_) * rows_;
  sum_.assign(cells, 0.0);
  sum_sq_.assign(cells, 0.0);
  count_.assign(cells, 0.0);
}

void LuminanceGrid::Add(int x0, int y0, const RgbaImage& tile) {
  for (int y = 0; y < tile.height; ++y) {
    const int r = (y0 + y) / kCellPx;
    for (int x = 0; x < tile.width; ++x) {
      const uint8_t* p = tile.Pixel(x, y);
      if (!p[3]) continue;
      const size_t i = Index((x0 + x) / kCellPx, r);
      const double l = Luma(p);
      sum_[i] += l;
      sum_sq_[i] += l * l;
      count_[i] += 1;
    }
  }
}

double LuminanceGrid::TotalCount() const {
  double n = 0;
  for (double c : count_) n += c;
  return n;
}

double LuminanceGrid::Mean() const {
  double s = 0;
  for (double v : sum_) s += v;
  const double n = TotalCount();
  return n > 0 ? s / n : 0.0;
}

Dodger::Dodger(const DodgeOptions& options, const LuminanceGrid& grid, double gain)
    : options_(options), gain_(gain), width_(grid.width_px()), height_(grid.height_px()) {
  options.Validate();
  if (options.method == DodgeMethod::kNone) {
    min_a_ = max_a_ = gain;
    return;
  }
  if (options.method == DodgeMethod::kWallis) {
    // Blocks of k x k grid cells; a block with under a quarter of its pixels opaque takes the
    // global statistics (facade edges, holes).
    const int k = std::max(1, (options.window_px + LuminanceGrid::kCellPx / 2) / LuminanceGrid::kCellPx);
    cell_px_ = k * LuminanceGrid::kCellPx;
    cols_ = (grid.cols() + k - 1) / k;
    rows_ = (grid.rows() + k - 1) / k;
    double all_n = 0, all_s = 0, all_ss = 0;
    for (int r = 0; r < grid.rows(); ++r) {
      for (int c = 0; c < grid.cols(); ++c) all_n += grid.Count(c, r), all_s += grid.Sum(c, r), all_ss += grid.SumSq(c, r);
    }
    const double g_mean = all_n > 0 ? all_s / all_n : 0;
    const double g_std = all_n > 0 ? std::sqrt(std::max(0.0, all_ss / all_n - g_mean * g_mean)) : 0;
    a_.resize(static_cast<size_t>(cols_) * rows_);
    b_.resize(a_.size());
    const double b = options.brightness, c = options.contrast, mt = options.target_mean, st = options.target_std;
    for (int br = 0; br < rows_; ++br) {
      for (int bc = 0; bc < cols_; ++bc) {
        double n = 0, s = 0, ss = 0;
        for (int r = br * k; r < std::min(grid.rows(), (br + 1) * k); ++r) {
          for (int cc = bc * k; cc < std::min(grid.cols(), (bc + 1) * k); ++cc) {
            n += grid.Count(cc, r), s += grid.Sum(cc, r), ss += grid.SumSq(cc, r);
          }
        }
        double ml = g_mean, sl = g_std;
        if (n >= 0.25 * cell_px_ * cell_px_) {
          ml = s / n;
          sl = std::sqrt(std::max(0.0, ss / n - ml * ml));
        }
        // The balancing gain moves the brightness (the mean term) only; the texture is
        // stretched by r1 alone, capped, so a dark or flat block is not turned into noise.
        const double r1 = std::min(options.max_gain, c * st / (c * sl + (1 - c) * st + 1e-12));
        const double r0 = b * mt + (1 - b) * gain * ml - r1 * ml;
        a_[static_cast<size_t>(br) * cols_ + bc] = static_cast<float>(r1);
        b_[static_cast<size_t>(br) * cols_ + bc] = static_cast<float>(r0);
      }
    }
    FinishRange();
    return;
  }
  // MASK: background = Gaussian of the cell means by normalised convolution (empty cells carry no
  // weight), sampled at cell centres; the stretch k from the residual variance over all cells.
  cell_px_ = LuminanceGrid::kCellPx;
  cols_ = grid.cols();
  rows_ = grid.rows();
  cv::Mat sum(rows_, cols_, CV_64F), count(rows_, cols_, CV_64F);
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) sum.at<double>(r, c) = grid.Sum(c, r), count.at<double>(r, c) = grid.Count(c, r);
  }
  const double sigma_cells = options.mask_sigma_px / cell_px_;
  const int radius = std::max(1, static_cast<int>(std::ceil(3 * sigma_cells)));
  const cv::Mat kernel = cv::getGaussianKernel(2 * radius + 1, sigma_cells, CV_64F);
  cv::Mat sum_blur, count_blur;
  cv::sepFilter2D(sum, sum_blur, CV_64F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  cv::sepFilter2D(count, count_blur, CV_64F, kernel, kernel, cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  a_.resize(static_cast<size_t>(cols_) * rows_);
  b_.resize(a_.size());
  std::vector<double> background(a_.size());
  double residual = 0, n_total = 0;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const double w = count_blur.at<double>(r, c);
      const double bg = w > 1e-6 ? sum_blur.at<double>(r, c) / w : grid.Mean();
      background[static_cast<size_t>(r) * cols_ + c] = bg;
      const double n = grid.Count(c, r), s = grid.Sum(c, r), ss = grid.SumSq(c, r);
      residual += ss - 2 * bg * s + bg * bg * n;
      n_total += n;
    }
  }
  // The stretch of the residual by the Wallis contrast law on its global std, capped.
  const double sr = n_total > 0 ? std::sqrt(std::max(0.0, residual / n_total)) : 0;
  const double c = options.contrast, st = options.target_std, bright = options.brightness;
  const double k = std::min(options.max_gain, c * st / (c * sr + (1 - c) * st + 1e-12));
  for (size_t i = 0; i < a_.size(); ++i) {
    a_[i] = static_cast<float>(k);
    b_[i] = static_cast<float>(bright * options.target_mean + (1 - bright) * gain * background[i] - k * background[i]);
  }
  FinishRange();
}

void Dodger::FinishRange() {
  if (a_.empty()) return;
  const auto [lo, hi] = std::minmax_element(a_.begin(), a_.end());
  min_a_ = *lo;
  max_a_ = *hi;
}

void Dodger::Apply(int x0, int y0, RgbaImage* tile) const {
  Transform(x0, y0, tile);
  if (options_.grey) GreyEdgePreserving(options_, tile);
}

void Dodger::Transform(int x0, int y0, RgbaImage* tile) const {
  if (options_.method == DodgeMethod::kNone) {
    if (gain_ == 1.0) return;
    for (size_t i = 0; i < tile->rgba.size(); i += 4) {
      uint8_t* p = &tile->rgba[i];
      if (!p[3]) continue;
      const float delta = static_cast<float>((gain_ - 1.0) * Luma(p));
      for (int ch = 0; ch < 3; ++ch) p[ch] = Clamp8(p[ch] + delta);
    }
    return;
  }
  // Column interpolation positions once per tile; coefficient rows interpolated once per row.
  std::vector<int> col0(tile->width);
  std::vector<float> col_t(tile->width);
  for (int x = 0; x < tile->width; ++x) GridPosition(x0 + x, cell_px_, cols_, &col0[x], &col_t[x]);
  std::vector<float> a_row(cols_), b_row(cols_);
  for (int y = 0; y < tile->height; ++y) {
    int r0;
    float t;
    GridPosition(y0 + y, cell_px_, rows_, &r0, &t);
    const int r1 = std::min(r0 + 1, rows_ - 1);
    for (int c = 0; c < cols_; ++c) {
      const size_t i0 = static_cast<size_t>(r0) * cols_ + c, i1 = static_cast<size_t>(r1) * cols_ + c;
      a_row[c] = a_[i0] + t * (a_[i1] - a_[i0]);
      b_row[c] = b_[i0] + t * (b_[i1] - b_[i0]);
    }
    uint8_t* p = tile->Pixel(0, y);
    for (int x = 0; x < tile->width; ++x, p += 4) {
      if (!p[3]) continue;
      const int c0 = col0[x], c1 = std::min(c0 + 1, cols_ - 1);
      const float s = col_t[x];
      const float a = a_row[c0] + s * (a_row[c1] - a_row[c0]);
      const float b = b_row[c0] + s * (b_row[c1] - b_row[c0]);
      const float y_old = Luma(p);
      const float delta = a * y_old + b - y_old;
      p[0] = Clamp8(p[0] + delta);
      p[1] = Clamp8(p[1] + delta);
      p[2] = Clamp8(p[2] + delta);
    }
  }
}

std::vector<double> BalanceGains(const std::vector<const LuminanceGrid*>& grids, const DodgeOptions& options) {
  std::vector<double> gains(grids.size(), 1.0);
  if (!options.balance || grids.size() < 2) return gains;
  double sum = 0, count = 0;
  for (const LuminanceGrid* grid : grids) sum += grid->Mean() * grid->TotalCount(), count += grid->TotalCount();
  if (count <= 0) return gains;
  const double mean = sum / count;
  for (size_t i = 0; i < grids.size(); ++i) {
    const double m = grids[i]->Mean();
    gains[i] = m > 1e-6 ? std::clamp(mean / m, 0.5, 2.0) : 1.0;
  }
  return gains;
}

StatisticsAccumulator::StatisticsAccumulator(int width_px, int height_px)
    : cols_((width_px + kBlockPx - 1) / kBlockPx), rows_((height_px + kBlockPx - 1) / kBlockPx) {
  sum_.assign(static_cast<size_t>(cols_) * rows_, 0.0);
  count_.assign(sum_.size(), 0.0);
}

void StatisticsAccumulator::Add(int x0, int y0, const RgbaImage& tile) {
  for (int y = 0; y < tile.height; ++y) {
    const size_t row = static_cast<size_t>((y0 + y) / kBlockPx) * cols_;
    for (int x = 0; x < tile.width; ++x) {
      const uint8_t* p = tile.Pixel(x, y);
      if (!p[3]) continue;
      const double l = Luma(p);
      const size_t i = row + (x0 + x) / kBlockPx;
      sum_[i] += l;
      count_[i] += 1;
      luma_sum_ += l;
      luma_count_ += 1;
      if (x + 1 < tile.width && y + 1 < tile.height && p[7] && tile.Pixel(x, y + 1)[3]) {
        const double dx = Luma(p + 4) - l, dy = Luma(tile.Pixel(x, y + 1)) - l;
        gradient_sum_ += dx * dx + dy * dy;
        gradient_count_ += 1;
      }
    }
  }
}

ImageStatistics StatisticsAccumulator::Result() const {
  ImageStatistics stats;
  double s = 0, ss = 0;
  const double full = static_cast<double>(kBlockPx) * kBlockPx;
  for (size_t i = 0; i < sum_.size(); ++i) {
    if (count_[i] < 0.5 * full) continue;
    const double mean = sum_[i] / count_[i];
    s += mean;
    ss += mean * mean;
    ++stats.blocks;
  }
  if (stats.blocks > 0) {
    const double mean = s / stats.blocks;
    stats.block_mean_std = std::sqrt(std::max(0.0, ss / stats.blocks - mean * mean));
  }
  stats.gradient_energy = gradient_count_ > 0 ? gradient_sum_ / gradient_count_ : 0.0;
  stats.mean_luminance = luma_count_ > 0 ? luma_sum_ / luma_count_ : 0.0;
  return stats;
}

RgbaImage DodgeImage(const RgbaImage& image, const DodgeOptions& options) {
  LuminanceGrid grid(image.width, image.height);
  grid.Add(0, 0, image);
  RgbaImage out = image;
  Dodger(options, grid).Apply(0, 0, &out);
  return out;
}

std::vector<RgbaImage> DodgeImages(const std::vector<RgbaImage>& images, const DodgeOptions& options) {
  std::vector<LuminanceGrid> grids;
  std::vector<const LuminanceGrid*> pointers;
  grids.reserve(images.size());
  for (const RgbaImage& image : images) {
    grids.emplace_back(image.width, image.height);
    grids.back().Add(0, 0, image);
    pointers.push_back(&grids.back());
  }
  const std::vector<double> gains = BalanceGains(pointers, options);
  std::vector<RgbaImage> out = images;
  for (size_t i = 0; i < out.size(); ++i) Dodger(options, grids[i], gains[i]).Apply(0, 0, &out[i]);
  return out;
}

ImageStatistics ComputeStatistics(const RgbaImage& image) {
  StatisticsAccumulator stats(image.width, image.height);
  stats.Add(0, 0, image);
  return stats.Result();
}

void GreyEdgePreserving(const DodgeOptions& options, RgbaImage* tile) {
  // A bilateral filter over the opaque pixels only (transparent neighbours carry no weight), in
  // plain loops with fixed tables, so any tile read with its halo gives the same pixels.
  const int w = tile->width, h = tile->height, radius = options.HaloPx();
  if (w == 0 || h == 0) return;
  std::vector<float> luma(static_cast<size_t>(w) * h, -1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = tile->Pixel(x, y);
      if (p[3]) luma[static_cast<size_t>(y) * w + x] = Luma(p);
    }
  }
  const int side = 2 * radius + 1;
  std::vector<float> spatial(static_cast<size_t>(side) * side);
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      spatial[static_cast<size_t>(dy + radius) * side + dx + radius] =
          static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * options.grey_sigma_px * options.grey_sigma_px)));
    }
  }
  constexpr int kStepsPerLuma = 4;
  std::vector<float> range(256 * kStepsPerLuma + 1);
  for (size_t i = 0; i < range.size(); ++i) {
    const double d = static_cast<double>(i) / kStepsPerLuma;
    range[i] = static_cast<float>(std::exp(-d * d / (2 * options.grey_sigma_luma * options.grey_sigma_luma)));
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      uint8_t* p = tile->Pixel(x, y);
      if (!p[3]) continue;
      const float centre = luma[static_cast<size_t>(y) * w + x];
      float sum = 0, weight = 0;
      for (int yy = std::max(0, y - radius); yy <= std::min(h - 1, y + radius); ++yy) {
        const float* row = &luma[static_cast<size_t>(yy) * w];
        const float* srow = &spatial[static_cast<size_t>(yy - y + radius) * side + radius - x];
        for (int xx = std::max(0, x - radius); xx <= std::min(w - 1, x + radius); ++xx) {
          const float v = row[xx];
          if (v < 0) continue;
          const float k = srow[xx] * range[static_cast<int>(std::abs(v - centre) * kStepsPerLuma + 0.5f)];
          sum += k * v;
          weight += k;
        }
      }
      p[0] = p[1] = p[2] = Clamp8(sum / weight);
    }
  }
}

double GradientMagnitudeCorrelation(const RgbaImage& a, const RgbaImage& b) {
  NOOK_CHECK(a.width == b.width && a.height == b.height) << "image sizes differ";
  auto magnitude = [](const RgbaImage& image) {
    const cv::Mat luma = LumaMat(image);
    cv::Mat gx, gy, mag;
    cv::Sobel(luma, gx, CV_32F, 1, 0);
    cv::Sobel(luma, gy, CV_32F, 0, 1);
    cv::magnitude(gx, gy, mag);
    return mag;
  };
  const cv::Mat ma = magnitude(a), mb = magnitude(b);
  cv::Scalar mean_a, std_a, mean_b, std_b;
  cv::meanStdDev(ma, mean_a, std_a);
  cv::meanStdDev(mb, mean_b, std_b);
  if (std_a[0] <= 0 || std_b[0] <= 0) return 0.0;
  const double covariance = cv::mean((ma - mean_a[0]).mul(mb - mean_b[0]))[0];
  return covariance / (std_a[0] * std_b[0]);
}

void DodgeMeasures::Add(const RgbaImage& before, const RgbaImage& after) {
  NOOK_CHECK(before.width == after.width && before.height == after.height) << "image sizes differ";
  const int w = before.width, h = before.height;
  if (w < 3 || h < 3) return;
  for (const auto& [image, blocks] : {std::pair{&before, &blocks_before_}, std::pair{&after, &blocks_after_}}) {
    // Block means again (StatisticsAccumulator keeps only their std): 64 px blocks, >= half opaque.
    constexpr int kBlock = StatisticsAccumulator::kBlockPx;
    for (int by = 0; by < h; by += kBlock) {
      for (int bx = 0; bx < w; bx += kBlock) {
        double s = 0, n = 0;
        for (int y = by; y < std::min(h, by + kBlock); ++y) {
          for (int x = bx; x < std::min(w, bx + kBlock); ++x) {
            const uint8_t* p = image->Pixel(x, y);
            if (p[3]) s += Luma(p), n += 1;
          }
        }
        if (n < 0.5 * kBlock * kBlock) continue;
        (*blocks)[0] += 1, (*blocks)[1] += s / n, (*blocks)[2] += (s / n) * (s / n);
      }
    }
  }
  const cv::Mat lb = LumaMat(before), la = LumaMat(after);
  cv::Mat opaque(h, w, CV_8U);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) opaque.at<uint8_t>(y, x) = before.Pixel(x, y)[3] ? 255 : 0;
  }
  cv::Mat interior, interior15;
  cv::erode(opaque, interior, cv::Mat::ones(3, 3, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  cv::erode(opaque, interior15, cv::Mat::ones(15, 15, CV_8U), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  cv::Mat lap_b, lap_a, gxb, gyb, gxa, gya, mag_b, mag_a;
  cv::Laplacian(lb, lap_b, CV_32F, 1);
  cv::Laplacian(la, lap_a, CV_32F, 1);
  cv::Sobel(lb, gxb, CV_32F, 1, 0), cv::Sobel(lb, gyb, CV_32F, 0, 1), cv::magnitude(gxb, gyb, mag_b);
  cv::Sobel(la, gxa, CV_32F, 1, 0), cv::Sobel(la, gya, CV_32F, 0, 1), cv::magnitude(gxa, gya, mag_a);
  // Local std over 15 x 15 before dodging; the flat quarter is at or under its 25th percentile.
  cv::Mat mean, mean_sq;
  cv::boxFilter(lb, mean, CV_32F, cv::Size(15, 15));
  cv::boxFilter(lb.mul(lb), mean_sq, CV_32F, cv::Size(15, 15));
  std::vector<float> local_std;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!interior15.at<uint8_t>(y, x)) continue;
      const float m = mean.at<float>(y, x);
      local_std.push_back(std::sqrt(std::max(0.0f, mean_sq.at<float>(y, x) - m * m)));
    }
  }
  // Constant-colour surfaces (untextured materials: std under half a grey level) are not part of
  // the flat quarter: their Laplacian is 0 before, so any 8-bit rounding of a smooth correction is
  // an infinite ratio; they are measured on their own, in grey levels.
  constexpr float kUntexturedStd = 0.5f;
  float flat_threshold = -1;
  std::vector<float> sorted;
  for (float v : local_std) {
    if (v >= kUntexturedStd) sorted.push_back(v);
  }
  if (!sorted.empty()) {
    auto quarter = sorted.begin() + sorted.size() / 4;
    std::nth_element(sorted.begin(), quarter, sorted.end());
    flat_threshold = *quarter;
  }
  size_t k = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!interior.at<uint8_t>(y, x)) continue;
      const double b = std::abs(lap_b.at<float>(y, x)), a = std::abs(lap_a.at<float>(y, x));
      lap_before_ += b, lap_after_ += a, lap_n_ += 1;
      luma_before_ += lb.at<float>(y, x), luma_after_ += la.at<float>(y, x);
      const double mb = mag_b.at<float>(y, x), ma = mag_a.at<float>(y, x);
      g_[0] += mb, g_[1] += ma, g_[2] += mb * mb, g_[3] += ma * ma, g_[4] += mb * ma, g_n_ += 1;
      if (!interior15.at<uint8_t>(y, x)) continue;
      const float sd = local_std[k++];
      if (sd < kUntexturedStd) {
        untextured_before_ += b, untextured_after_ += a, untextured_n_ += 1;
      } else if (sd <= flat_threshold) {
        flat_before_ += b, flat_after_ += a, flat_n_ += 1;
      }
    }
  }
}

double DodgeMeasures::BlockStd(const double (&b)[3]) {
  if (b[0] < 1) return 0;
  const double mean = b[1] / b[0];
  return std::sqrt(std::max(0.0, b[2] / b[0] - mean * mean));
}

double DodgeMeasures::EdgeCorrelation() const {
  if (g_n_ < 2) return 0;
  const double ma = g_[0] / g_n_, mb = g_[1] / g_n_;
  const double va = g_[2] / g_n_ - ma * ma, vb = g_[3] / g_n_ - mb * mb, cov = g_[4] / g_n_ - ma * mb;
  return va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : 0;
}

std::string DodgeMeasures::Brief() const {
  char text[256];
  const double bs = BlockMeanStdBefore(), as = BlockMeanStdAfter();
  std::snprintf(text, sizeof text,
                "mean %.1f -> %.1f, block-mean std %.2f -> %.2f (-%.0f %%), |lap| %.2f -> %.2f (x%.2f), "
                "flat |lap| %.2f -> %.2f (x%.2f), untextured |lap| %.2f -> %.2f (%.0f %%), edge r %.3f",
                MeanBefore(), MeanAfter(), bs, as, bs > 0 ? 100 * (1 - as / bs) : 0.0, LaplacianBefore(),
                LaplacianAfter(), LaplacianBefore() > 0 ? LaplacianAfter() / LaplacianBefore() : 0.0,
                FlatLaplacianBefore(), FlatLaplacianAfter(),
                FlatLaplacianBefore() > 0 ? FlatLaplacianAfter() / FlatLaplacianBefore() : 0.0,
                UntexturedLaplacianBefore(), UntexturedLaplacianAfter(), 100 * UntexturedShare(), EdgeCorrelation());
  return text;
}

}  // namespace nook
