#include "core/osgb.h"

#include <cpl_conv.h>
#include <osg/Geometry>
#include <osg/LOD>
#include <osg/Material>
#include <osg/Notify>
#include <osg/PagedLOD>
#include <osg/Switch>
#include <osg/Texture>
#include <osg/MatrixTransform>
#include <osg/PositionAttitudeTransform>
#include <osg/TriangleIndexFunctor>
#include <osgDB/Callbacks>
#include <osgDB/DataTypes>
#include <osgDB/Options>
#include <osgDB/ReaderWriter>
#include <osgDB/Registry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/limits.h"
#include "core/logging.h"
#include "core/model_files.h"
#include "core/scene_import.h"

namespace nook {
namespace fs = std::filesystem;

namespace {

constexpr std::uintmax_t kMaxMetadataBytes = std::uintmax_t{1} << 20;
constexpr std::size_t kSniffBytes = 64 << 10;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadiansPerDegree = kPi / 180.0;
// DISTANCE_FROM_EYE_POINT ranges: the angle one screen pixel is taken to span (osgb.h).
constexpr double kPixelAngleRad = 1e-3;
// A PIXEL_SIZE_ON_SCREEN range end at least this means "never replaced" (writers put 1e30 or FLT_MAX).
constexpr double kUnboundedRange = 1e20;

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
}

uint64_t Fnv1a(const void* data, size_t size, uint64_t hash = 14695981039346656037ull) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  return hash;
}

std::string Hex(uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(value));
  return text;
}

