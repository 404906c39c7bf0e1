// `nook render`: every planned photo of a plan rendered off-screen, written as an image set that
// photogrammetry tools read (COLMAP text model, cameras.json, JPEGs with EXIF GPS and DJI XMP).
#pragma once

#include <filesystem>
#include <string>

#include "core/plan.h"
#include "renderer/renderer.h"

namespace nook {

struct ImageSetOptions {
  std::filesystem::path out_dir;
  RenderOptions render;
  double scale = 0.0;       // image size = camera size * scale; 0: use width_px
  int width_px = 0;         // image width (height keeps the aspect); 0 and scale 0: full size
  bool color = true;
  bool depth = false;       // depth/<stem>.tiff, float32 z-depth in metres, 0 = no surface
  bool normal = false;      // normal/<stem>.tiff, float32 x 3 world normals
  bool triangle_id = false; // id/<stem>.tiff, int32 triangle index + 1, 0 = no surface
  std::string format = "jpg";  // jpg or png
  int jpeg_quality = 92;
  std::string strip;        // only this strip id; "" = all
  int shard_index = 0;      // render the images i with i % shard_count == shard_index
  int shard_count = 1;
  bool contact_sheet = true;
  bool overview = true;

  // Throws nook::InputError naming the option ("--shard 3/2: K must be < N").
  void Validate() const;
};

struct ImageSetSummary {
  int selected = 0;   // images this shard is responsible for
  int rendered = 0;   // newly rendered
  int skipped = 0;    // already on disk (resumed)
  int width_px = 0, height_px = 0;
  std::string backend;
  double seconds = 0.0;
};

// Renders the plan's viewpoints into options.out_dir: images/<viewpoint id>.<jpg|png>,
// colmap/{cameras,images,points3D}.txt, cameras.json, contact_sheet.jpg, overview.jpg.
// Existing images are kept (resumable); every file is written atomically.
ImageSetSummary RenderImageSet(const Plan& plan, const ImageSetOptions& options);

// The camera at the size the options ask for (intrinsics scaled; COLMAP convention kept).
Camera ImageSetCamera(const Camera& camera, const ImageSetOptions& options);

}  // namespace nook
