#include "core/point_cloud_io.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/point_cloud_readers.h"
#include "core/tile_formats.h"

namespace nook {
namespace point_cloud_internal {

void Fail(const std::filesystem::path& path, const std::string& place, const std::string& message) {
  throw InputError(path.string() + ": " + place + ": " + message);
}

std::size_t PointSink::VoxelKeyHash::operator()(const VoxelKey& key) const {
  // Mixes the three indices (the constants of splitmix64) so neighbouring voxels spread.
  std::uint64_t h = static_cast<std::uint64_t>(key.i) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(key.j) + 0xBF58476D1CE4E5B9ull + (h << 6) + (h >> 2);
  h ^= static_cast<std::uint64_t>(key.k) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
  return static_cast<std::size_t>(h);
}

PointSink::PointSink(const PointCloudReadOptions& options, std::string name, std::string place,
                     const Eigen::Vector3d& offset_m, std::optional<Eigen::Vector3d> origin_m, bool normals,
                     bool colors, PointCloudReport* report)
    : options_(options),
      name_(std::move(name)),
      place_(std::move(place)),
      offset_m_(offset_m),
      normals_(normals),
      colors_(colors),
      report_(report) {
  if (origin_m) {
    cloud_.origin_m = *origin_m;
    origin_set_ = true;
  }
}

void PointSink::Reserve(std::int64_t n) {
  if (options_.voxel_m || options_.extent || n <= 0) return;
  const auto count = static_cast<std::size_t>(std::min<std::int64_t>(n, options_.max_points));
  cloud_.positions.reserve(count);
  if (normals_) cloud_.normals.reserve(count);
  if (colors_) cloud_.colors.reserve(count);
}

void PointSink::CheckRoom(std::int64_t index) const {
  if (static_cast<std::int64_t>(cloud_.positions.size()) >= options_.max_points) {
    Fail(name_, place_ + " " + std::to_string(index),
         "more than max_points = " + std::to_string(options_.max_points) +
             " points kept (the limit of PointCloudReadOptions::max_points; thin with voxel_m or clip with extent)");
  }
}

void PointSink::Add(std::int64_t index, const Eigen::Vector3d& p, const Eigen::Vector3f& normal,
                    const Eigen::Vector3f& color) {
  if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    std::ostringstream where;
    where.precision(17);
    where << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    Fail(name_, place_ + " " + std::to_string(index),
         "coordinates " + where.str() + " are not finite or beyond +-1e8 (kMaxCrsCoordinateM)");
  }
  if (options_.extent && !options_.extent->contains(p)) {
    ++report_->points_outside_extent;
    return;
  }
  const Eigen::Vector3d p_in_proxy = p - offset_m_;
  if (!origin_set_) {
    cloud_.origin_m = p_in_proxy.array().round().matrix();
    origin_set_ = true;
  }
  Keep(index, p_in_proxy, normal, color);
}

void PointSink::Keep(std::int64_t index, const Eigen::Vector3d& p_in_proxy, const Eigen::Vector3f& normal,
                     const Eigen::Vector3f& color) {
  const auto store = [&] {
    CheckRoom(index);
    cloud_.positions.push_back((p_in_proxy - cloud_.origin_m).cast<float>());
    if (normals_) cloud_.normals.push_back(normal);
    if (colors_) cloud_.colors.push_back(color);
  };
  if (!options_.voxel_m) {
    store();
    return;
  }
  // The voxel of the file's coordinates: the grid stays put whatever offset_m is.
  const Eigen::Vector3d cell = ((p_in_proxy + offset_m_) / *options_.voxel_m).array().floor().matrix();
  const VoxelKey key{static_cast<std::int64_t>(cell.x()), static_cast<std::int64_t>(cell.y()),
                     static_cast<std::int64_t>(cell.z())};
  const auto [it, inserted] = voxel_index_.try_emplace(key, static_cast<std::int64_t>(cloud_.positions.size()));
  if (inserted) {
    store();
    if (options_.voxel_pick == VoxelPick::kMean) voxel_sums_.emplace_back();
  }
  if (options_.voxel_pick == VoxelPick::kFirst) return;
  VoxelSum& sum = voxel_sums_[it->second];
  sum.position += p_in_proxy - cloud_.origin_m;
  if (normals_) sum.normal += normal.cast<double>();
  if (colors_) sum.color += color.cast<double>();
  ++sum.count;
}

PointCloud PointSink::Finish() {
  for (std::size_t v = 0; v < voxel_sums_.size(); ++v) {
    const VoxelSum& sum = voxel_sums_[v];
    const double n = static_cast<double>(sum.count);
    cloud_.positions[v] = (sum.position / n).cast<float>();
    if (normals_) {
      // Opposed normals can cancel: keep the first point's then.
      if (sum.normal.norm() > 1e-9 * n) cloud_.normals[v] = sum.normal.normalized().cast<float>();
    }
    if (colors_) cloud_.colors[v] = (sum.color / n).cast<float>();
  }
  voxel_sums_ = {};
  voxel_index_ = {};
  report_->points_kept = cloud_.NumPoints();
  return std::move(cloud_);
}

const char* ChunkedInput::Take(std::size_t n) {
  if (end_ - begin_ < n && !Fill(n)) return nullptr;
  const char* data = buffer_.data() + begin_;
  begin_ += n;
  return data;
}

int ChunkedInput::Peek() {
  if (begin_ == end_ && !Fill(1)) return -1;
  return static_cast<unsigned char>(buffer_[begin_]);
}

bool ChunkedInput::Fill(std::size_t n) {
  if (buffer_.size() < std::max(n, chunk_bytes_)) buffer_.resize(std::max(n, chunk_bytes_));
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
  while (end_ < n) {
    stream_->read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
    const auto got = static_cast<std::size_t>(stream_->gcount());
    if (got == 0) return false;
    end_ += got;
  }
  return true;
}

}  // namespace point_cloud_internal

