#include "core/point_cloud_io.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/tile_formats.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {

namespace fs = std::filesystem;
using testing::LoadErrorOf;

// ---- Writers of the three formats, as the specifications lay them out ----

template <typename T>
void Put(std::string* out, T value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof value);
}
template <typename T>
void PutAt(std::string* out, std::size_t at, T value) {
  std::memcpy(out->data() + at, &value, sizeof value);
}

void WriteBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string ReadBytes(const fs::path& path) { return ReadFile(path); }

// A VLR: 54-byte header (reserved, user id, record id, length, description) + data.
std::string Vlr(const std::string& user, std::uint16_t record, const std::string& data) {
  std::string out;
  Put<std::uint16_t>(&out, 0);
  std::string id = user;
  id.resize(16, '\0');
  out += id;
  Put<std::uint16_t>(&out, record);
  Put<std::uint16_t>(&out, static_cast<std::uint16_t>(data.size()));
  out += std::string(32, '\0');
  return out + data;
}

// GeoKeyDirectoryTag with inline keys (id, value).
std::string GeoKeys(const std::vector<std::pair<int, int>>& keys) {
  std::string out;
  for (int v : {1, 1, 0, static_cast<int>(keys.size())}) Put<std::uint16_t>(&out, static_cast<std::uint16_t>(v));
  for (const auto& [id, value] : keys) {
    for (int v : {id, 0, 1, value}) Put<std::uint16_t>(&out, static_cast<std::uint16_t>(v));
  }
  return out;
}

struct LasSpec {
  int minor = 2;
  int format = 0;
  int record_length = 0;  // 0: the format's size
  Eigen::Vector3d scale = Eigen::Vector3d::Constant(0.01), offset = Eigen::Vector3d::Zero();
  std::uint16_t global_encoding = 0;
  std::string vlrs;  // concatenated Vlr()s
  int vlr_count = 0;
};

constexpr int kFormatBytes[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
int RecordLength(const LasSpec& spec) { return spec.record_length ? spec.record_length : kFormatBytes[spec.format]; }

// The public header block of LAS 1.<minor> (227, 235 or 375 bytes) followed by the VLRs.
std::string LasHeader(const LasSpec& spec, std::uint64_t count, const Eigen::Vector3d& min,
                      const Eigen::Vector3d& max) {
  const std::size_t header_size = spec.minor <= 2 ? 227 : spec.minor == 3 ? 235 : 375;
  std::string h(header_size, '\0');
  std::memcpy(h.data(), "LASF", 4);
  PutAt<std::uint16_t>(&h, 6, spec.global_encoding);
  h[24] = 1;
  h[25] = static_cast<char>(spec.minor);
  PutAt<std::uint16_t>(&h, 94, static_cast<std::uint16_t>(header_size));
  PutAt<std::uint32_t>(&h, 96, static_cast<std::uint32_t>(header_size + spec.vlrs.size()));
  PutAt<std::uint32_t>(&h, 100, static_cast<std::uint32_t>(spec.vlr_count));
  h[104] = static_cast<char>(spec.format);
  PutAt<std::uint16_t>(&h, 105, static_cast<std::uint16_t>(RecordLength(spec)));
  PutAt<std::uint32_t>(&h, 107, spec.format < 6 && count < (1ull << 32) ? static_cast<std::uint32_t>(count) : 0);
  for (int a = 0; a < 3; ++a) {
    PutAt<double>(&h, 131 + 8 * a, spec.scale[a]);
    PutAt<double>(&h, 155 + 8 * a, spec.offset[a]);
    PutAt<double>(&h, 179 + 16 * a, max[a]);
    PutAt<double>(&h, 187 + 16 * a, min[a]);
  }
  if (spec.minor >= 4) PutAt<std::uint64_t>(&h, 247, count);
  return h + spec.vlrs;
}

struct LasPoint {
  std::int32_t x = 0, y = 0, z = 0;
  int classification = 1;
  std::uint16_t r = 0, g = 0, b = 0;
};

void AppendLasRecord(const LasSpec& spec, const LasPoint& p, std::string* out) {
  std::string record(RecordLength(spec), '\0');
  PutAt(&record, 0, p.x);
  PutAt(&record, 4, p.y);
  PutAt(&record, 8, p.z);
  if (spec.format >= 6) {
    record[16] = static_cast<char>(p.classification);
  } else {
    record[15] = static_cast<char>(p.classification & 31);
  }
  const int rgb = spec.format == 2                       ? 20
                  : spec.format == 3 || spec.format == 5 ? 28
                  : spec.format >= 7 && spec.format != 9 ? 30
                                                         : -1;
  if (rgb >= 0) {
    PutAt(&record, rgb, p.r);
    PutAt(&record, rgb + 2, p.g);
    PutAt(&record, rgb + 4, p.b);
  }
  *out += record;
}

std::string LasFile(const LasSpec& spec, const std::vector<LasPoint>& points) {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(INFINITY), max = -min;
  for (const LasPoint& p : points) {
    const Eigen::Vector3d xyz = Eigen::Vector3d(p.x, p.y, p.z).cwiseProduct(spec.scale) + spec.offset;
    min = min.cwiseMin(xyz);
    max = max.cwiseMax(xyz);
  }
  if (points.empty()) min = max = Eigen::Vector3d::Zero();
  std::string out = LasHeader(spec, points.size(), min, max);
  for (const LasPoint& p : points) AppendLasRecord(spec, p, &out);
  return out;
}

// Three points of a small LAS, with classes 2, 7 and 18.
std::vector<LasPoint> ThreePoints() {
  return {{100, 200, 300, 2, 65535, 0, 0}, {-100, 250, 310, 7, 0, 65535, 0}, {150, -200, 320, 18, 0, 0, 65535}};
}

enum class PlyEncoding { kAscii, kLittle, kBig };

struct PlyVertex {
  float x, y, z, nx, ny, nz;
  std::uint8_t r, g, b;
};

template <typename T>
void PutEndian(std::string* out, T value, bool big) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big) std::reverse(bytes, bytes + sizeof(T));
  out->append(bytes, sizeof(T));
}

