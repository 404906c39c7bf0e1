#include "core/dem_terrain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path NgiDem() { return testing::SharedDataDir() / "ngi_aerial_dem" / "dem.tif"; }
fs::path OdmDsm() { return testing::SharedDataDir() / "odm_tuniu_dji" / "odm_dem" / "dsm.tif"; }

std::string Quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// Runs `command` with `input` on its stdin and returns its stdout lines.
std::vector<std::string> RunWithInput(const std::string& command, const std::string& input) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_cmd");
  std::ofstream(dir / "input.txt") << input;
  std::string output;
  EXPECT_EQ(testing::RunCommand(command + " < " + Quoted(dir / "input.txt") + " 2>/dev/null", &output), 0) << output;
  std::vector<std::string> lines;
  std::istringstream stream(output);
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

std::string PointLines(const std::vector<Eigen::Vector2d>& points) {
  std::ostringstream out;
  out.precision(17);
  for (const Eigen::Vector2d& p : points) out << p.x() << " " << p.y() << "\n";
  return out.str();
}

// What `gdallocationinfo -valonly -geoloc FILE x y` prints for each point (NaN for "nan").
std::vector<double> GdalLocationValues(const fs::path& file, const std::vector<Eigen::Vector2d>& points) {
  const auto lines = RunWithInput("gdallocationinfo -valonly -geoloc " + Quoted(file), PointLines(points));
  std::vector<double> values;
  for (const std::string& line : lines) values.push_back(line.find("nan") != std::string::npos ? kNaN : std::stod(line));
  EXPECT_EQ(values.size(), points.size());
  return values;
}

// What `gdaltransform -s_srs FROM -t_srs TO -output_xy` makes of the points.
std::vector<Eigen::Vector2d> GdalTransform(const std::string& from, const std::string& to,
                                           const std::vector<Eigen::Vector2d>& points) {
  const auto lines = RunWithInput("gdaltransform -s_srs " + from + " -t_srs " + to + " -output_xy", PointLines(points));
  std::vector<Eigen::Vector2d> out;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    double x = 0, y = 0;
    in >> x >> y;
    out.emplace_back(x, y);
  }
  EXPECT_EQ(out.size(), points.size());
  return out;
}

// The pixels of a window as `gdal_translate -of AAIGrid -srcwin` writes them: [row][column], NaN for nodata.
std::vector<std::vector<double>> GdalWindow(const fs::path& file, int column, int row, int width, int height) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_window");
  std::string output;
  const std::string command = "gdal_translate -q -of AAIGrid -srcwin " + std::to_string(column) + " " + std::to_string(row) +
                              " " + std::to_string(width) + " " + std::to_string(height) + " " + Quoted(file) + " " +
                              Quoted(dir / "w.asc");
  EXPECT_EQ(testing::RunCommand(command, &output), 0) << output;
  std::ifstream in(dir / "w.asc");
  std::string key, nodata;
  double value = 0;
  for (int i = 0; i < 5; ++i) in >> key >> value;  // ncols nrows xllcorner yllcorner cellsize
  in >> key >> nodata;
  EXPECT_EQ(key, "NODATA_value");
  std::vector<std::vector<double>> pixels(height, std::vector<double>(width));
  for (auto& line : pixels) {
    for (double& pixel : line) {
      std::string text;
      in >> text;
      pixel = (text == nodata || text == "nan" || text == "-nan") ? kNaN : std::stod(text);
    }
  }
  return pixels;
}

// Index of the mesh vertex nearest to `point` in x, y (proxy frame); its distance in *distance_m.
int NearestVertex(const Mesh& mesh, const Eigen::Vector2d& point, double* distance_m) {
  int best = -1;
  double best_d2 = INFINITY;
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const double d2 = (mesh.Vertex(i).head<2>() - point).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = i;
  }
  *distance_m = std::sqrt(best_d2);
  return best;
}

// Grid nodes of one axis as the header defines them: pixels 0, k, 2k, ... and size - 1; of those
// the ones whose centre (pixel-index units) lies in [lo, hi], plus one either side.
std::vector<int> ExpectedNodes(int size, int step, double lo, double hi) {
  std::vector<int> all;
  for (int p = 0; p < size - 1; p += step) all.push_back(p);
  all.push_back(size - 1);
  int first = 0, last = static_cast<int>(all.size()) - 1;
  for (int i = 0; i < static_cast<int>(all.size()); ++i) {
    if (all[i] < lo) first = i;
  }
  for (int i = static_cast<int>(all.size()) - 1; i >= 0; --i) {
    if (all[i] > hi) last = i;
  }
  return std::vector<int>(all.begin() + first, all.begin() + last + 1);
}

