// LAS 1.0-1.4 as the ASPRS specifications lay it out (LAS 1.4 R15, tables 3-4 and the point data
// record formats 0-10): see core/point_cloud_io.h for what is read.
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/point_cloud_readers.h"

namespace nook::point_cloud_internal {
namespace {

static_assert(std::endian::native == std::endian::little, "the LAS reader assumes a little-endian host");

// Sizes of the point data record formats 0-10 (bytes), and where their RGB starts (-1: none).
constexpr std::array<int, 11> kFormatBytes = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr std::array<int, 11> kRgbOffset = {-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};
constexpr std::size_t kVlrHeaderBytes = 54, kEvlrHeaderBytes = 60;
constexpr std::uint16_t kGeoKeyDirectoryRecord = 34735, kWktRecord = 2112, kLaszipRecord = 22204;
constexpr std::uint64_t kMaxWktBytes = std::uint64_t{1} << 20;
constexpr std::size_t kMaxChunkBytes = std::size_t{16} << 20;  // the reader's buffer at most

template <typename T>
T Get(const char* bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes + offset, sizeof value);
  return value;
}

std::string Number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// The bytes of `length` from `offset`, read from the file.
std::string ReadAt(std::ifstream& in, std::uint64_t offset, std::uint64_t length) {
  std::string bytes(length, '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(bytes.data(), static_cast<std::streamsize>(length));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

std::string FixedString(const char* bytes, std::size_t n) {
  std::string text(bytes, n);
  return text.substr(0, text.find('\0'));
}

// ---- CRS ----

// A node of WKT (1 or 2): KEYWORD[value, ...], values being quoted strings, numbers, bare words
// or nodes.
struct WktNode {
  std::string keyword;
  std::vector<std::string> values;  // the non-node values, unquoted
  std::vector<WktNode> children;
};

class WktParser {
 public:
  explicit WktParser(std::string_view text) : text_(text) {}
  std::optional<WktNode> Parse() {
    WktNode root;
    if (!ParseNode(&root, 0)) return std::nullopt;
    return root;
  }

 private:
  void SkipSpace() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
  }
  bool ParseWord(std::string* word) {
    SkipSpace();
    const std::size_t start = at_;
    while (at_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[at_])) || std::strchr("_.+-", text_[at_]) != nullptr)) {
      ++at_;
    }
    *word = std::string(text_.substr(start, at_ - start));
    return !word->empty();
  }
  bool ParseQuoted(std::string* value) {
    ++at_;  // the opening quote; "" inside stands for one quote
    while (at_ < text_.size()) {
      if (text_[at_] == '"') {
        if (at_ + 1 < text_.size() && text_[at_ + 1] == '"') {
          value->push_back('"');
          at_ += 2;
          continue;
        }
        ++at_;
        return true;
      }
      value->push_back(text_[at_++]);
    }
    return false;
  }
  bool ParseNode(WktNode* node, int depth) {
    if (depth > 32 || !ParseWord(&node->keyword)) return false;
    SkipSpace();
    if (at_ >= text_.size() || (text_[at_] != '[' && text_[at_] != '(')) return false;
    const char close = text_[at_] == '[' ? ']' : ')';
    ++at_;
    for (;;) {
      SkipSpace();
      if (at_ >= text_.size()) return false;
      if (text_[at_] == '"') {
        std::string value;
        if (!ParseQuoted(&value)) return false;
        node->values.push_back(value);
      } else {
        const std::size_t start = at_;
        std::string word;
        if (!ParseWord(&word)) return false;
        SkipSpace();
        if (at_ < text_.size() && (text_[at_] == '[' || text_[at_] == '(')) {
          at_ = start;
          node->children.emplace_back();
          if (!ParseNode(&node->children.back(), depth + 1)) return false;
        } else {
          node->values.push_back(word);
        }
      }
      SkipSpace();
      if (at_ < text_.size() && text_[at_] == ',') {
        ++at_;
        continue;
      }
      if (at_ < text_.size() && text_[at_] == close) {
        ++at_;
        return true;
      }
      return false;
    }
  }
  std::string_view text_;
  std::size_t at_ = 0;
};

