// Terrain from a DEM or DSM raster (issue #17): a GeoTIFF, or any single-band raster GDAL opens,
// triangulated into a mesh that is an obstacle, the ground of the AGL rule and, when asked, a target.
//
// What is read: band 1 of the raster through GDAL, its geotransform, CRS, nodata value, scale and
// offset, unit type and AREA_OR_POINT. Only the grid rows of the pixel window covering
// options.extent are read, each in stretches of at most 65536 pixels (from a step of 16 pixels on,
// only the grid's own pixels, through GDAL's block cache), so memory is a row stretch plus the
// mesh and a 10^5 x 10^5 DEM costs what the extent costs.
//
// Where the heights are. A DEM height belongs to its pixel's centre. GDAL's geotransform always
// describes pixel corners: for a GeoTIFF tagged PixelIsPoint (AREA_OR_POINT=Point) GDAL has
// already moved it half a pixel, so the centre of pixel (column c, row r) is, either way,
//   x = gt[0] + (c + 0.5) gt[1],  y = gt[3] + (r + 0.5) gt[5]
// (what gdallocationinfo -geoloc reads back). Rotated or sheared geotransforms (gt[2], gt[4] not 0)
// are refused. Height = raw value x band scale + band offset, in metres: a band unit type of feet
// ("ft", "foot", "US survey foot") or, without one, a vertical CRS in feet is converted to metres.
//
// The grid. Vertices sit at pixel centres of a grid of step k pixels (k = round(resolution_m /
// pixel size in metres, measured in the target CRS at the DEM's centre) per axis, at least 1;
// resolution_m 0 = every pixel): the grid columns are 0, k, 2k, ... and the
// raster's last column (rows alike), anchored at the raster's origin so that meshes of
// neighbouring extents share their vertices. Heights are those pixels' values, not averages:
// subsampling keeps every vertex an exact DEM value (no smoothing that would lower a ridge).
// Each grid cell whose four corners are valid becomes two triangles split along its shorter
// diagonal in 3D (ties: corner (c, r) to corner (c+k, r+k)); cells touching a nodata or NaN
// pixel are skipped. Triangles wind counter-clockwise seen from above (normals up), whatever the
// signs of the geotransform. One group "terrain", one material "terrain".
//
// Frames. x, y are converted from the DEM's CRS to options.crs with PROJ (exact transformations
// only: a ballpark one, which drops a datum shift, is refused) when the two differ; only the
// horizontal parts are converted, so heights stay in the DEM's vertical datum (as it states it,
// DemInfo::vertical_crs, or an undeclared one), whatever vertical datum options.crs names. The
// proxy frame is that CRS less offset_m, subtracted in double before the vertices become floats
// (Mesh::origin_m, the vertices' bounding-box centre in whole metres, keeps the millimetres). The
// conversion takes every point at height 0: a datum shift's dependence on height is below a
// millimetre per 100 m, and so x, y do not depend on z (nor on its datum).
//
// Errors: nook::InputError "<file>: <what>", for a file GDAL cannot open as a raster, no
// geotransform, a rotated one, no CRS (unless options.dem_in_proxy_frame), a geographic DEM
// without options.crs, a band that is not numeric (complex, colour-indexed), an unknown height
// unit, a CRS PROJ cannot read or convert, an extent that does not overlap the DEM, more
// triangles than options.max_triangles, an infinite height or one beyond kMaxCoordinateM, a
// read failure (a truncated file), and an extent holding no cell of four valid corners.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>

#include "core/mesh.h"

namespace nook {

// What a DEM file says about itself, read without reading its pixels.
struct DemInfo {
  std::string driver;                 // GDAL's short name: "GTiff"
  int width_px = 0, height_px = 0;
  std::array<double, 6> geotransform{};  // GDAL's: pixel corners (see above)
  double pixel_width = 0, pixel_height = 0;  // |gt[1]|, |gt[5]|, in the CRS's units
  std::string band_type;              // band 1: "Float32", "Int16", ...
  std::optional<double> nodata;       // band 1's nodata value (may be NaN); NaN pixels are nodata anyway
  double scale = 1, offset = 0;       // band 1: height = raw x scale + offset
  // The CRS ("" = none): WKT2 and PROJJSON as GDAL exports them, "EPSG:x" (or "EPSG:h+v" for a
  // compound CRS of two EPSG parts) when the file names an authority code, else ""; a CRS of no
  // code (a custom transverse Mercator) is known by its WKT alone. crs_name: the CRS's own name.
  std::string crs_wkt, crs_projjson, crs_epsg, crs_name;
  bool crs_geographic = false;        // x, y in degrees
  std::string vertical_crs;           // the vertical part of a compound CRS ("" = none declared)
  std::string height_unit;            // band 1's unit type as written ("" = none)
  double height_unit_m = 1;           // metres per height unit (band unit, else the vertical CRS's)
  bool pixel_is_point = false;        // AREA_OR_POINT=Point (informative: gt is already corners)
  // Outer edges of the raster in its CRS: min_x, min_y, max_x, max_y.
  std::array<double, 4> bounds{};

