// Pictures of a whole image set: a contact sheet of thumbnails and a bird's-eye overview of the
// proxy with the flight path and every camera frustum drawn.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/plan.h"
#include "renderer/renderer.h"

namespace nook {

// At most this many thumbnails on a contact sheet (50 rows of 8).
inline constexpr size_t kMaxContactSheetThumbnails = 400;

// Grid of thumbnails (`thumb_width_px` wide, captioned by file stem) of the images that exist,
// every k-th of them where there are more than kMaxContactSheetThumbnails; JPEG written
// atomically. Returns the number of thumbnails.
int WriteContactSheet(const std::vector<std::filesystem::path>& images, const std::filesystem::path& out,
                      int thumb_width_px = 192, int columns = 8);

// Renders the proxy from above at an oblique angle framing the plan (viewpoints, their targets and
// the path; the model's bounds when the plan has none), draws
// the path (or the strips in plan order) and the viewpoints' frusta, writes a JPEG atomically.
void WriteOverview(const Renderer& renderer, const Mesh& mesh, const Plan& plan, const std::filesystem::path& out,
                   int width_px = 1600, int height_px = 1000);

}  // namespace nook
