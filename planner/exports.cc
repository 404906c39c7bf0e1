#include "planner/exports.h"

#include <zip.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"

namespace nook::planner {
namespace {

// SOURCE_DATE_EPOCH (reproducible-builds.org) when set to seconds in [1980-01-02, 2100): the time
// the KMZ's createTime and its entries' modification times record, so the same plan and epoch
// give the same bytes (issue #18). ZIP's DOS times start in 1980, hence the lower bound.
std::optional<time_t> SourceDateEpoch() {
  const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
  if (!epoch) return std::nullopt;
  char* end = nullptr;
  const long long value = std::strtoll(epoch, &end, 10);
  if (end == epoch || *end != '\0' || value < 315619200 || value >= 4102444800) return std::nullopt;
  return static_cast<time_t>(value);
}

// The KMZ entries' modification time: SOURCE_DATE_EPOCH, else a fixed 2000-01-01 00:00 UTC.
time_t KmzEntryTime() { return SourceDateEpoch().value_or(time_t{946684800}); }

struct Range {
  size_t first = 0, last = 0;
};

std::vector<Range> Sorties(const Plan& plan) {
  std::vector<Range> sorties;
  if (plan.stats.contains("sorties")) {
    for (const auto& s : plan.stats["sorties"]) {
      sorties.push_back({s.at("first_waypoint").get<size_t>(), s.at("last_waypoint").get<size_t>()});
    }
  }
  if (sorties.empty() && !plan.path.empty()) sorties.push_back({0, plan.path.size() - 1});
  return sorties;
}

std::string Num(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

// Heading in WPML's [-180, 180].
double SignedHeading(double heading_deg) {
  double h = std::fmod(heading_deg, 360.0);
  if (h > 180) h -= 360;
  if (h < -180) h += 360;
  return h;
}

// Geodetic position and the selected height of every waypoint.
struct GeoPoint {
  GeodeticPoint wgs84;
  double height_m = 0.0;  // in the selected reference
};

class Geo {
 public:
  // Throws nook::InputError naming proxy.crs when the CRS cannot be used, or naming
  // flight.height_reference when the mission asks for absolute heights the CRS cannot give.
  Geo(const Mission& mission, HeightReference reference)
      : reference_(reference), georeference_(mission.proxy.crs, mission.proxy.offset_m) {
    georeference_.RequireHeight(reference == HeightReference::kEgm96       ? AbsoluteHeight::kEgm96
                                : reference == HeightReference::kEllipsoid ? AbsoluteHeight::kEllipsoid
                                                                           : AbsoluteHeight::kNone);
  }
  // `takeoff_z`: the height of the sortie's take-off point, for relative heights (each sortie
  // is relative to its own take-off site).
  GeoPoint At(const Eigen::Vector3d& p, double takeoff_z) const {
    GeoPoint g;
    g.wgs84 = georeference_.ToWgs84(p);
    switch (reference_) {
      case HeightReference::kRelativeToTakeoff: g.height_m = p.z() - takeoff_z; break;
      case HeightReference::kEgm96: g.height_m = georeference_.Egm96Height(p); break;
      case HeightReference::kEllipsoid: g.height_m = georeference_.EllipsoidalHeight(p); break;
    }
    return g;
  }
  // Height above mean sea level (EGM96) for formats that want one for home (QGC, WPL). Where the CRS
  // gives no absolute heights the mission is relative and the autopilot replaces home with its own
  // fix, so 0 stands for "unknown".
  double Amsl(const Eigen::Vector3d& p) const {
    return georeference_.HasHeight(AbsoluteHeight::kEgm96) ? georeference_.Egm96Height(p) : 0.0;
  }
  HeightReference reference() const { return reference_; }

 private:
  HeightReference reference_;
  Georeference georeference_;
};

// Height of a sortie's take-off point (its first waypoint).
double TakeoffZ(const Plan& plan, const Range& r) { return plan.path[r.first].position_m.z(); }

std::string ReferenceName(HeightReference r) {
  switch (r) {
    case HeightReference::kRelativeToTakeoff: return "relative_to_takeoff";
    case HeightReference::kEgm96: return "egm96";
    case HeightReference::kEllipsoid: return "ellipsoid";
  }
  return "";
}

std::string SortieName(const std::string& stem, const std::string& ext, size_t k, size_t count) {
  return count > 1 ? stem + "_" + std::to_string(k + 1) + ext : stem + ext;
}

std::string WaypointsCsv(const Plan& plan, const std::vector<Range>& sorties, const Geo* geo) {
  std::ostringstream out;
  out << "index,sortie,x_m,y_m,z_m,latitude_deg,longitude_deg,ellipsoidal_height_m,height_m,height_reference,"
         "heading_deg,gimbal_pitch_deg,photo,strip,viewpoint\n";
  for (size_t s = 0; s < sorties.size(); ++s) {
    for (size_t i = sorties[s].first; i <= sorties[s].last; ++i) {
      const Waypoint& w = plan.path[i];
      out << i << ',' << s + 1 << ',' << Num(w.position_m.x(), 4) << ',' << Num(w.position_m.y(), 4) << ','
          << Num(w.position_m.z(), 4) << ',';
      if (geo) {
        const GeoPoint g = geo->At(w.position_m, TakeoffZ(plan, sorties[s]));
        out << Num(g.wgs84.latitude_deg, 10) << ',' << Num(g.wgs84.longitude_deg, 10) << ','
            << (std::isfinite(g.wgs84.ellipsoidal_height_m) ? Num(g.wgs84.ellipsoidal_height_m, 4) : "") << ','
            << Num(g.height_m, 4) << ','
            << ReferenceName(geo->reference()) << ',';
      } else {
        out << ",,," << Num(w.position_m.z() - TakeoffZ(plan, sorties[s]), 4) << ",relative_to_takeoff,";
      }
      out << Num(w.heading_deg, 3) << ',' << Num(w.pitch_deg, 3) << ',' << (w.photo ? 1 : 0) << ',' << w.strip
          << ',' << w.viewpoint << '\n';
    }
  }
  return out.str();
}

std::string GeoJson(const Plan& plan, const std::vector<Range>& sorties, const Geo& geo) {
  nlohmann::ordered_json features = nlohmann::ordered_json::array();
  for (size_t s = 0; s < sorties.size(); ++s) {
    nlohmann::ordered_json coordinates = nlohmann::ordered_json::array();
    for (size_t i = sorties[s].first; i <= sorties[s].last; ++i) {
      const GeoPoint g = geo.At(plan.path[i].position_m, TakeoffZ(plan, sorties[s]));
      coordinates.push_back({g.wgs84.longitude_deg, g.wgs84.latitude_deg, g.height_m});
    }
    features.push_back({{"type", "Feature"},
                        {"properties", {{"kind", "path"}, {"sortie", s + 1}}},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coordinates}}}});
  }
  for (size_t s = 0; s < sorties.size(); ++s) {
    for (size_t i = sorties[s].first; i <= sorties[s].last; ++i) {
      const Waypoint& w = plan.path[i];
      if (!w.photo) continue;
      const GeoPoint g = geo.At(w.position_m, TakeoffZ(plan, sorties[s]));
      features.push_back({{"type", "Feature"},
                          {"properties", {{"kind", "photo"}, {"sortie", s + 1}, {"viewpoint", w.viewpoint},
                                          {"strip", w.strip}, {"heading_deg", w.heading_deg}, {"pitch_deg", w.pitch_deg}}},
                          {"geometry", {{"type", "Point"},
                                        {"coordinates", {g.wgs84.longitude_deg, g.wgs84.latitude_deg, g.height_m}}}}});
    }
  }
  return nlohmann::ordered_json{{"type", "FeatureCollection"}, {"features", features}}.dump(1) + "\n";
}

