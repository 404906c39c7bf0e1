#!/usr/bin/env bash
# How time and memory grow with the number of buildings (issue #15): Rotterdam Delfshaven's LoD2
# district (../shared/data/rotterdam_delfshaven_lod2, 853 buildings) cut into growing parts
# around its centre, each planned with `auto` at 1 cm and evaluated, under /usr/bin/time.
# The OBJ welds terraced houses into 129 blocks; a part is whole blocks (no cut walls), taken
# nearest the centre first until they hold the number of buildings asked for (a building
# belongs to the block whose footprint box holds its CityJSON centroid).
#   bench/city_growth.sh [OUT] [COUNTS...]      defaults: build/city_growth, 50 200 853
# Prints a Markdown table (README "District scale").
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/city_growth}
shift || true
counts=("${@:-50 200 853}")
read -r -a counts <<< "${counts[*]}"
nook=$(realpath "${NOOK_BINARY:-build/apps/nook}")
data=$(realpath ../shared/data/rotterdam_delfshaven_lod2)
rm -rf "$out"
mkdir -p "$out"

python3 - "$data" "$out" "${counts[@]}" <<'PY'
import json, math, os, sys
data, out, counts = sys.argv[1], sys.argv[2], [int(c) for c in sys.argv[3:]]
offset = json.load(open(os.path.join(data, "delfshaven_lod2.offset.json")))["offset_xyz"]
vertices, faces, header = [], [], []
for line in open(os.path.join(data, "delfshaven_lod2.obj")):
    if line.startswith("v "):
        vertices.append([float(t) for t in line.split()[1:4]])
    elif line.startswith("f "):
        faces.append([int(t.split("/")[0]) - 1 for t in line.split()[1:]])
# Blocks: faces connected through shared vertices.
parent = list(range(len(vertices)))
def find(x):
    while parent[x] != x:
        parent[x] = parent[parent[x]]
        x = parent[x]
    return x
for f in faces:
    for v in f[1:]:
        a, b = find(f[0]), find(v)
        if a != b:
            parent[a] = b
blocks = {}
for i, f in enumerate(faces):
    blocks.setdefault(find(f[0]), []).append(i)
boxes = {}
for root, members in blocks.items():
    xs = [vertices[v][0] for i in members for v in faces[i]]
    ys = [vertices[v][1] for i in members for v in faces[i]]
    boxes[root] = (min(xs), min(ys), max(xs), max(ys))
# Buildings: CityJSON centroids in the OBJ's frame, each given to the smallest box holding it.
city = json.load(open(os.path.join(data, "3-20-DELFSHAVEN.city.json")))
def indices(b):
    if isinstance(b, int):
        yield b
    else:
        for x in b:
            yield from indices(x)
buildings = {root: 0 for root in blocks}
for obj in city["CityObjects"].values():
    ids = [i for g in obj.get("geometry", []) for i in indices(g["boundaries"])]
    if not ids:
        continue
    cx = sum(city["vertices"][i][0] for i in ids) / len(ids) - offset[0]
    cy = sum(city["vertices"][i][1] for i in ids) / len(ids) - offset[1]
    holding = [r for r, (x0, y0, x1, y1) in boxes.items() if x0 - 0.5 <= cx <= x1 + 0.5 and y0 - 0.5 <= cy <= y1 + 0.5]
    if holding:
        buildings[min(holding, key=lambda r: (boxes[r][2] - boxes[r][0]) * (boxes[r][3] - boxes[r][1]))] += 1
total = sum(buildings.values())
centre_x = sum((b[0] + b[2]) / 2 for b in boxes.values()) / len(boxes)
centre_y = sum((b[1] + b[3]) / 2 for b in boxes.values()) / len(boxes)
order = sorted(blocks, key=lambda r: math.hypot((boxes[r][0] + boxes[r][2]) / 2 - centre_x,
                                                  (boxes[r][1] + boxes[r][3]) / 2 - centre_y))
for count in counts:
    chosen, held = [], 0
    for root in order:
        if held >= min(count, total):
            break
        chosen.append(root)
        held += buildings[root]
    part = os.path.join(out, str(count))
    os.makedirs(part)
    used = sorted({v for r in chosen for i in blocks[r] for v in faces[i]})
    index = {v: k + 1 for k, v in enumerate(used)}
    with open(os.path.join(part, "model.obj"), "w") as f:
        f.write("# %d of the %d buildings of Delfshaven (%d of %d blocks), nearest the centre\n" %
                (held, total, len(chosen), len(blocks)))
        for v in used:
            f.write("v %.4f %.4f %.4f\n" % tuple(vertices[v]))
        for r in chosen:
            for i in blocks[r]:
                f.write("f " + " ".join(str(index[v]) for v in faces[i]) + "\n")
    mission = {"name": "Delfshaven, %d buildings, auto, 1 cm" % held,
               "proxy": {"path": "model.obj"}, "camera": {"preset": "dji_m3e"},
               "requirements": {"gsd_m": 0.01, "min_clearance_m": 4.0},
               "objects": [{"type": "auto"}], "flight": {"battery_minutes": 30}}
    json.dump(mission, open(os.path.join(part, "mission.json"), "w"), indent=1)
    open(os.path.join(part, "buildings"), "w").write("%d %d\n" % (held, sum(len(blocks[r]) for r in chosen)))
PY

# "<wall s> <peak MiB>" of a command run under /usr/bin/time -v.
measure() {
  local log=$1
  shift
  /usr/bin/time -v "$@" >"$log" 2>&1 || { echo "failed: $* (see $log)" >&2; exit 1; }
  awk '/Elapsed \(wall clock\)/ { n = split($NF, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; wall = s }
       /Maximum resident set size/ { rss = $NF / 1024 }
       END { printf "%.1f %.0f", wall, rss }' "$log"
}

echo "| buildings | triangles | photos | sorties | nook plan s | plan peak MiB | nook evaluate s | evaluate peak MiB | coverage |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for count in "${counts[@]}"; do
  part="$out/$count"
  read -r buildings triangles <"$part/buildings"
  read -r plan_s plan_mib <<<"$(measure "$part/plan.log" "$nook" plan "$part/mission.json" --out "$part/plan" -q)"
  read -r eval_s eval_mib <<<"$(measure "$part/evaluate.log" "$nook" evaluate "$part/plan/plan.json" --out "$part/evaluation" -q)"
  python3 - "$part" "$buildings" "$triangles" "$plan_s" "$plan_mib" "$eval_s" "$eval_mib" <<'PY'
import json, sys
part, buildings, triangles, plan_s, plan_mib, eval_s, eval_mib = sys.argv[1:]
plan = json.load(open(part + "/plan/plan.json"))
coverage = json.load(open(part + "/evaluation/coverage.json"))
print("| %s | %s | %d | %d | %s | %s | %s | %s | %.1f %% |" % (
    buildings, triangles, plan["stats"]["photos"], len(plan["stats"].get("sorties", [])), plan_s, plan_mib,
    eval_s, eval_mib, 100 * coverage["coverage"]["fraction"]))
PY
done
