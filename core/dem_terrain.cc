#include "core/dem_terrain.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <proj.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/scene_import.h"
#include "core/terrain.h"

namespace nook {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kUsSurveyFootM = 1200.0 / 3937.0;
// Columns read at once from a window row: bounds the row buffer however wide the window is.
constexpr int kRowChunkPx = 1 << 16;
// From this grid step on, node pixels are read one by one (GDAL's block cache keeps each block
// decoded once) rather than whole row stretches of which only every k-th pixel is used.
constexpr int kPixelReadStep = 16;
// Points per side when a rectangle's outline is carried into another CRS (its edges bend).
constexpr int kOutlineSamples = 32;

void RegisterGdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// GDAL reports through CPLError; keep it off stderr for this scope and keep the message.
class QuietGdalErrors {
 public:
  QuietGdalErrors() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdalErrors() { CPLPopErrorHandler(); }
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
  static std::string Last() {
    const char* message = CPLGetLastErrorMsg();
    return message && *message ? message : "no message from GDAL";
  }
};

struct PjDeleter {
  void operator()(PJ* p) const { proj_destroy(p); }
};
using PjPtr = std::unique_ptr<PJ, PjDeleter>;

class ProjContext {
 public:
  ProjContext() : context_(proj_context_create()) {
    proj_context_set_enable_network(context_, 0);
    proj_log_level(context_, PJ_LOG_NONE);
  }
  ~ProjContext() { proj_context_destroy(context_); }
  ProjContext(const ProjContext&) = delete;
  ProjContext& operator=(const ProjContext&) = delete;
  PJ_CONTEXT* get() const { return context_; }

