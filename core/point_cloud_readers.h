// Internal to core/point_cloud_io.cc, core/las_reader.cc and core/ply_points.cc (not a public
// header): the pieces the LAS and PLY readers share, and their entry points.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/point_cloud.h"
#include "core/point_cloud_io.h"

namespace nook::point_cloud_internal {

// Where points go once decoded: clipped to options.extent, thinned on options.voxel_m, stored in
// the proxy frame (file coordinates less offset_m) relative to origin_m. Memory grows with the
// points or voxels kept, never with the points offered.
class PointSink {
 public:
  // `place` names a point in messages ("LAS point"); `origin_m` absent: the first point kept,
  // rounded to whole units. `report` is updated (points_outside_extent, points_kept).
  PointSink(const PointCloudReadOptions& options, std::string name, std::string place, const Eigen::Vector3d& offset_m,
            std::optional<Eigen::Vector3d> origin_m, bool normals, bool colors, PointCloudReport* report);

  // Point `index` of the file at `p` (file coordinates); normal and colour are read only when the
  // sink was made with them. Throws nook::InputError for a point that is not finite or beyond
  // +-kMaxCrsCoordinateM, and when more than options.max_points are kept.
  void Add(std::int64_t index, const Eigen::Vector3d& p, const Eigen::Vector3f& normal, const Eigen::Vector3f& color);
  // Room for n points when no clipping or thinning can drop any.
  void Reserve(std::int64_t n);
  PointCloud Finish();

 private:
  struct VoxelKey {
    std::int64_t i, j, k;
    bool operator==(const VoxelKey& other) const { return i == other.i && j == other.j && k == other.k; }
  };
  struct VoxelKeyHash {
    std::size_t operator()(const VoxelKey& key) const;
  };
  // Running sums of a voxel's points (kMean), relative to origin_m.
  struct VoxelSum {
    Eigen::Vector3d position = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero(),
                    color = Eigen::Vector3d::Zero();
    std::int64_t count = 0;
  };
  void Keep(std::int64_t index, const Eigen::Vector3d& p_in_proxy, const Eigen::Vector3f& normal,
            const Eigen::Vector3f& color);
  void CheckRoom(std::int64_t index) const;

  const PointCloudReadOptions& options_;
  std::string name_, place_;
  Eigen::Vector3d offset_m_;
  bool origin_set_ = false;
  bool normals_, colors_;
  PointCloudReport* report_;
  PointCloud cloud_;
  std::unordered_map<VoxelKey, std::int64_t, VoxelKeyHash> voxel_index_;  // -> index into the kept points
  std::vector<VoxelSum> voxel_sums_;                                      // kMean only
};

// Reads a file in pieces of at most a chunk, so that the readers' memory stays bounded.
class ChunkedInput {
 public:
  ChunkedInput(std::ifstream* stream, std::size_t chunk_bytes) : stream_(stream), chunk_bytes_(chunk_bytes) {}
  // A pointer to the next n bytes (n <= chunk size), or nullptr when the file ends first.
  const char* Take(std::size_t n);
  // The next byte without taking it; -1 at the end.
  int Peek();
  std::size_t BufferBytes() const { return buffer_.capacity(); }

 private:
  bool Fill(std::size_t n);
  std::ifstream* stream_;
  std::size_t chunk_bytes_;
  std::vector<char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
};

// LAS: the header, VLRs and EVLRs, checked against the file (info filled), and the points.
struct LasFile {
  PointCloudFileInfo info;
  std::uint64_t file_bytes = 0, point_offset = 0;
  bool laszip = false;  // compression bits or a LASzip VLR
};
LasFile ReadLasHeader(const std::filesystem::path& path);
void ReadLasPoints(const std::filesystem::path& path, const LasFile& las, const PointCloudReadOptions& options,
                   PointCloudReport* report, PointSink* sink);

// PLY: the header (info filled: vertex count, normals, colours, faces) and the vertices.
struct PlyFile;
struct PlyFileDeleter {
  void operator()(PlyFile* file) const;
};
std::unique_ptr<PlyFile, PlyFileDeleter> ReadPlyHeader(const std::filesystem::path& path, PointCloudFileInfo* info);
void ReadPlyPoints(PlyFile* ply, PointCloudReport* report, PointSink* sink);
// Whether the PLY can be checked against its size before reading (binary, vertex element first,
// no lists): then sink->Reserve is safe.
bool PlyVertexCountChecked(const PlyFile& ply);

// "<file>: <place>: <message>"
[[noreturn]] void Fail(const std::filesystem::path& path, const std::string& place, const std::string& message);

}  // namespace nook::point_cloud_internal
