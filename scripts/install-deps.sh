#!/usr/bin/env bash
# Installs the Debian 12 packages nook builds and tests with. Idempotent: apt-get skips what is there.
# Lean on purpose: the split OpenCV packages instead of libopencv-dev (which pulls VTK, Qt and more).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkgconf git
  python3-glad                     # GL loader generator, one function table per context (glad2 --mx)
  libembree-dev libtbb-dev         # ray casting
  libosmesa6-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libgl-dev   # off-screen OpenGL
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-stitching-dev
  libopencv-features2d-dev         # tests: SIFT matches of rendered photos against the true geometry
  libassimp-dev libeigen3-dev
  libproj-dev proj-bin proj-data   # georeference (cs2cs for tests)
  libgdal-dev gdal-bin             # GeoTIFF, OGR checks in tests; DEM terrain proxies
  libopenscenegraph-dev openscenegraph   # OSGB tile sets (the osgb plugin is in openscenegraph)
  libcgal-dev                      # point cloud -> proxy surface (alpha wrap, Poisson, advancing front)
  nlohmann-json3-dev libcli11-dev libzip-dev
  libexiv2-dev                     # EXIF GPS + DJI XMP in rendered JPEGs
  libgtest-dev libgmock-dev
  colmap libsqlite3-dev            # nook rehearse (CPU SfM, its database); tests: model_converter
  unzip zlib1g-dev                 # tests unzip the DJI KMZ; zlib compresses the report PNGs
  clang libclang-rt-14-dev lld     # scripts/sanitize.sh, scripts/fuzz.sh: ASan, UBSan, libFuzzer runtimes
  slurmctld slurmd slurm-client munge   # apps/slurm_array: nook submit slurm on a single-node cluster
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
