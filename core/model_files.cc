#include "core/model_files.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_file.h"
#include "core/limits.h"

namespace nook {
namespace fs = std::filesystem;

namespace {

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

// A file the model refers to (`reference`, as written in `source`) that exists: inside the model's
// folder unless allowed, and a regular file of at most `max_bytes`.
void CheckReferencedFile(const fs::path& source, const fs::path& folder, const std::string& reference,
                         const std::string& what, bool allow_outside_files, std::uintmax_t max_bytes) {
  if (reference.find('\0') != std::string::npos) {
    throw InputError(source.string() + ": " + what + " path contains a NUL character");
  }
  std::string relative = reference;
  for (char& c : relative) if (c == '\\') c = '/';
  const fs::path resolved = fs::path(relative).is_absolute() ? fs::path(relative) : folder / relative;
  std::error_code error;
  // A missing file reads nothing (an export's stale absolute texture path): the renderer falls
  // back to the material colour, assimp reports a missing buffer.
  if (!fs::exists(resolved, error)) return;
  if (!allow_outside_files && !IsInsideFolder(resolved, folder)) {
    throw InputError(source.string() + ": " + what + " \"" + reference + "\" lies outside the model's folder " +
                     fs::absolute(folder).lexically_normal().string() + "; refused (set proxy.allow_outside_files: true to allow it)");
  }
  try {
    CheckRegularFile(resolved, what, max_bytes);
  } catch (const InputError& inner) {
    throw InputError(source.string() + ": " + inner.what());
  }
}

// ---- PLY -------------------------------------------------------------------------------------

size_t PlyScalarBytes(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

struct PlyProperty {
  bool list = false;
  size_t count_bytes = 0;  // a list's count type
  bool count_signed = false;
  size_t bytes = 0;  // a scalar's, or a list item's, binary size (0: unknown type)
  std::string name;
};

struct PlyElement {
  std::string name;
  unsigned long long count = 0;
  size_t min_bytes = 0;
  std::vector<PlyProperty> properties;
  bool HasList() const {
    for (const PlyProperty& property : properties) if (property.list) return true;
    return false;
  }
};

struct PlyHeader {
  bool ascii = true, big_endian = false;
  std::uintmax_t header_bytes = 0;
  std::vector<PlyElement> elements;
};

PlyHeader ReadPlyHeader(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  PlyHeader header;
  bool ended = false;
  int line_number = 0;
  auto fail = [&](const std::string& message) {
    throw InputError(path.string() + ":" + std::to_string(line_number) + ": PLY header: " + message);
  };
  while (header.header_bytes < (1u << 20) && std::getline(in, line)) {
    ++line_number;
    header.header_bytes += line.size() + 1;
    std::istringstream words(Trim(line));
    std::string keyword;
    words >> keyword;
    if (line_number == 1) {
      if (keyword != "ply") fail("the file does not start with \"ply\"");
      continue;
    }
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        fail("unknown format \"" + format.substr(0, 32) + "\" (ascii, binary_little_endian, binary_big_endian)");
      }
      header.ascii = format == "ascii";
      header.big_endian = format == "binary_big_endian";
    } else if (keyword == "element") {
      PlyElement element;
      std::string count;
      words >> element.name >> count;
      if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos || count.size() > 18) {
        fail("element " + element.name + " has an invalid count \"" + count + "\"");
      }
      element.count = std::stoull(count);
      if (element.count > kMaxMeshElements) {
        fail("element " + element.name + " claims " + count + " entries; at most " +
             std::to_string(kMaxMeshElements) + " (docs/limits.md)");
      }
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) fail("a property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        property.list = true;
        words >> type;  // the count's type: an empty list takes just that
        // A float count is not walked (count_bytes 0); assimp reports what it makes of it.
        property.count_bytes = type.rfind("float", 0) == 0 || type == "double" ? 0 : PlyScalarBytes(type);
        property.count_signed = !type.empty() && type[0] != 'u';
        std::string item;
        words >> item;
        property.bytes = PlyScalarBytes(item);
      } else {
        property.bytes = PlyScalarBytes(type);
      }
      words >> property.name;
      PlyElement& element = header.elements.back();
      element.min_bytes += header.ascii ? 2 : std::max<size_t>(1, property.list ? property.count_bytes : property.bytes);
      element.properties.push_back(property);
    } else if (keyword == "end_header") {
      // Exactly the keyword on its line (a CR before the LF allowed): assimp starts the body
      // after any whitespace, this reader after the line end, and the two must read the same.
      std::string exact = line;
      if (!exact.empty() && exact.back() == '\r') exact.pop_back();
      if (exact != "end_header") fail("\"end_header\" must stand alone on its line");
      ended = true;
      break;
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      // assimp's reader skips what it does not know, and some such headers hang it.
      fail("unknown header keyword \"" + keyword.substr(0, 32) + "\" (format, element, property, comment, "
           "obj_info, end_header)");
    }
  }
  if (!ended) fail("no end_header in the first MiB");
  return header;
}

