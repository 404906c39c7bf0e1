#include "core/osgb.h"

#include <gtest/gtest.h>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Image>
#include <osg/MatrixTransform>
#include <osg/PagedLOD>
#include <osg/Texture2D>
#include <osgDB/ReadFile>
#include <osgDB/WriteFile>
#include <proj.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/mesh_io.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

// ---- writing OSGB with OpenSceneGraph ----

void WriteOsgb(const osg::Node& node, const fs::path& path, const std::string& options = "") {
  osg::ref_ptr<osgDB::Options> write_options = new osgDB::Options(options);
  ASSERT_TRUE(osgDB::writeNodeFile(node, path.string(), write_options.get())) << path;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

std::string Metadata(const std::string& srs, const std::string& origin) {
  return "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<ModelMetadata version=\"1\">\n"
         "\t<!--Spatial Reference System-->\n\t<SRS>" + srs + "</SRS>\n"
         "\t<!--Origin in Spatial Reference System-->\n\t<SRSOrigin>" + origin + "</SRSOrigin>\n"
         "\t<Texture>\n\t\t<ColorSource>Visible</ColorSource>\n\t</Texture>\n</ModelMetadata>\n";
}

// One triangle (or `count` side by side, 1 m apart), in a Geode.
osg::ref_ptr<osg::Geode> Triangles(int count = 1, float nan_at = -1) {
  osg::ref_ptr<osg::Geometry> geometry = new osg::Geometry;
  osg::ref_ptr<osg::Vec3Array> vertices = new osg::Vec3Array;
  for (int i = 0; i < count; ++i) {
    vertices->push_back(osg::Vec3(i, 0, 0));
    vertices->push_back(osg::Vec3(i + 1, 0, 0));
    vertices->push_back(osg::Vec3(i, 1, 0));
  }
  if (nan_at >= 0) (*vertices)[static_cast<size_t>(nan_at)].y() = std::numeric_limits<float>::quiet_NaN();
  geometry->setVertexArray(vertices);
  geometry->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, 3 * count));
  osg::ref_ptr<osg::Geode> geode = new osg::Geode;
  geode->addDrawable(geometry);
  return geode;
}

// A PagedLOD with `coarse` inline for [0, 100] px and the file `child` for [100, 1e30] px.
osg::ref_ptr<osg::PagedLOD> PagedLod(osg::Node* coarse, const std::string& child, double radius = 1) {
  osg::ref_ptr<osg::PagedLOD> lod = new osg::PagedLOD;
  lod->setRangeMode(osg::LOD::PIXEL_SIZE_ON_SCREEN);
  lod->setCenterMode(osg::LOD::USER_DEFINED_CENTER);
  lod->setCenter(osg::Vec3(0.5f, 0.5f, 0));
  lod->setRadius(static_cast<float>(radius));
  lod->addChild(coarse, 0, 100);
  lod->setFileName(1, child);
  lod->setRange(1, 100, 1e30f);
  return lod;
}

// A tile set folder: metadata.xml and Data/<tile>/... (files written by the caller).
fs::path TileSetFolder(const std::string& name, const std::string& srs, const std::string& origin) {
  const fs::path dir = testing::MakeTempDir(name);
  WriteText(dir / "metadata.xml", Metadata(srs, origin));
  fs::create_directories(dir / "Data");
  return dir;
}

// ---- a Terra-layout tile set made from a real model ----

struct SourceModel {
  Mesh mesh;                // the OBJ as LoadMesh reads it
  Eigen::Vector3d offset;   // OBJ -> EPSG:7415 (offset.json)
  fs::path folder;
};

SourceModel LoadRotterdam() {
  const fs::path dir = testing::SharedDataDir() / "rotterdam_textured/specs_twobuildings/two-buildings-textures";
  MeshLoadOptions options;
  options.orient_outward = false;
  SourceModel source{LoadMesh(dir / "twobuildings_t.obj", options), Eigen::Vector3d::Zero(), dir};
  const nlohmann::json offset = nlohmann::json::parse(std::ifstream(dir / "twobuildings_t.offset.json"));
  source.offset = Eigen::Vector3d(offset["offset_xyz"][0], offset["offset_xyz"][1], offset["offset_xyz"][2]);
  return source;
}

struct BuiltSet {
  fs::path metadata;
  std::vector<std::string> tiles;
  std::vector<int> fine_order;       // source triangles in the order LoadOsgb meets them
  std::vector<int> coarse_order;
  std::vector<double> radii_m;       // of each tile's PagedLOD
  std::set<std::string> textures;    // source images used
  std::set<std::string> coarse_textures;
};

// The local coordinates written for a source vertex.
using LocalOf = std::function<Eigen::Vector3d(const Eigen::Vector3d& source_vertex)>;