std::string PlyFile(PlyEncoding encoding, const std::vector<PlyVertex>& vertices, bool normals, bool colors,
                    int faces = 0) {
  static const char* const kNames[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  std::ostringstream header;
  header << "ply\nformat " << kNames[static_cast<int>(encoding)] << " 1.0\ncomment written by nook's test\n"
         << "element vertex " << vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) header << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) header << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (faces > 0) header << "element face " << faces << "\nproperty list uchar int vertex_indices\n";
  header << "end_header\n";
  std::string out = header.str();
  const bool big = encoding == PlyEncoding::kBig;
  for (const PlyVertex& v : vertices) {
    if (encoding == PlyEncoding::kAscii) {
      std::ostringstream line;
      line.precision(std::numeric_limits<float>::max_digits10);
      line << v.x << " " << v.y << " " << v.z;
      if (normals) line << " " << v.nx << " " << v.ny << " " << v.nz;
      if (colors) line << " " << int(v.r) << " " << int(v.g) << " " << int(v.b);
      out += line.str() + "\n";
      continue;
    }
    for (float f : {v.x, v.y, v.z}) PutEndian(&out, f, big);
    if (normals) {
      for (float f : {v.nx, v.ny, v.nz}) PutEndian(&out, f, big);
    }
    if (colors) {
      for (std::uint8_t c : {v.r, v.g, v.b}) out.push_back(static_cast<char>(c));
    }
  }
  for (int f = 0; f < faces; ++f) {
    if (encoding == PlyEncoding::kAscii) {
      out += "3 0 1 2\n";
    } else {
      out.push_back(3);
      for (int i : {0, 1, 2}) PutEndian<std::int32_t>(&out, i, big);
    }
  }
  return out;
}

std::vector<PlyVertex> SomeVertices() {
  std::vector<PlyVertex> vertices;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3f n = Eigen::Vector3f(std::sin(i * 0.7f), std::cos(i * 0.3f), 0.5f).normalized();
    vertices.push_back({1234.5678f + 0.37f * i, -87.125f + 1.13f * i, 3.0e-3f * i * i, n.x(), n.y(), n.z(),
                        static_cast<std::uint8_t>(5 * i), static_cast<std::uint8_t>(255 - 3 * i),
                        static_cast<std::uint8_t>(i)});
  }
  return vertices;
}

// A pnts: header + feature table JSON (padded to 8) + binary body.
std::string Pnts(const nlohmann::json& table, const std::string& binary) {
  std::string json = table.dump();
  while ((28 + json.size()) % 8 != 0) json.push_back(' ');
  std::string out = "pnts";
  Put<std::uint32_t>(&out, 1);
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(28 + json.size() + binary.size()));
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(json.size()));
  Put<std::uint32_t>(&out, static_cast<std::uint32_t>(binary.size()));
  Put<std::uint32_t>(&out, 0);
  Put<std::uint32_t>(&out, 0);
  return out + json + binary;
}