std::string Kml(const Plan& plan, const std::vector<Range>& sorties, const Geo& geo) {
  // Google Earth: "absolute" is above mean sea level (EGM96); relative heights use relativeToGround.
  const bool absolute = geo.reference() != HeightReference::kRelativeToTakeoff;
  const std::string mode = absolute ? "absolute" : "relativeToGround";
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n"
         "<name>nook flight path</name>\n<Folder><name>path</name>\n";
  auto coords = [&](const Eigen::Vector3d& p, const Range& r) {
    const GeoPoint g = geo.At(p, TakeoffZ(plan, r));
    return Num(g.wgs84.longitude_deg, 10) + "," + Num(g.wgs84.latitude_deg, 10) + "," + Num(g.height_m, 3);
  };
  for (size_t s = 0; s < sorties.size(); ++s) {
    out << "<Placemark><name>sortie " << s + 1 << "</name><LineString><altitudeMode>" << mode
        << "</altitudeMode><coordinates>";
    for (size_t i = sorties[s].first; i <= sorties[s].last; ++i) out << coords(plan.path[i].position_m, sorties[s]) << ' ';
    out << "</coordinates></LineString></Placemark>\n";
  }
  for (size_t s = 0; s < sorties.size(); ++s) {
    for (size_t i = sorties[s].first; i <= sorties[s].last; ++i) {
      const Waypoint& w = plan.path[i];
      if (!w.photo) continue;
      out << "<Placemark><name>" << w.viewpoint << "</name><description>heading " << Num(w.heading_deg, 1)
          << " deg, pitch " << Num(w.pitch_deg, 1) << " deg</description><Point><altitudeMode>" << mode
          << "</altitudeMode><coordinates>" << coords(w.position_m, sorties[s]) << "</coordinates></Point></Placemark>\n";
    }
  }
  out << "</Folder>\n</Document>\n</kml>\n";
  return out.str();
}