// One geometry of `triangles` (source indices), its vertices local less `centre`, drawn in one of
// four ways by `mode`: indexed TRIANGLES, DrawArrays TRIANGLES, indexed TRIANGLE_STRIPs,
// DrawArrayLengths TRIANGLE_FANs.
osg::ref_ptr<osg::Geometry> SourceGeometry(const Mesh& mesh, const std::vector<int>& triangles, const LocalOf& local_of,
                                           const Eigen::Vector3d& centre, int mode, osg::Image* image) {
  osg::ref_ptr<osg::Geometry> geometry = new osg::Geometry;
  osg::ref_ptr<osg::Vec3Array> vertices = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec2Array> uvs = new osg::Vec2Array;
  std::map<int, unsigned> index_of;
  auto add = [&](int v) {
    const Eigen::Vector3d p = local_of(mesh.Vertex(v)) - centre;
    vertices->push_back(osg::Vec3(float(p.x()), float(p.y()), float(p.z())));
    const Eigen::Vector2f uv = mesh.uvs.empty() ? Eigen::Vector2f::Zero() : mesh.uvs[v];
    uvs->push_back(osg::Vec2(uv.x(), uv.y()));
    return unsigned(vertices->size() - 1);
  };
  auto indexed = [&](int v) {
    auto [it, inserted] = index_of.emplace(v, 0);
    if (inserted) it->second = add(v);
    return it->second;
  };
  if (mode == 0) {
    osg::ref_ptr<osg::DrawElementsUInt> elements = new osg::DrawElementsUInt(GL_TRIANGLES);
    for (int t : triangles) for (int k = 0; k < 3; ++k) elements->push_back(indexed(mesh.triangles[t][k]));
    geometry->addPrimitiveSet(elements);
  } else if (mode == 1) {
    for (int t : triangles) for (int k = 0; k < 3; ++k) add(mesh.triangles[t][k]);
    geometry->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, int(vertices->size())));
  } else if (mode == 2) {
    for (int t : triangles) {
      osg::ref_ptr<osg::DrawElementsUShort> strip = new osg::DrawElementsUShort(GL_TRIANGLE_STRIP);
      for (int k = 0; k < 3; ++k) strip->push_back(static_cast<unsigned short>(indexed(mesh.triangles[t][k])));
      geometry->addPrimitiveSet(strip);
    }
  } else {
    osg::ref_ptr<osg::DrawArrayLengths> fans = new osg::DrawArrayLengths(GL_TRIANGLE_FAN, 0);
    for (int t : triangles) {
      for (int k = 0; k < 3; ++k) add(mesh.triangles[t][k]);
      fans->push_back(3);
    }
    geometry->addPrimitiveSet(fans);
  }
  geometry->setVertexArray(vertices);
  geometry->setTexCoordArray(0, uvs, osg::Array::BIND_PER_VERTEX);
  if (image) geometry->getOrCreateStateSet()->setTextureAttributeAndModes(0, new osg::Texture2D(image));
  return geometry;
}

// Splits the source's triangles into two tiles by x (at the middle of its bounds); each tile's top
// file holds a coarse level (every third triangle of the tile, images inline as pixels) and names
// the fine level (all of them, under a MatrixTransform, images inline as JPEG files), as Terra
// writes them. Images are embedded from copies removed afterwards, so only the OSGB holds them.
BuiltSet BuildTerraSet(const SourceModel& source, const fs::path& dir, const LocalOf& local_of) {
  const Mesh& mesh = source.mesh;
  BuiltSet set;
  set.metadata = dir / "metadata.xml";
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  const double split_x = (lo.x() + hi.x()) / 2;
  set.tiles = {"Tile_+000_+000", "Tile_+001_+000"};
  std::vector<std::vector<int>> tile_triangles(2);
  for (int t = 0; t < mesh.NumTriangles(); ++t) tile_triangles[mesh.TriangleCentroid(t).x() < split_x ? 0 : 1].push_back(t);

  // Images: read with OSG from copies that are gone when the set is read.
  const fs::path copies = dir / "image_copies";
  fs::create_directories(copies);
  std::map<int, osg::ref_ptr<osg::Image>> images;
  for (size_t m = 0; m < mesh.materials.size(); ++m) {
    if (!mesh.materials[m].diffuse_texture_found) continue;
    const fs::path copy = copies / fs::path(mesh.materials[m].diffuse_texture).filename();
    fs::copy_file(mesh.materials[m].diffuse_texture, copy, fs::copy_options::overwrite_existing);
    images[int(m)] = osgDB::readImageFile(copy.string());
    EXPECT_TRUE(images[int(m)]) << copy;
  }

  for (int tile = 0; tile < 2; ++tile) {
    const std::string name = set.tiles[tile];
    fs::create_directories(dir / "Data" / name);
    Eigen::Vector3d tile_lo = Eigen::Vector3d::Constant(INFINITY), tile_hi = -tile_lo;
    for (int t : tile_triangles[tile]) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = local_of(mesh.Vertex(mesh.triangles[t][k]));
        tile_lo = tile_lo.cwiseMin(p);
        tile_hi = tile_hi.cwiseMax(p);
      }
    }
    const Eigen::Vector3d centre = (tile_lo + tile_hi) / 2;
    const double radius = (tile_hi - tile_lo).norm() / 2;
    set.radii_m.push_back(radius);

    // Per material (ascending), in source order: the order LoadOsgb reads them back.
    std::map<int, std::vector<int>> fine, coarse;
    for (size_t i = 0; i < tile_triangles[tile].size(); ++i) {
      const int t = tile_triangles[tile][i];
      fine[mesh.triangle_material[t]].push_back(t);
      if (i % 3 == 0) coarse[mesh.triangle_material[t]].push_back(t);
    }
    osg::ref_ptr<osg::Geode> fine_geode = new osg::Geode, coarse_geode = new osg::Geode;
    for (const auto& [m, triangles] : fine) {
      osg::Image* image = images.count(m) ? images[m].get() : nullptr;
      if (image) set.textures.insert(mesh.materials[m].diffuse_texture);
      fine_geode->addDrawable(SourceGeometry(mesh, triangles, local_of, centre, m % 4, image));
      set.fine_order.insert(set.fine_order.end(), triangles.begin(), triangles.end());
    }
    for (const auto& [m, triangles] : coarse) {
      osg::Image* image = images.count(m) ? images[m].get() : nullptr;
      if (image) set.coarse_textures.insert(mesh.materials[m].diffuse_texture);
      coarse_geode->addDrawable(SourceGeometry(mesh, triangles, local_of, Eigen::Vector3d::Zero(), 0, image));
      set.coarse_order.insert(set.coarse_order.end(), triangles.begin(), triangles.end());
    }
    osg::ref_ptr<osg::MatrixTransform> placed = new osg::MatrixTransform(osg::Matrixd::translate(centre.x(), centre.y(), centre.z()));
    placed->addChild(fine_geode);
    const std::string child = name + "_L17_0.osgb";
    WriteOsgb(*placed, dir / "Data" / name / child, "WriteImageHint=IncludeFile");
    osg::ref_ptr<osg::PagedLOD> lod = PagedLod(coarse_geode, child, radius);
    lod->setCenter(osg::Vec3(float(centre.x()), float(centre.y()), float(centre.z())));
    WriteOsgb(*lod, dir / "Data" / name / (name + ".osgb"), "WriteImageHint=IncludeData");
  }
  fs::remove_all(copies);
  return set;
}