// Cells of the node grid whose four corner pixels hold heights, from gdal_translate's window.
long long ValidCells(const fs::path& file, const std::vector<int>& columns, const std::vector<int>& rows) {
  const auto pixels = GdalWindow(file, columns.front(), rows.front(), columns.back() - columns.front() + 1,
                                 rows.back() - rows.front() + 1);
  auto valid = [&](size_t i, size_t j) {
    return !std::isnan(pixels[rows[j] - rows.front()][columns[i] - columns.front()]);
  };
  long long cells = 0;
  for (size_t j = 0; j + 1 < rows.size(); ++j) {
    for (size_t i = 0; i + 1 < columns.size(); ++i) cells += valid(i, j) && valid(i + 1, j) && valid(i, j + 1) && valid(i + 1, j + 1);
  }
  return cells;
}

// Heights of a DEM's pixel centres against gdallocationinfo, and x, y against the geotransform's
// centres: `pixels` as (column, row). A nodata pixel must have no vertex.
void ExpectVerticesAtPixelCentres(const fs::path& file, const Mesh& mesh, const DemTerrainReport& report,
                                  const std::vector<Eigen::Vector2i>& pixels) {
  const DemInfo info = ReadDemInfo(file);
  std::vector<Eigen::Vector2d> centres;
  for (const Eigen::Vector2i& p : pixels) {
    const auto& gt = info.geotransform;
    centres.emplace_back(gt[0] + (p.x() + 0.5) * gt[1], gt[3] + (p.y() + 0.5) * gt[5]);  // written out here
  }
  const std::vector<double> heights = GdalLocationValues(file, centres);
  ASSERT_EQ(heights.size(), pixels.size());
  int with_height = 0;
  for (size_t k = 0; k < pixels.size(); ++k) {
    double distance = 0;
    const int v = NearestVertex(mesh, centres[k] - report.offset_m.head<2>(), &distance);
    SCOPED_TRACE("pixel (" + std::to_string(pixels[k].x()) + ", " + std::to_string(pixels[k].y()) + ")");
    if (std::isnan(heights[k])) {
      EXPECT_GT(distance, 0.4 * info.pixel_width);
      continue;
    }
    ++with_height;
    EXPECT_LT(distance, 1e-3);
    EXPECT_NEAR(mesh.Vertex(v).z() + report.offset_m.z(), heights[k], 1e-3);
  }
  EXPECT_GT(with_height, static_cast<int>(pixels.size()) / 2);
}

nlohmann::json GdalInfoJson(const fs::path& file) {
  std::string output;
  EXPECT_EQ(testing::RunCommand("gdalinfo -json " + Quoted(file) + " 2>/dev/null", &output), 0) << output;
  return nlohmann::json::parse(output);
}

// A synthetic DEM written with GDAL: Float32 raw pixels under a VRT, translated to a tiled GeoTIFF.
struct SyntheticDem {
  int width = 40, height = 30;
  std::array<double, 6> geotransform = {500000, 2, 0, 5001000, 0, -2};
  std::string srs = "EPSG:32632";     // "" = none
  bool with_geotransform = true;
  std::string translate_options = "-co TILED=YES -co BLOCKXSIZE=16 -co BLOCKYSIZE=16";
  std::vector<float> values;          // row-major, width x height
  std::string nodata = "-9999";       // "" = none
  std::string unit;                   // band unit type ("" = none)

