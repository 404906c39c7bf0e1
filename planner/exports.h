// Flight-controller and GIS exports of plan.path (field lists: reference/formats.md,
// "Flight-controller mission formats"; docs/flight_path.md documents every file).
//
// Always: waypoints.csv (local proxy-frame coordinates; WGS84 columns filled when the proxy has a
// CRS). With proxy.crs: path.geojson, path.kml (preview: one line per sortie, one point per
// photo), and per sortie mission.kmz (DJI WPML), mission.plan (QGroundControl), mission.waypoints
// (QGC WPL 110), litchi.csv; with several sorties the files are named mission_<k>.kmz etc.
// Flight-controller files hold a sortie's airborne waypoints (the take-off/landing points on the
// ground are the controllers' own take-off and return-to-home).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/mission.h"
#include "core/plan.h"

namespace nook::planner {

struct ExportOptions {
  // Height reference of the geo-referenced files; default flight.height_reference.
  std::optional<HeightReference> height_reference;
  // Throw nook::InputError when the proxy has no CRS (the CSV is still written first).
  bool require_georeference = false;
  int drone_enum = 77;    // WPML droneEnumValue (77: Mavic 3 Enterprise series)
  int payload_enum = 66;  // WPML payloadEnumValue (66: M3E camera)
};

struct ExportSummary {
  std::vector<std::filesystem::path> files;
  bool georeferenced = false;
  std::string message;  // why geo-referenced files were skipped, "" otherwise
  std::vector<std::string> skipped;   // files not written because a sortie breaks a format's limit
  std::vector<std::string> warnings;  // files written with a caveat (Litchi's 99-waypoint blocks)
};

// Writes the exports of plan.path into `dir` (created). Sorties come from plan.stats["sorties"]
// (first/last waypoint), else the whole path is one sortie. Throws nook::Error when a file cannot
// be written, nook::InputError for a missing CRS when required or an EGM96 reference without the
// geoid grid.
ExportSummary WriteFlightExports(const Plan& plan, const Mission& mission, const std::filesystem::path& dir,
                                 const ExportOptions& options = {});

// Waypoints per mission the controllers accept (airborne waypoints of one sortie): DJI WPML
// allows 65535 per wayline (DJI's WPML reference): a sortie over it gets no KMZ. Litchi takes 99
// per upload block and chains longer missions in flight: the file is written with a warning.
// preflight/limits.h holds the same table for `nook check`.
constexpr int kWpmlMaxWaypoints = 65535;
constexpr int kLitchiMaxWaypoints = 99;

// Litchi's CSV header (46 comma-separated names, formats.md).
std::string LitchiHeader();

}  // namespace nook::planner
