#include "ortho/raster_io.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace nook {
namespace {

// GDAL's block cache defaults to 5 % of RAM (6 GB on a 128 GB machine): enough to hold a whole
// DOM. Tiles are written in block-aligned rows, so a small cache suffices; GDAL_CACHEMAX overrides.
constexpr int64_t kBlockCacheBytes = 256LL << 20;

void RegisterGdal() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    if (!CPLGetConfigOption("GDAL_CACHEMAX", nullptr)) GDALSetCacheMax64(kBlockCacheBytes);
  });
}

std::string LastGdalError() {
  const char* message = CPLGetLastErrorMsg();
  return message && *message ? message : "unknown GDAL error";
}

// A CSL string list freed on scope exit.
struct Options {
  char** list = nullptr;
  ~Options() { CSLDestroy(list); }
  void Set(const char* key, const std::string& value) { list = CSLSetNameValue(list, key, value.c_str()); }
};

}  // namespace

struct RasterFile::Impl {
  GDALDataset* dataset = nullptr;
  std::string path;
  bool mask_alpha = false;  // alpha lives in the per-dataset mask (JPEG-in-TIFF)
  bool writable = false;
};

RasterFile::RasterFile() : impl_(std::make_unique<Impl>()) {}

RasterFile::~RasterFile() {
  if (impl_ && impl_->dataset) GDALClose(impl_->dataset);
}

TiffCompression ParseTiffCompression(const std::string& name, const std::string& what) {
  if (name == "none") return TiffCompression::kNone;
  if (name == "deflate") return TiffCompression::kDeflate;
  if (name == "jpeg") return TiffCompression::kJpeg;
  throw InputError(what + " = \"" + name + "\": must be none, deflate or jpeg");
}

std::unique_ptr<RasterFile> RasterFile::CreateGeoTiff(const std::filesystem::path& path, int width_px,
                                                      int height_px, const GeoTiffOptions& options) {
  RegisterGdal();
  NOOK_CHECK(width_px > 0 && height_px > 0 && options.block_px % 16 == 0) << width_px << " x " << height_px;
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) throw Error("GDAL has no GTiff driver");
  const bool jpeg = options.compression == TiffCompression::kJpeg;
  Options create;
  create.Set("TILED", "YES");
  create.Set("BLOCKXSIZE", std::to_string(options.block_px));
  create.Set("BLOCKYSIZE", std::to_string(options.block_px));
  const double raw_bytes = 4.0 * width_px * height_px;
  create.Set("BIGTIFF", options.bigtiff || raw_bytes > 3.5e9 ? "YES" : "NO");
  if (jpeg) {
    create.Set("COMPRESS", "JPEG");
    create.Set("PHOTOMETRIC", "YCBCR");
    create.Set("JPEG_QUALITY", std::to_string(options.jpeg_quality));
  } else {
    create.Set("PHOTOMETRIC", "RGB");
    create.Set("ALPHA", "YES");
    if (options.compression == TiffCompression::kDeflate) {
      create.Set("COMPRESS", "DEFLATE");
      create.Set("PREDICTOR", "2");
    }
  }
  auto file = std::unique_ptr<RasterFile>(new RasterFile());
  CPLErrorReset();
  file->impl_->dataset = driver->Create(path.c_str(), width_px, height_px, jpeg ? 3 : 4, GDT_Byte, create.list);
  if (!file->impl_->dataset) throw Error(path.string() + ": cannot create GeoTIFF: " + LastGdalError());
  file->impl_->path = path.string();
  file->impl_->writable = true;
  if (jpeg) {
    CPLSetThreadLocalConfigOption("GDAL_TIFF_INTERNAL_MASK", "YES");
    const CPLErr status = file->impl_->dataset->CreateMaskBand(GMF_PER_DATASET);
    CPLSetThreadLocalConfigOption("GDAL_TIFF_INTERNAL_MASK", nullptr);
    if (status != CE_None) throw Error(path.string() + ": cannot create the mask band: " + LastGdalError());
    file->impl_->mask_alpha = true;
  }
  return file;
}