  fs::path Write(const fs::path& dir, const std::string& name) const {
    const fs::path raw = dir / (name + ".raw"), vrt = dir / (name + ".vrt"), out = dir / name;
    std::ofstream(raw, std::ios::binary).write(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
    std::ofstream xml(vrt);
    xml.precision(17);
    xml << "<VRTDataset rasterXSize=\"" << width << "\" rasterYSize=\"" << height << "\">\n";
    if (!srs.empty()) xml << "  <SRS>" << srs << "</SRS>\n";
    if (with_geotransform) {
      xml << "  <GeoTransform>";
      for (int i = 0; i < 6; ++i) xml << (i ? ", " : "") << geotransform[i];
      xml << "</GeoTransform>\n";
    }
    xml << "  <VRTRasterBand dataType=\"Float32\" band=\"1\" subClass=\"VRTRawRasterBand\">\n";
    if (!nodata.empty()) xml << "    <NoDataValue>" << nodata << "</NoDataValue>\n";
    if (!unit.empty()) xml << "    <UnitType>" << unit << "</UnitType>\n";
    xml << "    <SourceFilename relativetoVRT=\"1\">" << raw.filename().string() << "</SourceFilename>\n"
        << "    <ImageOffset>0</ImageOffset><PixelOffset>4</PixelOffset><LineOffset>" << 4 * width
        << "</LineOffset><ByteOrder>LSB</ByteOrder>\n  </VRTRasterBand>\n</VRTDataset>\n";
    xml.close();
    std::string output;
    EXPECT_EQ(testing::RunCommand("gdal_translate -q " + translate_options + " " + Quoted(vrt) + " " + Quoted(out), &output), 0)
        << output;
    return out;
  }
};

// The plane z = a (x - x0) + b (y - y0) + c over the pixel centres; a, b, c and the centres are
// multiples of 1/4, so Float32 holds every height exactly.
constexpr double kA = 0.25, kB = -0.5, kC = 100.0;
double Plane(const SyntheticDem& dem, double x, double y) {
  return kA * (x - dem.geotransform[0]) + kB * (y - dem.geotransform[3]) + kC;
}
SyntheticDem PlaneDem() {
  SyntheticDem dem;
  dem.values.resize(dem.width * dem.height);
  for (int r = 0; r < dem.height; ++r) {
    for (int c = 0; c < dem.width; ++c) {
      const auto& gt = dem.geotransform;
      dem.values[r * dem.width + c] = static_cast<float>(Plane(dem, gt[0] + (c + 0.5) * gt[1], gt[3] + (r + 0.5) * gt[5]));
    }
  }
  return dem;
}

TEST(DemTerrainTest, ReadDemInfoOfNgiCustomTransverseMercatorAgreesWithGdalinfo) {
  NOOK_REQUIRE_SHARED_DATA();
  const DemInfo info = ReadDemInfo(NgiDem());
  const nlohmann::json gdal = GdalInfoJson(NgiDem());
  EXPECT_EQ(info.driver, "GTiff");
  EXPECT_EQ(info.width_px, gdal["size"][0].get<int>());
  EXPECT_EQ(info.height_px, gdal["size"][1].get<int>());
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(info.geotransform[i], gdal["geoTransform"][i].get<double>()) << i;
  EXPECT_EQ(info.width_px, 327);
  EXPECT_EQ(info.height_px, 508);
  EXPECT_DOUBLE_EQ(info.pixel_width, 24.0);
  EXPECT_DOUBLE_EQ(info.pixel_height, 24.0);
  EXPECT_EQ(info.band_type, "Float32");
  ASSERT_TRUE(info.nodata.has_value());
  EXPECT_TRUE(std::isnan(*info.nodata));
  EXPECT_EQ(info.crs_epsg, "");  // a custom transverse Mercator: no authority code
  EXPECT_EQ(info.crs_name, "unnamed");
  EXPECT_NE(info.crs_wkt.find("Transverse Mercator"), std::string::npos);
  EXPECT_NE(info.crs_projjson.find("\"Longitude of natural origin\""), std::string::npos);
  EXPECT_FALSE(info.crs_geographic);
  EXPECT_EQ(info.vertical_crs, "");
  EXPECT_FALSE(info.pixel_is_point);  // AREA_OR_POINT=Area
  EXPECT_DOUBLE_EQ(info.bounds[0], -60454.0);
  EXPECT_DOUBLE_EQ(info.bounds[1], -3735692.0);
  EXPECT_DOUBLE_EQ(info.bounds[2], -52606.0);
  EXPECT_DOUBLE_EQ(info.bounds[3], -3723500.0);
}

TEST(DemTerrainTest, ReadDemInfoOfOdmDsmNamesItsEpsgCode) {
  NOOK_REQUIRE_SHARED_DATA();
  const DemInfo info = ReadDemInfo(OdmDsm());
  EXPECT_EQ(info.crs_epsg, "EPSG:32651");
  EXPECT_EQ(info.crs_name, "WGS 84 / UTM zone 51N");
  EXPECT_EQ(info.width_px, 504);
  EXPECT_EQ(info.height_px, 469);
  EXPECT_NEAR(info.pixel_width, 0.8, 1e-12);
  const Eigen::Vector2d centre = info.PixelCentre(0, 0);
  EXPECT_NEAR(centre.x(), 292530.4916 + 0.4, 1e-9);
  EXPECT_NEAR(centre.y(), 2731245.09925 - 0.4, 1e-9);
}

TEST(DemTerrainTest, NgiWholeDemHeightsAreGdallocationinfosAtPixelCentres) {
  NOOK_REQUIRE_SHARED_DATA();
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(NgiDem(), {}, &report);
  std::printf("%s\n", report.BriefReport().c_str());
  EXPECT_EQ(report.dem_crs, "\"unnamed\"");
  EXPECT_FALSE(report.converted);
  // Default offset: the DEM's centre, whole metres, z = 0.
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(-56530, -3729596, 0));
  EXPECT_EQ(report.window_width_px, 327);
  EXPECT_EQ(report.window_height_px, 508);
  std::vector<Eigen::Vector2i> pixels = {{0, 0}, {326, 0}, {0, 507}, {326, 507}};
  for (int r = 3; r < 508; r += 41) {
    for (int c = 5; c < 327; c += 37) pixels.emplace_back(c, r);
  }
  ExpectVerticesAtPixelCentres(NgiDem(), mesh, report, pixels);
  // Closed form: 326 x 507 cells less those touching a nodata pixel, two triangles each.
  const std::vector<int> columns = ExpectedNodes(327, 1, -INFINITY, INFINITY), rows = ExpectedNodes(508, 1, -INFINITY, INFINITY);
  const long long valid = ValidCells(NgiDem(), columns, rows);
  EXPECT_EQ(report.cells, 326LL * 507);
  EXPECT_EQ(report.cells - report.cells_skipped, valid);
  EXPECT_EQ(mesh.NumTriangles(), 2 * valid);
  EXPECT_GT(report.cells_skipped, 0);  // the DEM has a NaN column
  std::printf("ngi: %lld cells, %lld skipped, %d triangles\n", report.cells, report.cells_skipped, mesh.NumTriangles());
  ASSERT_EQ(mesh.groups, std::vector<std::string>{"terrain"});
  ASSERT_EQ(mesh.materials.size(), 1u);
  for (int t = 0; t < mesh.NumTriangles(); ++t) ASSERT_GT(mesh.FaceNormal(t).z(), 0) << t;
}