// The bytes after a PLY header, read a MiB at a time: walking 1e8 faces one seek at a time would
// take minutes.
class PlyBody {
 public:
  PlyBody(const fs::path& path, std::uintmax_t offset) : in_(path, std::ios::binary), offset_(offset) {
    std::error_code error;
    size_ = fs::file_size(path, error);
    Fill();
  }
  std::uintmax_t Remaining() const { return size_ - std::min(size_, offset_ + position_); }
  // Skips `bytes`; false when the file ends first.
  bool Skip(std::uintmax_t bytes) {
    if (bytes > Remaining()) return false;
    position_ += bytes;
    return true;
  }
  // The next `bytes` (at most 8) as an unsigned little- or big-endian integer.
  bool Unsigned(size_t bytes, bool big_endian, std::uint64_t* value) {
    unsigned char raw[8];
    for (size_t i = 0; i < bytes; ++i) {
      if (!Byte(&raw[i])) return false;
    }
    *value = 0;
    for (size_t i = 0; i < bytes; ++i) *value |= std::uint64_t(raw[big_endian ? bytes - 1 - i : i]) << (8 * i);
    return true;
  }
  // The next whitespace-separated word of an ASCII body. `*nul`: it holds a NUL byte, which
  // assimp's parser takes for the end of a line, so the two would read different numbers.
  bool Word(std::string* word, bool* nul) {
    word->clear();
    *nul = false;
    unsigned char c;
    do {
      if (!Byte(&c)) return false;
    } while (std::isspace(c));
    do {
      *nul = *nul || c == '\0';
      if (word->size() < 64) *word += static_cast<char>(c);  // enough for any number
      if (!Byte(&c)) return true;
    } while (!std::isspace(c));
    return true;
  }

