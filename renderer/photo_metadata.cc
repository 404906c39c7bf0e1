#include "renderer/photo_metadata.h"

#include <exiv2/exiv2.hpp>

#include <cmath>
#include <cstdio>
#include <mutex>

#include "core/error.h"

namespace nook {
namespace {

std::string Signed(double value, int decimals) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%+.*f", decimals, value);
  return buffer;
}

// Degrees as EXIF degree/minute/second rationals ("48/1 45/1 4299/100").
std::string DegreesMinutesSeconds(double degrees) {
  degrees = std::abs(degrees);
  const int d = static_cast<int>(degrees);
  const double minutes_total = (degrees - d) * 60.0;
  const int m = static_cast<int>(minutes_total);
  const long long s = std::llround((minutes_total - m) * 60.0 * 10000.0);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%d/1 %d/1 %lld/10000", d, m, s);
  return buffer;
}

std::string Rational(double value, int denominator) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%lld/%d", std::llround(std::abs(value) * denominator), denominator);
  return buffer;
}

}  // namespace

void WritePhotoMetadata(const std::filesystem::path& jpeg, const PhotoMetadata& metadata) {
  static std::once_flag registered;
  std::call_once(registered, [] {
    Exiv2::XmpParser::initialize();
    Exiv2::XmpProperties::registerNs("http://www.dji.com/drone-dji/1.0/", "drone-dji");
  });
  try {
    auto image = Exiv2::ImageFactory::open(jpeg.string());
    image->readMetadata();
    Exiv2::ExifData& exif = image->exifData();
    const Camera& camera = metadata.camera;
    exif["Exif.Image.Make"] = "nook";
    exif["Exif.Image.Model"] = metadata.model;
    exif["Exif.Photo.FocalLength"] = Exiv2::URationalValue(
        Exiv2::URational(static_cast<uint32_t>(std::lround(camera.focal_length_mm * 100)), 100));
    const double diagonal_mm = std::hypot(camera.sensor_width_mm, camera.sensor_height_mm);
    exif["Exif.Photo.FocalLengthIn35mmFilm"] =
        static_cast<uint16_t>(std::lround(camera.focal_length_mm * 43.2666 / diagonal_mm));
    exif["Exif.Photo.PixelXDimension"] = static_cast<uint32_t>(camera.width_px);
    exif["Exif.Photo.PixelYDimension"] = static_cast<uint32_t>(camera.height_px);
    // Focal plane resolution lets tools recover the pixel pitch (pixels per cm of sensor).
    exif["Exif.Photo.FocalPlaneXResolution"] = Exiv2::URationalValue(
        Exiv2::URational(static_cast<uint32_t>(std::lround(camera.width_px / (camera.sensor_width_mm / 10) * 100)), 100));
    exif["Exif.Photo.FocalPlaneYResolution"] = Exiv2::URationalValue(
        Exiv2::URational(static_cast<uint32_t>(std::lround(camera.height_px / (camera.sensor_height_mm / 10) * 100)), 100));
    exif["Exif.Photo.FocalPlaneResolutionUnit"] = static_cast<uint16_t>(3);  // centimetres

    Exiv2::XmpData& xmp = image->xmpData();
    xmp["Xmp.drone-dji.GimbalPitchDegree"] = Signed(metadata.gimbal_pitch_deg, 2);
    xmp["Xmp.drone-dji.GimbalYawDegree"] = Signed(metadata.gimbal_yaw_deg, 2);
    xmp["Xmp.drone-dji.GimbalRollDegree"] = Signed(0.0, 2);
    xmp["Xmp.drone-dji.FlightYawDegree"] = Signed(metadata.flight_yaw_deg, 2);
    xmp["Xmp.drone-dji.FlightPitchDegree"] = Signed(0.0, 2);
    xmp["Xmp.drone-dji.FlightRollDegree"] = Signed(0.0, 2);
    xmp["Xmp.drone-dji.RelativeAltitude"] = Signed(metadata.relative_altitude_m, 3);
    xmp["Xmp.drone-dji.CalibratedFocalLength"] = Signed(camera.FocalPx(), 4).substr(1);
    xmp["Xmp.drone-dji.CalibratedOpticalCenterX"] = Signed(camera.cx_px, 4).substr(1);
    xmp["Xmp.drone-dji.CalibratedOpticalCenterY"] = Signed(camera.cy_px, 4).substr(1);
    if (metadata.position) {
      const GeodeticPoint& p = *metadata.position;
      exif["Exif.GPSInfo.GPSVersionID"] = "2 3 0 0";
      exif["Exif.GPSInfo.GPSLatitudeRef"] = p.latitude_deg >= 0 ? "N" : "S";
      exif["Exif.GPSInfo.GPSLatitude"] = DegreesMinutesSeconds(p.latitude_deg);
      exif["Exif.GPSInfo.GPSLongitudeRef"] = p.longitude_deg >= 0 ? "E" : "W";
      exif["Exif.GPSInfo.GPSLongitude"] = DegreesMinutesSeconds(p.longitude_deg);
      exif["Exif.GPSInfo.GPSMapDatum"] = "WGS-84";
      xmp["Xmp.drone-dji.GpsLatitude"] = Signed(p.latitude_deg, 9);
      xmp["Xmp.drone-dji.GpsLongitude"] = Signed(p.longitude_deg, 9);
      // Heights above sea level only where the CRS has a vertical datum (core/georeference.h):
      // a made-up altitude would mislead SfM's GPS priors by tens of metres.
      if (metadata.altitude_amsl_m) {
        const double altitude = *metadata.altitude_amsl_m;
        exif["Exif.GPSInfo.GPSAltitudeRef"] = static_cast<uint8_t>(altitude < 0 ? 1 : 0);
        exif["Exif.GPSInfo.GPSAltitude"] = Rational(altitude, 1000);
        xmp["Xmp.drone-dji.AbsoluteAltitude"] = Signed(altitude, 3);
      }
    }
    image->writeMetadata();
  } catch (const Exiv2::AnyError& error) {
    throw Error(jpeg.string() + ": cannot write photo metadata: " + error.what());
  }
}

}  // namespace nook