// The process's peak resident memory (KiB), and a reset of it to the current resident size where
// Linux allows (/proc/self/clear_refs "5"), so the peak of one phase can be measured.
long PeakRssKiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;  // KiB on Linux
}
bool ResetPeakRss() { return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5" << std::flush); }

// ---- Real LAS files (laspy's test data) ----

struct LaspyCase {
  const char* file;
  const char* version;
  int point_format, record_length;
  std::int64_t points;
  const char* crs;  // as the CRS records say (see below); a prefix for a WKT without EPSG code
  const char* crs_source;
  Eigen::Vector3d first;     // the first record, scaled (decoded independently with Python's struct)
  Eigen::Vector3d min, max;  // the header's bounds
};

// Counts, versions, formats and record lengths as NOTICE.md gives them. CRS: autzen_geo_proj's
// GeoKeys name ProjectedCSTypeGeoKey 2994 (its WKT's AUTHORITY is 2994 too); simple1_4's
// GeographicTypeGeoKey 4326 (global encoding 0: the keys rule); 1_4_w_evlr has only WKT records
// (PROJCS ... AUTHORITY["EPSG","2903"] with a VERTCS AUTHORITY["EPSG","5703"]);
// file_with_both sets the WKT bit (global encoding 16), and its WKT (ESRI's
// "NAD83_2011_Nebraska_ft") names no EPSG code, so the WKT itself is the CRS.
const LaspyCase kLaspyCases[] = {
    {"simple.las",
     "1.2",
     3,
     34,
     1065,
     "",
     "",
     {637012.24, 849028.31, 431.66},
     {635619.85, 848899.70, 406.59},
     {638982.55, 853535.43, 586.38}},
    {"autzen_geo_proj.las",
     "1.2",
     1,
     28,
     106,
     "EPSG:2994",
     "GeoTIFF keys",
     {636083.30, 849398.65, 407.35},
     {635616.31, 848977.79, 407.35},
     {638864.60, 853362.37, 536.84}},
    {"simple1_4.las",
     "1.4",
     7,
     36,
     22600,
     "EPSG:4326",
     "GeoTIFF keys",
     {1.0, 1.0, 100.0},
     {1.0, 1.0, 44.0},
     {226.0, 100.0, 254.0}},
    {"file_with_both_wkt_and_geotiff_vlrs.las",
     "1.4",
     6,
     30,
     25408,
     "PROJCS[\"NAD83_2011_Nebraska_ft\"",
     "WKT",
     {2445180.75, 604324.04, 1354.22},
     {2445180.0, 604300.0, 1352.7},
     {2445239.99, 604339.98, 1403.96}},
    {"1_4_w_evlr.las",
     "1.4",
     6,
     30,
     1000,
     "EPSG:2903+5703",
     "WKT",
     {1694510.3869346841, 1816497.966263977, 5598.3596128149675},
     {1694038.4456374517, 1816492.7062700584, 5592.7499174683535},
     {1694539.677014474, 1816497.9762624602, 5599.069686751426}},
};

TEST(PointCloudIo, ReadsEveryLaspyFileAsItsHeaderSays) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "laspy_las";
  for (const LaspyCase& c : kLaspyCases) {
    SCOPED_TRACE(c.file);
    const fs::path path = dir / c.file;
    EXPECT_TRUE(IsPointCloudFile(path));
    const PointCloudFileInfo info = ReadPointCloudInfo(path);
    EXPECT_EQ(info.version, c.version);
    EXPECT_EQ(info.las_point_format, c.point_format);
    EXPECT_EQ(info.record_length, c.record_length);
    EXPECT_EQ(info.point_count, c.points);
    EXPECT_FALSE(info.compressed);
    EXPECT_EQ(info.crs.rfind(c.crs, 0), 0u) << info.crs;
    EXPECT_EQ(info.crs_source, c.crs_source);
    ASSERT_TRUE(info.bounds);
    EXPECT_LT((info.bounds->min() - c.min).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((info.bounds->max() - c.max).cwiseAbs().maxCoeff(), 1e-6);

    PointCloudReport report;
    const PointCloud cloud = LoadPointCloud(path, {}, &report);
    ASSERT_EQ(cloud.NumPoints(), c.points);
    EXPECT_EQ(report.points_in_file, c.points);
    EXPECT_EQ(report.points_read, c.points);
    EXPECT_EQ(report.points_kept, c.points);
    // Default frame: the header's centre, x and y rounded to whole units, z = 0.
    const Eigen::Vector3d centre = (c.min + c.max) / 2;
    EXPECT_EQ(report.offset_m, Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0.0));
    const Eigen::Vector3d first = cloud.Point(0) + report.offset_m;
    EXPECT_LT((first - c.first).cwiseAbs().maxCoeff(), 1e-3) << first.transpose();
    // The points' bounds are the header's (to the float steps of the relative positions).
    Eigen::AlignedBox3d bounds;
    for (int i = 0; i < cloud.NumPoints(); ++i) bounds.extend(cloud.Point(i) + report.offset_m);
    EXPECT_LT((bounds.min() - c.min).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_LT((bounds.max() - c.max).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_EQ(cloud.HasNormals(), false);
    EXPECT_EQ(cloud.colors.empty(), c.point_format != 3 && c.point_format != 7);
    EXPECT_NE(report.BriefReport().find(std::to_string(c.points) + " points in file"), std::string::npos);
  }
}

TEST(PointCloudIo, LasColoursUnitsAndClassFilter) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "laspy_las";
  // simple.las's first record has RGB 68, 77, 88 (16-bit) -> / 65535.
  const PointCloud simple = LoadPointCloud(dir / "simple.las");
  EXPECT_FLOAT_EQ(simple.colors[0].x(), 68 / 65535.0f);
  EXPECT_FLOAT_EQ(simple.colors[0].y(), 77 / 65535.0f);
  EXPECT_FLOAT_EQ(simple.colors[0].z(), 88 / 65535.0f);
  // Units: the Nebraska WKT is in US survey feet; 2903 is too, by its GeoKeys-free WKT.
  const PointCloudFileInfo both = ReadPointCloudInfo(dir / "file_with_both_wkt_and_geotiff_vlrs.las");
  ASSERT_TRUE(both.crs_unit_m);
  EXPECT_NEAR(*both.crs_unit_m, 0.30480060960121924, 1e-15);
  // Its classes: 25 points of class 7 (low noise) among 25408 (counted with Python's struct).
  PointCloudReadOptions options;
  options.drop_classes = {7, 18};
  PointCloudReport report;
  const PointCloud kept = LoadPointCloud(dir / "file_with_both_wkt_and_geotiff_vlrs.las", options, &report);
  EXPECT_EQ(kept.NumPoints(), 25408 - 25);
  EXPECT_EQ(report.points_dropped_class, 25);
  EXPECT_NE(report.BriefReport().find("25 dropped by class"), std::string::npos) << report.BriefReport();
}

// ---- Synthetic LAS: CRS records, options, versions ----

TEST(PointCloudIo, CrsFromGeoKeysAndWkt) {
  const fs::path dir = testing::MakeTempDir("point_cloud_crs");
  LasSpec spec;
  spec.vlrs = Vlr("LASF_Projection", 34735, GeoKeys({{1024, 1}, {3072, 32632}, {3076, 9001}, {4096, 5773}}));
  spec.vlr_count = 1;
  WriteBytes(dir / "keys.las", LasFile(spec, ThreePoints()));
  PointCloudFileInfo info = ReadPointCloudInfo(dir / "keys.las");
  EXPECT_EQ(info.crs, "EPSG:32632+5773");
  EXPECT_EQ(info.crs_unit_m, 1.0);

  // A user-defined projection on a known datum: no code names the coordinates.
  spec.vlrs = Vlr("LASF_Projection", 34735, GeoKeys({{1024, 1}, {2048, 4269}, {3072, 32767}}));
  WriteBytes(dir / "user.las", LasFile(spec, ThreePoints()));
  info = ReadPointCloudInfo(dir / "user.las");
  EXPECT_EQ(info.crs, "");
  EXPECT_EQ(info.crs_source, "GeoTIFF keys");

  // A compound WKT (LAS 1.4, WKT bit) with codes on both parts.
  spec.minor = 4;
  spec.format = 6;
  spec.global_encoding = 0x10;
  spec.vlrs = Vlr("LASF_Projection", 2112,
                  "COMPD_CS[\"ETRS89 / UTM 32N + DHHN92\",PROJCS[\"ETRS89 / UTM zone 32N\",GEOGCS[\"ETRS89\","
                  "AUTHORITY[\"EPSG\",\"4258\"]],UNIT[\"metre\",1],AUTHORITY[\"EPSG\",\"25832\"]],"
                  "VERT_CS[\"DHHN92 height\",AUTHORITY[\"EPSG\",\"5783\"]]]");
  WriteBytes(dir / "wkt.las", LasFile(spec, ThreePoints()));
  info = ReadPointCloudInfo(dir / "wkt.las");
  EXPECT_EQ(info.crs, "EPSG:25832+5783");
  EXPECT_EQ(info.crs_source, "WKT");
  EXPECT_EQ(info.crs_unit_m, 1.0);
}

TEST(PointCloudIo, LasVersionsAndExtraBytesDecodeAlike) {
  const fs::path dir = testing::MakeTempDir("point_cloud_versions");
  for (int minor : {2, 3, 4}) {
    for (int format : {0, 1, 2, 3, 6, 7, 8, 10}) {
      if (minor < 4 && format > 5) continue;
      for (int extra : {0, 7}) {
        SCOPED_TRACE(std::to_string(minor) + " " + std::to_string(format) + " " + std::to_string(extra));
        LasSpec spec;
        spec.minor = minor;
        spec.format = format;
        spec.record_length = kFormatBytes[format] + extra;
        spec.scale = Eigen::Vector3d(0.001, 0.002, 0.01);
        spec.offset = Eigen::Vector3d(500000, 5000000, 100);
        WriteBytes(dir / "v.las", LasFile(spec, ThreePoints()));
        PointCloudReport report;
        const PointCloud cloud = LoadPointCloud(dir / "v.las", {}, &report);
        ASSERT_EQ(cloud.NumPoints(), 3);
        EXPECT_EQ(report.version, "1." + std::to_string(minor));
        // Point 1: X = -100, Y = 250, Z = 310 -> (499999.9, 5000000.5, 103.1).
        const Eigen::Vector3d p = cloud.Point(1) + report.offset_m;
        EXPECT_NEAR(p.x(), 499999.9, 1e-6);
        EXPECT_NEAR(p.y(), 5000000.5, 1e-6);
        EXPECT_NEAR(p.z(), 103.1, 1e-6);
        const bool rgb = format == 2 || format == 3 || format == 7 || format == 8 || format == 10;
        ASSERT_EQ(cloud.colors.size(), rgb ? 3u : 0u);
        if (rgb) {
          EXPECT_EQ(cloud.colors[1], Eigen::Vector3f(0, 1, 0));
        }
      }
    }
  }
}

TEST(PointCloudIo, ClipsThinsAndMovesTheFrame) {
  const fs::path dir = testing::MakeTempDir("point_cloud_options");
  // A 10 x 10 grid of points 0.1 m apart at (1000.05 + 0.1 i, 2000.05 + 0.1 j, 5).
  LasSpec spec;
  spec.scale = Eigen::Vector3d::Constant(0.01);
  std::vector<LasPoint> points;
  for (int j = 0; j < 10; ++j) {
    for (int i = 0; i < 10; ++i) points.push_back({100005 + 10 * i, 200005 + 10 * j, 500, 1, 0, 0, 0});
  }
  WriteBytes(dir / "grid.las", LasFile(spec, points));
  PointCloudReadOptions options;
  options.voxel_m = 0.5;  // 2 x 2 voxels of 25 points
  options.offset_m = Eigen::Vector3d(1000, 2000, 0);
  PointCloudReport report;
  PointCloud cloud = LoadPointCloud(dir / "grid.las", options, &report);
  ASSERT_EQ(cloud.NumPoints(), 4);
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(1000, 2000, 0));
  // The voxels in order of their first point; each point the mean of its 25.
  EXPECT_LT((cloud.Point(0) - Eigen::Vector3d(0.25, 0.25, 5)).norm(), 1e-5);
  EXPECT_LT((cloud.Point(1) - Eigen::Vector3d(0.75, 0.25, 5)).norm(), 1e-5);
  EXPECT_LT((cloud.Point(3) - Eigen::Vector3d(0.75, 0.75, 5)).norm(), 1e-5);
  EXPECT_NE(report.BriefReport().find("0.5 m voxels (mean) -> 4 points"), std::string::npos) << report.BriefReport();

  options.voxel_pick = VoxelPick::kFirst;
  cloud = LoadPointCloud(dir / "grid.las", options);
  ASSERT_EQ(cloud.NumPoints(), 4);
  EXPECT_LT((cloud.Point(1) - Eigen::Vector3d(0.55, 0.05, 5)).norm(), 1e-5);

  // Clipping in the file's coordinates: x in [1000.3, 1000.6] holds i = 3, 4, 5 of each row.
  options = {};
  options.extent =
      Eigen::AlignedBox3d(Eigen::Vector3d(1000.3, -INFINITY, -INFINITY), Eigen::Vector3d(1000.6, INFINITY, INFINITY));
  cloud = LoadPointCloud(dir / "grid.las", options, &report);
  EXPECT_EQ(cloud.NumPoints(), 30);
  EXPECT_EQ(report.points_outside_extent, 70);

  // max_points refused before reading, naming the limit; with thinning it applies to the kept.
  options = {};
  options.max_points = 99;
  std::string error = LoadErrorOf([&] { LoadPointCloud(dir / "grid.las", options); });
  EXPECT_NE(error.find("LAS header: 100 points, more than max_points = 99"), std::string::npos) << error;
  options.voxel_m = 0.05;
  error = LoadErrorOf([&] { LoadPointCloud(dir / "grid.las", options); });
  EXPECT_NE(error.find("LAS point 99: more than max_points = 99 points kept"), std::string::npos) << error;
  options.voxel_m = 0.0;
  error = LoadErrorOf([&] { LoadPointCloud(dir / "grid.las", options); });
  EXPECT_NE(error.find("voxel_m = 0: must be a length from 1e-4 m"), std::string::npos) << error;
}

