// World-space detail: albedo modulated by noise hashed from the surface's position, for materials
// whose texture asks for it (issue #19).
//
// nook's procedural textures tile every 4-6 m, so a photogrammetry tool matches a brick to its copy
// one tile further and folds the reconstruction. A texture that carries the marker below (a JPEG
// comment, COM segment, written by `nook asset`) asks the renderer to multiply the material's
// albedo by multi-octave value noise of the point's position relative to the mesh origin (proxy
// frame, float), at scales from 2 m down to 1.6 cm: every patch of the model then looks different,
// deterministically, and the same from every view. Octaves finer than about two pixels are faded
// out so the pattern does not alias differently per view. Real models' photo textures carry no
// such marker and are never altered.
#pragma once

#include <filesystem>

namespace nook {

// The JPEG comment that asks for world-space detail.
inline constexpr const char kWorldDetailMarker[] = "nook:world_detail";

// Whether `path` is a JPEG whose header holds a COM segment equal to kWorldDetailMarker. Reads at
// most the header segments before the image data (bounded by their declared lengths and the file);
// false for anything unreadable or not a JPEG.
bool TextureAsksForWorldDetail(const std::filesystem::path& path);

}  // namespace nook