const WktNode* Child(const WktNode& node, std::initializer_list<const char*> keywords) {
  for (const WktNode& child : node.children) {
    for (const char* keyword : keywords) {
      if (child.keyword == keyword) return &child;
    }
  }
  return nullptr;
}

// The EPSG code a WKT node names itself by (AUTHORITY["EPSG","2903"] or ID["EPSG",2903]).
std::optional<std::string> EpsgCode(const WktNode& node) {
  const WktNode* id = Child(node, {"AUTHORITY", "ID"});
  if (id && id->values.size() >= 2 && id->values[0] == "EPSG") return id->values[1];
  return std::nullopt;
}

constexpr std::initializer_list<const char*> kVerticalCrs = {"VERT_CS", "VERTCS", "VERTCRS", "VERTICALCRS"};

void CrsFromWkt(std::string wkt, PointCloudFileInfo* info) {
  while (!wkt.empty() && (wkt.back() == '\0' || std::isspace(static_cast<unsigned char>(wkt.back())))) wkt.pop_back();
  info->crs_source = "WKT";
  info->crs = wkt;  // PROJ reads WKT as it is, when no EPSG code names it
  const std::optional<WktNode> root = WktParser(wkt).Parse();
  if (!root) return;
  const WktNode* horizontal = &*root;
  const WktNode* vertical = Child(*root, kVerticalCrs);
  if (root->keyword == "COMPD_CS" || root->keyword == "COMPOUNDCRS") {
    if (root->children.empty()) return;
    horizontal = &root->children[0];
    vertical = Child(*root, kVerticalCrs);
  }
  const bool projected =
      horizontal->keyword == "PROJCS" || horizontal->keyword == "PROJCRS" || horizontal->keyword == "PROJECTEDCRS";
  if (projected) {
    const WktNode* unit = Child(*horizontal, {"UNIT", "LENGTHUNIT"});
    if (unit && unit->values.size() >= 2) {
      char* end = nullptr;
      const double factor = std::strtod(unit->values[1].c_str(), &end);
      if (end != unit->values[1].c_str() && std::isfinite(factor) && factor > 0) info->crs_unit_m = factor;
    }
  }
  std::optional<std::string> code =
      EpsgCode(root->keyword == "COMPD_CS" || root->keyword == "COMPOUNDCRS" ? *horizontal : *root);
  if (!code) return;
  std::string crs = "EPSG:" + *code;
  if (vertical) {
    const std::optional<std::string> vertical_code = EpsgCode(*vertical);
    if (!vertical_code) return;  // a vertical datum without a code: only the WKT says it all
    crs += "+" + *vertical_code;
  }
  info->crs = crs;
}

// Metres per unit of the GeoTIFF linear unit codes (EPSG 9001 metre, 9002 foot, 9003 US survey foot).
std::optional<double> GeoTiffUnit(int code) {
  if (code == 9001) return 1.0;
  if (code == 9002) return 0.3048;
  if (code == 9003) return 1200.0 / 3937.0;
  return std::nullopt;
}