namespace {

using point_cloud_internal::Fail;
using point_cloud_internal::PointSink;

PntsTile ReadPntsFile(const std::filesystem::path& path) {
  return ParsePnts(ReadFile(path, kMaxMeshBytes), path.string());
}

PointCloudFileInfo PntsInfo(const PntsTile& tile) {
  PointCloudFileInfo info;
  info.format = PointCloudFormat::kPnts;
  info.version = "1";
  info.point_count = static_cast<std::int64_t>(tile.positions.size());
  info.has_normals = !tile.normals.empty();
  info.has_colors = !tile.colors.empty();
  if (!tile.positions.empty()) {
    Eigen::AlignedBox3d bounds;
    for (const Eigen::Vector3d& p : tile.positions) bounds.extend(p);
    info.bounds = bounds;
  }
  return info;
}

// The first bytes of a file, for telling the formats apart.
std::string FirstBytes(const std::filesystem::path& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": point cloud file cannot be opened for reading");
  std::string bytes(n, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(n));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

std::optional<PointCloudFormat> SniffPointCloud(const std::string& first) {
  if (first.rfind("LASF", 0) == 0) return PointCloudFormat::kLas;
  if (first.rfind("pnts", 0) == 0) return PointCloudFormat::kPnts;
  if (first.rfind("ply\n", 0) == 0 || first.rfind("ply\r", 0) == 0) return PointCloudFormat::kPly;
  return std::nullopt;
}

PointCloudFormat FormatOf(const std::filesystem::path& path) {
  CheckRegularFile(path, "point cloud file", std::numeric_limits<std::uintmax_t>::max());
  const std::optional<PointCloudFormat> format = SniffPointCloud(FirstBytes(path, 4));
  if (!format) {
    Fail(path, "first bytes",
         "not a point cloud: a LAS file starts with \"LASF\", a PLY with \"ply\", a pnts with \"pnts\"");
  }
  return *format;
}

void CopyHeader(const PointCloudFileInfo& info, PointCloudReport* report) {
  report->format = info.format;
  report->version = info.version;
  report->las_point_format = info.las_point_format;
  report->crs = info.crs;
  report->crs_source = info.crs_source;
  report->crs_unit_m = info.crs_unit_m;
  report->points_in_file = info.point_count;
  report->has_normals = info.has_normals;
  report->has_colors = info.has_colors;
  report->ply_faces = info.ply_faces;
}

// A header's count refused before reading when nothing could drop points.
void CheckCount(const std::filesystem::path& path, const char* place, std::int64_t count,
                const PointCloudReadOptions& options) {
  if (!options.voxel_m && !options.extent && count > options.max_points) {
    Fail(path, place,
         std::to_string(count) + " points, more than max_points = " + std::to_string(options.max_points) +
             " (the limit of PointCloudReadOptions::max_points; thin with voxel_m or clip with extent)");
  }
}

PointCloud LoadLas(const std::filesystem::path& path, const PointCloudReadOptions& options, PointCloudReport* report) {
  const point_cloud_internal::LasFile las = point_cloud_internal::ReadLasHeader(path);
  if (las.laszip) {
    Fail(path, "LAS header",
         "a compressed LAZ file: not read, as Debian packages no LASzip. Decompress it first, e.g. `pdal translate " +
             path.filename().string() + " out.las` or `las2las -i " + path.filename().string() + " -o out.las`");
  }
  CopyHeader(las.info, report);
  CheckCount(path, "LAS header", las.info.point_count, options);
  const Eigen::Vector3d centre = las.info.bounds->center();
  const Eigen::Vector3d offset_m =
      options.offset_m.value_or(Eigen::Vector3d(std::round(centre.x()), std::round(centre.y()), 0.0));
  PointSink sink(options, path.string(), "LAS point", offset_m, (centre - offset_m).array().round().matrix(), false,
                 las.info.has_colors, report);
  report->offset_m = offset_m;
  sink.Reserve(las.info.point_count);
  point_cloud_internal::ReadLasPoints(path, las, options, report, &sink);
  return sink.Finish();
}

PointCloud LoadPly(const std::filesystem::path& path, const PointCloudReadOptions& options, PointCloudReport* report) {
  PointCloudFileInfo info;
  auto ply = point_cloud_internal::ReadPlyHeader(path, &info);
  CopyHeader(info, report);
  CheckCount(path, "PLY header", info.point_count, options);
  const Eigen::Vector3d offset_m = options.offset_m.value_or(Eigen::Vector3d::Zero());
  report->offset_m = offset_m;
  PointSink sink(options, path.string(), "PLY vertex", offset_m, std::nullopt, info.has_normals, info.has_colors,
                 report);
  if (point_cloud_internal::PlyVertexCountChecked(*ply)) sink.Reserve(info.point_count);
  point_cloud_internal::ReadPlyPoints(ply.get(), report, &sink);
  return sink.Finish();
}

PointCloud LoadPnts(const std::filesystem::path& path, const PointCloudReadOptions& options, PointCloudReport* report) {
  const PntsTile tile = ReadPntsFile(path);
  CopyHeader(PntsInfo(tile), report);
  CheckCount(path, "pnts", report->points_in_file, options);
  const Eigen::Vector3d offset_m = options.offset_m.value_or(Eigen::Vector3d::Zero());
  report->offset_m = offset_m;
  PointSink sink(options, path.string(), "pnts point", offset_m, std::nullopt, report->has_normals, report->has_colors,
                 report);
  sink.Reserve(report->points_in_file);
  const Eigen::Vector3f none = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < tile.positions.size(); ++i) {
    sink.Add(static_cast<std::int64_t>(i), tile.positions[i], tile.normals.empty() ? none : tile.normals[i],
             tile.colors.empty() ? none : tile.colors[i]);
  }
  report->points_read = report->points_in_file;
  return sink.Finish();
}