// DJI WPML: the airborne waypoints of one sortie (template.kml and waylines.wpml share them).
std::string WpmlPlacemarks(const Plan& plan, const Range& r, const Geo& geo, const Mission& mission, bool waylines) {
  std::ostringstream out;
  int index = 0, action_group = 0;
  for (size_t i = r.first + 1; i < r.last; ++i, ++index) {
    const Waypoint& w = plan.path[i];
    const GeoPoint g = geo.At(w.position_m, TakeoffZ(plan, r));
    const bool in_strip = !w.strip.empty();
    out << "<Placemark>\n<Point><coordinates>" << Num(g.wgs84.longitude_deg, 10) << ','
        << Num(g.wgs84.latitude_deg, 10) << "</coordinates></Point>\n<wpml:index>" << index << "</wpml:index>\n"
        << (waylines ? "<wpml:executeHeight>" : "<wpml:height>") << Num(g.height_m, 3)
        << (waylines ? "</wpml:executeHeight>\n" : "</wpml:height>\n") << "<wpml:waypointSpeed>"
        << Num(in_strip ? mission.flight.speed_mps : mission.flight.transition_speed_mps, 2)
        << "</wpml:waypointSpeed>\n<wpml:waypointHeadingParam><wpml:waypointHeadingMode>smoothTransition"
           "</wpml:waypointHeadingMode><wpml:waypointHeadingAngle>"
        << Num(SignedHeading(w.heading_deg), 2)
        << "</wpml:waypointHeadingAngle><wpml:waypointHeadingPathMode>followBadArc</wpml:waypointHeadingPathMode>"
           "</wpml:waypointHeadingParam>\n<wpml:waypointTurnParam><wpml:waypointTurnMode>"
           "toPointAndStopWithDiscontinuityCurvature</wpml:waypointTurnMode><wpml:waypointTurnDampingDist>0"
           "</wpml:waypointTurnDampingDist></wpml:waypointTurnParam>\n<wpml:useStraightLine>1</wpml:useStraightLine>\n";
    if (w.photo) {
      out << "<wpml:actionGroup><wpml:actionGroupId>" << action_group++ << "</wpml:actionGroupId>"
          << "<wpml:actionGroupStartIndex>" << index << "</wpml:actionGroupStartIndex><wpml:actionGroupEndIndex>"
          << index << "</wpml:actionGroupEndIndex><wpml:actionGroupMode>sequence</wpml:actionGroupMode>"
          << "<wpml:actionTrigger><wpml:actionTriggerType>reachPoint</wpml:actionTriggerType></wpml:actionTrigger>\n"
          << "<wpml:action><wpml:actionId>0</wpml:actionId><wpml:actionActuatorFunc>gimbalRotate"
          << "</wpml:actionActuatorFunc><wpml:actionActuatorFuncParam><wpml:gimbalHeadingYawBase>north"
          << "</wpml:gimbalHeadingYawBase><wpml:gimbalRotateMode>absoluteAngle</wpml:gimbalRotateMode>"
          << "<wpml:gimbalPitchRotateEnable>1</wpml:gimbalPitchRotateEnable><wpml:gimbalPitchRotateAngle>"
          << Num(w.pitch_deg, 2) << "</wpml:gimbalPitchRotateAngle><wpml:gimbalRollRotateEnable>0"
          << "</wpml:gimbalRollRotateEnable><wpml:gimbalRollRotateAngle>0</wpml:gimbalRollRotateAngle>"
          << "<wpml:gimbalYawRotateEnable>0</wpml:gimbalYawRotateEnable><wpml:gimbalYawRotateAngle>0"
          << "</wpml:gimbalYawRotateAngle><wpml:gimbalRotateTimeEnable>0</wpml:gimbalRotateTimeEnable>"
          << "<wpml:gimbalRotateTime>0</wpml:gimbalRotateTime><wpml:payloadPositionIndex>0"
          << "</wpml:payloadPositionIndex></wpml:actionActuatorFuncParam></wpml:action>\n"
          << "<wpml:action><wpml:actionId>1</wpml:actionId><wpml:actionActuatorFunc>takePhoto"
          << "</wpml:actionActuatorFunc><wpml:actionActuatorFuncParam><wpml:fileSuffix>" << w.viewpoint
          << "</wpml:fileSuffix><wpml:payloadPositionIndex>0</wpml:payloadPositionIndex>"
          << "</wpml:actionActuatorFuncParam></wpml:action>\n</wpml:actionGroup>\n";
    }
    out << "</Placemark>\n";
  }
  return out.str();
}