std::unique_ptr<RasterFile> RasterFile::Open(const std::filesystem::path& path) {
  RegisterGdal();
  auto file = std::unique_ptr<RasterFile>(new RasterFile());
  CPLErrorReset();
  file->impl_->dataset = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!file->impl_->dataset) throw Error(path.string() + ": cannot open raster: " + LastGdalError());
  file->impl_->path = path.string();
  file->impl_->mask_alpha = file->impl_->dataset->GetRasterCount() < 4;
  return file;
}

int RasterFile::width_px() const { return impl_->dataset->GetRasterXSize(); }
int RasterFile::height_px() const { return impl_->dataset->GetRasterYSize(); }

void RasterFile::SetGeoTransform(const std::array<double, 6>& geotransform) {
  std::array<double, 6> copy = geotransform;
  if (impl_->dataset->SetGeoTransform(copy.data()) != CE_None) {
    throw Error(impl_->path + ": cannot set the geotransform: " + LastGdalError());
  }
}

std::array<double, 6> RasterFile::GeoTransform() const {
  std::array<double, 6> geotransform{0, 1, 0, 0, 0, 1};
  impl_->dataset->GetGeoTransform(geotransform.data());
  return geotransform;
}

void RasterFile::SetCrs(const std::string& crs) {
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(crs.c_str()) != OGRERR_NONE) throw InputError("proxy.crs: unknown CRS \"" + crs + "\"");
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (impl_->dataset->SetSpatialRef(&srs) != CE_None) {
    throw Error(impl_->path + ": cannot set the CRS " + crs + ": " + LastGdalError());
  }
}

void RasterFile::Write(int x0, int y0, const RgbaImage& tile) {
  NOOK_CHECK(impl_->writable) << impl_->path << " is read-only";
  auto* data = const_cast<uint8_t*>(tile.rgba.data());
  const GSpacing pixel = 4, line = 4 * static_cast<GSpacing>(tile.width);
  int bands[4] = {1, 2, 3, 4};
  CPLErr status = impl_->dataset->RasterIO(GF_Write, x0, y0, tile.width, tile.height, data, tile.width, tile.height,
                                           GDT_Byte, impl_->mask_alpha ? 3 : 4, bands, pixel, line, 1, nullptr);
  if (status == CE_None && impl_->mask_alpha) {
    status = impl_->dataset->GetRasterBand(1)->GetMaskBand()->RasterIO(
        GF_Write, x0, y0, tile.width, tile.height, data + 3, tile.width, tile.height, GDT_Byte, pixel, line, nullptr);
  }
  if (status != CE_None) throw Error(impl_->path + ": write failed: " + LastGdalError());
}

namespace {

// Reads window (x0, y0, w, h) of bands 1-3 (grey replicated) and the alpha (band 4 or the mask)
// into `image`, resampled to its size as `extra` says.
CPLErr ReadRgba(GDALDataset* ds, int x0, int y0, int w, int h, RgbaImage* image, GDALRasterIOExtraArg* extra) {
  const int count = ds->GetRasterCount();
  const GSpacing pixel = 4, line = 4 * static_cast<GSpacing>(image->width);
  CPLErr status = CE_None;
  for (int b = 0; b < 4 && status == CE_None; ++b) {
    GDALRasterBand* band = nullptr;
    if (b < 3) band = ds->GetRasterBand(count >= 3 ? b + 1 : 1);
    else if (count >= 4) band = ds->GetRasterBand(4);
    else band = ds->GetRasterBand(1)->GetMaskBand();
    status = band->RasterIO(GF_Read, x0, y0, w, h, image->rgba.data() + b, image->width, image->height, GDT_Byte, pixel,
                            line, extra);
  }
  return status;
}

}  // namespace

RgbaImage RasterFile::Read(int x0, int y0, int w, int h) const {
  RgbaImage tile(w, h);
  if (ReadRgba(impl_->dataset, x0, y0, w, h, &tile, nullptr) != CE_None) {
    throw Error(impl_->path + ": read failed: " + LastGdalError());
  }
  return tile;
}

