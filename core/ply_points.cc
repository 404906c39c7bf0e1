// The vertices of a PLY file (Turk's format: ascii, binary_little_endian, binary_big_endian) as
// points: see core/point_cloud_io.h for what is read.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/point_cloud_readers.h"

namespace nook::point_cloud_internal {

enum class PlyEncoding { kAscii, kLittleEndian, kBigEndian };
enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;  // of a list
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
  bool HasList() const {
    return std::any_of(properties.begin(), properties.end(), [](const PlyProperty& p) { return p.is_list; });
  }
};

struct PlyFile {
  std::filesystem::path path;
  std::ifstream stream;
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t vertex_element = 0;
  std::uint64_t body_offset = 0, file_bytes = 0;
  int line = 0;  // of the header's end, for ascii messages
  bool count_checked = false;
};

void PlyFileDeleter::operator()(PlyFile* file) const { delete file; }

bool PlyVertexCountChecked(const PlyFile& ply) { return ply.count_checked; }

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;

std::size_t TypeBytes(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8: return 1;
    case PlyType::kInt16:
    case PlyType::kUint16: return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 0;
}

std::optional<PlyType> TypeOf(const std::string& name) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [text, type] : kNames) {
    if (name == text) return type;
  }
  return std::nullopt;
}

// A colour channel's value in [0, 1]: integers by their type's range, floats as they are.
double ColorScale(PlyType type) {
  switch (type) {
    case PlyType::kInt16:
    case PlyType::kUint16: return 1.0 / 65535.0;
    case PlyType::kFloat32:
    case PlyType::kFloat64: return 1.0;
    default: return 1.0 / 255.0;
  }
}

// A header line as a message quotes it: printable ASCII, at most 60 characters.
std::string Quoted(const std::string& line) {
  std::string text = line.substr(0, 60);
  for (char& c : text) {
    if (c < 0x20 || c > 0x7E) c = '?';
  }
  return "\"" + text + (line.size() > 60 ? "...\"" : "\"");
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string word; in >> word;) words.push_back(word);
  return words;
}

// Reads one header line (without its \n or \r\n), counting the bytes taken.
bool HeaderLine(std::ifstream& in, std::uint64_t* taken, std::string* line) {
  line->clear();
  for (char c; in.get(c);) {
    if (++*taken > kMaxHeaderBytes) return false;
    if (c == '\n') {
      if (!line->empty() && line->back() == '\r') line->pop_back();
      return true;
    }
    line->push_back(c);
  }
  return false;
}

void ParseHeaderLines(PlyFile* ply) {
  const std::filesystem::path& path = ply->path;
  std::uint64_t taken = 0;
  std::string line;
  bool format_seen = false;
  for (int number = 1;; ++number) {
    const std::string place = "PLY header line " + std::to_string(number);
    if (!HeaderLine(ply->stream, &taken, &line)) {
      Fail(path, place,
           taken > kMaxHeaderBytes ? "the header runs past 1 MiB without end_header"
                                   : "the file ends before end_header");
    }
    const std::vector<std::string> words = Words(line);
    if (number == 1) {
      if (line != "ply") Fail(path, place, "does not start with \"ply\"");
      continue;
    }
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "end_header") {
      ply->line = number;
      break;
    }
    if (words[0] == "format") {
      if (words.size() != 3 || words[2] != "1.0") Fail(path, place, Quoted(line) + ": expected format <encoding> 1.0");
      if (words[1] == "ascii")
        ply->encoding = PlyEncoding::kAscii;
      else if (words[1] == "binary_little_endian")
        ply->encoding = PlyEncoding::kLittleEndian;
      else if (words[1] == "binary_big_endian")
        ply->encoding = PlyEncoding::kBigEndian;
      else
        Fail(path, place, "format " + Quoted(words[1]) + ": ascii, binary_little_endian or binary_big_endian are read");
      format_seen = true;
    } else if (words[0] == "element") {
      PlyElement element;
      std::uint64_t count = 0;
      if (words.size() != 3 ||
          std::from_chars(words[2].data(), words[2].data() + words[2].size(), count).ec != std::errc{}) {
        Fail(path, place, Quoted(line) + ": expected element <name> <count>");
      }
      element.name = words[1];
      element.count = count;
      ply->elements.push_back(element);
    } else if (words[0] == "property") {
      if (ply->elements.empty()) Fail(path, place, "a property before any element");
      PlyProperty property;
      const bool list = words.size() == 5 && words[1] == "list";
      if (!list && words.size() != 3) Fail(path, place, Quoted(line) + ": expected property <type> <name>");
      const std::optional<PlyType> type = TypeOf(words[list ? 3 : 1]);
      const std::optional<PlyType> count_type = list ? TypeOf(words[2]) : PlyType::kUint8;
      if (!type || !count_type || (list && (*count_type == PlyType::kFloat32 || *count_type == PlyType::kFloat64))) {
        Fail(path, place, Quoted(line) + ": unknown property type");
      }
      property.type = *type;
      property.is_list = list;
      property.count_type = *count_type;
      property.name = words.back();
      ply->elements.back().properties.push_back(property);
    } else {
      Fail(path, place, Quoted(line) + ": not a PLY header line");
    }
  }
  if (!format_seen) Fail(path, "PLY header", "no format line");
  ply->body_offset = taken;
}