TEST(DemTerrainTest, OdmDsmExtentReadsTheWindowAndOneCellOfMargin) {
  NOOK_REQUIRE_SHARED_DATA();
  DemTerrainOptions options;
  options.extent = DemExtent{292600.3, 2730950.2, 292700.1, 2731100.7};
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(OdmDsm(), options, &report);
  std::printf("%s\n", report.BriefReport().c_str());
  const DemInfo info = ReadDemInfo(OdmDsm());
  const auto& gt = info.geotransform;
  // Pixel-centre index units of the extent: column u has its centre at gt0 + (u + 0.5) gt1.
  const double u_lo = (292600.3 - gt[0]) / gt[1] - 0.5, u_hi = (292700.1 - gt[0]) / gt[1] - 0.5;
  const double v_lo = (2731100.7 - gt[3]) / gt[5] - 0.5, v_hi = (2730950.2 - gt[3]) / gt[5] - 0.5;
  const std::vector<int> columns = ExpectedNodes(504, 1, u_lo, u_hi), rows = ExpectedNodes(469, 1, v_lo, v_hi);
  EXPECT_EQ(report.window_column, columns.front());
  EXPECT_EQ(report.window_row, rows.front());
  EXPECT_EQ(report.window_width_px, columns.back() - columns.front() + 1);
  EXPECT_EQ(report.window_height_px, rows.back() - rows.front() + 1);
  // The margin: the first and last kept centres lie just outside the extent.
  EXPECT_LT(info.PixelCentre(columns.front(), 0).x(), 292600.3);
  EXPECT_GT(info.PixelCentre(columns.front() + 1, 0).x(), 292600.3);
  EXPECT_GT(info.PixelCentre(columns.back(), 0).x(), 292700.1);
  std::printf("odm window: columns %d..%d, rows %d..%d\n", columns.front(), columns.back(), rows.front(), rows.back());
  const long long valid = ValidCells(OdmDsm(), columns, rows);
  EXPECT_EQ(report.cells, static_cast<long long>(columns.size() - 1) * (rows.size() - 1));
  EXPECT_EQ(mesh.NumTriangles(), 2 * valid);
  std::vector<Eigen::Vector2i> pixels = {{columns.front(), rows.front()}, {columns.back(), rows.front()},
                                         {columns.front(), rows.back()}, {columns.back(), rows.back()}};
  for (size_t j = 1; j < rows.size(); j += 17) {
    for (size_t i = 2; i < columns.size(); i += 13) pixels.emplace_back(columns[i], rows[j]);
  }
  ExpectVerticesAtPixelCentres(OdmDsm(), mesh, report, pixels);
  // Nothing outside the window.
  Eigen::Vector3d lo, hi;
  lo = hi = mesh.Vertex(0);
  for (int i = 0; i < mesh.NumVertices(); ++i) lo = lo.cwiseMin(mesh.Vertex(i)), hi = hi.cwiseMax(mesh.Vertex(i));
  EXPECT_GE(lo.x() + report.offset_m.x(), info.PixelCentre(columns.front(), 0).x() - 1e-3);
  EXPECT_LE(hi.x() + report.offset_m.x(), info.PixelCentre(columns.back(), 0).x() + 1e-3);
}

TEST(DemTerrainTest, OdmDsmCoarserStepSamplesEveryKthPixel) {
  NOOK_REQUIRE_SHARED_DATA();
  DemTerrainOptions options;
  options.resolution_m = 2.5;  // 0.8 m pixels: k = round(3.125) = 3
  options.extent = DemExtent{292560, 2730900, 292800, 2731200};
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(OdmDsm(), options, &report);
  std::printf("%s\n", report.BriefReport().c_str());
  EXPECT_EQ(report.step_x_px, 3);
  EXPECT_EQ(report.step_y_px, 3);
  const DemInfo info = ReadDemInfo(OdmDsm());
  const auto& gt = info.geotransform;
  const std::vector<int> columns =
      ExpectedNodes(504, 3, (292560 - gt[0]) / gt[1] - 0.5, (292800 - gt[0]) / gt[1] - 0.5);
  const std::vector<int> rows = ExpectedNodes(469, 3, (2731200 - gt[3]) / gt[5] - 0.5, (2730900 - gt[3]) / gt[5] - 0.5);
  for (int c : columns) EXPECT_TRUE(c % 3 == 0 || c == 503) << c;
  EXPECT_EQ(report.nodes_x, static_cast<int>(columns.size()));
  EXPECT_EQ(report.nodes_y, static_cast<int>(rows.size()));
  const long long valid = ValidCells(OdmDsm(), columns, rows);
  EXPECT_EQ(mesh.NumTriangles(), 2 * valid);
  std::printf("odm k=3: %zu x %zu nodes, %lld valid cells\n", columns.size(), rows.size(), valid);
  std::vector<Eigen::Vector2i> pixels = {{columns.front(), rows.front()}, {columns.back(), rows.back()}};
  for (size_t j = 0; j < rows.size(); j += 9) {
    for (size_t i = 1; i < columns.size(); i += 7) pixels.emplace_back(columns[i], rows[j]);
  }
  ExpectVerticesAtPixelCentres(OdmDsm(), mesh, report, pixels);
}