 private:
  bool Byte(unsigned char* c) {
    if (position_ >= buffer_.size()) {
      offset_ += position_;
      position_ = 0;
      Fill();
      if (buffer_.empty()) return false;
    }
    *c = static_cast<unsigned char>(buffer_[position_++]);
    return true;
  }
  void Fill() {
    buffer_.assign(static_cast<size_t>(std::min<std::uintmax_t>(Remaining(), 1u << 20)), '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(offset_));
    in_.read(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.resize(static_cast<size_t>(std::max<std::streamsize>(0, in_.gcount())));
  }

  std::ifstream in_;
  std::uintmax_t offset_ = 0, size_ = 0;
  std::string buffer_;
  size_t position_ = 0;  // in buffer_
};

// One list of element `entry`: its count must fit the bytes left (a count of 4e9 made assimp
// allocate 32 GB) and a face has 1 to kMaxPolygonCorners corners (a face of none failed an
// assertion in assimp's triangulation, which aborts).
void CheckPlyList(const fs::path& path, const PlyElement& element, unsigned long long entry,
                  const PlyProperty& property, long double count, long double remaining, bool ascii) {
  const std::string where = path.string() + ": PLY " + element.name + " " + std::to_string(entry) + " " + property.name;
  if (count < 0) throw InputError(where + ": a list of negative length");
  // ASCII: each entry a digit and all but the last a separator.
  const long double needed = ascii ? 2 * count - 1 : count * property.bytes;
  if (needed > remaining) {
    std::ostringstream message;
    message << where << ": a list of " << static_cast<unsigned long long>(count) << " entries, more than the "
            << static_cast<unsigned long long>(remaining) << " bytes left in the file (a truncated or corrupt file)";
    throw InputError(message.str());
  }
  const bool corners = element.name == "face" && (property.name == "vertex_indices" || property.name == "vertex_index");
  if (corners && count == 0) throw InputError(where + ": a face of 0 corners");
  if (corners && count > kMaxPolygonCorners) {
    throw InputError(where + ": a face of " + std::to_string(static_cast<unsigned long long>(count)) +
                     " corners; at most " + std::to_string(kMaxPolygonCorners) +
                     " (triangulate it in the modelling tool; docs/limits.md)");
  }
}

// Walks the entries of the elements that hold lists (fixed-size ones are skipped whole), checking
// every list's length. Returns early where the body does not parse: assimp reports that.
void CheckPlyLists(const fs::path& path, const PlyHeader& header) {
  for (const PlyElement& element : header.elements) {
    for (const PlyProperty& property : element.properties) {
      if (!header.ascii && (property.bytes == 0 || (property.list && property.count_bytes == 0))) return;
    }
  }
  PlyBody body(path, header.header_bytes);
  std::string word;
  bool nul = false;
  // Reads the next ASCII word of `entry`; false at the end of the file.
  auto next_word = [&](const PlyElement& element, unsigned long long entry) {
    if (!body.Word(&word, &nul)) return false;
    if (nul) {
      throw InputError(path.string() + ": PLY " + element.name + " " + std::to_string(entry) +
                       ": a NUL byte in an ASCII PLY (not a text file)");
    }
    return true;
  };
  for (const PlyElement& element : header.elements) {
    if (!header.ascii && !element.HasList()) {
      if (!body.Skip(element.count * element.min_bytes)) return;
      continue;
    }
    for (unsigned long long entry = 0; entry < element.count; ++entry) {
      for (const PlyProperty& property : element.properties) {
        if (header.ascii) {
          if (!next_word(element, entry)) return;
          if (!property.list) continue;
          const bool negative = word[0] == '-';
          const std::string digits = word.substr(negative ? 1 : 0);
          if (digits.empty() || digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos) return;
          const long double count = negative ? -1.0L : static_cast<long double>(std::stoull(digits));
          CheckPlyList(path, element, entry, property, count, body.Remaining(), true);
          for (auto k = static_cast<unsigned long long>(count); k > 0; --k) {
            if (!next_word(element, entry)) return;
          }
        } else if (!property.list) {
          if (!body.Skip(property.bytes)) return;
        } else {
          std::uint64_t raw = 0;
          if (!body.Unsigned(property.count_bytes, header.big_endian, &raw)) return;
          const int bits = static_cast<int>(8 * property.count_bytes);
          const bool negative = property.count_signed && bits < 64 && (raw >> (bits - 1)) != 0;
          const long double count = negative ? -1.0L : static_cast<long double>(raw);
          CheckPlyList(path, element, entry, property, count, body.Remaining(), false);
          if (!body.Skip(raw * property.bytes)) return;
        }
      }
    }
  }
}

void CheckPly(const fs::path& path) {
  const PlyHeader header = ReadPlyHeader(path);
  const std::uintmax_t file_bytes = fs::file_size(path);
  const std::uintmax_t body_bytes = file_bytes - std::min<std::uintmax_t>(header.header_bytes, file_bytes);
  long double needed = 0;
  for (const PlyElement& element : header.elements) {
    needed += static_cast<long double>(element.count) * element.min_bytes;
    if (needed > body_bytes) {
      throw InputError(path.string() + ": PLY header claims " + std::to_string(element.count) + " " + element.name +
                       " elements, more than the " + std::to_string(body_bytes) +
                       " bytes after the header can hold (a truncated or corrupt file)");
    }
  }
  CheckPlyLists(path, header);
}

// ---- OBJ / MTL -------------------------------------------------------------------------------

// "-s 1 1 1 -bm 0.5 name with spaces.jpg" -> "name with spaces.jpg" (MTL map options).
std::string StripMapOptions(std::string value) {
  while (value.rfind("-", 0) == 0) {
    std::istringstream options(value);
    std::string flag;
    options >> flag;
    const int arguments = (flag == "-s" || flag == "-o" || flag == "-t") ? 3 : (flag == "-mm") ? 2 : 1;
    for (int i = 0; i < arguments; ++i) options >> flag;
    std::getline(options, value);
    value = Trim(value);
  }
  return value;
}

void CheckMtl(const fs::path& mtl, const fs::path& folder, bool allow_outside_files) {
  std::ifstream in(mtl);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    line = Trim(line);
    const size_t space = line.find_first_of(" \t");
    if (space == std::string::npos) continue;
    const std::string keyword = Lower(line.substr(0, space));
    const bool is_map = keyword.rfind("map_", 0) == 0 || keyword == "bump" || keyword == "disp" ||
                        keyword == "decal" || keyword == "refl" || keyword == "norm";
    if (!is_map) continue;
    const std::string name = StripMapOptions(Trim(line.substr(space)));
    if (name.empty() || name[0] == '*') continue;
    CheckReferencedFile(mtl.string() + ":" + std::to_string(line_number), folder, name, "texture",
                        allow_outside_files, kMaxReadBytes);
  }
}

void CheckObj(const fs::path& path, bool allow_outside_files) {
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::ifstream in(path);
  std::string line;
  long long line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.size() > 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      size_t corners = 0;
      bool in_word = false;
      for (size_t i = 1; i < line.size(); ++i) {
        const bool space = line[i] == ' ' || line[i] == '\t' || line[i] == '\r';
        if (!space && !in_word) ++corners;
        in_word = !space;
      }
      if (corners > kMaxPolygonCorners) {
        throw InputError(path.string() + ":" + std::to_string(line_number) + ": a face of " + std::to_string(corners) +
                         " corners; at most " + std::to_string(kMaxPolygonCorners) +
                         " (triangulate it in the modelling tool; docs/limits.md)");
      }
    } else if (line.rfind("mtllib", 0) == 0 && line.size() > 7 && (line[6] == ' ' || line[6] == '\t')) {
      const std::string name = Trim(line.substr(7));
      if (name.empty()) continue;
      // One library whose name has spaces, or several names separated by spaces.
      std::vector<std::string> names = {name};
      std::error_code error;
      if (!fs::exists(folder / name, error)) {
        names.clear();
        std::istringstream words(name);
        for (std::string word; words >> word;) names.push_back(word);
      }
      const std::string source = path.string() + ":" + std::to_string(line_number);
      for (const std::string& library : names) {
        CheckReferencedFile(source, folder, library, "MTL library", allow_outside_files, kMaxMaterialBytes);
        const fs::path resolved = fs::path(library).is_absolute() ? fs::path(library) : folder / library;
        if (fs::is_regular_file(resolved, error)) CheckMtl(resolved, folder, allow_outside_files);
      }
    }
  }
}