  // x, y of the centre of pixel (column, row) in the DEM's CRS.
  Eigen::Vector2d PixelCentre(double column, double row) const;
};

// Whether proxy.format "auto" reads `path` as a DEM: by its extension (.tif, .tiff, .asc, .img,
// .vrt, .dem, any case); what the file holds is ReadDemInfo's to check.
bool IsDemFileName(const std::filesystem::path& path);

// Opens `path` with GDAL and reads its description. Throws nook::InputError when GDAL cannot open
// it as a raster, it has no band, band 1 is not numeric, its geotransform is missing or rotated,
// or its height unit is unknown. A missing CRS is not an error here (crs_wkt is empty).
DemInfo ReadDemInfo(const std::filesystem::path& path);

// A rectangle in the target CRS (options.crs, else the DEM's; the proxy frame's coordinates when
// options.dem_in_proxy_frame), metres: not less offset_m.
struct DemExtent {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
};

struct DemTerrainOptions {
  // The CRS to put the terrain in (the mission's proxy.crs: projected, in metres); "" = the DEM's
  // own CRS, which must then be projected in metres.
  std::string crs;
  // The proxy frame's origin in that CRS; absent: the DEM's centre in it, x and y rounded to whole
  // metres, z = 0 (heights stay the DEM's).
  std::optional<Eigen::Vector3d> offset_m;
  // Only the grid nodes whose pixel centres lie in this rectangle of the target CRS, plus one grid
  // node of margin on each side (so the terrain covers the whole extent); absent: the whole DEM.
  // Between CRSs the rectangle is carried into the DEM's CRS as the bounding box of its outline
  // (a little more than the rectangle where the grids turn against each other). Refused when it
  // does not overlap the DEM's bounds (those carried into the target CRS the same way).
  std::optional<DemExtent> extent;
  // Grid step in metres (see "The grid"); 0 = the DEM's pixel size.
  double resolution_m = 0;
  // Refused beyond this many triangles (counted before any pixel is read: 2 per grid cell).
  long long max_triangles = 20'000'000;
  // The DEM's coordinates are proxy-frame coordinates already (a CRS it has is then ignored): crs
  // must be "", offset_m defaults to zero. Without it a DEM without CRS is refused (it would float
  // anywhere).
  bool dem_in_proxy_frame = false;
};

// Where a DEM proxy puts its frame when the mission says nothing: the CRS (`crs`, else the DEM's
// own: "EPSG:x", else its WKT) and the default offset_m of LoadDemTerrain in it. Throws what
// LoadDemTerrain throws for the file and the CRS.
struct DemFrame {
  std::string crs;
  Eigen::Vector3d default_offset_m = Eigen::Vector3d::Zero();
};
DemFrame ReadDemFrame(const std::filesystem::path& path, const std::string& crs = "");

// What LoadDemTerrain made (nook info prints it, LoadMesh logs BriefReport()).
struct DemTerrainReport {
  std::string file;                   // file name
  std::string dem_crs;                // crs_epsg, else the CRS's name in quotes; "proxy frame"
  std::string crs;                    // the terrain's CRS: options.crs, else dem_crs
  bool converted = false;             // x, y went through PROJ
  std::string heights;                // what z is, in words
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();
  int width_px = 0, height_px = 0;    // of the DEM
  double pixel_width = 0, pixel_height = 0;  // in the DEM CRS's units
  std::string pixel_unit = "m";       // "m", or "deg" for a geographic DEM
  int step_x_px = 1, step_y_px = 1;   // grid step k per axis
  // The pixel window read: first column and row, and its size.
  int window_column = 0, window_row = 0, window_width_px = 0, window_height_px = 0;
  int nodes_x = 0, nodes_y = 0;       // grid nodes in the window
  long long cells = 0;                // (nodes_x - 1)(nodes_y - 1)
  long long cells_skipped = 0;        // touching a nodata (or NaN) node
  long long nodata_nodes = 0;         // grid nodes without a height
  int triangles = 0, vertices = 0;
  double z_min_m = 0, z_max_m = 0;    // of the vertices, heights as stored (not less offset_m.z)
  // "dsm.tif (EPSG:32651, 504 x 469 px of 0.8 m): window 304 x 379 px, step 3 px, 12726 cells
  //  (44 skipped: nodata) -> 25364 triangles, z 58.0..111.3 m"; " -> EPSG:32650" after the
  //  parenthesis when converted.
  std::string BriefReport() const;
};

// Loads the DEM at `path` as terrain (see the top of this file). `report` may be null.
Mesh LoadDemTerrain(const std::filesystem::path& path, const DemTerrainOptions& options = {},
                    DemTerrainReport* report = nullptr);

}  // namespace nook