double Area(const Mesh& mesh) {
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) area += mesh.TriangleArea(t);
  return area;
}

// The largest distance between the corners of `read` (triangle k, at origin + offset) and those of
// source triangle order[k] mapped by `truth`.
double MaxCornerError(const Mesh& read, const Eigen::Vector3d& offset, const Mesh& source, const std::vector<int>& order,
                      const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& truth) {
  double worst = 0;
  for (int k = 0; k < read.NumTriangles(); ++k) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d got = read.Vertex(read.triangles[k][c]) + offset;
      const Eigen::Vector3d want = truth(source.Vertex(source.triangles[order[k]][c]));
      worst = std::max(worst, (got - want).norm());
    }
  }
  return worst;
}

TEST(Osgb, ReadsATerraTileSetOfARealModelAtItsFinestLevel) {
  NOOK_REQUIRE_SHARED_DATA();
  const SourceModel source = LoadRotterdam();
  const Eigen::Vector3d srs_origin(92526.25, 436628.5, 3.0);
  const fs::path dir = TileSetFolder("osgb_terra", "EPSG:7415", "92526.25,436628.5,3");
  const BuiltSet set = BuildTerraSet(source, dir, [&](const Eigen::Vector3d& v) { return v + source.offset - srs_origin; });
  fs::remove_all(OsgbTextureFolder(set.metadata));

  EXPECT_TRUE(IsOsgbTileSet(set.metadata));
  MeshLoadOptions options;
  options.orient_outward = false;  // compare corners in the order written
  OsgbReport report;
  const Mesh mesh = LoadOsgb(set.metadata, options, &report);

  // Every triangle once, where the source has it (EPSG:7415 = SRSOrigin + local).
  ASSERT_EQ(mesh.NumTriangles(), source.mesh.NumTriangles());
  EXPECT_EQ(mesh.NumTriangles(), 130);
  EXPECT_NEAR(Area(mesh), Area(source.mesh), 1e-3 * Area(source.mesh));
  EXPECT_LT(MaxCornerError(mesh, report.offset_m, source.mesh, set.fine_order,
                           [&](const Eigen::Vector3d& v) { return v + source.offset; }),
            1e-3);
  // The proxy frame: EPSG:7415 less SRSOrigin with x, y rounded to whole metres.
  EXPECT_EQ(report.crs, "EPSG:7415");
  EXPECT_FALSE(report.converted);
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(92526, 436629, 0));
  EXPECT_EQ(mesh.groups, set.tiles);
  Eigen::Vector3d lo, hi;
  MeshBounds(source.mesh, &lo, &hi);
  for (int k = 0; k < mesh.NumTriangles(); ++k) {
    const int source_tile = source.mesh.TriangleCentroid(set.fine_order[k]).x() < (lo.x() + hi.x()) / 2 ? 0 : 1;
    ASSERT_EQ(mesh.triangle_group[k], source_tile) << k;
  }
  // Texture coordinates as written, each image once in the cache folder, its pixels the source
  // JPEG's (both decoded by OSG: the same rows up).
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  for (int k = 0; k < mesh.NumTriangles(); ++k) {
    for (int c = 0; c < 3; ++c) {
      ASSERT_LT((mesh.uvs[mesh.triangles[k][c]] - source.mesh.uvs[source.mesh.triangles[set.fine_order[k]][c]]).norm(), 1e-6);
    }
  }
  EXPECT_GE(set.textures.size(), 5u);
  EXPECT_EQ(report.textures, int(set.textures.size()));
  EXPECT_EQ(report.textures_written, int(set.textures.size()));
  EXPECT_EQ(report.texture_folder, OsgbTextureFolder(set.metadata).string());
  int textured = 0;
  for (int k = 0; k < mesh.NumTriangles(); ++k) {
    const Material& material = mesh.materials[mesh.triangle_material[k]];
    const Material& original = source.mesh.materials[source.mesh.triangle_material[set.fine_order[k]]];
    ASSERT_EQ(material.diffuse_texture_found, original.diffuse_texture_found) << k;
    if (!material.diffuse_texture_found) continue;
    ++textured;
    ASSERT_TRUE(fs::is_regular_file(material.diffuse_texture)) << material.diffuse_texture;
    EXPECT_EQ(fs::path(material.diffuse_texture).parent_path(), OsgbTextureFolder(set.metadata));
    osg::ref_ptr<osg::Image> written = osgDB::readImageFile(material.diffuse_texture);
    osg::ref_ptr<osg::Image> jpeg = osgDB::readImageFile(original.diffuse_texture);
    ASSERT_TRUE(written && jpeg);
    ASSERT_EQ(written->s(), jpeg->s());
    ASSERT_EQ(written->t(), jpeg->t());
    ASSERT_EQ(written->getTotalSizeInBytes(), jpeg->getTotalSizeInBytes());
    EXPECT_EQ(std::memcmp(written->data(), jpeg->data(), jpeg->getTotalSizeInBytes()), 0) << material.diffuse_texture;
  }
  EXPECT_GT(textured, 50);
  EXPECT_EQ(report.tiles, 2);
  EXPECT_EQ(report.files_read, 4);
  EXPECT_EQ(report.levels, 2);
  EXPECT_EQ(report.triangles, 130);
  EXPECT_EQ(report.BriefReport(), "OSGB EPSG:7415 (origin 92526.25 436628.5 3), offset 92526 436629 0: 2 tiles, 4 files, 2 levels, " +
                                      std::to_string(report.textures) + " textures (" + std::to_string(report.textures) +
                                      " written to " + report.texture_folder + ") -> 130 triangles");

  // Read again: the textures are in the folder already; the default orientation changes nothing
  // of the counts.
  OsgbReport again;
  const Mesh reread = LoadOsgb(set.metadata, {}, &again);
  EXPECT_EQ(reread.NumTriangles(), 130);
  EXPECT_EQ(again.textures, report.textures);
  EXPECT_EQ(again.textures_written, 0);
}