std::string Point(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out.precision(12);
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

// ---- metadata.xml ----

// Decodes the five predefined entities, numeric character references below 128 and CDATA.
std::string XmlText(const std::string& raw) {
  std::string out;
  for (size_t i = 0; i < raw.size();) {
    if (raw.compare(i, 9, "<![CDATA[") == 0) {
      const size_t end = raw.find("]]>", i + 9);
      const size_t stop = end == std::string::npos ? raw.size() : end;
      out += raw.substr(i + 9, stop - i - 9);
      i = end == std::string::npos ? raw.size() : end + 3;
      continue;
    }
    if (raw[i] == '&') {
      static const std::pair<const char*, char> kEntities[] = {
          {"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}, {"&apos;", '\''}};
      bool decoded = false;
      for (const auto& [name, c] : kEntities) {
        if (raw.compare(i, std::strlen(name), name) == 0) {
          out += c;
          i += std::strlen(name);
          decoded = true;
          break;
        }
      }
      if (!decoded && raw.compare(i, 2, "&#") == 0) {
        const size_t end = raw.find(';', i);
        if (end != std::string::npos && end - i <= 8) {
          const bool hex = raw[i + 2] == 'x' || raw[i + 2] == 'X';
          const long code = std::strtol(raw.c_str() + i + (hex ? 3 : 2), nullptr, hex ? 16 : 10);
          if (code > 0 && code < 128) {
            out += static_cast<char>(code);
            i = end + 1;
            decoded = true;
          }
        }
      }
      if (decoded) continue;
    }
    out += raw[i++];
  }
  return out;
}

// The text of the first element <name> (or <name attributes>) after `from`; nullopt when absent.
std::optional<std::string> ElementText(const std::string& xml, const std::string& name, const std::string& file,
                                       size_t from = 0) {
  const std::string open = "<" + name;
  for (size_t at = xml.find(open, from); at != std::string::npos; at = xml.find(open, at + 1)) {
    const size_t after = at + open.size();
    if (after >= xml.size()) break;
    const char next = xml[after];
    if (next != '>' && next != '/' && !std::isspace(static_cast<unsigned char>(next))) continue;  // <SRSOrigin> for <SRS
    const size_t close = xml.find('>', after);
    if (close == std::string::npos) throw InputError(file + ": <" + name + ">: the element is not closed");
    if (xml[close - 1] == '/') return std::string();
    const size_t end = xml.find("</" + name, close + 1);
    if (end == std::string::npos) throw InputError(file + ": <" + name + ">: no </" + name + "> closes it");
    return Trim(XmlText(xml.substr(close + 1, end - close - 1)));
  }
  return std::nullopt;
}

// "a,b[,c]": `count` finite numbers separated by commas (spaces around them allowed).
std::optional<std::vector<double>> Numbers(const std::string& text, size_t count) {
  std::vector<double> numbers;
  std::stringstream fields(text);
  std::string field;
  while (std::getline(fields, field, ',')) {
    field = Trim(field);
    if (field.empty()) return std::nullopt;
    char* end = nullptr;
    const double value = std::strtod(field.c_str(), &end);
    if (*end != '\0' || !std::isfinite(value)) return std::nullopt;
    numbers.push_back(value);
  }
  if (numbers.size() != count) return std::nullopt;
  return numbers;
}

// ---- the OSGB binary header ----

uint32_t Uint32At(const std::string& bytes, size_t at) {
  uint32_t value;
  std::memcpy(&value, bytes.data() + at, 4);
  return value;
}

// Where the compressor name lies, and which, after the header checks of osgb.h.
struct OsgbHeader {
  size_t compressor_at = 0;  // offset of the compressor name's length
  size_t payload_at = 0;     // first byte after the compressor name
  std::string compressor;    // "0" (none) or "zlib"
};

OsgbHeader CheckOsgbHeader(const std::string& bytes, const std::string& file) {
  const std::string where = file + ": not an OSGB file (OpenSceneGraph binary): ";
  if (bytes.empty()) throw InputError(file + ": empty file (0 bytes): not an OSGB file");
  if (bytes.size() < 24) throw InputError(where + "shorter than its 24-byte header");
  const uint32_t low = Uint32At(bytes, 0), high = Uint32At(bytes, 4);
  if (low == __builtin_bswap32(OSG_HEADER_LOW) && high == __builtin_bswap32(OSG_HEADER_HIGH)) {
    throw InputError(file + ": a big-endian OSGB file; only little-endian ones (as Terra and ContextCapture write) are read");
  }
  if (low != OSG_HEADER_LOW || high != OSG_HEADER_HIGH) {
    throw InputError(where + "its first 8 bytes are not the magic numbers 0x6C910EA1 0x1AFB4545");
  }
  const uint32_t type = Uint32At(bytes, 8), version = Uint32At(bytes, 12), attributes = Uint32At(bytes, 16);
  if (type != 1) throw InputError(file + ": byte 8: holds OSG object type " + std::to_string(type) + ", not a scene (1)");
  if (version == 0 || version > 1000) throw InputError(file + ": byte 12: OSG file version " + std::to_string(version) + " is not one");
  if (attributes & ~0x7u) throw InputError(file + ": byte 16: unknown OSGB attributes " + std::to_string(attributes));
  size_t at = 20;
  auto string_at = [&](const char* what, size_t max_length) {
    if (at + 4 > bytes.size()) throw InputError(file + ": byte " + std::to_string(at) + ": " + what + " beyond the file's end");
    const uint32_t length = Uint32At(bytes, at);
    if (length > max_length || at + 4 + length > bytes.size()) {
      throw InputError(file + ": byte " + std::to_string(at) + ": " + what + " of " + std::to_string(length) +
                       " bytes: too long, or beyond the file's end");
    }
    std::string text = bytes.substr(at + 4, length);
    at += 4 + length;
    return text;
  };
  if (attributes & 0x1) {  // custom serializer domains: a count, then name and version pairs
    if (at + 4 > bytes.size()) throw InputError(file + ": byte 20: domain count beyond the file's end");
    const uint32_t domains = Uint32At(bytes, at);
    at += 4;
    if (domains > 256) throw InputError(file + ": byte 20: " + std::to_string(domains) + " serializer domains; at most 256");
    for (uint32_t d = 0; d < domains; ++d) {
      string_at("a domain name", 256);
      if (at + 4 > bytes.size()) throw InputError(file + ": byte " + std::to_string(at) + ": domain version beyond the file's end");
      at += 4;
    }
  }
  OsgbHeader header;
  header.compressor_at = at;
  header.compressor = string_at("the compressor name", 64);
  header.payload_at = at;
  if (header.compressor != "0" && header.compressor != "zlib") {
    throw InputError(file + ": byte " + std::to_string(header.compressor_at) + ": compressor \"" + header.compressor +
                     "\": only uncompressed (\"0\") and \"zlib\" OSGB files are read");
  }
  return header;
}

// The gzip stream OSG's zlib compressor writes after the header, inflated (at most kMaxMeshBytes)
// and put back behind the header with compressor "0": OSG then reads it from a stream that fails
// at its end instead of from its own unguarded one.
std::string Decompressed(const std::string& bytes, const OsgbHeader& header, const std::string& file) {
  const size_t size = bytes.size() - header.payload_at;
  if (size < 18 || static_cast<unsigned char>(bytes[header.payload_at]) != 0x1f ||
      static_cast<unsigned char>(bytes[header.payload_at + 1]) != 0x8b) {
    throw InputError(file + ": byte " + std::to_string(header.payload_at) + ": the zlib-compressed part is not a gzip stream");
  }
  // CPLZLibInflate fails alike on a corrupt stream and on a full buffer: double the buffer up to
  // the cap (uninitialised, so untouched pages cost nothing).
  for (size_t capacity = std::max<size_t>(size * 4, 1 << 20);; capacity = std::min<size_t>(capacity * 2, kMaxMeshBytes)) {
    std::unique_ptr<char[]> buffer(new char[capacity]);
    size_t inflated = 0;
    if (CPLZLibInflate(bytes.data() + header.payload_at, size, buffer.get(), capacity, &inflated)) {
      std::string out = bytes.substr(0, header.compressor_at);
      const uint32_t one = 1;
      out.append(reinterpret_cast<const char*>(&one), 4);
      out += '0';
      out.append(buffer.get(), inflated);
      return out;
    }
    if (capacity >= kMaxMeshBytes) {
      throw InputError(file + ": its gzip-compressed part is corrupt, truncated, or inflates to more than " +
                       std::to_string(kMaxMeshBytes >> 20) + " MiB (docs/limits.md)");
    }
  }
}

// ---- OpenSceneGraph ----

// OSG's notifications go to nook's log (debug), not straight to stderr.
class NotifyToLog : public osg::NotifyHandler {
 public:
  void notify(osg::NotifySeverity, const char* message) override {
    std::string text = Trim(message ? message : "");
    if (!text.empty()) NOOK_LOG(kDebug) << "OpenSceneGraph: " << text;
  }
};

// An OSGB file may name external images and nodes (any path, /dev/zero included): none is read.
class RefuseExternalFiles : public osgDB::ReadFileCallback {
 public:
  osgDB::ReaderWriter::ReadResult readObject(const std::string&, const osgDB::Options*) override { return Refused(); }
  osgDB::ReaderWriter::ReadResult readImage(const std::string&, const osgDB::Options*) override { return Refused(); }
  osgDB::ReaderWriter::ReadResult readHeightField(const std::string&, const osgDB::Options*) override { return Refused(); }
  osgDB::ReaderWriter::ReadResult readNode(const std::string&, const osgDB::Options*) override { return Refused(); }
  osgDB::ReaderWriter::ReadResult readShader(const std::string&, const osgDB::Options*) override { return Refused(); }
  osgDB::ReaderWriter::ReadResult readScript(const std::string&, const osgDB::Options*) override { return Refused(); }

 private:
  static osgDB::ReaderWriter::ReadResult Refused() { return osgDB::ReaderWriter::ReadResult::FILE_NOT_HANDLED; }
};

osgDB::ReaderWriter* PluginFor(const char* extension) {
  static std::once_flag once;
  std::call_once(once, [] { osg::setNotifyHandler(new NotifyToLog); });
  osgDB::ReaderWriter* plugin = osgDB::Registry::instance()->getReaderWriterForExtension(extension);
  if (!plugin) {
    throw Error(std::string("OpenSceneGraph has no plugin for .") + extension + " (osgdb_" +
                (std::string(extension) == "osgb" ? "osg" : extension) + ".so in its osgPlugins folder)");
  }
  return plugin;
}

// Reads one .osgb file after the checks of osgb.h.
osg::ref_ptr<osg::Node> ReadOsgbNode(const fs::path& path) {
  const std::string file = path.string();
  CheckRegularFile(path, "OSGB file", kMaxMeshBytes);
  std::string bytes = ReadFile(path, kMaxMeshBytes);
  const OsgbHeader header = CheckOsgbHeader(bytes, file);
  if (header.compressor == "zlib") bytes = Decompressed(bytes, header, file);
  osgDB::ReaderWriter* plugin = PluginFor("osgb");
  osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
  options->setReadFileCallback(new RefuseExternalFiles);
  options->setObjectCacheHint(osgDB::Options::CACHE_NONE);
  // OSG reads on past a failed stream with sizes it never read (and hangs): make every failed
  // read or seek throw instead, out through OSG to here.
  std::istringstream stream(std::move(bytes));
  stream.exceptions(std::ios::failbit | std::ios::badbit);
  osgDB::ReaderWriter::ReadResult result;
  try {
    result = plugin->readNode(stream, options.get());
  } catch (const std::ios_base::failure&) {
    throw InputError(file + ": truncated or corrupt: OpenSceneGraph read past its end");
  } catch (const std::bad_alloc&) {
    throw InputError(file + ": corrupt: a size in it asks for more memory than there is");
  } catch (const std::length_error&) {
    throw InputError(file + ": corrupt: a size in it is beyond any array's");
  } catch (const std::exception& error) {
    throw InputError(file + ": corrupt: OpenSceneGraph failed reading it (" + error.what() + ")");
  }
  osg::ref_ptr<osg::Node> node = result.getNode();
  if (!node) {
    const std::string message = Trim(result.message());
    throw InputError(file + ": OpenSceneGraph cannot read it as an OSGB scene" +
                     (message.empty() ? std::string() : " (" + message + ")"));
  }
  return node;
}

// The triangles of a geometry, by OSG's own decomposition of every primitive mode.
struct TriangleCollector {
  std::vector<Eigen::Vector3i>* triangles = nullptr;
  unsigned int vertices = 0;
  unsigned int bad_index = 0;
  bool out_of_range = false;
  int degenerate = 0;
  void operator()(unsigned int a, unsigned int b, unsigned int c) {
    if (a >= vertices || b >= vertices || c >= vertices) {
      if (!out_of_range) bad_index = std::max({a, b, c});
      out_of_range = true;
      return;
    }
    if (a == b || b == c || a == c) {
      ++degenerate;
      return;
    }
    triangles->emplace_back(static_cast<int>(a), static_cast<int>(b), static_cast<int>(c));
  }
};

// A geometry's vertex array as doubles; nullopt for a type not read here.
std::optional<std::vector<osg::Vec3d>> VertexArray(const osg::Array* array) {
  std::vector<osg::Vec3d> out;
  if (const auto* floats = dynamic_cast<const osg::Vec3Array*>(array)) {
    out.reserve(floats->size());
    for (const osg::Vec3f& v : *floats) out.emplace_back(v.x(), v.y(), v.z());
  } else if (const auto* doubles = dynamic_cast<const osg::Vec3dArray*>(array)) {
    out.assign(doubles->begin(), doubles->end());
  } else if (const auto* homogeneous = dynamic_cast<const osg::Vec4Array*>(array)) {
    out.reserve(homogeneous->size());
    for (const osg::Vec4f& v : *homogeneous) out.emplace_back(v.x() / v.w(), v.y() / v.w(), v.z() / v.w());
  } else {
    return std::nullopt;
  }
  return out;
}

const osg::Image* TextureImage(const osg::StateSet* state) {
  if (!state) return nullptr;
  const auto* texture = dynamic_cast<const osg::Texture*>(state->getTextureAttribute(0, osg::StateAttribute::TEXTURE));
  return texture && texture->getNumImages() > 0 ? texture->getImage(0) : nullptr;
}

const osg::Material* MaterialOf(const osg::StateSet* state) {
  return state ? dynamic_cast<const osg::Material*>(state->getAttribute(osg::StateAttribute::MATERIAL)) : nullptr;
}

bool WritableImage(const osg::Image& image) {
  if (!image.data() || image.s() <= 0 || image.t() <= 0 || image.r() != 1 || image.isCompressed()) return false;
  if (image.getDataType() != GL_UNSIGNED_BYTE) return false;
  const GLenum format = image.getPixelFormat();
  return format == GL_RGB || format == GL_RGBA || format == GL_LUMINANCE || format == GL_LUMINANCE_ALPHA;
}

// What the walk carries down the scene graph.
struct Inherited {
  osg::Matrixd srs_from_node;          // OSG convention: p_parent = p_node * matrix
  const osg::Image* image = nullptr;   // of the nearest StateSet with a texture
  const osg::Material* material = nullptr;
};

// One LOD level: the children or files of the ranges that are equal.
struct Level {
  double min = 0, max = 0;
  std::vector<unsigned int> ranges;
};

}  // namespace

// ---- public: metadata, detection, texture folder ----

bool IsOsgbTileSet(const fs::path& path) {
  const std::string extension = Lower(path.extension().string());
  if (extension == ".osgb") {
    CheckRegularFile(path, "mesh file", kMaxMeshBytes);
    return true;
  }
  if (extension != ".xml") return false;
  CheckRegularFile(path, "mesh file", kMaxMeshBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": mesh file cannot be opened for reading");
  std::string head(kSniffBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t at = head.find("<ModelMetadata");
  return at != std::string::npos && at + 14 < head.size() &&
         (head[at + 14] == '>' || std::isspace(static_cast<unsigned char>(head[at + 14])));
}

OsgbMetadata ReadOsgbMetadata(const fs::path& metadata_xml) {
  const std::string file = metadata_xml.string();
  const std::string xml = ReadFile(metadata_xml, kMaxMetadataBytes);
  const size_t model = xml.find("<ModelMetadata");
  if (model == std::string::npos) throw InputError(file + ": no <ModelMetadata> element: not an OSGB tile set's metadata.xml");
  OsgbMetadata metadata;
  const std::optional<std::string> srs = ElementText(xml, "SRS", file, model);
  if (!srs) throw InputError(file + ": <SRS>: missing (the CRS of the tile set, e.g. EPSG:32650 or ENU:lat,lon)");
  if (srs->empty()) throw InputError(file + ": <SRS>: empty (give the CRS of the tile set, e.g. EPSG:32650 or ENU:lat,lon)");
  metadata.srs = *srs;
  const std::string lower = Lower(*srs);
  if (lower.rfind("epsg:", 0) == 0) {
    metadata.kind = OsgbSrsKind::kEpsg;
    const std::string codes = srs->substr(5);
    if (codes.empty() || codes.find_first_not_of("0123456789+") != std::string::npos || codes.front() == '+' ||
        codes.back() == '+') {
      throw InputError(file + ": <SRS> = \"" + *srs + "\": not an EPSG code (EPSG:<digits>, or EPSG:<digits>+<digits>)");
    }
  } else if (lower.rfind("enu:", 0) == 0) {
    metadata.kind = OsgbSrsKind::kEnu;
    const auto numbers = Numbers(srs->substr(4), 2);
    if (!numbers || std::abs((*numbers)[0]) > 90 || std::abs((*numbers)[1]) > 180) {
      throw InputError(file + ": <SRS> = \"" + *srs +
                       "\": ENU needs its origin as \"ENU:<latitude>,<longitude>\" in degrees (latitude in [-90, 90], "
                       "longitude in [-180, 180])");
    }
    metadata.enu_latitude_deg = (*numbers)[0];
    metadata.enu_longitude_deg = (*numbers)[1];
  } else {
    metadata.kind = OsgbSrsKind::kWkt;
  }
  const std::optional<std::string> origin = ElementText(xml, "SRSOrigin", file, model);
  if (!origin) throw InputError(file + ": <SRSOrigin>: missing (the origin of the tiles' coordinates, \"x,y,z\" in the SRS)");
  const auto numbers = Numbers(*origin, 3);
  if (!numbers) {
    throw InputError(file + ": <SRSOrigin> = \"" + origin->substr(0, 80) + "\": must be three finite numbers \"x,y,z\"");
  }
  metadata.srs_origin = Eigen::Vector3d((*numbers)[0], (*numbers)[1], (*numbers)[2]);
  if (metadata.srs_origin.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    throw InputError(file + ": <SRSOrigin> = \"" + *origin + "\": beyond +-1e8 (docs/limits.md)");
  }
  return metadata;
}

fs::path OsgbTextureFolder(const fs::path& path) {
  const std::string absolute = fs::absolute(path).lexically_normal().string();
  return fs::temp_directory_path() / ("nook-osgb-" + Hex(Fnv1a(absolute.data(), absolute.size())));
}

namespace {

// SRS coordinates -> the proxy frame, in double.
using ProxyFromSrs = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// Walks the tiles' PagedLOD trees into a mesh in the proxy frame.
class OsgbReader {
 public:
  OsgbReader(const fs::path& path, const MeshLoadOptions& options, const Eigen::Vector3d& srs_origin,
             ProxyFromSrs proxy_from_srs, OsgbReport* report)
      : root_folder_(fs::absolute(path).lexically_normal().parent_path()),
        texture_folder_(OsgbTextureFolder(path)),
        options_(options),
        srs_origin_(srs_origin),
        proxy_from_srs_(std::move(proxy_from_srs)),
        report_(report) {
    report_->texture_folder = texture_folder_.string();
  }

  void ReadTile(const std::string& name, const fs::path& top_file) {
    tile_ = name;
    group_ = static_cast<int>(mesh_.groups.size());
    mesh_.groups.push_back(name);
    ++report_->tiles;
    ReadLevelFile(fs::absolute(top_file).lexically_normal(), 1, Inherited{});
  }

  Mesh Finish(const fs::path& path) {
    if (mesh_.materials.empty()) mesh_.materials.push_back(Material{"default"});
    if (!has_uvs_) mesh_.uvs.clear();
    if (mesh_.triangles.empty()) throw InputError(path.string() + ": no tile holds triangles (" + report_->BriefReport() + ")");
    const std::string name = path.has_parent_path() && path.extension() == ".xml"
                                 ? (path.parent_path().filename() / path.filename()).string()
                                 : path.filename().string();
    PlaceVertices(positions_, options_.orient_outward, name, &mesh_);
    return std::move(mesh_);
  }

 private:
  void ReadLevelFile(const fs::path& path, int level, const Inherited& inherited) {
    const fs::path canonical = fs::weakly_canonical(path);
    if (std::find(stack_.begin(), stack_.end(), canonical) != stack_.end()) {
      std::string chain;
      for (const fs::path& file : stack_) chain += file.filename().string() + " -> ";
      throw InputError(stack_.back().string() + ": refers back to " + path.string() + ": a cycle of PagedLOD files (" +
                       chain + path.filename().string() + ")");
    }
    if (level > kMaxOsgbLevels) {
      throw InputError(stack_.back().string() + ": PagedLOD files nested more than " + std::to_string(kMaxOsgbLevels) +
                       " deep; at most that many are read (docs/limits.md)");
    }
    if (++files_ > kMaxOsgbFiles) {
      throw InputError(path.string() + ": more than " + std::to_string(kMaxOsgbFiles) +
                       " OSGB files opened; at most that many are read (docs/limits.md)");
    }
    osg::ref_ptr<osg::Node> node = ReadOsgbNode(path);
    ++report_->files_read;
    report_->levels = std::max(report_->levels, level);
    stack_.push_back(canonical);
    named_.push_back(path);
    image_hashes_.emplace_back();
    Visit(*node, inherited, level, 0);
    image_hashes_.pop_back();
    named_.pop_back();
    stack_.pop_back();
  }

  const fs::path& File() const { return named_.back(); }

  void Visit(const osg::Node& node, Inherited state, int level, int depth) {
    if (depth > kMaxOsgbSceneDepth) {
      throw InputError(File().string() + ": its scene graph is nested more than " + std::to_string(kMaxOsgbSceneDepth) +
                       " nodes deep; at most that many are read (docs/limits.md)");
    }
    if (const osg::Image* image = TextureImage(node.getStateSet())) state.image = image;
    if (const osg::Material* material = MaterialOf(node.getStateSet())) state.material = material;
    if (const auto* lod = dynamic_cast<const osg::LOD*>(&node)) {
      VisitLod(*lod, state, level, depth);
      return;
    }
    if (const osg::Geometry* geometry = node.asGeometry()) {
      AddGeometry(*geometry, state);
      return;
    }
    // The transforms tile writers use; others (AutoTransform, Camera) depend on the view: left as identity.
    if (dynamic_cast<const osg::MatrixTransform*>(&node) || dynamic_cast<const osg::PositionAttitudeTransform*>(&node)) {
      node.asTransform()->computeLocalToWorldMatrix(state.srs_from_node, nullptr);
    }
    const osg::Group* group = node.asGroup();
    if (!group) return;  // other drawables (text, shapes) and leaves hold no triangles read here
    const auto* switch_node = dynamic_cast<const osg::Switch*>(&node);
    for (unsigned int i = 0; i < group->getNumChildren(); ++i) {
      if (switch_node && !switch_node->getValue(i)) continue;
      Visit(*group->getChild(i), state, level, depth + 1);
    }
  }

  // Chooses the LOD's level (osgb.h: the finest, or the first from the coarsest within
  // lod_error_m) and reads its inline children and files.
  void VisitLod(const osg::LOD& lod, const Inherited& state, int level, int depth) {
    const auto* paged = dynamic_cast<const osg::PagedLOD*>(&lod);
    const bool pixels = lod.getRangeMode() == osg::LOD::PIXEL_SIZE_ON_SCREEN;
    std::vector<Level> levels;
    for (unsigned int i = 0; i < lod.getNumRanges(); ++i) {
      const bool inline_child = i < lod.getNumChildren();
      const bool file_child = paged && i < paged->getNumFileNames() && !paged->getFileName(i).empty();
      if (!inline_child && !file_child) continue;
      const double min = lod.getMinRange(i), max = lod.getMaxRange(i);
      auto same = std::find_if(levels.begin(), levels.end(), [&](const Level& l) { return l.min == min && l.max == max; });
      if (same == levels.end()) {
        levels.push_back(Level{min, max, {}});
        same = levels.end() - 1;
      }
      same->ranges.push_back(i);
    }
    if (levels.empty()) return;
    // Coarse to fine: shown at smaller pixel sizes, or from farther away.
    std::stable_sort(levels.begin(), levels.end(), [&](const Level& a, const Level& b) {
      return pixels ? std::tie(a.max, a.min) < std::tie(b.max, b.min) : std::tie(b.min, b.max) < std::tie(a.min, a.max);
    });
    size_t chosen = levels.size() - 1;
    if (options_.lod_error_m) {
      const bool user_radius = lod.getCenterMode() != osg::LOD::USE_BOUNDING_SPHERE_CENTER && lod.getRadius() > 0;
      const double radius = user_radius ? lod.getRadius() : lod.getBound().radius();
      for (size_t l = 0; l + 1 < levels.size(); ++l) {
        const double error = pixels ? (levels[l].max >= kUnboundedRange || levels[l].max <= 0 ? 0 : 2 * radius / levels[l].max)
                                    : levels[l].min * kPixelAngleRad;
        if (error <= *options_.lod_error_m) {
          chosen = l;
          ++report_->lods_stopped;
          break;
        }
      }
    }
    for (unsigned int i : levels[chosen].ranges) {
      if (i < lod.getNumChildren()) {
        Visit(*lod.getChild(i), state, level, depth + 1);
      } else {
        ReadLevelFile(ResolveChild(paged->getFileName(i)), level + 1, state);
      }
    }
  }

  fs::path ResolveChild(const std::string& name) const {
    const std::string named = File().string() + ": PagedLOD child \"" + name + "\"";
    if (name.find("://") != std::string::npos) throw InputError(named + ": only files beside it are read (no URLs)");
    if (name.find('\0') != std::string::npos) throw InputError(named + ": contains a NUL character");
    std::string relative = name;
    for (char& c : relative) if (c == '\\') c = '/';
    const fs::path resolved = (fs::path(relative).is_absolute() ? fs::path(relative) : File().parent_path() / relative).lexically_normal();
    if (!options_.allow_outside_files && !IsInsideFolder(resolved, root_folder_)) {
      throw InputError(named + ": lies outside the tile set's folder " + root_folder_.string() +
                       "; refused (set proxy.allow_outside_files: true to allow it)");
    }
    try {
      CheckRegularFile(resolved, "OSGB file", kMaxMeshBytes);
    } catch (const InputError& error) {
      throw InputError(named + ": " + error.what());
    }
    return resolved;
  }

  void AddGeometry(const osg::Geometry& geometry, const Inherited& state) {
    ++report_->geometries;
    for (unsigned int p = 0; p < geometry.getNumPrimitiveSets(); ++p) {
      const GLenum mode = geometry.getPrimitiveSet(p)->getMode();
      if (mode == GL_POINTS || mode == GL_LINES || mode == GL_LINE_STRIP || mode == GL_LINE_LOOP) ++report_->skipped_primitives;
    }
    const osg::Array* vertex_array = geometry.getVertexArray();
    if (!vertex_array || vertex_array->getNumElements() == 0) return;
    const std::optional<std::vector<osg::Vec3d>> vertices = VertexArray(vertex_array);
    if (!vertices) {
      throw InputError(File().string() + ": tile \"" + tile_ + "\": a geometry's vertex array is a " +
                       vertex_array->className() + "; Vec3Array, Vec3dArray and Vec4Array are read");
    }
    std::vector<Eigen::Vector3i> triangles;
    osg::TriangleIndexFunctor<TriangleCollector> collector;
    collector.triangles = &triangles;
    collector.vertices = static_cast<unsigned int>(vertices->size());
    geometry.accept(collector);
    if (collector.out_of_range) {
      throw InputError(File().string() + ": tile \"" + tile_ + "\": a geometry's triangle refers to vertex " +
                       std::to_string(collector.bad_index) + " of its " + std::to_string(vertices->size()));
    }
    if (triangles.empty()) return;
    if (positions_.size() + vertices->size() > kMaxMeshElements || mesh_.triangles.size() + triangles.size() > kMaxMeshElements) {
      throw InputError(File().string() + ": more than " + std::to_string(kMaxMeshElements) +
                       " vertices or triangles in all; at most that many are read (docs/limits.md)");
    }
    const auto* uvs = dynamic_cast<const osg::Vec2Array*>(geometry.getTexCoordArray(0));
    const bool has_uvs = uvs && uvs->size() == vertices->size();
    const int material = MaterialIndex(has_uvs ? state.image : nullptr, state.material);

    const int base = static_cast<int>(positions_.size());
    for (size_t v = 0; v < vertices->size(); ++v) {
      const osg::Vec3d& local = (*vertices)[v];
      if (!std::isfinite(local.x()) || !std::isfinite(local.y()) || !std::isfinite(local.z())) {
        throw InputError(File().string() + ": tile \"" + tile_ + "\": vertex " + std::to_string(v) + " = " +
                         Point(Eigen::Vector3d(local.x(), local.y(), local.z())) + ": not a finite number");
      }
      const osg::Vec3d placed = local * state.srs_from_node;
      const Eigen::Vector3d in_srs = srs_origin_ + Eigen::Vector3d(placed.x(), placed.y(), placed.z());
      if (!in_srs.allFinite() || in_srs.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
        throw InputError(File().string() + ": tile \"" + tile_ + "\": vertex " + std::to_string(v) + " lies at " +
                         Point(in_srs) + " in the SRS: " + (in_srs.allFinite() ? "beyond +-1e8 (docs/limits.md)" : "not finite"));
      }
      try {
        positions_.push_back(proxy_from_srs_(in_srs));
      } catch (const Error& error) {
        throw InputError(File().string() + ": tile \"" + tile_ + "\": vertex " + std::to_string(v) + " at " + Point(in_srs) +
                         ": " + error.what());
      }
      mesh_.uvs.push_back(has_uvs ? Eigen::Vector2f((*uvs)[v].x(), (*uvs)[v].y()) : Eigen::Vector2f::Zero());
    }
    has_uvs_ |= has_uvs;
    for (const Eigen::Vector3i& t : triangles) {
      mesh_.triangles.push_back(t + Eigen::Vector3i::Constant(base));
      mesh_.triangle_material.push_back(material);
      mesh_.triangle_group.push_back(group_);
    }
    report_->triangles += static_cast<int>(triangles.size());
  }

  // The material of a texture image (written once, by content) or of an untextured surface.
  int MaterialIndex(const osg::Image* image, const osg::Material* osg_material) {
    Eigen::Vector3f diffuse(0.8f, 0.8f, 0.8f);
    if (osg_material) {
      const osg::Vec4 d = osg_material->getDiffuse(osg::Material::FRONT);
      diffuse = Eigen::Vector3f(d.r(), d.g(), d.b()).cwiseMax(0.0f).cwiseMin(1.0f);
    }
    std::optional<uint64_t> hash = image ? ImageHash(*image) : std::nullopt;
    std::string name;
    if (hash) {
      name = "osgb_" + Hex(*hash);
    } else if (osg_material) {
      std::ostringstream out;
      out << "osgb_rgb_" << std::lround(diffuse.x() * 255) << "_" << std::lround(diffuse.y() * 255) << "_"
          << std::lround(diffuse.z() * 255);
      name = out.str();
    } else {
      name = "default";
    }
    const auto found = materials_.find(name);
    if (found != materials_.end()) return found->second;
    Material material{name, diffuse};
    if (hash) {
      const fs::path png = WriteTexture(*image, *hash);
      material.diffuse_texture = png.string();
      material.diffuse_texture_name = image->getFileName().empty() ? png.filename().string() : image->getFileName();
      material.diffuse_texture_found = true;
      ++report_->textures;
    }
    const int index = static_cast<int>(mesh_.materials.size());
    mesh_.materials.push_back(material);
    materials_.emplace(name, index);
    return index;
  }

  // The content hash of a writable image (cached per file: one image serves many geometries);
  // nullopt for one that is not written (counted once per file).
  std::optional<uint64_t> ImageHash(const osg::Image& image) {
    auto& hashes = image_hashes_.back();
    const auto cached = hashes.find(&image);
    if (cached != hashes.end()) return cached->second;
    std::optional<uint64_t> hash;
    if (WritableImage(image)) {
      const int header[] = {image.s(), image.t(), static_cast<int>(image.getPixelFormat()), static_cast<int>(image.getPacking())};
      hash = Fnv1a(image.data(), image.getTotalSizeInBytes(), Fnv1a(header, sizeof header));
    } else {
      ++report_->textures_skipped;
    }
    hashes.emplace(&image, hash);
    return hash;
  }

  fs::path WriteTexture(const osg::Image& image, uint64_t hash) {
    const fs::path png = texture_folder_ / (Hex(hash) + ".png");
    std::error_code error;
    if (fs::is_regular_file(png, error)) return png;  // named by its content: written before
    std::ostringstream encoded;
    const osgDB::ReaderWriter::WriteResult result = PluginFor("png")->writeImage(image, encoded);
    if (!result.success()) {
      throw Error("cannot write the texture " + png.string() + " of " + File().string() + ": OpenSceneGraph's PNG writer failed (" +
                  result.message() + ")");
    }
    WriteFileAtomically(png, encoded.str());
    ++report_->textures_written;
    return png;
  }

  const fs::path root_folder_;
  const fs::path texture_folder_;
  const MeshLoadOptions& options_;
  const Eigen::Vector3d srs_origin_;
  const ProxyFromSrs proxy_from_srs_;
  OsgbReport* report_;
  std::string tile_;
  int group_ = 0;
  std::vector<fs::path> stack_;  // canonical paths of the files being walked, the tile's top file first
  std::vector<fs::path> named_;  // the same, as referred to
  std::vector<std::map<const osg::Image*, std::optional<uint64_t>>> image_hashes_;  // per open file
  std::size_t files_ = 0;
  std::vector<Eigen::Vector3d> positions_;  // proxy frame, double until the origin is known
  Mesh mesh_;
  std::map<std::string, int> materials_;
  bool has_uvs_ = false;
};

// WGS84 ECEF of a point east/north/up of the ellipsoid point (latitude, longitude, height 0).
Eigen::Vector3d EcefFromEnu(double latitude_deg, double longitude_deg, const Eigen::Vector3d& enu) {
  constexpr double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = latitude_deg * kRadiansPerDegree, lambda = longitude_deg * kRadiansPerDegree;
  const double n = a / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  const Eigen::Vector3d origin(n * std::cos(phi) * std::cos(lambda), n * std::cos(phi) * std::sin(lambda),
                               n * (1 - e2) * std::sin(phi));
  const Eigen::Vector3d east(-std::sin(lambda), std::cos(lambda), 0);
  const Eigen::Vector3d north(-std::sin(phi) * std::cos(lambda), -std::sin(phi) * std::sin(lambda), std::cos(phi));
  const Eigen::Vector3d up(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda), std::sin(phi));
  return origin + enu.x() * east + enu.y() * north + enu.z() * up;
}

Eigen::Vector3d RoundedXy(const Eigen::Vector2d& xy) { return Eigen::Vector3d(std::round(xy.x()), std::round(xy.y()), 0); }

bool SameCrs(const std::string& a, const std::string& b) { return Lower(Trim(a)) == Lower(Trim(b)); }

// The frame of the tile set: the proxy CRS, its offset and the conversion to it. The
// Georeferences live as long as the returned function.
ProxyFromSrs SetUpFrame(const fs::path& path, const OsgbMetadata& metadata, const MeshLoadOptions& options,
                        OsgbReport* report) {
  const std::string file = path.string();
  auto prefixed = [&](const std::string& what, const std::function<void()>& work) {
    try {
      work();
    } catch (const InputError& error) {
      throw InputError(file + ": " + what + ": " + error.what());
    }
  };
  if (metadata.kind == OsgbSrsKind::kEnu) {
    const Eigen::Vector3d origin_ecef = EcefFromEnu(metadata.enu_latitude_deg, metadata.enu_longitude_deg, metadata.srs_origin);
    const GeodeticPoint origin = GeodeticFromEcef(origin_ecef);
    report->crs = options.crs;
    if (report->crs.empty()) {
      prefixed("<SRS> " + metadata.srs, [&] { report->crs = UtmCrs(origin.latitude_deg, origin.longitude_deg); });
      report->crs_from_location = true;
    }
    report->offset_m = options.offset_m.value_or(
        RoundedXy(CrsHorizontalFromWgs84(report->crs, origin.latitude_deg, origin.longitude_deg)));
    report->converted = true;
    auto target = std::make_shared<Georeference>(report->crs, report->offset_m);
    const double latitude = metadata.enu_latitude_deg, longitude = metadata.enu_longitude_deg;
    return [target, latitude, longitude](const Eigen::Vector3d& enu) {
      return target->FromEcef(EcefFromEnu(latitude, longitude, enu));
    };
  }
  report->crs = options.crs.empty() ? metadata.srs : options.crs;
  if (SameCrs(report->crs, metadata.srs)) {
    report->offset_m = options.offset_m.value_or(RoundedXy(metadata.srs_origin.head<2>()));
    const Eigen::Vector3d offset = report->offset_m;
    return [offset](const Eigen::Vector3d& p) -> Eigen::Vector3d { return p - offset; };
  }
  std::shared_ptr<Georeference> source;
  prefixed("<SRS> " + metadata.srs, [&] { source = std::make_shared<Georeference>(metadata.srs, metadata.srs_origin); });
  const GeodeticPoint origin = source->ToWgs84(Eigen::Vector3d::Zero());
  report->offset_m =
      options.offset_m.value_or(RoundedXy(CrsHorizontalFromWgs84(report->crs, origin.latitude_deg, origin.longitude_deg)));
  report->converted = true;
  auto target = std::make_shared<Georeference>(report->crs, report->offset_m);
  const bool heights = source->HasHeight(AbsoluteHeight::kEllipsoid) && target->HasHeight(AbsoluteHeight::kEllipsoid);
  const Eigen::Vector3d srs_origin = metadata.srs_origin, offset = report->offset_m;
  return [source, target, heights, srs_origin, offset](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const GeodeticPoint g = source->ToWgs84(p - srs_origin);
    if (heights) return target->FromWgs84(g);
    const double z = p.z() - offset.z();
    const Eigen::Vector2d xy = target->HorizontalFromWgs84(g.latitude_deg, g.longitude_deg, z);
    return Eigen::Vector3d(xy.x(), xy.y(), z);
  };
}

}  // namespace

std::string OsgbReport::BriefReport() const {
  std::ostringstream out;
  out.precision(12);
  if (srs.empty()) {
    out << "OSGB file" << (crs.empty() ? "" : " in " + crs);
  } else {
    out << "OSGB " << srs << " (origin " << srs_origin.x() << " " << srs_origin.y() << " " << srs_origin.z() << ")";
    if (converted) out << " -> " << crs << (crs_from_location ? " (UTM zone of the origin)" : "");
  }
  out << ", offset " << offset_m.x() << " " << offset_m.y() << " " << offset_m.z() << ": " << tiles << " tile"
      << (tiles == 1 ? "" : "s");
  if (folders_skipped) out << " (" << folders_skipped << " folders without a tile file skipped)";
  out << ", " << files_read << " files, " << levels << " level" << (levels == 1 ? "" : "s");
  if (lod_error_m) out << ", stopped at error <= " << *lod_error_m << " m (" << lods_stopped << " LODs)";
  out << ", " << textures << " textures";
  if (textures) out << " (" << textures_written << " written to " << texture_folder << ")";
  if (textures_skipped) out << ", " << textures_skipped << " compressed or unsupported images left out";
  if (skipped_primitives) out << ", " << skipped_primitives << " point/line sets skipped";
  out << " -> " << triangles << " triangles";
  return out.str();
}

OsgbFrame ReadOsgbFrame(const fs::path& path, const std::string& crs) {
  OsgbFrame frame;
  frame.crs = crs;
  if (Lower(path.extension().string()) == ".osgb") return frame;
  MeshLoadOptions options;
  options.crs = crs;
  OsgbReport report;
  (void)SetUpFrame(path, ReadOsgbMetadata(path), options, &report);
  frame.crs = report.crs;
  frame.default_offset_m = report.offset_m;
  return frame;
}

Mesh LoadOsgb(const fs::path& path, const MeshLoadOptions& options, OsgbReport* report_out) {
  const std::string file = path.string();
  if (options.up != 'z') throw InputError(file + ": an OSGB tile set is Z up; the up axis 'y' does not apply to it");
  if (options.unit_scale != 1.0) throw InputError(file + ": an OSGB tile set is in metres; unit_scale does not apply to it");
  if (!options.lod.empty()) throw InputError(file + ": lod applies to CityJSON; an OSGB tile set takes lod_error_m");
  if (options.lod_error_m && !(*options.lod_error_m >= 0)) throw InputError(file + ": lod_error_m must be >= 0");
  OsgbReport report;
  report.lod_error_m = options.lod_error_m;
  const bool lone = Lower(path.extension().string()) == ".osgb";
  std::vector<std::pair<std::string, fs::path>> tiles;
  ProxyFromSrs proxy_from_srs;
  Eigen::Vector3d srs_origin = Eigen::Vector3d::Zero();
  if (lone) {
    CheckRegularFile(path, "mesh file", kMaxMeshBytes);
    report.crs = options.crs;
    report.offset_m = options.offset_m.value_or(Eigen::Vector3d::Zero());
    const Eigen::Vector3d offset = report.offset_m;
    proxy_from_srs = [offset](const Eigen::Vector3d& p) -> Eigen::Vector3d { return p - offset; };
    tiles.emplace_back(path.stem().string(), path);
  } else {
    const OsgbMetadata metadata = ReadOsgbMetadata(path);
    report.srs = metadata.srs;
    report.srs_origin = srs_origin = metadata.srs_origin;
    proxy_from_srs = SetUpFrame(path, metadata, options, &report);
    const fs::path data = path.parent_path() / "Data";
    std::error_code error;
    if (!fs::is_directory(data, error)) throw InputError(file + ": no Data folder beside it (" + data.string() + ")");
    std::vector<fs::path> folders;
    for (const auto& entry : fs::directory_iterator(data, error)) {
      if (entry.is_directory(error)) folders.push_back(entry.path());
    }
    std::sort(folders.begin(), folders.end());
    for (const fs::path& folder : folders) {
      const fs::path top = folder / (folder.filename().string() + ".osgb");
      if (fs::is_regular_file(top, error)) {
        tiles.emplace_back(folder.filename().string(), top);
      } else {
        ++report.folders_skipped;
      }
    }
    if (tiles.empty()) {
      throw InputError(file + ": " + data.string() + " holds no tile (a folder <name> with <name>/<name>.osgb)");
    }
  }
  OsgbReader reader(path, options, srs_origin, proxy_from_srs, &report);
  for (const auto& [name, top] : tiles) reader.ReadTile(name, top);
  Mesh mesh = reader.Finish(path);
  report.triangles = mesh.NumTriangles();
  if (report_out) *report_out = std::move(report);
  return mesh;
}

}  // namespace nook