 private:
  PJ_CONTEXT* context_;
};

std::string Fixed(double value, int digits = 3) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

std::string Rectangle(double min_x, double min_y, double max_x, double max_y) {
  return "[" + Fixed(min_x) + ", " + Fixed(min_y) + ", " + Fixed(max_x) + ", " + Fixed(max_y) + "]";
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// Metres per unit of a band's unit type; 0 when unknown.
double HeightUnitMetres(const std::string& unit) {
  const std::string u = Lower(unit);
  if (u.empty() || u == "m" || u == "metre" || u == "metres" || u == "meter" || u == "meters") return 1.0;
  if (u == "ft" || u == "foot" || u == "feet" || u == "international foot") return 0.3048;
  if (u == "us survey foot" || u == "us-ft" || u == "ftus" || u == "us_survey_foot" || u == "foot_us") return kUsSurveyFootM;
  return 0.0;
}

// A BoundCRS's base (the CRS a WKT1 TOWGS84 wraps), else a clone.
PjPtr Unbound(PJ_CONTEXT* context, const PJ* crs) {
  if (proj_get_type(crs) == PJ_TYPE_BOUND_CRS) return PjPtr(proj_get_source_crs(context, crs));
  return PjPtr(proj_clone(context, crs));
}

// The horizontal part of a CRS (the first component of a compound one).
PjPtr HorizontalPart(PJ_CONTEXT* context, const PJ* crs) {
  PjPtr base = Unbound(context, crs);
  if (base && proj_get_type(base.get()) == PJ_TYPE_COMPOUND_CRS) return PjPtr(proj_crs_get_sub_crs(context, base.get(), 0));
  return PjPtr(proj_clone(context, crs));
}

// Metres per unit of a CRS's first axis (0 when it has none).
double AxisUnitMetres(PJ_CONTEXT* context, const PJ* crs) {
  PjPtr base = Unbound(context, crs);
  PjPtr cs(base ? proj_crs_get_coordinate_system(context, base.get()) : nullptr);
  double factor = 0;
  if (!cs || !proj_cs_get_axis_info(context, cs.get(), 0, nullptr, nullptr, nullptr, &factor, nullptr, nullptr, nullptr)) {
    return 0;
  }
  return factor;
}

PJ_TYPE BaseType(PJ_CONTEXT* context, const PJ* crs) {
  PjPtr base = Unbound(context, crs);
  return base ? proj_get_type(base.get()) : PJ_TYPE_UNKNOWN;
}

std::string IdOf(const PJ* object) {
  const char* authority = proj_get_id_auth_name(object, 0);
  const char* code = proj_get_id_code(object, 0);
  return authority && code ? std::string(authority) + ":" + code : "";
}

// The CRS facts of DemInfo, from the WKT GDAL exported.
void DescribeCrs(const std::string& wkt, DemInfo* info) {
  ProjContext context;
  PjPtr crs(proj_create(context.get(), wkt.c_str()));
  if (!crs) return;
  const char* name = proj_get_name(crs.get());
  info->crs_name = name ? name : "unnamed";
  PjPtr base = Unbound(context.get(), crs.get());
  const PJ_TYPE type = base ? proj_get_type(base.get()) : PJ_TYPE_UNKNOWN;
  std::string id = IdOf(crs.get());
  if (type == PJ_TYPE_COMPOUND_CRS) {
    PjPtr horizontal(proj_crs_get_sub_crs(context.get(), base.get(), 0));
    PjPtr vertical(proj_crs_get_sub_crs(context.get(), base.get(), 1));
    if (vertical) {
      const char* vertical_name = proj_get_name(vertical.get());
      const std::string vertical_id = IdOf(vertical.get());
      info->vertical_crs = std::string(vertical_name ? vertical_name : "unnamed") +
                           (vertical_id.empty() ? "" : " (" + vertical_id + ")");
      const std::string horizontal_id = horizontal ? IdOf(horizontal.get()) : "";
      if (id.empty() && horizontal_id.rfind("EPSG:", 0) == 0 && vertical_id.rfind("EPSG:", 0) == 0) {
        id = horizontal_id + "+" + vertical_id.substr(5);
      }
      const double unit_m = AxisUnitMetres(context.get(), vertical.get());
      if (unit_m > 0) info->height_unit_m = unit_m;
    }
  }
  if (id.rfind("EPSG:", 0) == 0) info->crs_epsg = id;
  const PJ_TYPE horizontal_type = BaseType(context.get(), HorizontalPart(context.get(), crs.get()).get());
  info->crs_geographic = horizontal_type == PJ_TYPE_GEOGRAPHIC_2D_CRS || horizontal_type == PJ_TYPE_GEOGRAPHIC_3D_CRS;
}

std::string ExportCrs(const OGRSpatialReference& srs, bool projjson) {
  char* text = nullptr;
  OGRErr error = OGRERR_NONE;
  if (projjson) {
    error = srs.exportToPROJJSON(&text, nullptr);
  } else {
    const char* const options[] = {"FORMAT=WKT2_2019", nullptr};
    error = srs.exportToWkt(&text, options);
  }
  std::string out = error == OGRERR_NONE && text ? text : "";
  CPLFree(text);
  return out;
}

GDALDatasetUniquePtr OpenRaster(const fs::path& path) {
  RegisterGdal();
  const std::string file = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw InputError(file + ": not a regular file");
  QuietGdalErrors quiet;
  GDALDatasetUniquePtr dataset(GDALDataset::Open(file.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!dataset) {
    const bool said = CPLGetLastErrorType() != CE_None;
    throw InputError(file + ": GDAL cannot open it as a raster (" +
                     (said ? QuietGdalErrors::Last() : std::string("no GDAL driver recognises the format")) + ")");
  }
  if (dataset->GetRasterCount() < 1) throw InputError(file + ": the raster has no band");
  return dataset;
}

DemInfo DescribeDataset(GDALDataset& dataset, const std::string& file) {
  QuietGdalErrors quiet;
  DemInfo info;
  GDALDriver* driver = dataset.GetDriver();
  info.driver = driver ? driver->GetDescription() : "";
  info.width_px = dataset.GetRasterXSize();
  info.height_px = dataset.GetRasterYSize();
  if (info.width_px < 1 || info.height_px < 1) throw InputError(file + ": the raster has no pixels");
  GDALRasterBand& band = *dataset.GetRasterBand(1);
  const GDALDataType type = band.GetRasterDataType();
  info.band_type = GDALGetDataTypeName(type) ? GDALGetDataTypeName(type) : "unknown";
  if (type == GDT_Unknown || GDALDataTypeIsComplex(type)) {
    throw InputError(file + ": band 1 is of type " + info.band_type + ", not a real number type a height can be");
  }
  if (band.GetColorInterpretation() == GCI_PaletteIndex) {
    throw InputError(file + ": band 1 is colour-indexed (a palette image), not heights");
  }
  int has_nodata = 0;
  const double nodata = band.GetNoDataValue(&has_nodata);
  if (has_nodata) info.nodata = nodata;
  int has = 0;
  const double scale = band.GetScale(&has);
  if (has && scale != 0 && std::isfinite(scale)) info.scale = scale;
  const double offset = band.GetOffset(&has);
  if (has && std::isfinite(offset)) info.offset = offset;

  if (dataset.GetGeoTransform(info.geotransform.data()) != CE_None) {
    throw InputError(file + ": no geotransform (the raster is not georeferenced: a DEM needs its pixel positions)");
  }
  const auto& gt = info.geotransform;
  if (gt[2] != 0 || gt[4] != 0) {
    throw InputError(file + ": the geotransform is rotated or sheared (" + Fixed(gt[2], 9) + ", " + Fixed(gt[4], 9) +
                     "); warp it north-up first (gdalwarp)");
  }
  if (!(gt[1] != 0 && gt[5] != 0) || !std::isfinite(gt[0] + gt[1] + gt[3] + gt[5])) {
    throw InputError(file + ": the geotransform has a pixel size of zero or not a number");
  }
  info.pixel_width = std::abs(gt[1]);
  info.pixel_height = std::abs(gt[5]);
  const double x0 = gt[0], x1 = gt[0] + info.width_px * gt[1];
  const double y0 = gt[3], y1 = gt[3] + info.height_px * gt[5];
  info.bounds = {std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)};

  const char* area_or_point = dataset.GetMetadataItem(GDALMD_AREA_OR_POINT);
  info.pixel_is_point = area_or_point && Lower(area_or_point) == "point";

  if (const OGRSpatialReference* srs = dataset.GetSpatialRef(); srs && !srs->IsEmpty()) {
    info.crs_wkt = ExportCrs(*srs, false);
    info.crs_projjson = ExportCrs(*srs, true);
    DescribeCrs(info.crs_wkt, &info);
  }
  const char* unit = band.GetUnitType();
  info.height_unit = unit ? unit : "";
  if (!info.height_unit.empty()) {
    info.height_unit_m = HeightUnitMetres(info.height_unit);
    if (info.height_unit_m == 0) {
      throw InputError(file + ": band 1's unit \"" + info.height_unit +
                       "\" is not a length unit nook reads (m, metre, ft, foot, US survey foot)");
    }
  }
  return info;
}

// x, y from the DEM's CRS to the target CRS (horizontal parts only: z is left alone), or the
// identity when both are the same CRS or the DEM is in the proxy frame already.
class HorizontalTransform {
 public:
  HorizontalTransform() = default;
  explicit HorizontalTransform(PjPtr operation) : operation_(std::move(operation)) {}
  bool identity() const { return !operation_; }

  // NaN where PROJ fails (outside the projection's domain).
  Eigen::Vector2d Apply(const Eigen::Vector2d& xy, PJ_DIRECTION direction = PJ_FWD) const {
    if (!operation_) return xy;
    proj_errno_reset(operation_.get());
    // At height 0: a datum shift's dependence on height is below a millimetre per 100 m.
    const PJ_COORD c = proj_trans(operation_.get(), direction, proj_coord(xy.x(), xy.y(), 0, 0));
    if (proj_errno(operation_.get()) != 0 || !std::isfinite(c.xy.x) || !std::isfinite(c.xy.y)) {
      return Eigen::Vector2d(kNaN, kNaN);
    }
    return Eigen::Vector2d(c.xy.x, c.xy.y);
  }

  // Bounding box of the rectangle's outline carried through Apply: min_x, min_y, max_x, max_y
  // (NaN when a point fails).
  std::array<double, 4> Outline(const std::array<double, 4>& box, PJ_DIRECTION direction) const {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
    for (int i = 0; i <= kOutlineSamples; ++i) {
      const double t = static_cast<double>(i) / kOutlineSamples;
      const double x = box[0] + t * (box[2] - box[0]), y = box[1] + t * (box[3] - box[1]);
      for (const Eigen::Vector2d& p : {Eigen::Vector2d(x, box[1]), Eigen::Vector2d(x, box[3]),
                                       Eigen::Vector2d(box[0], y), Eigen::Vector2d(box[2], y)}) {
        const Eigen::Vector2d q = Apply(p, direction);
        if (!q.allFinite()) return {kNaN, kNaN, kNaN, kNaN};
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
      }
    }
    return {lo.x(), lo.y(), hi.x(), hi.y()};
  }

 private:
  PjPtr operation_;  // made in the caller's PJ_CONTEXT, which outlives it
};

// Checks that `crs` (a PROJ object) is projected in metres, or throws `what` + the reason.
void RequireProjectedMetres(PJ_CONTEXT* context, const PJ* crs, const std::string& what) {
  PjPtr horizontal = HorizontalPart(context, crs);
  const PJ_TYPE type = horizontal ? BaseType(context, horizontal.get()) : PJ_TYPE_UNKNOWN;
  if (type == PJ_TYPE_GEOGRAPHIC_2D_CRS || type == PJ_TYPE_GEOGRAPHIC_3D_CRS) {
    throw InputError(what + " is geographic (degrees); the terrain needs a projected CRS in metres (give proxy.crs)");
  }
  if (type != PJ_TYPE_PROJECTED_CRS) {
    throw InputError(what + " is not a projected CRS (nor a compound CRS with a projected horizontal part)");
  }
  if (std::abs(AxisUnitMetres(context, horizontal.get()) - 1.0) > 1e-12) {
    throw InputError(what + " is not in metres; give a proxy.crs in metres to convert the DEM to");
  }
}

// The DEM's frame and the target frame, with the transformation between them.
struct Frames {
  std::string dem_crs;     // for messages and the report
  std::string target_crs;  // "" = the DEM's own
  HorizontalTransform transform;
};

Frames MakeFrames(const ProjContext& context, const DemInfo& info, const DemTerrainOptions& options,
                  const std::string& file) {
  Frames frames;
  PJ_CONTEXT* ctx = context.get();
  if (info.crs_wkt.empty() || options.dem_in_proxy_frame) {
    if (!options.dem_in_proxy_frame) {
      throw InputError(file + ": the DEM has no CRS, so the terrain would float anywhere; assign one (gdal_edit.py "
                       "-a_srs) or say that its coordinates are the proxy frame's");
    }
    if (!options.crs.empty()) {
      throw InputError(file + ": the DEM is in the proxy frame already; proxy.crs \"" + options.crs + "\" cannot apply");
    }
    frames.dem_crs = "proxy frame";
    return frames;
  }
  frames.dem_crs = info.crs_epsg.empty() ? "\"" + info.crs_name + "\"" : info.crs_epsg;
  PjPtr dem(proj_create(ctx, info.crs_wkt.c_str()));
  if (!dem) throw InputError(file + ": PROJ cannot read the DEM's CRS " + frames.dem_crs);
  if (options.crs.empty()) {
    RequireProjectedMetres(ctx, dem.get(), file + ": the DEM's CRS " + frames.dem_crs);
    return frames;
  }
  const std::string target_name = "proxy.crs \"" + options.crs + "\"";
  PjPtr target(proj_create(ctx, options.crs.c_str()));
  if (!target || !proj_is_crs(target.get())) throw InputError(file + ": " + target_name + ": PROJ cannot read it as a CRS");
  RequireProjectedMetres(ctx, target.get(), file + ": " + target_name);
  frames.target_crs = options.crs;
  PjPtr from = HorizontalPart(ctx, dem.get()), to = HorizontalPart(ctx, target.get());
  if (!from || !to) throw InputError(file + ": PROJ cannot take the horizontal part of " + frames.dem_crs);
  if (proj_is_equivalent_to_with_ctx(ctx, from.get(), to.get(), PJ_COMP_EQUIVALENT)) return frames;
  const char* const operation_options[] = {"ALLOW_BALLPARK=NO", nullptr};
  PjPtr raw(proj_create_crs_to_crs_from_pj(ctx, from.get(), to.get(), nullptr, operation_options));
  PjPtr operation(raw ? proj_normalize_for_visualization(ctx, raw.get()) : nullptr);
  if (!operation) {
    throw InputError(file + ": PROJ has no exact transformation from the DEM's CRS " + frames.dem_crs + " to " +
                     target_name + " (only ballpark ones, which drop the datum shift, or none)");
  }
  frames.transform = HorizontalTransform(std::move(operation));
  return frames;
}

// The grid nodes of one axis kept for a window: node i is pixel min(i k, size - 1).
struct GridAxis {
  int size_px = 0, step = 1;
  int first = 0, last = 0;  // node indices kept (first > last: none)
  int Count() const { return last - first + 1; }
  int NodeCount() const { return static_cast<int>((static_cast<long long>(size_px) - 1 + step - 1) / step + 1); }
  int Pixel(int node) const {
    return static_cast<int>(std::min<long long>(static_cast<long long>(node) * step, size_px - 1));
  }
};

// Nodes whose pixel centres lie in [lo, hi] (in pixel-index units: 0 = the first pixel's centre),
// plus one node either side where the raster has one.
GridAxis KeepNodes(int size_px, int step, double lo, double hi) {
  GridAxis axis;
  axis.size_px = size_px;
  axis.step = step;
  const int nodes = axis.NodeCount();
  axis.first = 0;
  axis.last = nodes - 1;
  if (std::isfinite(lo)) {
    // Largest node strictly below lo.
    int i = static_cast<int>(std::clamp(std::ceil(lo / step) - 1, -1.0, static_cast<double>(nodes - 1)));
    while (i + 1 < nodes && axis.Pixel(i + 1) < lo) ++i;
    while (i >= 0 && axis.Pixel(i) >= lo) --i;
    axis.first = std::max(i, 0);
  }
  if (std::isfinite(hi)) {
    // Smallest node strictly above hi.
    int i = static_cast<int>(std::clamp(std::floor(hi / step) + 1, 0.0, static_cast<double>(nodes)));
    while (i - 1 >= 0 && axis.Pixel(i - 1) > hi) --i;
    while (i < nodes && axis.Pixel(i) <= hi) ++i;
    axis.last = std::min(i, nodes - 1);
  }
  return axis;
}

// Reads the heights of one grid row: pixel row `row`, the pixels of nodes axis.first..last,
// in metres; NaN for nodata. Reads at most kRowChunkPx pixels at once.
class RowReader {
 public:
  RowReader(GDALRasterBand& band, const DemInfo& info, const std::string& file) : band_(band), info_(info), file_(file) {}

  void Read(int row, const GridAxis& columns, std::vector<double>* heights) {
    heights->assign(columns.Count(), kNaN);
    const int end_px = columns.Pixel(columns.last);
    int chunk_start = -1, chunk_size = 0;
    for (int node = columns.first; node <= columns.last; ++node) {
      const int column = columns.Pixel(node);
      if (column >= chunk_start + chunk_size) {
        chunk_start = column;
        chunk_size = columns.step >= kPixelReadStep ? 1 : std::min(kRowChunkPx, end_px - column + 1);
        buffer_.resize(chunk_size);
        QuietGdalErrors quiet;
        if (band_.RasterIO(GF_Read, chunk_start, row, chunk_size, 1, buffer_.data(), chunk_size, 1, GDT_Float64, 0, 0,
                           nullptr) != CE_None) {
          throw InputError(file_ + ": row " + std::to_string(row) + ", columns " + std::to_string(chunk_start) + ".." +
                           std::to_string(chunk_start + chunk_size - 1) + ": GDAL cannot read the pixels (" +
                           QuietGdalErrors::Last() + ")");
        }
      }
      (*heights)[node - columns.first] = Height(buffer_[column - chunk_start], column, row);
    }
  }

 private:
  double Height(double raw, int column, int row) const {
    if (std::isnan(raw) || IsNodata(raw)) return kNaN;
    const double height_m = (raw * info_.scale + info_.offset) * info_.height_unit_m;
    if (!std::isfinite(height_m) || std::abs(height_m) > kMaxCoordinateM) {
      std::ostringstream message;
      message << file_ << ": pixel (column " << column << ", row " << row << "): height " << raw
              << (std::isfinite(height_m) ? " beyond +-1e8 m (docs/limits.md)" : " is infinite and not the nodata value");
      throw InputError(message.str());
    }
    return height_m;
  }

  bool IsNodata(double raw) const {
    if (!info_.nodata) return false;
    // A Float32 band's nodata is written as decimal text: compare as the band stores it.
    if (info_.band_type == "Float32") return static_cast<float>(raw) == static_cast<float>(*info_.nodata);
    return raw == *info_.nodata;
  }

  GDALRasterBand& band_;
  const DemInfo& info_;
  const std::string& file_;
  std::vector<double> buffer_;
};

// Grid step in pixels per axis for resolution_m, with the pixel size measured in the target
// frame at the DEM's centre (a converted or geographic DEM's pixels are not its CRS units).
Eigen::Vector2i GridStep(const DemInfo& info, const Frames& frames, double resolution_m, const std::string& file) {
  if (resolution_m == 0) return Eigen::Vector2i(1, 1);
  Eigen::Vector2d pixel_m(info.pixel_width, info.pixel_height);
  if (!frames.transform.identity()) {
    const double c = info.width_px / 2.0, r = info.height_px / 2.0;
    const Eigen::Vector2d centre = frames.transform.Apply(info.PixelCentre(c, r));
    pixel_m = Eigen::Vector2d((frames.transform.Apply(info.PixelCentre(c + 1, r)) - centre).norm(),
                              (frames.transform.Apply(info.PixelCentre(c, r + 1)) - centre).norm());
    if (!pixel_m.allFinite()) throw InputError(file + ": PROJ cannot convert the DEM's centre to the target CRS");
  }
  auto step = [&](double pixel, int size) {
    return static_cast<int>(std::clamp(std::round(resolution_m / pixel), 1.0, static_cast<double>(std::max(size - 1, 1))));
  };
  return Eigen::Vector2i(step(pixel_m.x(), info.width_px), step(pixel_m.y(), info.height_px));
}

// The DEM's bounds in the target frame.
std::array<double, 4> TargetBounds(const DemInfo& info, const Frames& frames, const std::string& file) {
  if (frames.transform.identity()) return info.bounds;
  const std::array<double, 4> bounds = frames.transform.Outline(info.bounds, PJ_FWD);
  if (!std::isfinite(bounds[0])) throw InputError(file + ": PROJ cannot convert the DEM's bounds to " + frames.target_crs);
  return bounds;
}

// The kept nodes of both axes for options.extent (all nodes without one).
void KeepWindow(const DemInfo& info, const Frames& frames, const DemTerrainOptions& options, const Eigen::Vector2i& step,
                const std::string& file, GridAxis* columns, GridAxis* rows) {
  double u_lo = -INFINITY, u_hi = INFINITY, v_lo = -INFINITY, v_hi = INFINITY;
  if (options.extent) {
    const DemExtent& e = *options.extent;
    const std::string frame = frames.target_crs.empty() ? frames.dem_crs : frames.target_crs;
    if (!(e.min_x < e.max_x && e.min_y < e.max_y) || !std::isfinite(e.min_x + e.max_x + e.min_y + e.max_y)) {
      throw InputError(file + ": extent " + Rectangle(e.min_x, e.min_y, e.max_x, e.max_y) + " is empty or not finite");
    }
    const std::array<double, 4> bounds = TargetBounds(info, frames, file);
    if (e.max_x < bounds[0] || e.min_x > bounds[2] || e.max_y < bounds[1] || e.min_y > bounds[3]) {
      throw InputError(file + ": extent " + Rectangle(e.min_x, e.min_y, e.max_x, e.max_y) +
                       " does not overlap the DEM's bounds " + Rectangle(bounds[0], bounds[1], bounds[2], bounds[3]) +
                       " in " + frame);
    }
    const std::array<double, 4> in_dem = frames.transform.Outline({e.min_x, e.min_y, e.max_x, e.max_y}, PJ_INV);
    if (!std::isfinite(in_dem[0])) throw InputError(file + ": PROJ cannot convert the extent to the DEM's CRS");
    const auto& gt = info.geotransform;
    const double u0 = (in_dem[0] - gt[0]) / gt[1] - 0.5, u1 = (in_dem[2] - gt[0]) / gt[1] - 0.5;
    const double v0 = (in_dem[1] - gt[3]) / gt[5] - 0.5, v1 = (in_dem[3] - gt[3]) / gt[5] - 0.5;
    u_lo = std::min(u0, u1), u_hi = std::max(u0, u1), v_lo = std::min(v0, v1), v_hi = std::max(v0, v1);
  }
  *columns = KeepNodes(info.width_px, step.x(), u_lo, u_hi);
  *rows = KeepNodes(info.height_px, step.y(), v_lo, v_hi);
}

// One grid row's nodes: heights (NaN = none), positions in the proxy frame and mesh vertex indices
// (-1 until a cell uses the node).
struct NodeRow {
  std::vector<double> heights;
  std::vector<Eigen::Vector3d> points;
  std::vector<int> vertices;
};

class GridTriangulator {
 public:
  GridTriangulator(std::vector<Eigen::Vector3d>* positions, Mesh* mesh) : positions_(positions), mesh_(mesh) {}

  // Two triangles for the cell of nodes i, i+1 of rows `above` (the lower row index) and `below`.
  void AddCell(NodeRow* above, NodeRow* below, int i) {
    const Eigen::Vector3d& p00 = above->points[i];
    const Eigen::Vector3d& p10 = above->points[i + 1];
    const Eigen::Vector3d& p01 = below->points[i];
    const Eigen::Vector3d& p11 = below->points[i + 1];
    const int a = Vertex(above, i), b = Vertex(above, i + 1), c = Vertex(below, i), d = Vertex(below, i + 1);
    if ((p10 - p01).squaredNorm() < (p11 - p00).squaredNorm()) {
      AddTriangle(a, b, c);
      AddTriangle(b, d, c);
    } else {
      AddTriangle(a, b, d);
      AddTriangle(a, d, c);
    }
  }

 private:
  int Vertex(NodeRow* row, int i) {
    if (row->vertices[i] < 0) {
      row->vertices[i] = static_cast<int>(positions_->size());
      positions_->push_back(row->points[i]);
    }
    return row->vertices[i];
  }

  // Counter-clockwise seen from above, whatever the geotransform's signs and the CRS conversion.
  void AddTriangle(int a, int b, int c) {
    const Eigen::Vector3d& pa = (*positions_)[a];
    const Eigen::Vector3d u = (*positions_)[b] - pa, v = (*positions_)[c] - pa;
    if (u.x() * v.y() - u.y() * v.x() < 0) std::swap(b, c);
    mesh_->triangles.emplace_back(a, b, c);
  }

  std::vector<Eigen::Vector3d>* positions_;
  Mesh* mesh_;
};

std::string HeightsText(const DemInfo& info, bool dem_in_proxy_frame) {
  std::string text = "heights as the DEM stores them";
  if (!info.vertical_crs.empty()) {
    text += " (" + info.vertical_crs + ")";
  } else if (!dem_in_proxy_frame) {
    text += " (no vertical datum declared)";
  }
  if (info.height_unit_m != 1.0) text += ", converted to metres from " + (info.height_unit.empty() ? "the vertical CRS's unit" : info.height_unit);
  return text + "; only x, y are converted between CRSs";
}

}  // namespace

Eigen::Vector2d DemInfo::PixelCentre(double column, double row) const {
  const auto& gt = geotransform;
  return Eigen::Vector2d(gt[0] + (column + 0.5) * gt[1], gt[3] + (row + 0.5) * gt[5]);
}

bool IsDemFileName(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* dem : {".tif", ".tiff", ".asc", ".img", ".vrt", ".dem"}) {
    if (extension == dem) return true;
  }
  return false;
}

