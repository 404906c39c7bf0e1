// Checks of a model file and of the files it refers to, before assimp reads any of them: assimp
// trusts headers (a PLY claiming 2^31 vertices allocates them), follows any path (a glTF buffer
// "../../../../etc/passwd" becomes vertex data, an OBJ "mtllib /dev/zero" is read for ever) and
// triangulates a 100,000-corner polygon in quadratic time. These checks are linear in the file's
// size and refuse what would crash, hang or leak, naming the file and the line or element.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace nook {

// Throws nook::InputError unless:
//  - `path` is a regular file of at most kMaxMeshBytes (core/limits.h);
//  - a PLY's header is well formed and its element counts fit the file's size (each element takes
//    at least its binary size, or 2 bytes per property in ASCII) and kMaxMeshElements, and each
//    list in the body (a face's corners) fits the bytes left, a face has 1 to kMaxPolygonCorners
//    corners, and an ASCII body holds no NUL byte;
//  - a binary STL has exactly 84 + 50 n bytes for its n triangles, 3 n at most kMaxMeshElements;
//  - a GLB's header and chunk lengths lie within the file, buffers[0] within its BIN chunk;
//  - an OBJ's faces have at most kMaxPolygonCorners corners, and its mtllib files (and their
//    map_* textures) are regular files of at most kMaxMaterialBytes;
//  - a glTF's buffers[].uri and images[].uri are data: URIs or regular files;
//  - unless `allow_outside_files`, every existing file referred to lies in the model's folder or
//    below it (a missing one reads nothing).
void CheckModelFiles(const std::filesystem::path& path, bool allow_outside_files);

// The checks of a GLB file above for a GLB held in memory (a 3D Tiles b3dm's embedded glTF):
// header and chunk lengths within `glb`, buffers[0] within its BIN chunk, no buffer read from a
// file (assimp would look for it relative to the working directory), images beside `source`
// (the file holding the GLB) unless `allow_outside_files`. Messages start "<source>: embedded glTF: ".
void CheckGlbBytes(std::string_view glb, const std::filesystem::path& source, bool allow_outside_files);

// A URI's %XX escapes decoded ("a%20b.jpg" -> "a b.jpg"); other characters kept.
std::string PercentDecode(const std::string& uri);

// Whether `file` lies in `folder` or below it (both resolved, symbolic links followed).
bool IsInsideFolder(const std::filesystem::path& file, const std::filesystem::path& folder);

}  // namespace nook