int PropertyIndex(const PlyElement& element, const char* name) {
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    if (element.properties[i].name == name && !element.properties[i].is_list) return static_cast<int>(i);
  }
  return -1;
}

// Decodes PLY values from the body, ascii or binary, with what a message needs to say where.
class PlyValues {
 public:
  PlyValues(PlyFile* ply, std::size_t chunk_bytes)
      : ply_(ply), input_(&ply->stream, chunk_bytes), line_(ply->line + 1) {}

  // The next value of `type`, of record `index` of `element` (named when the file ends there).
  double Next(PlyType type, const std::string& element, std::uint64_t index) {
    return ply_->encoding == PlyEncoding::kAscii ? NextToken(type, element, index) : NextBinary(type, element, index);
  }
  [[noreturn]] void FailAt(const std::string& place, const std::string& message) const {
    Fail(ply_->path, place, message);
  }
  // Where a record is, for messages: "PLY vertex 3" (+ " (line 12)" for ascii).
  std::string Place(const std::string& element, std::uint64_t index) const {
    std::string place = "PLY " + element + " " + std::to_string(index);
    if (ply_->encoding == PlyEncoding::kAscii) place += " (line " + std::to_string(line_) + ")";
    return place;
  }

 private:
  double NextToken(PlyType type, const std::string& element, std::uint64_t index) {
    int c = input_.Peek();
    while (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      if (c == '\n') ++line_;
      input_.Take(1);
      c = input_.Peek();
    }
    token_.clear();
    while (c != -1 && c != ' ' && c != '\t' && c != '\r' && c != '\n') {
      if (token_.size() > 64) FailAt(Place(element, index), "a value of more than 64 characters");
      token_.push_back(static_cast<char>(c));
      input_.Take(1);
      c = input_.Peek();
    }
    if (token_.empty())
      FailAt(Place(element, index), "the file ends inside the element (fewer values than the header says)");
    // A float property is the float nearest the text, as its writer meant it.
    const char* begin = token_.data() + (token_[0] == '+' ? 1 : 0);
    const char* const end = token_.data() + token_.size();
    double value = 0;
    float single = 0;
    const std::from_chars_result parsed =
        type == PlyType::kFloat32 ? std::from_chars(begin, end, single) : std::from_chars(begin, end, value);
    if (parsed.ec != std::errc{} || parsed.ptr != end)
      FailAt(Place(element, index), Quoted(token_) + " is not a number");
    return type == PlyType::kFloat32 ? single : value;
  }
  template <typename T>
  double Decode(const char* bytes) {
    char copy[sizeof(T)];
    std::memcpy(copy, bytes, sizeof(T));
    if ((ply_->encoding == PlyEncoding::kBigEndian) != (std::endian::native == std::endian::big)) {
      std::reverse(copy, copy + sizeof(T));
    }
    T value;
    std::memcpy(&value, copy, sizeof(T));
    return static_cast<double>(value);
  }
  double NextBinary(PlyType type, const std::string& element, std::uint64_t index) {
    const char* bytes = input_.Take(TypeBytes(type));
    if (!bytes) FailAt(Place(element, index), "the file ends inside the element (fewer bytes than the header says)");
    switch (type) {
      case PlyType::kInt8: return Decode<std::int8_t>(bytes);
      case PlyType::kUint8: return Decode<std::uint8_t>(bytes);
      case PlyType::kInt16: return Decode<std::int16_t>(bytes);
      case PlyType::kUint16: return Decode<std::uint16_t>(bytes);
      case PlyType::kInt32: return Decode<std::int32_t>(bytes);
      case PlyType::kUint32: return Decode<std::uint32_t>(bytes);
      case PlyType::kFloat32: return Decode<float>(bytes);
      case PlyType::kFloat64: return Decode<double>(bytes);
    }
    return 0;
  }

