#!/usr/bin/env bash
# Rehearsal of a photogrammetry run on rendered images: renders 20-40 photos of a textured bundled
# proxy at ~1600 px, runs COLMAP's CPU sparse reconstruction with the known intrinsics, aligns the
# model to the true camera centres with a similarity transform and reports the share of registered
# images and the camera-centre error relative to the mean camera distance.
#
# usage: bench/colmap_reconstruction.sh [MISSION.json] [WORK_DIR]
#   defaults: assets/tower/mission.json, build/colmap_rehearsal. Needs a built nook and colmap.
set -euo pipefail
cd "$(dirname "$0")/.."
mission=${1:-assets/tower/mission.json}
work=${2:-build/colmap_rehearsal}
nook=./build/apps/nook
rm -rf "$work"
mkdir -p "$work"

# An orbit of the proxy gives evenly spread, convergent views; keep about 30 of them.
$nook baseline orbit "$mission" --out "$work/plan" >/dev/null
count=$(/usr/bin/python3 -c "import json,sys; p=json.load(open('$work/plan/plan.json')); print(sum(len(s['viewpoints']) for s in p['strips']))")
every=$(( (count + 29) / 30 ))
$nook render "$work/plan/plan.json" --out "$work/render" --width 1600 --shard 0/$every --no-overview >/dev/null
images=$(ls "$work/render/images" | wc -l)
echo "rendered $images of $count planned images (every ${every}th) at 1600 px"

# Known intrinsics from the rendered set (PINHOLE fx fy cx cy).
read -r _ model width height fx fy cx cy < <(grep -v '^#' "$work/render/colmap/cameras.txt" | head -1)
db="$work/database.db"
colmap feature_extractor --database_path "$db" --image_path "$work/render/images" \
  --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 \
  --ImageReader.camera_params "$fx,$fy,$cx,$cy" --SiftExtraction.use_gpu 0 >"$work/features.log" 2>&1
colmap exhaustive_matcher --database_path "$db" --SiftMatching.use_gpu 0 >"$work/matching.log" 2>&1
mkdir -p "$work/sparse"
colmap mapper --database_path "$db" --image_path "$work/render/images" --output_path "$work/sparse" \
  --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0 --Mapper.ba_refine_extra_params 0 \
  >"$work/mapper.log" 2>&1
best=$(ls -d "$work"/sparse/*/ | head -1)

# True camera centres (proxy frame) for the similarity alignment.
/usr/bin/python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
cams = json.load(open(f"{work}/render/cameras.json"))
with open(f"{work}/ref_centres.txt", "w") as out:
    for image in cams["images"]:
        x, y, z = image["position_m"]
        out.write(f"{image['name']} {x:.6f} {y:.6f} {z:.6f}\n")
PY
mkdir -p "$work/aligned"
colmap model_aligner --input_path "$best" --output_path "$work/aligned" --ref_images_path "$work/ref_centres.txt" \
  --ref_is_gps 0 --alignment_type custom --robust_alignment 1 --robust_alignment_max_error 1.0 \
  >"$work/aligner.log" 2>&1
colmap model_converter --input_path "$work/aligned" --output_path "$work/aligned" --output_type TXT >/dev/null 2>&1

/usr/bin/python3 - "$work" "$images" <<'PY'
import json, math, sys
work, rendered = sys.argv[1], int(sys.argv[2])
truth = {}
for line in open(f"{work}/ref_centres.txt"):
    name, x, y, z = line.split()
    truth[name] = (float(x), float(y), float(z))
def quat_to_r(w, x, y, z):
    return [[1-2*(y*y+z*z), 2*(x*y-w*z), 2*(x*z+w*y)],
            [2*(x*y+w*z), 1-2*(x*x+z*z), 2*(y*z-w*x)],
            [2*(x*z-w*y), 2*(y*z+w*x), 1-2*(x*x+y*y)]]
errors, lines = [], [l for l in open(f"{work}/aligned/images.txt") if l.strip() and not l.startswith("#")]
for line in lines[0::2]:
    f = line.split()
    qw, qx, qy, qz, tx, ty, tz = map(float, f[1:8])
    r = quat_to_r(qw, qx, qy, qz)
    c = [-(r[0][i]*tx + r[1][i]*ty + r[2][i]*tz) for i in range(3)]
    t = truth[f[9]]
    errors.append(math.dist(c, t))
plan = json.load(open(f"{work}/plan/plan.json"))
distances = [v["distance_m"] for s in plan["strips"] for v in s["viewpoints"]]
mean_distance = sum(distances) / len(distances)
registered = len(errors)
print(f"registered: {registered}/{rendered} images ({100.0*registered/rendered:.1f} %)")
print(f"camera-centre error: mean {sum(errors)/len(errors):.4f} m, max {max(errors):.4f} m, "
      f"mean camera distance {mean_distance:.2f} m -> {100.0*sum(errors)/len(errors)/mean_distance:.3f} % (max {100.0*max(errors)/mean_distance:.3f} %)")
PY