// 10^7 points of LAS 1.4 format 6 (300 MB), thinned on 0.25 m voxels while streaming: the count
// is that of the occupied voxels of the pattern, and memory grows by far less than the file.
TEST(PointCloudIo, ThinsTenMillionPointsInBoundedMemory) {
  const fs::path dir = testing::MakeTempDir("point_cloud_large");
  const fs::path path = dir / "large.las";
  constexpr std::int64_t kPoints = 10'000'000;
  LasSpec spec;
  spec.minor = 4;
  spec.format = 6;
  spec.scale = Eigen::Vector3d::Constant(0.001);
  spec.offset = Eigen::Vector3d(500000, 5000000, 0);
  // Point i: ix = i % 1000, iy = i / 1000 % 1000, iz = i / 10^6 at
  // (0.01 ix + 0.005, 0.01 iy + 0.005, 0.1 iz + 0.03) + offset: no point on a voxel face.
  const auto point = [](std::int64_t i) {
    const int ix = static_cast<int>(i % 1000), iy = static_cast<int>(i / 1000 % 1000),
              iz = static_cast<int>(i / 1000000);
    return LasPoint{10 * ix + 5, 10 * iy + 5, 100 * iz + 30, 1, 0, 0, 0};
  };
  const auto start = std::chrono::steady_clock::now();
  {
    std::ofstream out(path, std::ios::binary);
    out << LasHeader(spec, kPoints, Eigen::Vector3d(500000.005, 5000000.005, 0.03),
                     Eigen::Vector3d(500009.995, 5000009.995, 0.93));
    std::string chunk;
    for (std::int64_t i = 0; i < kPoints; ++i) {
      AppendLasRecord(spec, point(i), &chunk);
      if (chunk.size() >= (4u << 20) || i + 1 == kPoints) {
        out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        chunk.clear();
      }
    }
  }
  ASSERT_EQ(fs::file_size(path), 375u + 30u * kPoints);
  const double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  PointCloudReadOptions options;
  options.voxel_m = 0.25;
  PointCloudReport report;
  const bool reset = ResetPeakRss();
  const long rss_before_kib = PeakRssKiB();
  const auto read_start = std::chrono::steady_clock::now();
  const PointCloud cloud = LoadPointCloud(path, options, &report);
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  const long growth_kib = PeakRssKiB() - rss_before_kib;
  // The same file without thinning, to show what the measure sees: 10^7 float positions (114 MiB).
  ResetPeakRss();
  const long rss_before_raw_kib = PeakRssKiB();
  const std::int64_t raw_points = LoadPointCloud(path).NumPoints();
  const long raw_growth_kib = PeakRssKiB() - rss_before_raw_kib;
  fs::remove_all(dir);
  EXPECT_EQ(raw_points, kPoints);
  EXPECT_GT(raw_growth_kib, 100 * 1024);

  // Voxels per axis: x and y 10 m / 0.25 m = 40 (500000 and 5000000 are multiples of 0.25);
  // z: the layers 0.03 .. 0.93 fall in floor(z / 0.25) = 0 (3 layers), 1 (2), 2 (3), 3 (2).
  EXPECT_EQ(cloud.NumPoints(), 40 * 40 * 4);
  EXPECT_EQ(report.points_read, kPoints);
  EXPECT_EQ(report.points_kept, 6400);
  // The frame: the header's centre rounded, z = 0; the first voxel's mean is closed form.
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(500005, 5000005, 0));
  const Eigen::Vector3d first = cloud.Point(0) + report.offset_m;
  EXPECT_NEAR(first.x(), 500000.125, 1e-5);
  EXPECT_NEAR(first.y(), 5000000.125, 1e-5);
  EXPECT_NEAR(first.z(), 0.13, 1e-5);
  // The last voxel to be met: (39, 39, 3), mean z of the layers 0.83 and 0.93.
  const Eigen::Vector3d last = cloud.Point(cloud.NumPoints() - 1) + report.offset_m;
  EXPECT_NEAR(last.x(), 500009.875, 1e-5);
  EXPECT_NEAR(last.y(), 5000009.875, 1e-5);
  EXPECT_NEAR(last.z(), 0.88, 1e-5);
  // 300 MB of records; the reader holds a 2 MB chunk (65536 x 30 bytes) and 6400 voxels.
  std::cout << "10^7 points: written in " << write_s << " s, read and thinned in " << read_s << " s; peak RSS grew by "
            << growth_kib << " KiB while reading (file: " << 30 * kPoints / 1024 << " KiB; peak "
            << (reset ? "reset before reading" : "not resettable: growth over the writer's")
            << "); unthinned, the same read grew it by " << raw_growth_kib << " KiB\n";
  EXPECT_LT(growth_kib, 30 * 1024);
}