TEST(Osgb, LodErrorPicksTheCoarseLevelByPixelSizeAndRadius) {
  NOOK_REQUIRE_SHARED_DATA();
  const SourceModel source = LoadRotterdam();
  const Eigen::Vector3d srs_origin(92526, 436628, 0);
  const fs::path dir = TileSetFolder("osgb_lod", "EPSG:7415", "92526,436628,0");
  const BuiltSet set = BuildTerraSet(source, dir, [&](const Eigen::Vector3d& v) { return v + source.offset - srs_origin; });
  // Each coarse level is replaced at 100 px: its error is 2 r / 100 (osgb.h).
  const double largest_error = 2 * std::max(set.radii_m[0], set.radii_m[1]) / 100;
  const double smallest_error = 2 * std::min(set.radii_m[0], set.radii_m[1]) / 100;
  EXPECT_GT(smallest_error, 0.1);

  MeshLoadOptions options;
  options.orient_outward = false;
  options.lod_error_m = largest_error * 1.01;
  OsgbReport report;
  const Mesh coarse = LoadOsgb(set.metadata, options, &report);
  EXPECT_EQ(coarse.NumTriangles(), int(set.coarse_order.size()));
  EXPECT_EQ(coarse.NumTriangles(), 44);  // ceil(n / 3) of each tile
  EXPECT_EQ(report.files_read, 2);  // the fine files are not opened
  EXPECT_EQ(report.levels, 1);
  EXPECT_EQ(report.lods_stopped, 2);
  EXPECT_LT(MaxCornerError(coarse, report.offset_m, source.mesh, set.coarse_order,
                           [&](const Eigen::Vector3d& v) { return v + source.offset; }),
            1e-3);
  // Inline pixel data: written under the same names as the fine level's JPEGs decoded.
  EXPECT_EQ(report.textures, int(set.coarse_textures.size()));
  for (const Material& material : coarse.materials) {
    if (material.diffuse_texture_found) EXPECT_TRUE(fs::is_regular_file(material.diffuse_texture));
  }

  options.lod_error_m = smallest_error * 0.99;
  const Mesh fine = LoadOsgb(set.metadata, options, &report);
  EXPECT_EQ(fine.NumTriangles(), 130);
  EXPECT_EQ(report.files_read, 4);
  EXPECT_EQ(report.lods_stopped, 0);
}