std::string WpmlDocument(const Plan& plan, const Range& r, const Geo& geo, const Mission& mission,
                         const ExportOptions& options, bool waylines) {
  const char* height_mode = geo.reference() == HeightReference::kRelativeToTakeoff ? "relativeToStartPoint"
                            : geo.reference() == HeightReference::kEgm96           ? "EGM96"
                                                                                   : "WGS84";
  const long long now_ms = SourceDateEpoch() ? static_cast<long long>(*SourceDateEpoch()) * 1000
                                             : std::chrono::duration_cast<std::chrono::milliseconds>(
                                                   std::chrono::system_clock::now().time_since_epoch()).count();
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\" "
         "xmlns:wpml=\"http://www.dji.com/wpmz/1.0.2\">\n<Document>\n";
  if (!waylines) out << "<wpml:author>nook</wpml:author><wpml:createTime>" << now_ms << "</wpml:createTime><wpml:updateTime>" << now_ms << "</wpml:updateTime>\n";
  out << "<wpml:missionConfig><wpml:flyToWaylineMode>safely</wpml:flyToWaylineMode><wpml:finishAction>goHome"
         "</wpml:finishAction><wpml:exitOnRCLost>executeLostAction</wpml:exitOnRCLost><wpml:executeRCLostAction>"
         "goBack</wpml:executeRCLostAction><wpml:takeOffSecurityHeight>"
      << Num(std::max(1.5, mission.requirements.min_clearance_m), 1)
      << "</wpml:takeOffSecurityHeight><wpml:globalTransitionalSpeed>" << Num(mission.flight.transition_speed_mps, 2)
      << "</wpml:globalTransitionalSpeed><wpml:globalRTHHeight>"
      << Num(mission.flight.max_altitude_m.value_or(120.0) > 100 ? 100.0 : *mission.flight.max_altitude_m, 1)
      << "</wpml:globalRTHHeight><wpml:droneInfo><wpml:droneEnumValue>" << options.drone_enum
      << "</wpml:droneEnumValue><wpml:droneSubEnumValue>0</wpml:droneSubEnumValue></wpml:droneInfo>"
         "<wpml:payloadInfo><wpml:payloadEnumValue>"
      << options.payload_enum
      << "</wpml:payloadEnumValue><wpml:payloadPositionIndex>0</wpml:payloadPositionIndex></wpml:payloadInfo>"
         "</wpml:missionConfig>\n<Folder>\n";
  if (waylines) {
    out << "<wpml:templateId>0</wpml:templateId><wpml:executeHeightMode>" << height_mode
        << "</wpml:executeHeightMode><wpml:waylineId>0</wpml:waylineId><wpml:autoFlightSpeed>"
        << Num(mission.flight.speed_mps, 2) << "</wpml:autoFlightSpeed>\n";
  } else {
    out << "<wpml:templateType>waypoint</wpml:templateType><wpml:templateId>0</wpml:templateId>"
           "<wpml:waylineCoordinateSysParam><wpml:coordinateMode>WGS84</wpml:coordinateMode><wpml:heightMode>"
        << height_mode << "</wpml:heightMode></wpml:waylineCoordinateSysParam><wpml:autoFlightSpeed>"
        << Num(mission.flight.speed_mps, 2) << "</wpml:autoFlightSpeed>\n";
  }
  out << WpmlPlacemarks(plan, r, geo, mission, waylines) << "</Folder>\n</Document>\n</kml>\n";
  return out.str();
}