// ---- PLY ----

TEST(PointCloudIo, PlyPointsRoundTripExactly) {
  const fs::path dir = testing::MakeTempDir("point_cloud_ply");
  const std::vector<PlyVertex> vertices = SomeVertices();
  for (PlyEncoding encoding : {PlyEncoding::kAscii, PlyEncoding::kLittle, PlyEncoding::kBig}) {
    for (bool normals : {false, true}) {
      for (bool colors : {false, true}) {
        SCOPED_TRACE(std::to_string(static_cast<int>(encoding)) + " " + std::to_string(normals) +
                     std::to_string(colors));
        WriteBytes(dir / "p.ply", PlyFile(encoding, vertices, normals, colors));
        EXPECT_TRUE(IsPointCloudFile(dir / "p.ply"));
        PointCloudReport report;
        const PointCloud cloud = LoadPointCloud(dir / "p.ply", {}, &report);
        ASSERT_EQ(cloud.NumPoints(), static_cast<int>(vertices.size()));
        EXPECT_EQ(report.offset_m, Eigen::Vector3d::Zero());
        ASSERT_EQ(cloud.HasNormals(), normals);
        ASSERT_EQ(cloud.colors.size(), colors ? vertices.size() : 0u);
        for (std::size_t i = 0; i < vertices.size(); ++i) {
          const PlyVertex& v = vertices[i];
          EXPECT_EQ(cloud.Point(static_cast<int>(i)), Eigen::Vector3d(v.x, v.y, v.z)) << i;
          if (normals) {
            EXPECT_LT((cloud.normals[i] - Eigen::Vector3f(v.nx, v.ny, v.nz)).norm(), 1e-6f);
          }
          if (colors) {
            EXPECT_EQ(cloud.colors[i], Eigen::Vector3f(v.r / 255.0f, v.g / 255.0f, v.b / 255.0f));
          }
        }
      }
    }
  }
}