// GeoKeyDirectoryTag: a u16 header (version, revision, minor, key count) and per key (id,
// location, count, value); location 0 puts the value inline, as the CRS codes are.
void CrsFromGeoKeys(const std::string& data, const std::filesystem::path& path, const std::string& place,
                    PointCloudFileInfo* info) {
  if (data.size() < 8)
    Fail(path, place, "GeoKeyDirectoryTag of " + std::to_string(data.size()) + " bytes, less than its 8-byte header");
  const std::size_t keys = Get<std::uint16_t>(data.data(), 6);
  if (8 + 8 * keys > data.size()) {
    Fail(path, place,
         "GeoKeyDirectoryTag says " + std::to_string(keys) + " keys (" + std::to_string(8 + 8 * keys) +
             " bytes); the record has " + std::to_string(data.size()));
  }
  int projected = 0, geographic = 0, vertical = 0, unit = 0;
  bool user_defined_projection = false;
  for (std::size_t k = 0; k < keys; ++k) {
    const char* key = data.data() + 8 + 8 * k;
    const int id = Get<std::uint16_t>(key, 0), location = Get<std::uint16_t>(key, 2),
              value = Get<std::uint16_t>(key, 6);
    if (id == 3072 && value == 32767) user_defined_projection = true;
    if (location != 0 || value == 0 || value == 32767) continue;  // elsewhere, undefined or user-defined
    if (id == 3072) projected = value;
    if (id == 2048) geographic = value;
    if (id == 4096) vertical = value;
    if (id == 3076) unit = value;
  }
  info->crs_source = "GeoTIFF keys";
  // A user-defined projection has no code: its geographic base alone would misname the coordinates.
  if (user_defined_projection) return;
  const int horizontal = projected ? projected : geographic;
  if (horizontal == 0) return;
  info->crs = "EPSG:" + std::to_string(horizontal) + (vertical ? "+" + std::to_string(vertical) : "");
  if (projected) info->crs_unit_m = GeoTiffUnit(unit);
}

// ---- Header ----

struct Header {
  int minor = 0;
  std::uint16_t global_encoding = 0;
  std::uint64_t header_size = 0, point_offset = 0, vlrs = 0, record_length = 0, count = 0;
  int raw_format = 0;
  std::uint64_t evlr_start = 0, evlrs = 0;
};

std::uint64_t MinHeaderBytes(int minor) { return minor <= 2 ? 227 : minor == 3 ? 235 : 375; }