std::string ShortCrs(const std::string& crs) {
  if (crs.empty()) return "no CRS";
  if (crs.size() <= 48) return crs;
  return crs.substr(0, 45) + "...";
}

}  // namespace

const char* PointCloudFormatName(PointCloudFormat format) {
  switch (format) {
    case PointCloudFormat::kLas: return "LAS";
    case PointCloudFormat::kPly: return "PLY";
    case PointCloudFormat::kPnts: return "pnts";
  }
  return "?";
}

void PointCloudReadOptions::Check() const {
  const auto fail = [](const std::string& message) { throw InputError(message); };
  if (voxel_m && !(std::isfinite(*voxel_m) && *voxel_m >= kMinPointCloudVoxelM && *voxel_m <= 1e4)) {
    std::ostringstream value;
    value << *voxel_m;
    fail("voxel_m = " + value.str() + ": must be a length from 1e-4 m (kMinPointCloudVoxelM) to 1e4 m");
  }
  if (extent &&
      (extent->min().hasNaN() || extent->max().hasNaN() || (extent->min().array() > extent->max().array()).any())) {
    fail("extent: its min must be at most its max on every axis (and not NaN)");
  }
  if (offset_m && (!offset_m->allFinite() || offset_m->cwiseAbs().maxCoeff() > kMaxCrsCoordinateM)) {
    fail("offset_m: must be three finite numbers within +-1e8 (kMaxCrsCoordinateM)");
  }
  for (int c : drop_classes) {
    if (c < 0 || c > 255) fail("drop_classes: " + std::to_string(c) + " is not a LAS classification (0 to 255)");
  }
  if (max_points < 0 || max_points > kMaxPointCloudPoints) {
    fail("max_points = " + std::to_string(max_points) +
         ": must be from 0 to kMaxPointCloudPoints = " + std::to_string(kMaxPointCloudPoints));
  }
  if (chunk_points < 1 || chunk_points > (1 << 24)) {
    fail("chunk_points = " + std::to_string(chunk_points) + ": must be from 1 to 16777216");
  }
}