TEST(PointCloudIo, PlyWithFacesIsAMeshButItsVerticesRead) {
  const fs::path dir = testing::MakeTempDir("point_cloud_ply_faces");
  WriteBytes(dir / "m.ply", PlyFile(PlyEncoding::kLittle, SomeVertices(), false, false, 2));
  EXPECT_FALSE(IsPointCloudFile(dir / "m.ply"));
  PointCloudReport report;
  const PointCloud cloud = LoadPointCloud(dir / "m.ply", {}, &report);
  EXPECT_EQ(cloud.NumPoints(), 50);
  EXPECT_EQ(report.ply_faces, 2);
  EXPECT_NE(report.BriefReport().find("the PLY has 2 faces: a mesh"), std::string::npos) << report.BriefReport();
  // An element before the vertices (with a list) is read past.
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement camera 2\nproperty list uchar float k\n"
      "element vertex 1\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
  for (int n : {2, 1}) {
    ply.push_back(static_cast<char>(n));
    for (int k = 0; k < n; ++k) Put<float>(&ply, 9.0f);
  }
  for (double d : {500000.25, 5000000.5, 12.125}) Put(&ply, d);
  WriteBytes(dir / "c.ply", ply);
  const PointCloud one = LoadPointCloud(dir / "c.ply");
  ASSERT_EQ(one.NumPoints(), 1);
  EXPECT_EQ(one.Point(0), Eigen::Vector3d(500000.25, 5000000.5, 12.125));
}

// ---- pnts ----