Header ParseHeader(const std::string& bytes, std::uint64_t file_bytes, const std::filesystem::path& path,
                   PointCloudFileInfo* info) {
  const std::string place = "LAS header";
  if (bytes.size() < 4 || bytes.compare(0, 4, "LASF") != 0) Fail(path, place, "does not start with \"LASF\"");
  if (bytes.size() < 227) {
    Fail(path, place,
         "a file of " + std::to_string(file_bytes) + " bytes, shorter than the 227-byte public header block");
  }
  const char* b = bytes.data();
  Header h;
  const int major = static_cast<unsigned char>(b[24]);
  h.minor = static_cast<unsigned char>(b[25]);
  if (major != 1 || h.minor > 4) {
    Fail(
        path, place,
        "version " + std::to_string(major) + "." + std::to_string(h.minor) + " (bytes 24-25); LAS 1.0 to 1.4 are read");
  }
  info->version = "1." + std::to_string(h.minor);
  h.global_encoding = Get<std::uint16_t>(b, 6);
  h.header_size = Get<std::uint16_t>(b, 94);
  const std::uint64_t min_header = MinHeaderBytes(h.minor);
  if (file_bytes < min_header) {
    Fail(path, place,
         "a file of " + std::to_string(file_bytes) + " bytes, shorter than the " + std::to_string(min_header) +
             "-byte header of LAS " + info->version + " (truncated)");
  }
  if (h.header_size < min_header) {
    Fail(path, place,
         "header size " + std::to_string(h.header_size) + " (byte 94) is less than the " + std::to_string(min_header) +
             " bytes of a LAS " + info->version + " header");
  }
  h.point_offset = Get<std::uint32_t>(b, 96);
  h.vlrs = Get<std::uint32_t>(b, 100);
  h.raw_format = static_cast<unsigned char>(b[104]);
  h.record_length = Get<std::uint16_t>(b, 105);
  if (h.point_offset < h.header_size || h.point_offset > file_bytes) {
    Fail(path, place,
         "offset to point data " + std::to_string(h.point_offset) + " (byte 96) is outside [header size " +
             std::to_string(h.header_size) + ", file size " + std::to_string(file_bytes) + "]");
  }
  const int format = h.raw_format & 0x3F;
  info->compressed = (h.raw_format & 0xC0) != 0;
  if (format > 10) {
    Fail(path, place,
         "unknown point data record format " + std::to_string(format) + " (byte 104); formats 0 to 10 are defined");
  }
  info->las_point_format = format;
  info->record_length = static_cast<int>(h.record_length);
  if (h.record_length < static_cast<std::uint64_t>(kFormatBytes[format]) && !info->compressed) {
    Fail(path, place,
         "point data record length " + std::to_string(h.record_length) + " (byte 105) is less than the " +
             std::to_string(kFormatBytes[format]) + " bytes of point format " + std::to_string(format));
  }
  h.count = Get<std::uint32_t>(b, 107);
  if (h.minor >= 4) {
    h.evlr_start = Get<std::uint64_t>(b, 235);
    h.evlrs = Get<std::uint32_t>(b, 243);
    const std::uint64_t count64 = Get<std::uint64_t>(b, 247);
    if (count64 != 0) h.count = count64;  // the legacy count is 0 for formats 6-10 and beyond 2^32
  }
  const char* axes = "xyz";
  for (int a = 0; a < 3; ++a) {
    const double scale = Get<double>(b, 131 + 8 * a), offset = Get<double>(b, 155 + 8 * a);
    if (!std::isfinite(scale) || scale == 0.0) {
      Fail(path, place,
           std::string(1, axes[a]) + " scale factor " + Number(scale) + " (byte " + std::to_string(131 + 8 * a) +
               "): must be finite and non-zero");
    }
    if (!std::isfinite(offset)) {
      Fail(path, place,
           std::string(1, axes[a]) + " offset " + Number(offset) + " (byte " + std::to_string(155 + 8 * a) +
               "): must be finite");
    }
    info->scale[a] = scale;
    info->offset[a] = offset;
  }
  Eigen::Vector3d max(Get<double>(b, 179), Get<double>(b, 195), Get<double>(b, 211));
  Eigen::Vector3d min(Get<double>(b, 187), Get<double>(b, 203), Get<double>(b, 219));
  if (!min.allFinite() || !max.allFinite() || min.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM ||
      max.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    Fail(path, place, "bounds (bytes 179-226) are not finite or beyond +-1e8 (kMaxCrsCoordinateM)");
  }
  info->bounds = Eigen::AlignedBox3d(min.cwiseMin(max), max.cwiseMax(min));  // an empty file may swap them
  info->point_count = static_cast<std::int64_t>(std::min<std::uint64_t>(h.count, INT64_MAX));
  info->has_colors = kRgbOffset[format] >= 0;
  info->vlrs = static_cast<int>(std::min<std::uint64_t>(h.vlrs, INT32_MAX));
  info->evlrs = static_cast<int>(h.evlrs);
  return h;
}

// count x record length must fit between the point offset and the end of the point data.
void CheckPointData(const Header& h, std::uint64_t file_bytes, const std::filesystem::path& path) {
  const std::uint64_t data_end = h.evlrs > 0 && h.evlr_start > 0 ? std::min(h.evlr_start, file_bytes) : file_bytes;
  if (h.record_length == 0 ? h.count == 0
                           : h.count <= (data_end - std::min(data_end, h.point_offset)) / h.record_length)
    return;
  const long double bytes = static_cast<long double>(h.count) * h.record_length;
  std::ostringstream message;
  message.precision(20);
  message << "LAS header says " << h.count << " points of " << h.record_length << " bytes = " << bytes
          << " bytes from offset " << h.point_offset << "; the file has " << file_bytes << " bytes";
  if (data_end < file_bytes) message << " (the EVLRs start at " << data_end << ")";
  Fail(path, "LAS header", message.str());
}