TEST(DemTerrainTest, OdmDsmConvertedToTheNeighbouringUtmZoneMovesAsGdaltransformSays) {
  NOOK_REQUIRE_SHARED_DATA();
  DemTerrainOptions options;
  options.crs = "EPSG:32650";
  options.extent = DemExtent{899850, 2735150, 899950, 2735250};  // in zone 50
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(OdmDsm(), options, &report);
  std::printf("%s\n", report.BriefReport().c_str());
  EXPECT_TRUE(report.converted);
  EXPECT_EQ(report.crs, "EPSG:32650");
  EXPECT_NE(report.heights.find("only x, y are converted"), std::string::npos);
  const DemInfo info = ReadDemInfo(OdmDsm());
  std::vector<Eigen::Vector2d> centres;
  std::vector<Eigen::Vector2i> pixels;
  for (int r = report.window_row; r < report.window_row + report.window_height_px; r += 23) {
    for (int c = report.window_column; c < report.window_column + report.window_width_px; c += 19) {
      pixels.emplace_back(c, r);
      centres.push_back(info.PixelCentre(c, r));
    }
  }
  const std::vector<Eigen::Vector2d> expected = GdalTransform("EPSG:32651", "EPSG:32650", centres);
  const std::vector<double> heights = GdalLocationValues(OdmDsm(), centres);
  ASSERT_EQ(expected.size(), centres.size());
  double worst_m = 0;
  int checked = 0;
  for (size_t k = 0; k < centres.size(); ++k) {
    if (std::isnan(heights[k])) continue;
    double distance = 0;
    const int v = NearestVertex(mesh, expected[k] - report.offset_m.head<2>(), &distance);
    EXPECT_LT(distance, 1e-3) << pixels[k].transpose();
    EXPECT_NEAR(mesh.Vertex(v).z(), heights[k], 1e-3);  // heights unchanged by a horizontal conversion
    worst_m = std::max(worst_m, distance);
    ++checked;
  }
  EXPECT_GT(checked, 10);
  std::printf("EPSG:32651 -> EPSG:32650: %d vertices, worst distance to gdaltransform %.2e m\n", checked, worst_m);
  // The offset is the DEM's centre in zone 50, whole metres.
  const Eigen::Vector2d centre = GdalTransform("EPSG:32651", "EPSG:32650", {info.PixelCentre(251.5, 234)})[0];
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0));
  for (int t = 0; t < mesh.NumTriangles(); ++t) ASSERT_GT(mesh.FaceNormal(t).z(), 0) << t;
}

TEST(DemTerrainTest, SyntheticPlaneGivesExactlyThePlaneWithItsHolesSkipped) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_plane");
  SyntheticDem dem = PlaneDem();
  dem.values[2 * dem.width + 3] = -9999;  // nodata
  dem.values[9 * dem.width + 6] = NAN;    // NaN, not the nodata value
  dem.values[15 * dem.width + 20] = -9999;
  const fs::path file = dem.Write(dir, "plane.tif");
  for (int step : {1, 3}) {
    SCOPED_TRACE("step " + std::to_string(step));
    DemTerrainOptions options;
    options.resolution_m = step == 1 ? 0 : 6;
    options.offset_m = Eigen::Vector3d(500000, 5000000, 50);
    DemTerrainReport report;
    const Mesh mesh = LoadDemTerrain(file, options, &report);
    std::printf("%s\n", report.BriefReport().c_str());
    const std::vector<int> columns = ExpectedNodes(40, step, -INFINITY, INFINITY), rows = ExpectedNodes(30, step, -INFINITY, INFINITY);
    auto hole = [&](int c, int r) { return (c == 3 && r == 2) || (c == 6 && r == 9) || (c == 20 && r == 15); };
    long long cells = 0, kept = 0;
    double plan_area_m2 = 0;
    for (size_t j = 0; j + 1 < rows.size(); ++j) {
      for (size_t i = 0; i + 1 < columns.size(); ++i) {
        ++cells;
        if (hole(columns[i], rows[j]) || hole(columns[i + 1], rows[j]) || hole(columns[i], rows[j + 1]) ||
            hole(columns[i + 1], rows[j + 1])) {
          continue;
        }
        ++kept;
        plan_area_m2 += 2.0 * (columns[i + 1] - columns[i]) * 2.0 * (rows[j + 1] - rows[j]);
      }
    }
    EXPECT_EQ(report.cells, cells);
    EXPECT_EQ(report.cells_skipped, cells - kept);
    EXPECT_EQ(mesh.NumTriangles(), 2 * kept);
    EXPECT_EQ(step == 1 ? 12 : 4, cells - kept);  // step 3 sees only the NaN at node (6, 9)
    double area_m2 = 0;
    for (int t = 0; t < mesh.NumTriangles(); ++t) {
      ASSERT_GT(mesh.FaceNormal(t).z(), 0) << t;
      area_m2 += mesh.TriangleArea(t);
    }
    EXPECT_NEAR(area_m2, plan_area_m2 * std::sqrt(1 + kA * kA + kB * kB), 1e-6 * area_m2);
    for (int i = 0; i < mesh.NumVertices(); ++i) {
      const Eigen::Vector3d p = mesh.Vertex(i) + *options.offset_m;
      ASSERT_NEAR(p.z(), Plane(dem, p.x(), p.y()), 1e-4) << i;
      // On a pixel centre of a grid node.
      const double c = (p.x() - 500000) / 2 - 0.5, r = (5001000 - p.y()) / 2 - 0.5;
      ASSERT_NEAR(c, std::round(c), 1e-5);
      ASSERT_NEAR(r, std::round(r), 1e-5);
      ASSERT_TRUE(std::find(columns.begin(), columns.end(), int(std::round(c))) != columns.end()) << c;
      ASSERT_TRUE(std::find(rows.begin(), rows.end(), int(std::round(r))) != rows.end()) << r;
    }
    // z rises east and south: lowest at the north-west corner pixel, highest at the south-east one.
    EXPECT_EQ(report.z_min_m, Plane(dem, 500001, 5001000 - 1));
    EXPECT_EQ(report.z_max_m, Plane(dem, 500000 + 79, 5001000 - 59));
    EXPECT_EQ(report.z_min_m, 100.75);
    EXPECT_EQ(report.z_max_m, 149.25);
  }
}