// ENU east/north/up -> WGS84 UTM zone 31N, straight through PROJ's own pipeline.
Eigen::Vector3d UtmOfEnu(double latitude_deg, double longitude_deg, const Eigen::Vector3d& enu) {
  PJ_CONTEXT* context = proj_context_create();
  std::ostringstream definition;
  definition.precision(12);
  definition << "+proj=pipeline +step +inv +proj=topocentric +ellps=WGS84 +lat_0=" << latitude_deg << " +lon_0="
             << longitude_deg << " +h_0=0 +step +inv +proj=cart +ellps=WGS84 +step +proj=utm +zone=31 +ellps=WGS84";
  PJ* pipeline = proj_create(context, definition.str().c_str());
  EXPECT_NE(pipeline, nullptr);
  const PJ_COORD c = proj_trans(pipeline, PJ_FWD, proj_coord(enu.x(), enu.y(), enu.z(), 0));
  proj_destroy(pipeline);
  proj_context_destroy(context);
  return Eigen::Vector3d(c.xyz.x, c.xyz.y, c.xyz.z);
}

TEST(Osgb, EnuTileSetLandsWherePROJPutsIt) {
  NOOK_REQUIRE_SHARED_DATA();
  const SourceModel source = LoadRotterdam();
  // The OBJ's local coordinates taken as east/north/up metres at a point in Rotterdam.
  const double latitude = 51.9123, longitude = 4.4567;
  const Eigen::Vector3d srs_origin(12.5, -7.25, 1.5);
  const fs::path dir = TileSetFolder("osgb_enu", "ENU:51.9123,4.4567", "12.5,-7.25,1.5");
  const BuiltSet set = BuildTerraSet(source, dir, [&](const Eigen::Vector3d& v) { return v - srs_origin; });
  MeshLoadOptions options;
  options.orient_outward = false;
  OsgbReport report;
  const Mesh mesh = LoadOsgb(set.metadata, options, &report);
  EXPECT_EQ(report.crs, "EPSG:32631");
  EXPECT_TRUE(report.crs_from_location);
  EXPECT_TRUE(report.converted);
  // The offset: the ENU origin in UTM, x and y rounded.
  const Eigen::Vector3d origin_utm = UtmOfEnu(latitude, longitude, srs_origin);
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(std::round(origin_utm.x()), std::round(origin_utm.y()), 0));
  ASSERT_EQ(mesh.NumTriangles(), 130);
  // z: the WGS84 ellipsoidal height (EPSG:32631 has no vertical datum).
  EXPECT_LT(MaxCornerError(mesh, report.offset_m, source.mesh, set.fine_order,
                           [&](const Eigen::Vector3d& v) { return UtmOfEnu(latitude, longitude, v); }),
            1e-3);
}

TEST(Osgb, ConvertsToAnotherCrsThroughPROJ) {
  NOOK_REQUIRE_SHARED_DATA();
  const SourceModel source = LoadRotterdam();
  const Eigen::Vector3d srs_origin(92526, 436628, 0);
  const fs::path dir = TileSetFolder("osgb_crs", "EPSG:28992", "92526,436628,0");
  const BuiltSet set = BuildTerraSet(source, dir, [&](const Eigen::Vector3d& v) { return v + source.offset - srs_origin; });
  MeshLoadOptions options;
  options.orient_outward = false;
  options.crs = "EPSG:32631";
  OsgbReport report;
  const Mesh mesh = LoadOsgb(set.metadata, options, &report);
  EXPECT_TRUE(report.converted);
  ASSERT_EQ(mesh.NumTriangles(), 130);
  // PROJ's own RD New -> UTM 31N; z stays (neither CRS has a vertical datum).
  PJ_CONTEXT* context = proj_context_create();
  PJ* raw = proj_create_crs_to_crs(context, "EPSG:28992", "EPSG:32631", nullptr);
  PJ* rd_to_utm = proj_normalize_for_visualization(context, raw);
  auto truth = [&](const Eigen::Vector3d& v) {
    const Eigen::Vector3d rd = v + source.offset;
    const PJ_COORD c = proj_trans(rd_to_utm, PJ_FWD, proj_coord(rd.x(), rd.y(), rd.z(), 0));
    return Eigen::Vector3d(c.xyz.x, c.xyz.y, rd.z());
  };
  EXPECT_LT(MaxCornerError(mesh, report.offset_m, source.mesh, set.fine_order, truth), 1e-3);
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(std::round(truth(Eigen::Vector3d(0, 0, 0) - source.offset + srs_origin).x()),
                                             std::round(truth(Eigen::Vector3d(0, 0, 0) - source.offset + srs_origin).y()), 0));
  proj_destroy(rd_to_utm);
  proj_destroy(raw);
  proj_context_destroy(context);
}