TEST(PointCloudIo, ReadsTheCesiumPntsTile) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "cesium_3dtiles_request_volume";
  const std::string bytes = ReadBytes(dir / "points.pnts");
  const PntsTile tile = ParsePnts(bytes, "points.pnts");
  // Its feature table: {"POSITION":{"byteOffset":0},"RGB":{"byteOffset":1500000},"POINTS_LENGTH":125000}.
  ASSERT_EQ(tile.positions.size(), 125000u);
  EXPECT_EQ(tile.colors.size(), 125000u);
  EXPECT_EQ(tile.color_semantic, "RGB");
  EXPECT_TRUE(tile.normals.empty());
  EXPECT_FALSE(tile.rtc_center);
  // Every point inside the tile's boundingVolume (a sphere of radius 1.25 m about the origin)
  // and, through the tile's transform from tileset.json, on the Earth's surface.
  const nlohmann::json tileset = nlohmann::json::parse(ReadBytes(dir / "tileset.json"));
  const nlohmann::json& child = tileset["root"]["children"][2];
  ASSERT_EQ(child["content"]["uri"], "points.pnts");
  Eigen::Matrix4d transform;
  for (int i = 0; i < 16; ++i) transform.data()[i] = child["transform"][i].get<double>();
  double max_radius = 0, min_norm = INFINITY, max_norm = 0;
  for (const Eigen::Vector3d& p : tile.positions) {
    max_radius = std::max(max_radius, p.norm());
    const double norm = (transform * p.homogeneous()).head<3>().norm();
    min_norm = std::min(min_norm, norm);
    max_norm = std::max(max_norm, norm);
  }
  EXPECT_LE(max_radius, 1.25 + 1e-6);
  EXPECT_GT(min_norm, 6.36e6);
  EXPECT_LT(max_norm, 6.38e6);

  EXPECT_TRUE(IsPointCloudFile(dir / "points.pnts"));
  PointCloudReport report;
  const PointCloud cloud = LoadPointCloud(dir / "points.pnts", {}, &report);
  EXPECT_EQ(cloud.NumPoints(), 125000);
  EXPECT_LT((cloud.Point(7) - tile.positions[7]).norm(), 1e-6);
  EXPECT_EQ(ReadPointCloudInfo(dir / "points.pnts").point_count, 125000);
}

TEST(PointCloudIo, PntsQuantizedOctNormalsRgb565AndRtc) {
  // Two points: q = (0, 0, 0) and (65535, 32768, 65535) in a 10 m cube at (100, 200, 300),
  // relative to RTC_CENTER (1000, 0, 0); normals +z and -x oct-encoded; colours RGB565.
  std::string binary;
  for (int v : {0, 0, 0, 65535, 32768, 65535}) Put<std::uint16_t>(&binary, static_cast<std::uint16_t>(v));
  binary += std::string("\x80\x80\x00\x80", 4);  // (0.5, 0.5) -> +z; (0, 0.5) -> -x
  binary += std::string(2, '\0');
  Put<std::uint16_t>(&binary, 0xF800);  // red
  Put<std::uint16_t>(&binary, 0x07E0);  // green
  const nlohmann::json table = {{"POINTS_LENGTH", 2},
                                {"RTC_CENTER", {1000, 0, 0}},
                                {"QUANTIZED_VOLUME_OFFSET", {100, 200, 300}},
                                {"QUANTIZED_VOLUME_SCALE", {10, 10, 10}},
                                {"POSITION_QUANTIZED", {{"byteOffset", 0}}},
                                {"NORMAL_OCT16P", {{"byteOffset", 12}}},
                                {"RGB565", {{"byteOffset", 18}}}};
  const PntsTile tile = ParsePnts(Pnts(table, binary), "q.pnts");
  ASSERT_EQ(tile.positions.size(), 2u);
  EXPECT_TRUE(tile.quantized);
  EXPECT_EQ(tile.positions[0], Eigen::Vector3d(1100, 200, 300));
  EXPECT_LT((tile.positions[1] - Eigen::Vector3d(1110, 200 + 10 * 32768 / 65535.0, 310)).norm(), 1e-9);
  // 128 / 255 is a hair above the centre: the decoded normals are within 1 degree.
  EXPECT_GT(tile.normals[0].dot(Eigen::Vector3f(0, 0, 1)), 0.9998f);
  EXPECT_GT(tile.normals[1].dot(Eigen::Vector3f(-1, 0, 0)), 0.9998f);
  EXPECT_EQ(tile.colors[0], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(tile.colors[1], Eigen::Vector3f(0, 1, 0));
}

// ---- Errors ----

TEST(PointCloudIo, RefusesBrokenLasFiles) {
  const fs::path dir = testing::MakeTempDir("point_cloud_errors");
  const auto error_of = [&](const std::string& bytes, const std::string& name = "e.las") {
    WriteBytes(dir / name, bytes);
    return LoadErrorOf([&] { LoadPointCloud(dir / name); });
  };
  const std::string good = LasFile(LasSpec{}, ThreePoints());
  EXPECT_NE(error_of("LASX" + good.substr(4)).find("not a point cloud"), std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 100)).find("e.las: LAS header: a file of 100 bytes, shorter than the 227-byte"),
            std::string::npos);
  LasSpec v14;
  v14.minor = 4;
  EXPECT_NE(error_of(LasFile(v14, {}).substr(0, 300)).find("shorter than the 375-byte header of LAS 1.4"),
            std::string::npos);
  std::string bad = good;
  PutAt<std::uint16_t>(&bad, 94, 200);
  EXPECT_NE(error_of(bad).find("header size 200 (byte 94) is less than the 227 bytes"), std::string::npos);
  bad = good;
  PutAt<std::uint32_t>(&bad, 96, 100000);
  EXPECT_NE(error_of(bad).find("offset to point data 100000 (byte 96) is outside [header size 227, file size 287]"),
            std::string::npos);
  bad = good;
  PutAt<std::uint32_t>(&bad, 107, 25000);
  EXPECT_NE(error_of(bad).find("LAS header says 25000 points of 20 bytes = 500000 bytes from offset 227; the file "
                               "has 287 bytes"),
            std::string::npos)
      << error_of(bad);
  bad = good;
  bad[104] = 11;
  EXPECT_NE(error_of(bad).find("unknown point data record format 11 (byte 104)"), std::string::npos);
  bad = good;
  PutAt<std::uint16_t>(&bad, 105, 19);
  EXPECT_NE(error_of(bad).find("point data record length 19 (byte 105) is less than the 20 bytes of point format 0"),
            std::string::npos);
  bad = good;
  PutAt<double>(&bad, 139, 0.0);
  EXPECT_NE(error_of(bad).find("y scale factor 0 (byte 139): must be finite and non-zero"), std::string::npos);
  bad = good;
  PutAt<double>(&bad, 147, NAN);
  EXPECT_NE(error_of(bad).find("z scale factor nan (byte 147)"), std::string::npos) << error_of(bad);
  // A VLR longer than the room before the points.
  LasSpec spec;
  spec.vlrs = Vlr("LASF_Projection", 34735, GeoKeys({{3072, 32632}}));
  spec.vlr_count = 1;
  bad = LasFile(spec, ThreePoints());
  PutAt<std::uint16_t>(&bad, 227 + 20, 500);
  EXPECT_NE(error_of(bad).find("LAS VLR 0 at byte 227: its 500 bytes of data run past the offset to point data 297"),
            std::string::npos)
      << error_of(bad);
  // LAZ: the compression bit of the point format, or the name.
  bad = good;
  bad[104] = static_cast<char>(0x80 | 3);
  const std::string laz = error_of(bad);
  EXPECT_NE(laz.find("a compressed LAZ file: not read, as Debian packages no LASzip"), std::string::npos) << laz;
  EXPECT_NE(laz.find("pdal translate e.las out.las"), std::string::npos) << laz;
  EXPECT_NE(error_of(good, "e.laz").find("LAZ"), std::string::npos);
  EXPECT_TRUE(ReadPointCloudInfo(dir / "e.laz").compressed);
}