TEST(DemTerrainTest, SouthUpAndPixelIsPointRastersKeepCentresAndUpwardNormals) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_flipped");
  SyntheticDem dem = PlaneDem();
  dem.geotransform = {500000, 2, 0, 4999000, 0, 2};  // rows go north
  dem.translate_options += " -mo AREA_OR_POINT=Point";
  const fs::path file = dem.Write(dir, "south_up.tif");
  const DemInfo info = ReadDemInfo(file);
  EXPECT_TRUE(info.pixel_is_point);
  EXPECT_DOUBLE_EQ(info.geotransform[3], 4999000.0);  // GDAL keeps it at the corner
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(file, {}, &report);
  EXPECT_EQ(mesh.NumTriangles(), 2 * 39 * 29);
  for (int t = 0; t < mesh.NumTriangles(); ++t) ASSERT_GT(mesh.FaceNormal(t).z(), 0) << t;
  ExpectVerticesAtPixelCentres(file, mesh, report, {{0, 0}, {39, 0}, {0, 29}, {39, 29}, {17, 11}});
}

TEST(DemTerrainTest, CompoundCrsAndFeetAreReadAndHeightsConvertedToMetres) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_vertical");
  SyntheticDem dem = PlaneDem();
  dem.srs = "EPSG:32632+5773";
  dem.unit = "ft";
  const fs::path file = dem.Write(dir, "feet.tif");
  const DemInfo info = ReadDemInfo(file);
  EXPECT_EQ(info.crs_epsg, "EPSG:32632+5773");
  EXPECT_EQ(info.vertical_crs, "EGM96 height (EPSG:5773)");
  EXPECT_EQ(info.height_unit, "ft");
  EXPECT_DOUBLE_EQ(info.height_unit_m, 0.3048);
  DemTerrainOptions options;
  options.crs = "EPSG:32632";  // the horizontal part: x, y need no conversion, z stays EGM96
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(file, options, &report);
  EXPECT_FALSE(report.converted);
  EXPECT_NE(report.heights.find("EGM96 height (EPSG:5773)"), std::string::npos) << report.heights;
  EXPECT_NE(report.heights.find("converted to metres from ft"), std::string::npos) << report.heights;
  EXPECT_NEAR(report.z_min_m, 100.75 * 0.3048, 1e-9);
  EXPECT_NEAR(report.z_max_m, 149.25 * 0.3048, 1e-9);
  for (int i = 0; i < mesh.NumVertices(); ++i) {
    const Eigen::Vector3d p = mesh.Vertex(i) + report.offset_m;
    ASSERT_NEAR(p.z(), 0.3048 * Plane(dem, p.x(), p.y()), 1e-4) << i;
  }
  dem.unit = "furlong";
  EXPECT_NE(testing::LoadErrorOf([&] { ReadDemInfo(dem.Write(dir, "furlong.tif")); }).find("\"furlong\" is not a length unit"),
            std::string::npos);
}