TEST(Osgb, ReadsEveryPrimitiveModeOfALoneFileCompressedOrNot) {
  // A unit square as QUADS (2 triangles), a 2 x 1 QUAD_STRIP (4), a regular pentagon as POLYGON
  // (3), a TRIANGLE_FAN of the same (3), a 1 x 2 TRIANGLE_STRIP (4, as DrawElementsUByte), and a
  // line strip (skipped).
  osg::ref_ptr<osg::Geometry> geometry = new osg::Geometry;
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  for (const auto& p : {osg::Vec3(0, 0, 0), osg::Vec3(1, 0, 0), osg::Vec3(1, 1, 0), osg::Vec3(0, 1, 0)}) v->push_back(p);  // 0-3
  for (int i = 0; i < 3; ++i) {  // 4-9: quad strip pairs along x at y = 10, 11
    v->push_back(osg::Vec3(float(i), 10, 0));
    v->push_back(osg::Vec3(float(i), 11, 0));
  }
  const double kPi = 3.14159265358979323846;
  for (int i = 0; i < 5; ++i) v->push_back(osg::Vec3(float(20 + std::cos(2 * kPi * i / 5)), float(std::sin(2 * kPi * i / 5)), 0));  // 10-14
  for (int i = 0; i < 3; ++i) {  // 15-20: strip along y at x = 30, 31
    v->push_back(osg::Vec3(30, float(i), 0));
    v->push_back(osg::Vec3(31, float(i), 0));
  }
  geometry->setVertexArray(v);
  geometry->addPrimitiveSet(new osg::DrawArrays(GL_QUADS, 0, 4));
  geometry->addPrimitiveSet(new osg::DrawArrays(GL_QUAD_STRIP, 4, 6));
  geometry->addPrimitiveSet(new osg::DrawArrays(GL_POLYGON, 10, 5));
  osg::ref_ptr<osg::DrawElementsUShort> fan = new osg::DrawElementsUShort(GL_TRIANGLE_FAN);
  for (unsigned short i = 10; i < 15; ++i) fan->push_back(i);
  geometry->addPrimitiveSet(fan);
  osg::ref_ptr<osg::DrawElementsUByte> strip = new osg::DrawElementsUByte(GL_TRIANGLE_STRIP);
  for (unsigned char i = 15; i < 21; ++i) strip->push_back(i);
  geometry->addPrimitiveSet(strip);
  geometry->addPrimitiveSet(new osg::DrawArrays(GL_LINE_STRIP, 0, 4));
  osg::ref_ptr<osg::Geode> geode = new osg::Geode;
  geode->addDrawable(geometry);
  const double pentagon = 5.0 / 2 * std::sin(2 * kPi / 5);

  const fs::path dir = testing::MakeTempDir("osgb_modes");
  for (const std::string compressor : {"", "Compressor=zlib"}) {
    const fs::path file = dir / (compressor.empty() ? "plain.osgb" : "zlib.osgb");
    WriteOsgb(*geode, file, compressor);
    EXPECT_TRUE(IsOsgbTileSet(file));
    MeshLoadOptions options;
    options.orient_outward = false;
    options.offset_m = Eigen::Vector3d(1, 2, 3);
    OsgbReport report;
    const Mesh mesh = LoadOsgb(file, options, &report);
    EXPECT_EQ(mesh.NumTriangles(), 2 + 4 + 3 + 3 + 4) << file;
    EXPECT_NEAR(Area(mesh), 1 + 2 + 2 * pentagon + 2, 1e-5) << file;
    EXPECT_EQ(report.skipped_primitives, 1);
    EXPECT_EQ(mesh.groups, std::vector<std::string>{file.stem().string()});
    // A lone file: its own coordinates less offset_m.
    Eigen::Vector3d lo, hi;
    MeshBounds(mesh, &lo, &hi);
    EXPECT_LT((lo - Eigen::Vector3d(-1, -2 - std::sin(2 * kPi / 5), -3)).norm(), 1e-5);
    EXPECT_LT((hi - Eigen::Vector3d(30, 9, -3)).norm(), 1e-5);
  }
}

// ---- errors ----

