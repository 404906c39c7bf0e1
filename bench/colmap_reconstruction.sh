#!/usr/bin/env bash
# SfM rehearsal: does a photogrammetry tool reconstruct nook's rendered photos where they were taken?
#
# Renders 20-40 photos of a textured bundled proxy at ~1600 px, two neighbouring strips of nook's
# own plan (a facade block with 70 % forward and 50 % side overlap), runs COLMAP's CPU sparse
# reconstruction with the known intrinsics (PINHOLE, fixed in bundle adjustment), fits a
# similarity transform (Umeyama, least squares over every registered image, nothing dropped) from
# the model to the true camera centres and reports the share of registered images and the
# camera-centre error relative to the mean camera distance (the plan's distance_m, camera to the
# surface it photographs). Exits 1 when a goal is missed (>= 95 % registered, mean centre error
# < 1 % of the mean camera distance), 2 when a step fails. docs/renderer.md explains the choices.
#
# usage: bench/colmap_reconstruction.sh [WORK_DIR]            (default build/colmap_rehearsal)
# environment (defaults in brackets):
#   NOOK      nook binary [build/apps/nook]      MISSION  mission JSON [assets/city_wall/mission.json]
#   PLAN      nook or orbit (nook baseline orbit) [nook]
#   STRIPS    strips to keep [o0_s00,o6_s00: the two strips along the city wall's outer south face]
#   EVERY     keep 1 in N photos of a strip [1]  WIDTH    image width in px [1600]
#   TEXTURES  aperiodic or bundled [aperiodic]   MATCHER  spatial or exhaustive [spatial]
#   NEIGHBOURS, MAX_PAIR_DISTANCE  spatial matching: photos per photo and metres [8, 30]
#   THREADS   COLMAP threads [1]                 FEATURES SIFT features per image [4096]
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-build/colmap_rehearsal}
nook=${NOOK:-build/apps/nook}
mission=${MISSION:-assets/city_wall/mission.json}
strips=${STRIPS:-o0_s00,o6_s00}
every=${EVERY:-1}
width=${WIDTH:-1600}
threads=${THREADS:-1}
features=${FEATURES:-4096}
python=/usr/bin/python3

fail() { echo "colmap_reconstruction: $1" >&2; exit 2; }
step() {  # step NAME LOG COMMAND...: runs COMMAND into LOG, timed; on failure shows the log's tail
  local name=$1 log=$2 start=$SECONDS
  shift 2
  if ! "$@" >"$log" 2>&1; then tail -n 20 "$log" >&2; fail "$name failed (log: $log)"; fi
  echo "  $name: $((SECONDS - start)) s"
}
[[ -x $nook ]] || fail "nook binary not found at $nook (set NOOK=path/to/nook)"
command -v colmap >/dev/null || fail "colmap not installed"
rm -rf "$work"
mkdir -p "$work/sparse"

# The photos: nook's strips along one facade, photographed as a surveyor would (forward overlap
# 70 %, side overlap 50 %, 18 m from the wall, nearly parallel views). Orbits of the bundled
# proxies (PLAN=orbit STRIPS=orbit_s01 EVERY=2) fail however they are thinned: seen level from
# 110 m, a third of every photo is ground edge-on near the horizon, whose features match between
# any two views in a near-degenerate band, so photos register with wrong or zero baselines.
if [[ ${PLAN:-nook} == orbit ]]; then
  step "orbit plan" "$work/plan.log" "$nook" baseline orbit "$mission" --out "$work/plan"
else
  step "plan" "$work/plan.log" "$nook" plan "$mission" --out "$work/plan"
fi
"$python" - "$work" "$strips" "$every" <<'PY' || fail "cannot select the photos"
import json, sys
work, strips, every = sys.argv[1], sys.argv[2].split(","), int(sys.argv[3])
plan = json.load(open(f"{work}/plan/plan.json"))
known = [s["id"] for s in plan["strips"]]
missing = [s for s in strips if s not in known]
if missing:
    sys.exit(f"strips {missing} not in the plan (it has {known})")
plan["strips"] = [dict(s, viewpoints=s["viewpoints"][::every]) for s in plan["strips"] if s["id"] in strips]
plan.pop("path", None)  # the flight path refers to photos that are no longer in the plan
json.dump(plan, open(f"{work}/plan/rehearsal.json", "w"), indent=1)
count = sum(len(s["viewpoints"]) for s in plan["strips"])
print(f"  selected {count} photos: 1 in {every} of {', '.join(strips)}")
if not 20 <= count <= 40:
    print(f"  warning: {count} photos, the rehearsal is meant for 20-40", file=sys.stderr)
PY
step "render" "$work/render.log" "$nook" render "$work/plan/rehearsal.json" --out "$work/render" \
  --width "$width" --no-overview
images=$(find "$work/render/images" -name '*.jpg' | wc -l)