TEST(DemTerrainTest, GeographicDemNeedsAProjectedCrsAndLandsWhereGdaltransformSays) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::MakeTempDir("dem_terrain_geographic");
  const fs::path file = dir / "dsm_4326.tif";
  std::string output;
  ASSERT_EQ(testing::RunCommand("gdalwarp -q -t_srs EPSG:4326 -r near " + Quoted(OdmDsm()) + " " + Quoted(file), &output), 0)
      << output;
  const DemInfo info = ReadDemInfo(file);
  EXPECT_TRUE(info.crs_geographic);
  EXPECT_EQ(info.crs_epsg, "EPSG:4326");
  EXPECT_NE(testing::LoadErrorOf([&] { LoadDemTerrain(file); }).find("the DEM's CRS EPSG:4326 is geographic"),
            std::string::npos);
  DemTerrainOptions options;
  options.crs = "EPSG:32651";
  options.resolution_m = 2.4;  // about 3 pixels of ~0.8 m, measured in the target CRS
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(file, options, &report);
  std::printf("%s\n", report.BriefReport().c_str());
  EXPECT_TRUE(report.converted);
  EXPECT_EQ(report.step_x_px, 3);
  EXPECT_EQ(report.step_y_px, 3);
  std::vector<Eigen::Vector2d> centres;
  for (int r = 0; r < info.height_px; r += 3 * 31) {
    for (int c = 0; c < info.width_px; c += 3 * 29) centres.push_back(info.PixelCentre(c, r));
  }
  const std::vector<Eigen::Vector2d> expected = GdalTransform("EPSG:4326", "EPSG:32651", centres);
  const std::vector<double> heights = GdalLocationValues(file, centres);
  int checked = 0;
  for (size_t k = 0; k < centres.size(); ++k) {
    if (std::isnan(heights[k])) continue;
    double distance = 0;
    const int v = NearestVertex(mesh, expected[k] - report.offset_m.head<2>(), &distance);
    EXPECT_LT(distance, 1e-3) << k;
    EXPECT_NEAR(mesh.Vertex(v).z(), heights[k], 1e-3) << k;
    ++checked;
  }
  EXPECT_GT(checked, 5);
  for (int t = 0; t < mesh.NumTriangles(); ++t) ASSERT_GT(mesh.FaceNormal(t).z(), 0) << t;
}

TEST(DemTerrainTest, HugeSparseDemReadsOnlyTheWindowOrTheSampledRows) {
  // 10^5 x 10^5 pixels of 1 m (40 GB as Float32), written sparse: GDAL reads absent tiles as 0.
  const fs::path dir = testing::MakeTempDir("dem_terrain_huge");
  const fs::path file = dir / "huge.tif";
  std::string output;
  ASSERT_EQ(testing::RunCommand("gdal_create -q -of GTiff -ot Float32 -outsize 100000 100000 -bands 1 -a_srs EPSG:32632 "
                                "-a_ullr 400000 5100000 500000 5000000 -co TILED=YES -co SPARSE_OK=TRUE " + Quoted(file),
                                &output),
            0)
      << output;
  EXPECT_NE(testing::LoadErrorOf([&] { LoadDemTerrain(file); }).find("more than 20000000; coarsen"), std::string::npos);
  DemTerrainOptions options;
  options.extent = DemExtent{450000.3, 5050000.3, 450100.3, 5050100.3};  // centres x.5: 100 inside, +1 either side
  DemTerrainReport report;
  Mesh mesh = LoadDemTerrain(file, options, &report);
  EXPECT_EQ(report.window_column, 50000 - 1);
  EXPECT_EQ(report.window_row, 100000 - 50100 - 1);
  EXPECT_EQ(report.window_width_px, 102);
  EXPECT_EQ(report.window_height_px, 102);
  EXPECT_EQ(mesh.NumTriangles(), 2 * 101 * 101);
  EXPECT_EQ(report.z_min_m, 0);
  EXPECT_EQ(report.z_max_m, 0);
  // The whole DEM at 2 km: every 2000th row and column, and the last ones.
  DemTerrainOptions coarse;
  coarse.resolution_m = 2000;
  mesh = LoadDemTerrain(file, coarse, &report);
  EXPECT_EQ(report.step_x_px, 2000);
  EXPECT_EQ(report.nodes_x, 51);
  EXPECT_EQ(report.nodes_y, 51);
  EXPECT_EQ(mesh.NumTriangles(), 2 * 50 * 50);
  Eigen::Vector3d lo = mesh.Vertex(0), hi = lo;
  for (int i = 0; i < mesh.NumVertices(); ++i) lo = lo.cwiseMin(mesh.Vertex(i)), hi = hi.cwiseMax(mesh.Vertex(i));
  EXPECT_NEAR(lo.x() + report.offset_m.x(), 400000.5, 1e-3);  // column 0
  EXPECT_NEAR(hi.x() + report.offset_m.x(), 499999.5, 1e-3);  // the last column, 99999
  std::printf("%s\n", report.BriefReport().c_str());
}

