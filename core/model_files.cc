#include "core/model_files.h"

#include <cstdint>
#include <cstring>
#include <fstream>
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

void CheckPly(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t header_bytes = 0;
  bool ascii = true, ended = false;
  struct Element {
    std::string name;
    unsigned long long count = 0;
    size_t min_bytes = 0;
  };
  std::vector<Element> elements;
  int line_number = 0;
  auto fail = [&](const std::string& message) {
    throw InputError(path.string() + ":" + std::to_string(line_number) + ": PLY header: " + message);
  };
  while (header_bytes < (1u << 20) && std::getline(in, line)) {
    ++line_number;
    header_bytes += line.size() + 1;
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
      ascii = format == "ascii";
    } else if (keyword == "element") {
      Element element;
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
      elements.push_back(element);
    } else if (keyword == "property") {
      if (elements.empty()) fail("a property before any element");
      std::string type;
      words >> type;
      if (type == "list") words >> type;  // the count's type: an empty list takes just that
      elements.back().min_bytes += ascii ? 2 : std::max<size_t>(1, PlyScalarBytes(type));
    } else if (keyword == "end_header") {
      ended = true;
      break;
    }
  }
  if (!ended) fail("no end_header in the first MiB");
  const std::uintmax_t body_bytes = fs::file_size(path) - std::min<std::uintmax_t>(header_bytes, fs::file_size(path));
  long double needed = 0;
  for (const Element& element : elements) {
    needed += static_cast<long double>(element.count) * element.min_bytes;
    if (needed > body_bytes) {
      throw InputError(path.string() + ": PLY header claims " + std::to_string(element.count) + " " + element.name +
                       " elements, more than the " + std::to_string(body_bytes) +
                       " bytes after the header can hold (a truncated or corrupt file)");
    }
  }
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

void CheckGltfJson(const fs::path& path, const nlohmann::json& document, bool allow_outside_files) {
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
        throw InputError(path.string() + ": " + list + "[" + std::to_string(i) + "].uri \"" + uri +
                         "\": only files beside the model and data: URIs are read");
      }
      CheckReferencedFile(path.string() + ": " + list + "[" + std::to_string(i) + "].uri", folder,
                          PercentDecode(uri), std::string(list) == "buffers" ? "buffer" : "image",
                          allow_outside_files, kMaxMeshBytes);
    }
  }
}

void CheckGlb(const fs::path& path, bool allow_outside_files) {
  std::ifstream in(path, std::ios::binary);
  unsigned char header[20];
  if (!in.read(reinterpret_cast<char*>(header), sizeof header)) return;  // assimp reports it
  auto u32 = [&](int at) {
    return std::uint32_t(header[at]) | std::uint32_t(header[at + 1]) << 8 | std::uint32_t(header[at + 2]) << 16 |
           std::uint32_t(header[at + 3]) << 24;
  };
  if (std::memcmp(header, "glTF", 4) != 0 || std::memcmp(header + 16, "JSON", 4) != 0) return;
  const std::uint32_t json_bytes = u32(12);
  if (json_bytes > fs::file_size(path) - 20) {
    throw InputError(path.string() + ": GLB JSON chunk claims " + std::to_string(json_bytes) +
                     " bytes, more than the file holds");
  }
  std::string text(json_bytes, '\0');
  in.read(text.data(), json_bytes);
  CheckGltfJson(path, ParseJsonStrict(text, path.string()), allow_outside_files);
}

}  // namespace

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
  if (extension == ".ply") CheckPly(path);
  else if (extension == ".obj") CheckObj(path, allow_outside_files);
  else if (extension == ".gltf") CheckGltfJson(path, ReadJsonFile(path, "glTF file", kMaxMaterialBytes), allow_outside_files);
  else if (extension == ".glb") CheckGlb(path, allow_outside_files);
}

}  // namespace nook