// ---- glTF ------------------------------------------------------------------------------------


// `embedded`: the glTF is held in memory (a 3D Tiles b3dm), where assimp would look for a buffer
// file relative to the working directory: only data: URIs and the BIN chunk are read there.
// `name` is the glTF in messages, `path` the file whose folder its references are resolved against.
void CheckGltfJson(const std::string& name, const fs::path& path, const nlohmann::json& document, bool allow_outside_files,
                   bool embedded = false) {
  if (!document.is_object()) return;  // assimp reports the format error
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  for (const char* list : {"buffers", "images"}) {
    if (!document.contains(list) || !document[list].is_array()) continue;
    const nlohmann::json& entries = document[list];
    for (size_t i = 0; i < entries.size(); ++i) {
      if (!entries[i].is_object() || !entries[i].contains("uri") || !entries[i]["uri"].is_string()) continue;
      const std::string uri = entries[i]["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      if (uri.find("://") != std::string::npos) {
        throw InputError(name + ": " + list + "[" + std::to_string(i) + "].uri \"" + uri +
                         "\": only files beside the model and data: URIs are read");
      }
      if (embedded && std::string(list) == "buffers") {
        throw InputError(name + ": buffers[" + std::to_string(i) + "].uri \"" + uri +
                         "\": an embedded glTF's buffers are read from its BIN chunk or data: URIs only");
      }
      CheckReferencedFile(name + ": " + list + "[" + std::to_string(i) + "].uri", folder,
                          PercentDecode(uri), std::string(list) == "buffers" ? "buffer" : "image",
                          allow_outside_files, kMaxMeshBytes);
    }
  }
}