TEST(DemTerrainTest, DemWithoutCrsIsRefusedUnlessInTheProxyFrame) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_nocrs");
  SyntheticDem dem = PlaneDem();
  dem.srs = "";
  dem.geotransform = {-40, 2, 0, 30, 0, -2};
  const fs::path file = dem.Write(dir, "local.tif");
  EXPECT_NE(testing::LoadErrorOf([&] { LoadDemTerrain(file); }).find("has no CRS"), std::string::npos);
  DemTerrainOptions options;
  options.dem_in_proxy_frame = true;
  DemTerrainReport report;
  const Mesh mesh = LoadDemTerrain(file, options, &report);
  EXPECT_EQ(report.offset_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(report.dem_crs, "proxy frame");
  EXPECT_EQ(mesh.NumTriangles(), 2 * 39 * 29);
  Eigen::Vector3d lo = mesh.Vertex(0), hi = lo;
  for (int i = 0; i < mesh.NumVertices(); ++i) lo = lo.cwiseMin(mesh.Vertex(i)), hi = hi.cwiseMax(mesh.Vertex(i));
  EXPECT_NEAR(lo.x(), -39, 1e-6);
  EXPECT_NEAR(hi.x(), 39, 1e-6);
  EXPECT_NEAR(lo.y(), -29, 1e-6);
  EXPECT_NEAR(hi.y(), 29, 1e-6);
  options.crs = "EPSG:32632";
  EXPECT_NE(testing::LoadErrorOf([&] { LoadDemTerrain(file, options); }).find("cannot apply"), std::string::npos);
}

TEST(DemTerrainTest, ErrorsNameTheFileAndWhatIsWrong) {
  const fs::path dir = testing::MakeTempDir("dem_terrain_errors");
  auto error_of = [](const fs::path& file, const DemTerrainOptions& options = {}) {
    return testing::LoadErrorOf([&] { LoadDemTerrain(file, options); });
  };
  auto expect_error = [&](const fs::path& file, const DemTerrainOptions& options, const std::string& what) {
    const std::string message = error_of(file, options);
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
    std::printf("%s\n", message.c_str());
  };

  // A PNG without georeferencing.
  SyntheticDem image = PlaneDem();
  image.srs = "";
  image.with_geotransform = false;
  image.nodata = "";
  image.translate_options = "-of PNG -ot UInt16";
  expect_error(image.Write(dir, "photo.png"), {}, "no geotransform");

  // Not a raster at all, and a band of complex numbers.
  std::ofstream(dir / "notes.tif") << "not a tiff";
  expect_error(dir / "notes.tif", {}, "GDAL cannot open it as a raster");
  SyntheticDem complex = PlaneDem();
  complex.translate_options = "-ot CFloat32";
  expect_error(complex.Write(dir, "complex.tif"), {}, "not a real number type");

  // An extent outside the DEM, and one inside a nodata block.
  SyntheticDem holed = PlaneDem();
  for (int r = 5; r < 20; ++r) {
    for (int c = 10; c < 30; ++c) holed.values[r * holed.width + c] = -9999;
  }
  const fs::path holed_file = holed.Write(dir, "holed.tif");
  DemTerrainOptions outside;
  outside.extent = DemExtent{600000, 5000000, 600100, 5000100};
  expect_error(holed_file, outside,
               "extent [600000.000, 5000000.000, 600100.000, 5000100.000] does not overlap the DEM's bounds "
               "[500000.000, 5000940.000, 500080.000, 5001000.000] in EPSG:32632");
  DemTerrainOptions in_hole;
  in_hole.extent = DemExtent{500030, 5000970, 500040, 5000980};  // columns 15..19, rows 10..14, +1 margin
  expect_error(holed_file, in_hole, "holds no cell of four valid heights");
  EXPECT_NO_THROW(LoadDemTerrain(holed_file));

  // An infinite height that is not the nodata value.
  SyntheticDem infinite = PlaneDem();
  infinite.values[7] = INFINITY;
  expect_error(infinite.Write(dir, "infinite.tif"), {}, "pixel (column 7, row 0): height inf is infinite");

  // Too many triangles, and CRSs that cannot be used.
  const fs::path plane = PlaneDem().Write(dir, "plane.tif");
  DemTerrainOptions few;
  few.max_triangles = 100;
  expect_error(plane, few, "resolution_m");
  DemTerrainOptions geographic;
  geographic.crs = "EPSG:4326";
  expect_error(plane, geographic, "proxy.crs \"EPSG:4326\" is geographic");
  DemTerrainOptions unknown;
  unknown.crs = "EPSG:999999";
  expect_error(plane, unknown, "PROJ cannot read it as a CRS");

  // A datum PROJ knows no exact transformation of (an ellipsoid without a datum shift).
  SyntheticDem custom = PlaneDem();
  custom.srs = "+proj=tmerc +lon_0=9 +k=0.9996 +x_0=500000 +ellps=intl +units=m +no_defs +type=crs";
  DemTerrainOptions to_utm;
  to_utm.crs = "EPSG:32632";
  expect_error(custom.Write(dir, "custom_datum.tif"), to_utm, "PROJ has no exact transformation from the DEM's CRS");

  // A truncated GeoTIFF (the real DSM cut in half).
  if (!testing::SharedDataDir().empty()) {
    std::ifstream in(OdmDsm(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "truncated.tif", std::ios::binary).write(bytes.data(), bytes.size() / 2);
    expect_error(dir / "truncated.tif", {}, "GDAL");
  }
}

}  // namespace
}  // namespace nook