  PlyFile* ply_;
  ChunkedInput input_;
  std::int64_t line_;
  std::string token_;
};

// One record's values (list properties read and dropped); returns the scalar values by property.
void ReadRecord(const PlyElement& element, std::uint64_t index, PlyValues* values, std::vector<double>* out) {
  for (std::size_t p = 0; p < element.properties.size(); ++p) {
    const PlyProperty& property = element.properties[p];
    if (!property.is_list) {
      (*out)[p] = values->Next(property.type, element.name, index);
      continue;
    }
    const double count = values->Next(property.count_type, element.name, index);
    if (!(count >= 0 && count <= 1e6) || count != std::floor(count)) {
      values->FailAt(values->Place(element.name, index), "list " + property.name + " of " + std::to_string(count) +
                                                             " items: must be a count from 0 to 1e6");
    }
    for (int k = 0; k < static_cast<int>(count); ++k) (void)values->Next(property.type, element.name, index);
  }
}

}  // namespace

std::unique_ptr<PlyFile, PlyFileDeleter> ReadPlyHeader(const std::filesystem::path& path, PointCloudFileInfo* info) {
  CheckRegularFile(path, "PLY file", std::numeric_limits<std::uintmax_t>::max());
  std::unique_ptr<PlyFile, PlyFileDeleter> ply(new PlyFile);
  ply->path = path;
  ply->stream.open(path, std::ios::binary);
  if (!ply->stream) throw InputError(path.string() + ": PLY file cannot be opened for reading");
  ply->file_bytes = std::filesystem::file_size(path);
  ParseHeaderLines(ply.get());
  const auto vertex =
      std::find_if(ply->elements.begin(), ply->elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == ply->elements.end()) Fail(path, "PLY header", "no vertex element");
  ply->vertex_element = static_cast<std::size_t>(vertex - ply->elements.begin());
  for (const char* axis : {"x", "y", "z"}) {
    if (PropertyIndex(*vertex, axis) < 0)
      Fail(path, "PLY header", std::string("the vertex element has no property ") + axis);
  }
  static const char* const kEncodingNames[] = {"ascii", "binary_little_endian", "binary_big_endian"};
  info->format = PointCloudFormat::kPly;
  info->version = std::string(kEncodingNames[static_cast<int>(ply->encoding)]) + " 1.0";
  info->point_count = static_cast<std::int64_t>(std::min<std::uint64_t>(vertex->count, INT64_MAX));
  info->has_normals =
      PropertyIndex(*vertex, "nx") >= 0 && PropertyIndex(*vertex, "ny") >= 0 && PropertyIndex(*vertex, "nz") >= 0;
  info->has_colors =
      PropertyIndex(*vertex, "red") >= 0 && PropertyIndex(*vertex, "green") >= 0 && PropertyIndex(*vertex, "blue") >= 0;
  for (const PlyElement& element : ply->elements) {
    if (element.name == "face")
      info->ply_faces = static_cast<std::int64_t>(std::min<std::uint64_t>(element.count, INT64_MAX));
  }
  // The vertex count against the file before anything is allocated for it, where the layout
  // allows (the vertices first, no lists): binary vertices have a fixed size, ascii ones at least
  // two characters a value.
  if (ply->vertex_element == 0 && !vertex->HasList()) {
    std::uint64_t bytes_per_vertex = 0;
    for (const PlyProperty& property : vertex->properties) {
      bytes_per_vertex += ply->encoding == PlyEncoding::kAscii ? 2 : TypeBytes(property.type);
    }
    const std::uint64_t body = ply->file_bytes - std::min(ply->file_bytes, ply->body_offset);
    if (ply->encoding != PlyEncoding::kAscii) info->record_length = static_cast<int>(bytes_per_vertex);
    if (vertex->count > (body + 1) / bytes_per_vertex) {
      Fail(path, "PLY header",
           "element vertex " + std::to_string(vertex->count) + " of " +
               (ply->encoding == PlyEncoding::kAscii ? "at least " : "") + std::to_string(bytes_per_vertex) +
               " bytes each; the " + std::to_string(body) + " bytes after the header at byte " +
               std::to_string(ply->body_offset) + " cannot hold them");
    }
    ply->count_checked = true;
  }
  return ply;
}