RgbaImage RasterFile::ReadDecimated(int max_side_px) const {
  const int w = width_px(), h = height_px();
  const double scale = std::min(1.0, static_cast<double>(max_side_px) / std::max(w, h));
  RgbaImage image(std::max(1, static_cast<int>(std::lround(w * scale))),
                  std::max(1, static_cast<int>(std::lround(h * scale))));
  GDALRasterIOExtraArg extra;
  INIT_RASTERIO_EXTRA_ARG(extra);
  extra.eResampleAlg = GRIORA_Average;
  if (ReadRgba(impl_->dataset, 0, 0, w, h, &image, &extra) != CE_None) {
    throw Error(impl_->path + ": read failed: " + LastGdalError());
  }
  return image;
}

void RasterFile::BuildOverviews() {
  std::vector<int> levels;
  for (int f = 2; std::max(width_px(), height_px()) / f >= 128; f *= 2) levels.push_back(f);
  if (levels.empty()) return;
  CPLSetThreadLocalConfigOption("COMPRESS_OVERVIEW", impl_->mask_alpha ? "JPEG" : "DEFLATE");
  const CPLErr status = impl_->dataset->BuildOverviews("AVERAGE", static_cast<int>(levels.size()), levels.data(), 0,
                                                       nullptr, GDALDummyProgress, nullptr);
  CPLSetThreadLocalConfigOption("COMPRESS_OVERVIEW", nullptr);
  if (status != CE_None) throw Error(impl_->path + ": cannot build overviews: " + LastGdalError());
}

void RasterFile::Close() {
  if (!impl_->dataset) return;
  CPLErrorReset();
  impl_->dataset->FlushCache();
  const bool failed = CPLGetLastErrorType() >= CE_Failure;
  GDALClose(impl_->dataset);
  impl_->dataset = nullptr;
  if (failed || CPLGetLastErrorType() >= CE_Failure) throw Error(impl_->path + ": write failed: " + LastGdalError());
}

void CopyRaster(const std::filesystem::path& source, const std::filesystem::path& target, const std::string& format,
                int jpeg_quality) {
  RegisterGdal();
  GDALDatasetH input = GDALOpen(source.c_str(), GA_ReadOnly);
  if (!input) throw Error(source.string() + ": cannot open raster: " + LastGdalError());
  std::vector<std::string> args;
  if (format == "png") {
    args = {"-of", "PNG", "-co", "ZLEVEL=6", "-co", "WORLDFILE=NO"};
  } else if (format == "jpg") {
    args = {"-of", "JPEG", "-b", "1", "-b", "2", "-b", "3", "-co", "QUALITY=" + std::to_string(jpeg_quality),
            "-co", "WORLDFILE=NO"};
  } else {
    GDALClose(input);
    throw InputError("format = \"" + format + "\": must be png or jpg");
  }
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  GDALTranslateOptions* options = GDALTranslateOptionsNew(argv.data(), nullptr);
  // PNG/JPEG cannot hold a CRS: keep GDAL from writing .aux.xml files beside them.
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
  int usage_error = 0;
  CPLErrorReset();
  GDALDatasetH output = GDALTranslate(target.c_str(), input, options, &usage_error);
  GDALTranslateOptionsFree(options);
  const bool ok = output != nullptr;
  if (output) GDALClose(output);
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr);
  GDALClose(input);
  if (!ok) throw Error(target.string() + ": cannot write " + format + ": " + LastGdalError());
}

std::string WorldFileText(const std::array<double, 6>& gt) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, "%.12f\n%.12f\n%.12f\n%.12f\n%.12f\n%.12f\n", gt[1], gt[4], gt[2], gt[5],
                gt[0] + gt[1] / 2 + gt[2] / 2, gt[3] + gt[4] / 2 + gt[5] / 2);
  return buffer;
}

std::string WorldFileExtension(const std::filesystem::path& image) {
  const std::string ext = image.extension().string();
  if (ext == ".png") return ".pgw";
  if (ext == ".jpg" || ext == ".jpeg") return ".jgw";
  return ".tfw";
}

std::string CrsWkt(const std::string& crs) {
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(crs.c_str()) != OGRERR_NONE) return "";
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  std::string result = wkt ? wkt : "";
  CPLFree(wkt);
  return result;
}

}  // namespace nook