// The VLRs between the header and the point data, and the EVLRs after it: the CRS records and
// the LASzip one.
void ReadRecords(std::ifstream& in, const Header& h, std::uint64_t file_bytes, const std::filesystem::path& path,
                 LasFile* las) {
  std::optional<std::string> geokeys, wkt;
  std::string geokeys_place;
  std::uint64_t at = h.header_size;
  for (std::uint64_t v = 0; v < h.vlrs; ++v) {
    const std::string place = "LAS VLR " + std::to_string(v) + " at byte " + std::to_string(at);
    if (h.point_offset - at < kVlrHeaderBytes) {
      Fail(path, place,
           "its 54-byte header runs past the offset to point data " + std::to_string(h.point_offset) +
               " (the header says " + std::to_string(h.vlrs) + " VLRs)");
    }
    const std::string head = ReadAt(in, at, kVlrHeaderBytes);
    if (head.size() < kVlrHeaderBytes) Fail(path, place, "the file ends in the VLR header");
    const std::string user = FixedString(head.data() + 2, 16);
    const std::uint16_t record = Get<std::uint16_t>(head.data(), 18), length = Get<std::uint16_t>(head.data(), 20);
    if (h.point_offset - at - kVlrHeaderBytes < length) {
      Fail(path, place,
           "its " + std::to_string(length) + " bytes of data run past the offset to point data " +
               std::to_string(h.point_offset));
    }
    if (user == "LASF_Projection" && record == kGeoKeyDirectoryRecord) {
      geokeys = ReadAt(in, at + kVlrHeaderBytes, length);
      geokeys_place = place;
    }
    if (user == "LASF_Projection" && record == kWktRecord) wkt = ReadAt(in, at + kVlrHeaderBytes, length);
    if (user == "laszip encoded" && record == kLaszipRecord) las->laszip = true;
    at += kVlrHeaderBytes + length;
  }
  if (h.evlrs > 0 && !las->info.compressed) {  // a LAZ's point data size is not known from its header
    at = h.evlr_start;
    const std::uint64_t points_end = h.point_offset + h.count * h.record_length;  // checked: within the file
    if (at < points_end) {
      Fail(path, "LAS header",
           "start of the first EVLR " + std::to_string(at) + " (byte 235) lies before the end of the point data " +
               std::to_string(points_end));
    }
    for (std::uint64_t v = 0; v < h.evlrs; ++v) {
      const std::string place = "LAS EVLR " + std::to_string(v) + " at byte " + std::to_string(at);
      if (at > file_bytes || file_bytes - at < kEvlrHeaderBytes)
        Fail(path, place, "its 60-byte header runs past the end of the file");
      const std::string head = ReadAt(in, at, kEvlrHeaderBytes);
      const std::string user = FixedString(head.data() + 2, 16);
      const std::uint16_t record = Get<std::uint16_t>(head.data(), 18);
      const std::uint64_t length = Get<std::uint64_t>(head.data(), 20);
      if (file_bytes - at - kEvlrHeaderBytes < length) {
        Fail(path, place,
             "its " + std::to_string(length) + " bytes of data run past the end of the " + std::to_string(file_bytes) +
                 "-byte file");
      }
      if (user == "LASF_Projection" && record == kWktRecord) {
        if (length > kMaxWktBytes)
          Fail(path, place, "a WKT record of " + std::to_string(length) + " bytes (at most 1 MiB is read)");
        wkt = ReadAt(in, at + kEvlrHeaderBytes, length);
      }
      at += kEvlrHeaderBytes + length;
    }
  }
  // LAS 1.4: the global encoding's bit 4 says the CRS is the WKT record's.
  const bool wkt_first = (h.global_encoding & 0x10) != 0;
  if (wkt && (wkt_first || !geokeys)) {
    CrsFromWkt(*wkt, &las->info);
  } else if (geokeys) {
    CrsFromGeoKeys(*geokeys, path, geokeys_place, &las->info);
  }
}