# Known intrinsics (PINHOLE fx fy cx cy, COLMAP pixel convention) from the rendered set.
read -r _ _ size_w size_h fx fy cx cy < <(grep -v '^#' "$work/render/colmap/cameras.txt" | head -1)
echo "  $images images of $size_w x $size_h px, fx $fx px"
db="$work/database.db"
step "features" "$work/features.log" colmap feature_extractor --database_path "$db" \
  --image_path "$work/render/images" --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 \
  --ImageReader.camera_params "$fx,$fy,$cx,$cy" --SiftExtraction.use_gpu 0 \
  --SiftExtraction.num_threads "$threads" --SiftExtraction.max_num_features "$features"
# Pairs: the photos' EXIF GPS (written by nook render) picks each photo's neighbours within 30 m,
# as photogrammetry tools do for drone photos; poses come from the images alone. MATCHER=exhaustive
# (not tried on these strips) would also pair photos 64 m apart, where the aperiodic textures repeat.
if [[ ${MATCHER:-spatial} == spatial ]]; then
  step "matching" "$work/matching.log" colmap spatial_matcher --database_path "$db" \
    --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads" --SpatialMatching.is_gps 1 \
    --SpatialMatching.ignore_z 0 --SpatialMatching.max_num_neighbors "${NEIGHBOURS:-8}" \
    --SpatialMatching.max_distance "${MAX_PAIR_DISTANCE:-30}"
else
  step "matching" "$work/matching.log" colmap exhaustive_matcher --database_path "$db" \
    --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads"
fi
step "mapper" "$work/mapper.log" colmap mapper --database_path "$db" --image_path "$work/render/images" \
  --output_path "$work/sparse" --Mapper.num_threads "$threads" --Mapper.ba_refine_focal_length 0 \
  --Mapper.ba_refine_principal_point 0 --Mapper.ba_refine_extra_params 0
models=$(find "$work/sparse" -mindepth 1 -maxdepth 1 -type d | sort)
[[ -n $models ]] || fail "the mapper produced no model (log: $work/mapper.log)"
for model in $models; do
  colmap model_converter --input_path "$model" --output_path "$model" --output_type TXT >/dev/null 2>&1 ||
    fail "cannot convert $model to text"
done

# Largest model against the truth: similarity fit, errors, goals.
"$python" - "$work" "$images" $models <<'PY'
import json, sys
import numpy as np
work, rendered, models = sys.argv[1], int(sys.argv[2]), sys.argv[3:]

def centres(model):  # image name -> camera centre C = -R^T t (images.txt: world-to-camera)
    out = {}
    lines = [l for l in open(f"{model}/images.txt") if not l.startswith("#")]
    for line in lines[0::2]:
        f = line.split()
        if len(f) < 10:
            continue
        w, x, y, z = map(float, f[1:5])
        t = np.array(list(map(float, f[5:8])))
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        out[f[9]] = -r.T @ t
    return out

reconstructions = [centres(m) for m in models]
best = max(reconstructions, key=len)
cams = json.load(open(f"{work}/render/cameras.json"))
truth = {i["name"]: np.array(i["position_m"]) for i in cams["images"]}
plan = json.load(open(f"{work}/plan/rehearsal.json"))
mean_distance = np.mean([v["distance_m"] for s in plan["strips"] for v in s["viewpoints"]])
names = sorted(best)
src = np.array([best[n] for n in names])
dst = np.array([truth[n] for n in names])
# Umeyama (1991): dst ~ s R src + t in the least-squares sense.
mu_s, mu_d = src.mean(0), dst.mean(0)
a, b = src - mu_s, dst - mu_d
u, d, vt = np.linalg.svd(b.T @ a / len(names))
e = np.eye(3)
if np.linalg.det(u) * np.linalg.det(vt) < 0:
    e[2, 2] = -1
rotation = u @ e @ vt
scale = np.trace(np.diag(d) @ e) / (a ** 2).sum(1).mean()
aligned = scale * (rotation @ a.T).T + mu_d
errors = np.linalg.norm(aligned - dst, axis=1)
registered = len(names) / rendered
relative = errors.mean() / mean_distance
print(f"models: {len(reconstructions)} (images per model: {', '.join(str(len(r)) for r in reconstructions)})")
print(f"registered: {len(names)}/{rendered} images = {100 * registered:.1f} % (goal >= 95 %)")
print(f"camera-centre error after a similarity fit (scale {scale:.4f}): mean {errors.mean():.4f} m, "
      f"median {np.median(errors):.4f} m, max {errors.max():.4f} m")
print(f"mean camera distance {mean_distance:.2f} m -> mean error {100 * relative:.3f} % "
      f"(max {100 * errors.max() / mean_distance:.3f} %) of it (goal < 1 %)")
ok = registered >= 0.95 and relative < 0.01
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)
PY