void WriteKmz(const std::filesystem::path& path, const std::string& template_kml, const std::string& waylines) {
  WriteFileAtomically(path, [&](const std::filesystem::path& temporary) {
    int error = 0;
    zip_t* archive = zip_open(temporary.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
    if (!archive) throw Error(path.string() + ": cannot create the KMZ (libzip error " + std::to_string(error) + ")");
    auto add = [&](const char* name, const std::string& text) {
      zip_source_t* source = zip_source_buffer(archive, text.data(), text.size(), 0);
      const zip_int64_t index =
          source ? zip_file_add(archive, name, source, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8) : zip_int64_t{-1};
      if (index < 0 || zip_file_set_mtime(archive, static_cast<zip_uint64_t>(index), KmzEntryTime(), 0) < 0) {
        if (source && index < 0) zip_source_free(source);
        const std::string why = zip_strerror(archive);
        zip_discard(archive);
        throw Error(path.string() + ": cannot add " + name + ": " + why);
      }
    };
    add("wpmz/template.kml", template_kml);
    add("wpmz/waylines.wpml", waylines);
    if (zip_close(archive) != 0) {
      const std::string why = zip_strerror(archive);
      zip_discard(archive);
      throw Error(path.string() + ": cannot write the KMZ: " + why);
    }
  });
}

std::string QgcPlan(const Plan& plan, const Range& r, const Geo& geo, const Mission& mission) {
  const int frame = geo.reference() == HeightReference::kRelativeToTakeoff ? 3 : 0;
  const GeodeticPoint home = geo.At(plan.path[r.first].position_m, TakeoffZ(plan, r)).wgs84;
  nlohmann::ordered_json items = nlohmann::ordered_json::array();
  int id = 1;
  auto item = [&](int command, int item_frame, std::vector<nlohmann::ordered_json> params, std::optional<double> altitude) {
    nlohmann::ordered_json j;
    j["autoContinue"] = true;
    j["command"] = command;
    j["doJumpId"] = id++;
    j["frame"] = item_frame;
    j["params"] = params;
    j["type"] = "SimpleItem";
    if (altitude) {
      j["AMSLAltAboveTerrain"] = nullptr;
      j["Altitude"] = *altitude;
      j["AltitudeMode"] = frame == 3 ? 1 : 2;
    }
    items.push_back(j);
  };
  const nlohmann::ordered_json null = nullptr;
  const GeoPoint first = geo.At(plan.path[r.first + 1].position_m, TakeoffZ(plan, r));
  item(22, frame, {0, 0, 0, null, first.wgs84.latitude_deg, first.wgs84.longitude_deg, first.height_m}, first.height_m);
  for (size_t i = r.first + 1; i < r.last; ++i) {
    const Waypoint& w = plan.path[i];
    const GeoPoint g = geo.At(w.position_m, TakeoffZ(plan, r));
    item(16, frame, {w.photo ? mission.flight.photo_stop_s : 0.0, 0, 0, w.heading_deg, g.wgs84.latitude_deg,
                     g.wgs84.longitude_deg, g.height_m}, g.height_m);
    if (w.photo) {
      item(1000, 2, {w.pitch_deg, w.heading_deg, null, null, 0, 0, 0}, std::nullopt);
      item(2000, 2, {0, 0, 1, 0, 0, 0, 0}, std::nullopt);
    }
  }
  item(20, 2, {0, 0, 0, 0, 0, 0, 0}, std::nullopt);
  nlohmann::ordered_json doc;
  doc["fileType"] = "Plan";
  doc["geoFence"] = {{"circles", nlohmann::ordered_json::array()}, {"polygons", nlohmann::ordered_json::array()}, {"version", 2}};
  doc["groundStation"] = "QGroundControl";
  doc["mission"] = {{"cruiseSpeed", mission.flight.transition_speed_mps},
                    {"firmwareType", 12},
                    {"hoverSpeed", mission.flight.speed_mps},
                    {"items", items},
                    {"plannedHomePosition", {home.latitude_deg, home.longitude_deg, geo.Amsl(plan.path[r.first].position_m)}},
                    {"vehicleType", 2},
                    {"version", 2}};
  doc["rallyPoints"] = {{"points", nlohmann::ordered_json::array()}, {"version", 2}};
  doc["version"] = 1;
  return doc.dump(4) + "\n";
}

std::string Wpl(const Plan& plan, const Range& r, const Geo& geo, const Mission& mission) {
  const int frame = geo.reference() == HeightReference::kRelativeToTakeoff ? 3 : 0;
  std::ostringstream out;
  out << "QGC WPL 110\n";
  int index = 0;
  auto row = [&](int current, int row_frame, int command, double p1, double p2, double p3, double p4, double lat,
                 double lon, double alt) {
    out << index++ << '\t' << current << '\t' << row_frame << '\t' << command << '\t' << Num(p1, 6) << '\t'
        << Num(p2, 6) << '\t' << Num(p3, 6) << '\t' << Num(p4, 6) << '\t' << Num(lat, 10) << '\t' << Num(lon, 10)
        << '\t' << Num(alt, 6) << "\t1\n";
  };
  const GeodeticPoint home = geo.At(plan.path[r.first].position_m, TakeoffZ(plan, r)).wgs84;
  row(1, 0, 16, 0, 0, 0, 0, home.latitude_deg, home.longitude_deg, geo.Amsl(plan.path[r.first].position_m));
  const GeoPoint first = geo.At(plan.path[r.first + 1].position_m, TakeoffZ(plan, r));
  row(0, frame, 22, 0, 0, 0, 0, first.wgs84.latitude_deg, first.wgs84.longitude_deg, first.height_m);
  for (size_t i = r.first + 1; i < r.last; ++i) {
    const Waypoint& w = plan.path[i];
    const GeoPoint g = geo.At(w.position_m, TakeoffZ(plan, r));
    row(0, frame, 16, w.photo ? mission.flight.photo_stop_s : 0.0, 0, 0, w.heading_deg, g.wgs84.latitude_deg,
        g.wgs84.longitude_deg, g.height_m);
    if (w.photo) {
      row(0, 2, 1000, w.pitch_deg, w.heading_deg, 0, 0, 0, 0, 0);
      row(0, 2, 2000, 0, 0, 1, 0, 0, 0, 0);
    }
  }
  row(0, 2, 20, 0, 0, 0, 0, 0, 0, 0);
  return out.str();
}

std::string Litchi(const Plan& plan, const Range& r, const Geo& geo, const Mission& mission) {
  std::ostringstream out;
  out << LitchiHeader() << '\n';
  for (size_t i = r.first + 1; i < r.last; ++i) {
    const Waypoint& w = plan.path[i];
    // Litchi heights are above take-off (altitudemode 0) whatever the export reference.
    const double height = w.position_m.z() - plan.path[r.first].position_m.z();
    const GeoPoint g = geo.At(w.position_m, TakeoffZ(plan, r));
    out << Num(g.wgs84.latitude_deg, 10) << ',' << Num(g.wgs84.longitude_deg, 10) << ',' << Num(height, 3) << ','
        << Num(w.heading_deg, 2) << ",0,0,2," << Num(w.pitch_deg, 2);
    for (int a = 0; a < 15; ++a) {
      if (w.photo && a == 0) out << ",0," << static_cast<int>(1000 * mission.flight.photo_stop_s);
      else if (w.photo && a == 1) out << ",1,0";
      else out << ",-1,0";
    }
    out << ",0," << Num(w.strip.empty() ? mission.flight.transition_speed_mps : mission.flight.speed_mps, 2)
        << ",0,0,0,0,-1,-1\n";
  }
  return out.str();
}

}  // namespace