void ReadPlyPoints(PlyFile* ply, PointCloudReport* report, PointSink* sink) {
  PlyValues values(ply, std::size_t{1} << 20);
  std::vector<double> record;
  // The elements before the vertices are read and dropped; those after them are not read.
  for (std::size_t e = 0; e < ply->vertex_element; ++e) {
    const PlyElement& element = ply->elements[e];
    record.assign(element.properties.size(), 0.0);
    for (std::uint64_t i = 0; i < element.count; ++i) ReadRecord(element, i, &values, &record);
  }
  const PlyElement& vertex = ply->elements[ply->vertex_element];
  const int x = PropertyIndex(vertex, "x"), y = PropertyIndex(vertex, "y"), z = PropertyIndex(vertex, "z");
  const int nx = PropertyIndex(vertex, "nx"), ny = PropertyIndex(vertex, "ny"), nz = PropertyIndex(vertex, "nz");
  const int red = PropertyIndex(vertex, "red"), green = PropertyIndex(vertex, "green"),
            blue = PropertyIndex(vertex, "blue");
  const bool normals = report->has_normals, colors = report->has_colors;
  const Eigen::Vector3d color_scale =
      colors ? Eigen::Vector3d(ColorScale(vertex.properties[red].type), ColorScale(vertex.properties[green].type),
                               ColorScale(vertex.properties[blue].type))
             : Eigen::Vector3d::Zero();
  record.assign(vertex.properties.size(), 0.0);
  Eigen::Vector3f normal = Eigen::Vector3f::Zero(), color = Eigen::Vector3f::Zero();
  for (std::uint64_t i = 0; i < vertex.count; ++i) {
    ReadRecord(vertex, i, &values, &record);
    ++report->points_read;
    const Eigen::Vector3d p(record[x], record[y], record[z]);
    if (!p.allFinite()) Fail(ply->path, values.Place("vertex", i), "x, y, z are not finite (NaN or infinity)");
    if (normals) {
      const Eigen::Vector3d n(record[nx], record[ny], record[nz]);
      if (!n.allFinite()) Fail(ply->path, values.Place("vertex", i), "nx, ny, nz are not finite (NaN or infinity)");
      // A writer without normals at hand may write zeros: kept as zeros and counted.
      if (n.squaredNorm() == 0.0) ++report->zero_normals;
      normal = n.squaredNorm() > 0.0 ? Eigen::Vector3f(n.normalized().cast<float>()) : Eigen::Vector3f::Zero();
    }
    if (colors) {
      color = Eigen::Vector3d(record[red], record[green], record[blue]).cwiseProduct(color_scale).cast<float>();
    }
    sink->Add(static_cast<std::int64_t>(i), p, normal, color);
  }
}

}  // namespace nook::point_cloud_internal