std::uint32_t LittleEndian32(const unsigned char* bytes) {
  return std::uint32_t(bytes[0]) | std::uint32_t(bytes[1]) << 8 | std::uint32_t(bytes[2]) << 16 |
         std::uint32_t(bytes[3]) << 24;
}

// Reads `size` bytes at `offset` into `out`; false when the source has fewer.
using ReadBytes = std::function<bool(std::uintmax_t offset, char* out, std::size_t size)>;

// A GLB is a 12-byte header (magic, version, total length) and chunks of (length, type, data):
// JSON first, then an optional BIN chunk that buffers[0] without a uri refers to. Every length
// must lie within the `available` bytes. `name` is the GLB in messages ("a.glb", "b.b3dm: embedded
// glTF"), `path` the file its references are resolved against.
void CheckGlbLayout(const std::string& name, const fs::path& path, std::uintmax_t available, const ReadBytes& read,
                    bool allow_outside_files, bool embedded) {
  unsigned char header[12];
  if (!read(0, reinterpret_cast<char*>(header), sizeof header) || std::memcmp(header, "glTF", 4) != 0) {
    return;  // assimp reports it
  }
  const std::uint32_t total = LittleEndian32(header + 8);
  if (total > available) {
    throw InputError(name + ": GLB header claims " + std::to_string(total) + " bytes; the " +
                     (embedded ? "tile holds " : "file has ") + std::to_string(available) + " (a truncated or corrupt file)");
  }
  std::string json_text;
  std::uintmax_t bin_bytes = 0;
  bool has_bin = false;
  std::uintmax_t offset = 12;
  for (int chunk = 0; offset + 8 <= total; ++chunk) {
    unsigned char chunk_header[8];
    if (!read(offset, reinterpret_cast<char*>(chunk_header), sizeof chunk_header)) break;
    const std::uint32_t length = LittleEndian32(chunk_header);
    const std::string type(reinterpret_cast<const char*>(chunk_header + 4), 4);
    if (length > total - offset - 8) {
      throw InputError(name + ": GLB chunk " + std::to_string(chunk) + " at byte " + std::to_string(offset) +
                       " claims " + std::to_string(length) + " bytes, more than the " +
                       std::to_string(total - offset - 8) + " left in the file");
    }
    if (chunk == 0) {
      if (type != std::string("JSON", 4)) return;  // assimp reports it
      json_text.resize(length);
      if (!read(offset + 8, json_text.data(), length)) return;
    } else if (type == std::string("BIN\0", 4) && !has_bin) {
      has_bin = true;
      bin_bytes = length;
    }
    offset += 8 + std::uintmax_t{length};
  }
  if (json_text.empty()) return;
  const nlohmann::json document = ParseJsonStrict(json_text, name);
  CheckGltfJson(name, path, document, allow_outside_files, embedded);
  // buffers[0] without a uri is the BIN chunk: its byteLength must fit in it.
  if (!document.is_object() || !document.contains("buffers") || !document["buffers"].is_array() ||
      document["buffers"].empty()) {
    return;
  }
  const nlohmann::json& buffer = document["buffers"][0];
  if (!buffer.is_object() || buffer.contains("uri") || !buffer.contains("byteLength") ||
      !buffer["byteLength"].is_number()) {
    return;
  }
  const double claimed = buffer["byteLength"].get<double>();
  if (claimed > static_cast<double>(bin_bytes)) {
    std::ostringstream message;
    message << name << ": buffers[0].byteLength = " << claimed << ": more than the " << bin_bytes
            << " bytes of the GLB's BIN chunk" << (has_bin ? "" : " (the file has none)");
    throw InputError(message.str());
  }
}

void CheckGlb(const fs::path& path, bool allow_outside_files) {
  std::ifstream in(path, std::ios::binary);
  const ReadBytes read = [&](std::uintmax_t offset, char* out, std::size_t size) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(offset));
    return static_cast<bool>(in.read(out, static_cast<std::streamsize>(size)));
  };
  CheckGlbLayout(path.string(), path, fs::file_size(path), read, allow_outside_files, false);
}

// ---- STL -------------------------------------------------------------------------------------