DemInfo ReadDemInfo(const fs::path& path) {
  GDALDatasetUniquePtr dataset = OpenRaster(path);
  return DescribeDataset(*dataset, path.string());
}

std::string DemTerrainReport::BriefReport() const {
  std::ostringstream out;
  out << file << " (" << dem_crs << ", " << width_px << " x " << height_px << " px of " << pixel_width;
  if (pixel_height != pixel_width) out << " x " << pixel_height;
  out << " " << pixel_unit << ")";
  if (converted) out << " -> " << crs;
  out << ": window " << window_width_px << " x " << window_height_px << " px, step " << step_x_px;
  if (step_y_px != step_x_px) out << " x " << step_y_px;
  out << " px, " << cells << " cells";
  if (cells_skipped) out << " (" << cells_skipped << " skipped: nodata)";
  out << " -> " << triangles << " triangles, z " << Fixed(z_min_m, 1) << ".." << Fixed(z_max_m, 1) << " m";
  return out.str();
}

DemFrame ReadDemFrame(const fs::path& path, const std::string& crs) {
  const std::string file = path.string();
  GDALDatasetUniquePtr dataset = OpenRaster(path);
  const DemInfo info = DescribeDataset(*dataset, file);
  const ProjContext context;
  DemTerrainOptions options;
  options.crs = crs;
  const Frames frames = MakeFrames(context, info, options, file);
  DemFrame frame;
  frame.crs = !crs.empty() ? crs : !info.crs_epsg.empty() ? info.crs_epsg : info.crs_wkt;
  const Eigen::Vector2d centre = frames.transform.Apply(info.PixelCentre(info.width_px / 2.0 - 0.5, info.height_px / 2.0 - 0.5));
  if (!centre.allFinite()) throw InputError(file + ": PROJ cannot convert the DEM's centre to " + frame.crs);
  frame.default_offset_m = Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0);
  return frame;
}

