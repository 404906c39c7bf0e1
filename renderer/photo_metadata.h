// EXIF GPS and DJI-style XMP in rendered JPEGs, so Metashape, ODM and COLMAP read them like drone
// photos (formats.md "DJI photo metadata").
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "core/camera.h"
#include "core/georeference.h"

namespace nook {

struct PhotoMetadata {
  std::optional<GeodeticPoint> position;  // WGS84; absent for a plan without CRS
  std::optional<double> altitude_amsl_m;  // EGM96 where available
  double relative_altitude_m = 0.0;       // above take-off
  double gimbal_pitch_deg = 0.0;          // 0 horizon, -90 nadir
  double gimbal_yaw_deg = 0.0;            // heading, clockwise from north, (-180, 180]
  double flight_yaw_deg = 0.0;
  Camera camera;                           // at the rendered size
  std::string model = "nook synthetic";
};

// Writes EXIF (Make, Model, FocalLength, FocalLengthIn35mmFilm, GPS) and XMP drone-dji tags into
// an existing JPEG in place. Throws nook::Error naming the file.
void WritePhotoMetadata(const std::filesystem::path& jpeg, const PhotoMetadata& metadata);

}  // namespace nook