std::string LitchiHeader() {
  std::string header = "latitude,longitude,altitude(m),heading(deg),curvesize(m),rotationdir,gimbalmode,gimbalpitchangle";
  for (int a = 1; a <= 15; ++a) header += ",actiontype" + std::to_string(a) + ",actionparam" + std::to_string(a);
  return header + ",altitudemode,speed(m/s),poi_latitude,poi_longitude,poi_altitude(m),poi_altitudemode,"
                  "photo_timeinterval,photo_distinterval";
}

ExportSummary WriteFlightExports(const Plan& plan, const Mission& mission, const std::filesystem::path& dir,
                                 const ExportOptions& options) {
  CreateDirectories(dir);
  ExportSummary summary;
  const std::vector<Range> sorties = Sorties(plan);
  for (const Range& r : sorties) {
    NOOK_CHECK(r.first <= r.last && r.last < plan.path.size()) << "sortie range outside plan.path";
  }
  const HeightReference reference = options.height_reference.value_or(mission.flight.height_reference);
  std::unique_ptr<Geo> geo;
  if (!mission.proxy.crs.empty() && !plan.path.empty()) geo = std::make_unique<Geo>(mission, reference);
  auto write = [&](const std::string& name, const std::string& text) {
    WriteFileAtomically(dir / name, text);
    summary.files.push_back(dir / name);
  };
  write("waypoints.csv", WaypointsCsv(plan, sorties, geo.get()));
  if (!geo) {
    summary.message = plan.path.empty() ? "the plan has no path: only waypoints.csv written"
                                        : "proxy.crs is not set: geo-referenced exports (path.geojson, path.kml, "
                                          "mission.kmz, mission.plan, mission.waypoints, litchi.csv) need a CRS; "
                                          "wrote waypoints.csv in local coordinates only";
    if (options.require_georeference && !plan.path.empty()) throw InputError(mission.file.string() + ": " + summary.message);
    return summary;
  }
  summary.georeferenced = true;
  write("path.geojson", GeoJson(plan, sorties, *geo));
  write("path.kml", Kml(plan, sorties, *geo));
  for (size_t s = 0; s < sorties.size(); ++s) {
    if (sorties[s].last < sorties[s].first + 2) continue;  // no airborne waypoint
    const int airborne = static_cast<int>(sorties[s].last - sorties[s].first) - 1;
    auto over_limit = [&](const std::string& file, const char* format, int limit) {
      if (airborne <= limit) return false;
      summary.skipped.push_back(file + ": sortie " + std::to_string(s + 1) + " has " + std::to_string(airborne) +
                                " waypoints, " + format + " takes at most " + std::to_string(limit) +
                                " (set flight.max_waypoints to " + std::to_string(limit) + " to split the sorties)");
      return true;
    };
    const std::string kmz_name = SortieName("mission", ".kmz", s, sorties.size());
    if (!over_limit(kmz_name, "DJI WPML", kWpmlMaxWaypoints)) {
      WriteKmz(dir / kmz_name, WpmlDocument(plan, sorties[s], *geo, mission, options, false),
               WpmlDocument(plan, sorties[s], *geo, mission, options, true));
      summary.files.push_back(dir / kmz_name);
    }
    write(SortieName("mission", ".plan", s, sorties.size()), QgcPlan(plan, sorties[s], *geo, mission));
    write(SortieName("mission", ".waypoints", s, sorties.size()), Wpl(plan, sorties[s], *geo, mission));
    const std::string litchi_name = SortieName("litchi", ".csv", s, sorties.size());
    write(litchi_name, Litchi(plan, sorties[s], *geo, mission));
    if (airborne > kLitchiMaxWaypoints) {
      summary.warnings.push_back(litchi_name + ": sortie " + std::to_string(s + 1) + " has " + std::to_string(airborne) +
                                 " waypoints; Litchi (4.24 and later) uploads it in blocks of " +
                                 std::to_string(kLitchiMaxWaypoints) +
                                 " chained in flight, with the RC link needed at each block (flight.max_waypoints: " +
                                 std::to_string(kLitchiMaxWaypoints) + " splits the sorties instead)");
    }
  }
  return summary;
}

}  // namespace nook::planner