Mesh LoadDemTerrain(const fs::path& path, const DemTerrainOptions& options, DemTerrainReport* report_out) {
  const std::string file = path.string();
  if (!(options.resolution_m >= 0) || !std::isfinite(options.resolution_m)) {
    throw InputError(file + ": resolution_m = " + std::to_string(options.resolution_m) + ": must be >= 0 (0 = the DEM's pixel)");
  }
  GDALDatasetUniquePtr dataset = OpenRaster(path);
  const DemInfo info = DescribeDataset(*dataset, file);
  const ProjContext context;
  const Frames frames = MakeFrames(context, info, options, file);

  DemTerrainReport report;
  report.file = path.filename().string();
  report.dem_crs = frames.dem_crs;
  report.crs = frames.target_crs.empty() ? frames.dem_crs : frames.target_crs;
  report.converted = !frames.transform.identity();
  report.heights = HeightsText(info, options.dem_in_proxy_frame);
  report.width_px = info.width_px;
  report.height_px = info.height_px;
  report.pixel_width = info.pixel_width;
  report.pixel_height = info.pixel_height;
  report.pixel_unit = info.crs_geographic ? "deg" : "m";

  // The frame's origin: the DEM's centre in the target CRS unless given.
  if (options.offset_m) {
    report.offset_m = *options.offset_m;
  } else if (!options.dem_in_proxy_frame) {
    const Eigen::Vector2d centre = frames.transform.Apply(info.PixelCentre(info.width_px / 2.0 - 0.5, info.height_px / 2.0 - 0.5));
    if (!centre.allFinite()) throw InputError(file + ": PROJ cannot convert the DEM's centre to " + report.crs);
    report.offset_m = Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0);
  }
  if (!report.offset_m.allFinite() || report.offset_m.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    throw InputError(file + ": offset_m beyond +-1e8 m (docs/limits.md)");
  }

  const Eigen::Vector2i step = GridStep(info, frames, options.resolution_m, file);
  report.step_x_px = step.x();
  report.step_y_px = step.y();
  GridAxis columns, rows;
  KeepWindow(info, frames, options, step, file, &columns, &rows);
  report.window_column = columns.Pixel(columns.first);
  report.window_row = rows.Pixel(rows.first);
  report.window_width_px = columns.Pixel(columns.last) - report.window_column + 1;
  report.window_height_px = rows.Pixel(rows.last) - report.window_row + 1;
  report.nodes_x = columns.Count();
  report.nodes_y = rows.Count();
  report.cells = static_cast<long long>(report.nodes_x - 1) * (report.nodes_y - 1);
  const long long max_triangles = std::min<long long>(options.max_triangles, static_cast<long long>(kMaxMeshElements));
  if (2 * report.cells > max_triangles) {
    throw InputError(file + ": " + std::to_string(report.nodes_x) + " x " + std::to_string(report.nodes_y) +
                     " grid nodes (step " + std::to_string(step.x()) + " px) would make up to " +
                     std::to_string(2 * report.cells) + " triangles, more than " + std::to_string(max_triangles) +
                     "; coarsen the proxy's DEM resolution (resolution_m) or give a smaller extent");
  }

  Mesh mesh;
  mesh.groups = {kTerrainGroup};
  Material material;
  material.name = "terrain";
  mesh.materials = {material};
  std::vector<Eigen::Vector3d> positions;
  GridTriangulator triangulator(&positions, &mesh);
  RowReader reader(*dataset->GetRasterBand(1), info, file);
  NodeRow above, below;
  report.z_min_m = INFINITY;
  report.z_max_m = -INFINITY;
  for (int j = rows.first; j <= rows.last; ++j) {
    const int row = rows.Pixel(j);
    reader.Read(row, columns, &below.heights);
    below.points.resize(below.heights.size());
    below.vertices.assign(below.heights.size(), -1);
    for (size_t i = 0; i < below.heights.size(); ++i) {
      const double h = below.heights[i];
      if (std::isnan(h)) {
        ++report.nodata_nodes;
        continue;
      }
      const Eigen::Vector2d xy = frames.transform.Apply(info.PixelCentre(columns.Pixel(columns.first + int(i)), row));
      if (!xy.allFinite()) {
        throw InputError(file + ": PROJ cannot convert pixel (column " + std::to_string(columns.Pixel(columns.first + int(i))) +
                         ", row " + std::to_string(row) + ") to " + report.crs + " (outside its domain)");
      }
      below.points[i] = Eigen::Vector3d(xy.x(), xy.y(), h) - report.offset_m;
      if (below.points[i].cwiseAbs().maxCoeff() > kMaxCoordinateM) {
        throw InputError(file + ": pixel (column " + std::to_string(columns.Pixel(columns.first + int(i))) + ", row " +
                         std::to_string(row) + ") lies beyond +-1e8 m of offset_m (docs/limits.md)");
      }
    }
    if (j > rows.first) {
      for (int i = 0; i + 1 < report.nodes_x; ++i) {
        if (std::isnan(above.heights[i]) || std::isnan(above.heights[i + 1]) || std::isnan(below.heights[i]) ||
            std::isnan(below.heights[i + 1])) {
          ++report.cells_skipped;
          continue;
        }
        triangulator.AddCell(&above, &below, i);
      }
    }
    std::swap(above, below);
  }
  if (mesh.triangles.empty()) {
    const std::string where = options.extent ? "the extent " + Rectangle(options.extent->min_x, options.extent->min_y,
                                                                         options.extent->max_x, options.extent->max_y)
                                             : "the DEM";
    throw InputError(file + ": " + where + " holds no cell of four valid heights (" +
                     std::to_string(report.nodata_nodes) + " of " +
                     std::to_string(static_cast<long long>(report.nodes_x) * report.nodes_y) + " grid nodes are nodata)");
  }
  for (const Eigen::Vector3d& p : positions) {
    report.z_min_m = std::min(report.z_min_m, p.z() + report.offset_m.z());
    report.z_max_m = std::max(report.z_max_m, p.z() + report.offset_m.z());
  }
  mesh.triangle_material.assign(mesh.triangles.size(), 0);
  mesh.triangle_group.assign(mesh.triangles.size(), 0);
  PlaceVertices(positions, /*orient_outward=*/false, report.file, &mesh);
  report.triangles = mesh.NumTriangles();
  report.vertices = mesh.NumVertices();
  if (report_out) *report_out = std::move(report);
  return mesh;
}

}  // namespace nook
