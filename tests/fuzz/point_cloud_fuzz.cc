// Fuzzes the point-cloud readers: the first byte picks the format (LAS, PLY, pnts) and the
// options (voxel thinning or not, a class filter), the rest is the file -> ReadPointCloudInfo,
// IsPointCloudFile and LoadPointCloud (header, VLR/EVLR and GeoKey/WKT parsing, chunked point
// decoding, PLY header and body, the pnts feature table).
#include "core/error.h"
#include "core/point_cloud_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {".las", ".ply", ".pnts"};
  const auto path = nook::fuzz::WriteInput(std::string("cloud") + kExtensions[data[0] % 3], data + 1, size - 1);
  nook::PointCloudReadOptions options;
  if (data[0] & 0x10) options.voxel_m = 0.5;
  if (data[0] & 0x20) options.voxel_pick = nook::VoxelPick::kFirst;
  if (data[0] & 0x40) options.drop_classes = {7, 18};
  options.max_points = 1'000'000;  // the fuzzer's memory limit, not the reader's
  options.chunk_points = 7;        // several chunks even for tiny inputs
  try {
    (void)nook::IsPointCloudFile(path);
    (void)nook::ReadPointCloudInfo(path);
  } catch (const nook::InputError&) {
  }
  try {
    (void)nook::LoadPointCloud(path, options);
  } catch (const nook::InputError&) {
  }
  return 0;
}
