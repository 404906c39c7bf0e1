// Raster files through GDAL (formats.md "Geo-referenced rasters"): block-by-block GeoTIFF writing
// and reading, copies to PNG/JPEG, world files. No GDAL type appears here.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>

#include "ortho/dodging.h"

namespace nook {

enum class TiffCompression { kNone, kDeflate, kJpeg };
// "none", "deflate", "jpeg"; throws nook::InputError naming `what`.
TiffCompression ParseTiffCompression(const std::string& name, const std::string& what = "compression");

struct GeoTiffOptions {
  TiffCompression compression = TiffCompression::kDeflate;
  int block_px = 256;        // internal tile side (multiple of 16)
  int jpeg_quality = 90;     // JPEG-in-TIFF only
  bool bigtiff = false;      // forced on above 4 GB of raw data anyway
};

// An RGBA raster being written (or read back) block by block. RGBA GeoTIFFs carry the alpha as an
// extra sample (ALPHA=YES); JPEG-in-TIFF stores RGB (YCbCr) with an internal mask band instead.
class RasterFile {
 public:
  // Creates a GeoTIFF of width x height RGBA pixels. Throws nook::Error naming the path.
  static std::unique_ptr<RasterFile> CreateGeoTiff(const std::filesystem::path& path, int width_px, int height_px,
                                                   const GeoTiffOptions& options);
  // Opens an existing raster (any GDAL format) for reading; bands 1-3 RGB (grey replicated), alpha
  // from band 4 or the mask. Throws nook::Error naming the path.
  static std::unique_ptr<RasterFile> Open(const std::filesystem::path& path);
  ~RasterFile();
  RasterFile(const RasterFile&) = delete;
  RasterFile& operator=(const RasterFile&) = delete;

  int width_px() const;
  int height_px() const;
  // {GT0 .. GT5}: GT0, GT3 the upper-left corner of the upper-left pixel.
  void SetGeoTransform(const std::array<double, 6>& geotransform);
  std::array<double, 6> GeoTransform() const;
  // Any CRS GDAL/PROJ understands ("EPSG:32632"); throws nook::InputError when unknown.
  void SetCrs(const std::string& crs);
  // Writes / reads the pixel window of `tile` whose top-left pixel is (x0, y0).
  void Write(int x0, int y0, const RgbaImage& tile);
  RgbaImage Read(int x0, int y0, int w, int h) const;
  // The whole raster scaled down (average) so its longer side is at most max_side_px, read
  // through the overviews where the file has them: memory for the result only, whatever the
  // raster's size (a 400 Mpx DOM's preview).
  RgbaImage ReadDecimated(int max_side_px) const;
  // Average-resampled internal overviews down to ~256 px (GeoTIFF written by this class).
  void BuildOverviews();
  // Flushes and closes; throws nook::Error when GDAL reports a write failure.
  void Close();

 private:
  RasterFile();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Copies a raster to PNG or JPEG ("png", "jpg") with GDAL's CreateCopy (streamed; JPEG drops alpha).
void CopyRaster(const std::filesystem::path& source, const std::filesystem::path& target, const std::string& format,
                int jpeg_quality = 92);

// The world-file text for a geotransform: A, D, B, E, C, F with C, F the CENTRE of the upper-left
// pixel (C = GT0 + GT1/2 + GT2/2, F = GT3 + GT4/2 + GT5/2).
std::string WorldFileText(const std::array<double, 6>& geotransform);
// ".tfw", ".pgw", ".jgw" for ".tif", ".png", ".jpg".
std::string WorldFileExtension(const std::filesystem::path& image);
// WKT of a CRS (empty when GDAL/PROJ do not know it).
std::string CrsWkt(const std::string& crs);

}  // namespace nook