// A binary STL is an 80-byte header, a triangle count n and 50 bytes per triangle; assimp reads a
// file as binary only when it has exactly 84 + 50 n bytes, else as ASCII when it starts with
// "solid" and its first 500 bytes are ASCII (binary headers often start with "solid" too).
void CheckStl(const fs::path& path) {
  const std::uintmax_t file_bytes = fs::file_size(path);
  std::ifstream in(path, std::ios::binary);
  std::string start(500, '\0');
  in.read(start.data(), static_cast<std::streamsize>(start.size()));
  start.resize(static_cast<size_t>(in.gcount()));
  const size_t first = start.find_first_not_of(" \t\r\n");
  const bool ascii = first != std::string::npos && Lower(start.substr(first, 5)) == "solid" &&
                     std::none_of(start.begin(), start.end(), [](char c) { return static_cast<unsigned char>(c) > 127; });
  if (start.size() < 84) {
    if (ascii) return;
    throw InputError(path.string() + ": a binary STL of " + std::to_string(file_bytes) +
                     " bytes, shorter than its 84-byte header");
  }
  const std::uint64_t triangles = LittleEndian32(reinterpret_cast<const unsigned char*>(start.data()) + 80);
  const std::uint64_t expected = 84 + 50 * triangles;
  if (expected != file_bytes) {
    if (ascii) return;
    throw InputError(path.string() + ": binary STL claims " + std::to_string(triangles) + " triangles (84 + 50 x " +
                     std::to_string(triangles) + " = " + std::to_string(expected) + " bytes); the file has " +
                     std::to_string(file_bytes) + " bytes (a truncated or corrupt file)");
  }
  if (3 * triangles > kMaxMeshElements) {
    throw InputError(path.string() + ": binary STL of " + std::to_string(triangles) + " triangles, " +
                     std::to_string(3 * triangles) + " vertices; at most " + std::to_string(kMaxMeshElements) +
                     " (docs/limits.md)");
  }
}

}  // namespace

void CheckGlbBytes(std::string_view glb, const fs::path& source, bool allow_outside_files) {
  const ReadBytes read = [&](std::uintmax_t offset, char* out, std::size_t size) {
    if (offset > glb.size() || size > glb.size() - offset) return false;
    std::memcpy(out, glb.data() + offset, size);
    return true;
  };
  CheckGlbLayout(source.string() + ": embedded glTF", source, glb.size(), read, allow_outside_files, true);
}

std::string PercentDecode(const std::string& uri) {
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

bool IsInsideFolder(const fs::path& file, const fs::path& folder) {
  std::error_code error;
  const fs::path resolved_file = fs::weakly_canonical(fs::absolute(file), error);
  if (error) return false;
  const fs::path resolved_folder = fs::weakly_canonical(fs::absolute(folder), error);
  if (error) return false;
  auto f = resolved_file.begin();
  for (auto d = resolved_folder.begin(); d != resolved_folder.end(); ++d, ++f) {
    if (d->empty()) continue;  // a trailing separator
    if (f == resolved_file.end() || *f != *d) return false;
  }
  return true;
}

void CheckModelFiles(const fs::path& path, bool allow_outside_files) {
  CheckRegularFile(path, "mesh file", kMaxMeshBytes);
  const std::string extension = Lower(path.extension().string());
  // assimp picks its reader by the content when the extension's reader declines, so the checks go
  // by the content too: a PLY under another name is checked as one, and a .glb must be a GLB.
  char magic[4] = {0, 0, 0, 0};
  {
    std::ifstream in(path, std::ios::binary);
    in.read(magic, sizeof magic);
  }
  const bool ply_content = std::memcmp(magic, "ply", 3) == 0 && (magic[3] == '\n' || magic[3] == '\r');
  if (extension == ".glb" && std::memcmp(magic, "glTF", 4) != 0) {
    throw InputError(path.string() + ": not a GLB file (it does not start with \"glTF\")");
  }
  if (extension == ".ply" || ply_content) CheckPly(path);
  else if (extension == ".obj") CheckObj(path, allow_outside_files);
  else if (extension == ".gltf") CheckGltfJson(path.string(), path, ReadJsonFile(path, "glTF file", kMaxMaterialBytes), allow_outside_files);
  else if (extension == ".glb") CheckGlb(path, allow_outside_files);
  else if (extension == ".stl") CheckStl(path);
}

}  // namespace nook