TEST(Osgb, RefusesBadMetadata) {
  const fs::path dir = testing::MakeTempDir("osgb_metadata");
  auto error_of = [&](const std::string& xml) {
    WriteText(dir / "metadata.xml", xml);
    return testing::LoadErrorOf([&] { ReadOsgbMetadata(dir / "metadata.xml"); });
  };
  const std::string file = (dir / "metadata.xml").string();
  EXPECT_EQ(error_of("<ModelMetadata version=\"1\"><SRSOrigin>1,2,3</SRSOrigin></ModelMetadata>"),
            file + ": <SRS>: missing (the CRS of the tile set, e.g. EPSG:32650 or ENU:lat,lon)");
  EXPECT_EQ(error_of("<ModelMetadata><SRS> </SRS><SRSOrigin>1,2,3</SRSOrigin></ModelMetadata>"),
            file + ": <SRS>: empty (give the CRS of the tile set, e.g. EPSG:32650 or ENU:lat,lon)");
  EXPECT_EQ(error_of("<ModelMetadata><SRS>EPSG:32650</SRS></ModelMetadata>"),
            file + ": <SRSOrigin>: missing (the origin of the tiles' coordinates, \"x,y,z\" in the SRS)");
  EXPECT_EQ(error_of("<ModelMetadata><SRS>EPSG:32650</SRS><SRSOrigin>1,2</SRSOrigin></ModelMetadata>"),
            file + ": <SRSOrigin> = \"1,2\": must be three finite numbers \"x,y,z\"");
  EXPECT_EQ(error_of("<ModelMetadata><SRS>EPSG:32650</SRS><SRSOrigin>1,nan,3</SRSOrigin></ModelMetadata>"),
            file + ": <SRSOrigin> = \"1,nan,3\": must be three finite numbers \"x,y,z\"");
  EXPECT_EQ(error_of("<ModelMetadata><SRS>EPSG:abc</SRS><SRSOrigin>0,0,0</SRSOrigin></ModelMetadata>"),
            file + ": <SRS> = \"EPSG:abc\": not an EPSG code (EPSG:<digits>, or EPSG:<digits>+<digits>)");
  EXPECT_NE(error_of("<ModelMetadata><SRS>ENU:95,10</SRS><SRSOrigin>0,0,0</SRSOrigin></ModelMetadata>")
                .find("<SRS> = \"ENU:95,10\": ENU needs its origin"),
            std::string::npos);
  EXPECT_EQ(error_of("<Other/>"), file + ": no <ModelMetadata> element: not an OSGB tile set's metadata.xml");

  // What is read: <SRS> not taken from <SRSOrigin>, entities decoded, ENU parsed.
  WriteText(dir / "metadata.xml", "<ModelMetadata version=\"1\">\n <SRSOrigin> 0, 0 ,0 </SRSOrigin>\n <SRS>ENU:30.5,114.25</SRS>\n</ModelMetadata>");
  const OsgbMetadata enu = ReadOsgbMetadata(dir / "metadata.xml");
  EXPECT_EQ(enu.kind, OsgbSrsKind::kEnu);
  EXPECT_EQ(enu.enu_latitude_deg, 30.5);
  EXPECT_EQ(enu.enu_longitude_deg, 114.25);
  WriteText(dir / "metadata.xml", "<ModelMetadata><SRS>PROJCS[&quot;x&quot;]</SRS><SRSOrigin>1.5,-2,3e2</SRSOrigin></ModelMetadata>");
  const OsgbMetadata wkt = ReadOsgbMetadata(dir / "metadata.xml");
  EXPECT_EQ(wkt.kind, OsgbSrsKind::kWkt);
  EXPECT_EQ(wkt.srs, "PROJCS[\"x\"]");
  EXPECT_EQ(wkt.srs_origin, Eigen::Vector3d(1.5, -2, 300));
  EXPECT_TRUE(IsOsgbTileSet(dir / "metadata.xml"));
  WriteText(dir / "other.xml", "<Other/>");
  EXPECT_FALSE(IsOsgbTileSet(dir / "other.xml"));
}

TEST(Osgb, RefusesFilesThatAreNotWholeOsgb) {
  const fs::path dir = testing::MakeTempDir("osgb_garbage");
  WriteOsgb(*Triangles(50), dir / "good.osgb");
  WriteOsgb(*Triangles(50), dir / "good_zlib.osgb", "Compressor=zlib");
  const std::string good = ReadBytes(dir / "good.osgb"), zlib = ReadBytes(dir / "good_zlib.osgb");
  ASSERT_GT(good.size(), 600u);
  auto error_of = [&](const std::string& bytes) {
    const fs::path file = dir / "bad.osgb";
    WriteText(file, bytes);
    return testing::LoadErrorOf([&] { LoadOsgb(file); });
  };
  const std::string file = (dir / "bad.osgb").string();
  EXPECT_EQ(error_of(""), file + ": empty file (0 bytes): not an OSGB file");
  std::mt19937 random(17);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(random());
  EXPECT_EQ(error_of(noise),
            file + ": not an OSGB file (OpenSceneGraph binary): its first 8 bytes are not the magic numbers 0x6C910EA1 0x1AFB4545");
  EXPECT_EQ(error_of(good.substr(0, 16)), file + ": not an OSGB file (OpenSceneGraph binary): shorter than its 24-byte header");
  std::string other_type = good;
  other_type[8] = 2;  // an image, not a scene
  EXPECT_EQ(error_of(other_type), file + ": byte 8: holds OSG object type 2, not a scene (1)");
  std::string compressor = zlib;
  compressor.replace(compressor.find("zlib"), 4, "lzma");
  EXPECT_EQ(error_of(compressor), file + ": byte 20: compressor \"lzma\": only uncompressed (\"0\") and \"zlib\" OSGB files are read");
  // Truncated anywhere past the header: refused, never a hang (OSG alone loops on some).
  for (size_t size : {size_t(25), size_t(60), size_t(200), size_t(405), size_t(410), good.size() / 2, good.size() - 1}) {
    EXPECT_EQ(error_of(good.substr(0, size)), file + ": truncated or corrupt: OpenSceneGraph read past its end") << size;
  }
  for (size_t size : {zlib.size() / 2, zlib.size() - 1}) {
    EXPECT_EQ(error_of(zlib.substr(0, size)),
              file + ": its gzip-compressed part is corrupt, truncated, or inflates to more than 2048 MiB (docs/limits.md)")
        << size;
  }
  // A valid header and noise after it.
  EXPECT_NE(error_of(good.substr(0, 29) + noise).find(file + ": "), std::string::npos);
  // The whole files read.
  EXPECT_EQ(LoadOsgb(dir / "good.osgb").NumTriangles(), 50);
  EXPECT_EQ(LoadOsgb(dir / "good_zlib.osgb").NumTriangles(), 50);
}