bool HasLazExtension(const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return extension == ".laz";
}

}  // namespace

LasFile ReadLasHeader(const std::filesystem::path& path) {
  CheckRegularFile(path, "LAS file", std::numeric_limits<std::uintmax_t>::max());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": LAS file cannot be opened for reading");
  LasFile las;
  las.file_bytes = std::filesystem::file_size(path);
  las.info.format = PointCloudFormat::kLas;
  const Header h =
      ParseHeader(ReadAt(in, 0, std::min<std::uint64_t>(las.file_bytes, 375)), las.file_bytes, path, &las.info);
  las.point_offset = h.point_offset;
  las.laszip = las.info.compressed || HasLazExtension(path);
  if (!las.info.compressed) CheckPointData(h, las.file_bytes, path);
  ReadRecords(in, h, las.file_bytes, path, &las);
  las.info.compressed = las.laszip;
  return las;
}

void ReadLasPoints(const std::filesystem::path& path, const LasFile& las, const PointCloudReadOptions& options,
                   PointCloudReport* report, PointSink* sink) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": LAS file cannot be opened for reading");
  in.seekg(static_cast<std::streamoff>(las.point_offset));
  const PointCloudFileInfo& info = las.info;
  const std::size_t record = static_cast<std::size_t>(info.record_length);
  const int format = info.las_point_format;
  const int rgb = kRgbOffset[format];
  const int class_byte = format >= 6 ? 16 : 15;
  const unsigned class_mask = format >= 6 ? 0xFF : 0x1F;  // formats 0-5: bits 0-4, the flags above
  std::array<bool, 256> drop{};
  for (int c : options.drop_classes) drop[static_cast<std::size_t>(c)] = true;
  // Records per chunk: options.chunk_points, fewer where records are long (at most 64 KiB each).
  const std::int64_t per_chunk =
      std::clamp<std::int64_t>(static_cast<std::int64_t>(kMaxChunkBytes / record), 1, options.chunk_points);
  std::vector<char> chunk(record * static_cast<std::size_t>(std::min(per_chunk, info.point_count)));
  const Eigen::Vector3f no_normal = Eigen::Vector3f::Zero();
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
  for (std::int64_t first = 0; first < info.point_count; first += per_chunk) {
    const std::int64_t n = std::min<std::int64_t>(per_chunk, info.point_count - first);
    in.read(chunk.data(), static_cast<std::streamsize>(n * static_cast<std::int64_t>(record)));
    if (in.gcount() != static_cast<std::streamsize>(n * static_cast<std::int64_t>(record))) {
      Fail(path, "LAS point " + std::to_string(first + in.gcount() / static_cast<std::streamsize>(record)),
           "the file ends inside the point data (it changed while being read?)");
    }
    for (std::int64_t i = 0; i < n; ++i) {
      const char* p = chunk.data() + i * static_cast<std::int64_t>(record);
      ++report->points_read;
      if (drop[static_cast<unsigned char>(p[class_byte]) & class_mask]) {
        ++report->points_dropped_class;
        continue;
      }
      const Eigen::Vector3d xyz(Get<std::int32_t>(p, 0) * info.scale.x() + info.offset.x(),
                                Get<std::int32_t>(p, 4) * info.scale.y() + info.offset.y(),
                                Get<std::int32_t>(p, 8) * info.scale.z() + info.offset.z());
      if (rgb >= 0) {
        color = Eigen::Vector3f(Get<std::uint16_t>(p, rgb), Get<std::uint16_t>(p, rgb + 2),
                                Get<std::uint16_t>(p, rgb + 4)) /
                65535.0f;
      }
      sink->Add(first + i, xyz, no_normal, color);
    }
  }
}

}  // namespace nook::point_cloud_internal