std::string PointCloudReport::BriefReport() const {
  std::ostringstream out;
  out << PointCloudFormatName(format) << " " << version;
  if (las_point_format >= 0) out << " point format " << las_point_format;
  out << ", " << ShortCrs(crs);
  if (!crs_source.empty()) out << " (" << crs_source << ")";
  out << ": " << points_in_file << " points in file, " << points_read << " read";
  if (points_dropped_class > 0) out << ", " << points_dropped_class << " dropped by class";
  if (points_outside_extent > 0) out << ", " << points_outside_extent << " outside the extent";
  if (voxel_m) out << ", " << *voxel_m << " m voxels (" << (voxel_pick == VoxelPick::kMean ? "mean" : "first") << ")";
  out << " -> " << points_kept << " points";
  if (ply_faces > 0) out << " (the PLY has " << ply_faces << " faces: a mesh; its vertices were read as points)";
  return out.str();
}

PointCloudFileInfo ReadPointCloudInfo(const std::filesystem::path& path) {
  switch (FormatOf(path)) {
    case PointCloudFormat::kLas: return point_cloud_internal::ReadLasHeader(path).info;
    case PointCloudFormat::kPly: {
      PointCloudFileInfo info;
      (void)point_cloud_internal::ReadPlyHeader(path, &info);
      return info;
    }
    case PointCloudFormat::kPnts: return PntsInfo(ReadPntsFile(path));
  }
  return {};
}

bool IsPointCloudFile(const std::filesystem::path& path) {
  CheckRegularFile(path, "model file", std::numeric_limits<std::uintmax_t>::max());
  const std::optional<PointCloudFormat> format = SniffPointCloud(FirstBytes(path, 4));
  if (!format) return false;
  if (*format != PointCloudFormat::kPly) return true;
  try {
    PointCloudFileInfo info;
    (void)point_cloud_internal::ReadPlyHeader(path, &info);
    return info.ply_faces == 0 && info.point_count > 0;
  } catch (const InputError&) {
    return false;  // not a PLY nook reads as points; the mesh reader will say why
  }
}

PointCloud LoadPointCloud(const std::filesystem::path& path, const PointCloudReadOptions& options,
                          PointCloudReport* report) {
  options.Check();
  PointCloudReport local;
  PointCloudReport* out = report ? report : &local;
  *out = {};
  out->voxel_m = options.voxel_m;
  out->voxel_pick = options.voxel_pick;
  switch (FormatOf(path)) {
    case PointCloudFormat::kLas: return LoadLas(path, options, out);
    case PointCloudFormat::kPly: return LoadPly(path, options, out);
    case PointCloudFormat::kPnts: return LoadPnts(path, options, out);
  }
  return {};
}

}  // namespace nook