TEST(PointCloudIo, RefusesBrokenPlyAndPnts) {
  const fs::path dir = testing::MakeTempDir("point_cloud_errors2");
  std::vector<PlyVertex> vertices = SomeVertices();
  vertices[1].y = NAN;
  WriteBytes(dir / "nan.ply", PlyFile(PlyEncoding::kAscii, vertices, false, false));
  std::string error = LoadErrorOf([&] { LoadPointCloud(dir / "nan.ply"); });
  EXPECT_NE(error.find("nan.ply: PLY vertex 1 (line 10): x, y, z are not finite"), std::string::npos) << error;
  vertices[1].y = INFINITY;
  WriteBytes(dir / "inf.ply", PlyFile(PlyEncoding::kLittle, vertices, false, false));
  error = LoadErrorOf([&] { LoadPointCloud(dir / "inf.ply"); });
  EXPECT_NE(error.find("inf.ply: PLY vertex 1: x, y, z are not finite"), std::string::npos) << error;
  // A header claiming more vertices than the file holds: refused before reading.
  std::string ply = PlyFile(PlyEncoding::kLittle, SomeVertices(), false, false);
  ply.replace(ply.find("vertex 50"), 9, "vertex 5000000000");
  WriteBytes(dir / "many.ply", ply);
  error = LoadErrorOf([&] { LoadPointCloud(dir / "many.ply"); });
  EXPECT_NE(error.find("PLY header: element vertex 5000000000 of 12 bytes each"), std::string::npos) << error;

  // pnts: a byteOffset beyond the binary body; a truncated file; no positions.
  std::string binary(24, '\0');
  error = LoadErrorOf([&] {
    ParsePnts(Pnts({{"POINTS_LENGTH", 2}, {"POSITION", {{"byteOffset", 16}}}}, binary), "b.pnts");
  });
  EXPECT_NE(error.find("b.pnts: pnts: feature table POSITION.byteOffset = 16: 2 points x 12 bytes = 24 bytes there run "
                       "past the 24-byte feature table binary"),
            std::string::npos)
      << error;
  const std::string tile = Pnts({{"POINTS_LENGTH", 2}, {"POSITION", {{"byteOffset", 0}}}}, binary);
  error = LoadErrorOf([&] { ParsePnts(tile.substr(0, tile.size() - 1), "t.pnts"); });
  EXPECT_NE(error.find("t.pnts: pnts: header byteLength"), std::string::npos) << error;
  error = LoadErrorOf([&] { ParsePnts(tile.substr(0, 20), "t.pnts"); });
  EXPECT_NE(error.find("shorter than the 28-byte header"), std::string::npos) << error;
  error = LoadErrorOf([&] { ParsePnts("pntz" + tile.substr(4), "t.pnts"); });
  EXPECT_NE(error.find("does not start with \"pnts\""), std::string::npos) << error;
  error = LoadErrorOf([&] { ParsePnts(Pnts({{"POINTS_LENGTH", 2}}, binary), "t.pnts"); });
  EXPECT_NE(error.find("neither POSITION nor POSITION_QUANTIZED"), std::string::npos) << error;
  EXPECT_EQ(ParsePnts(tile, "t.pnts").positions.size(), 2u);
}

}  // namespace
}  // namespace nook