TEST(Osgb, RefusesMissingChildrenCyclesDeepChainsAndNonFiniteVertices) {
  const fs::path dir = TileSetFolder("osgb_structure", "EPSG:32650", "500000,3300000,0");
  const fs::path tile = dir / "Data" / "Tile_+000_+000";
  fs::create_directories(tile);
  const fs::path metadata = dir / "metadata.xml";
  const fs::path top = tile / "Tile_+000_+000.osgb";

  // A missing child: the parent file and the child's name.
  WriteOsgb(*PagedLod(Triangles(), "Tile_+000_+000_L16_0.osgb"), top);
  EXPECT_EQ(testing::LoadErrorOf([&] { LoadOsgb(metadata); }),
            top.string() + ": PagedLOD child \"Tile_+000_+000_L16_0.osgb\": " + (tile / "Tile_+000_+000_L16_0.osgb").string() +
                ": OSGB file not found");
  // Outside the tile set's folder.
  WriteOsgb(*PagedLod(Triangles(), "../../../outside.osgb"), top);
  WriteOsgb(*Triangles(), dir.parent_path() / "outside.osgb");
  EXPECT_NE(testing::LoadErrorOf([&] { LoadOsgb(metadata); }).find("PagedLOD child \"../../../outside.osgb\": lies outside"),
            std::string::npos);
  // A cycle: a child naming its parent.
  WriteOsgb(*PagedLod(Triangles(), "Tile_+000_+000_L16_0.osgb"), top);
  WriteOsgb(*PagedLod(Triangles(), "Tile_+000_+000.osgb"), tile / "Tile_+000_+000_L16_0.osgb");
  EXPECT_NE(testing::LoadErrorOf([&] { LoadOsgb(metadata); })
                .find("refers back to " + top.string() + ": a cycle of PagedLOD files (Tile_+000_+000.osgb -> "
                      "Tile_+000_+000_L16_0.osgb -> Tile_+000_+000.osgb)"),
            std::string::npos);
  // A chain 70 files deep: at most 64 levels.
  for (int level = 0; level < 70; ++level) {
    const fs::path file = level == 0 ? top : tile / ("L" + std::to_string(level) + ".osgb");
    WriteOsgb(*PagedLod(Triangles(), "L" + std::to_string(level + 1) + ".osgb"), file);
  }
  EXPECT_EQ(testing::LoadErrorOf([&] { LoadOsgb(metadata); }),
            (tile / "L63.osgb").string() + ": PagedLOD files nested more than 64 deep; at most that many are read (docs/limits.md)");
  // Stopping at the coarse level reads the top files only: the chain is not followed.
  MeshLoadOptions coarse;
  coarse.lod_error_m = 1.0;  // 2 x 1 m / 100 px = 0.02 m
  OsgbReport report;
  EXPECT_EQ(LoadOsgb(metadata, coarse, &report).NumTriangles(), 1);
  EXPECT_EQ(report.files_read, 1);
  // A NaN vertex: the file, the tile and the vertex.
  fs::remove_all(tile);
  fs::create_directories(tile);
  WriteOsgb(*PagedLod(Triangles(), "Tile_+000_+000_L16_0.osgb"), top);
  WriteOsgb(*Triangles(2, 4), tile / "Tile_+000_+000_L16_0.osgb");
  EXPECT_EQ(testing::LoadErrorOf([&] { LoadOsgb(metadata); }),
            (tile / "Tile_+000_+000_L16_0.osgb").string() + ": tile \"Tile_+000_+000\": vertex 4 = (2, nan, 0): not a finite number");
  // No tile at all.
  fs::remove_all(tile);
  EXPECT_EQ(testing::LoadErrorOf([&] { LoadOsgb(metadata); }),
            metadata.string() + ": " + (dir / "Data").string() + " holds no tile (a folder <name> with <name>/<name>.osgb)");
}

}  // namespace
}  // namespace nook
