#!/usr/bin/env bash
# Peak memory and wall time of a whole `nook run` (every stage) at city scale (issue #15: <= 2 GB):
# the whole Delfshaven district (853 LoD2 buildings, previews at 320 px) and the PLATEAU block.
#   bench/district_run.sh [OUT] [MISSION...]
#   defaults: build/district_run, bench/missions/delfshaven_auto_1cm.json plateau_auto_1cm.json
# Prints a Markdown table (README "A whole district"); about 10 minutes on this 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/district_run}
shift || true
missions=("$@")
if [ ${#missions[@]} -eq 0 ]; then
  missions=(bench/missions/delfshaven_auto_1cm.json bench/missions/plateau_auto_1cm.json)
fi
nook=$(realpath "${NOOK_BINARY:-build/apps/nook}")
echo "| mission | photos | wall | peak MiB | plan s | render s | evaluate s | ortho s | report s |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
for mission in "${missions[@]}"; do
  name=$(basename "$mission" .json)
  rm -rf "$out/$name"
  mkdir -p "$out/$name"
  log="$out/$name.log"
  /usr/bin/time -v "$nook" run "$mission" --out "$out/$name" >"$log" 2>&1 || { echo "failed: $mission (see $log)" >&2; exit 1; }
  photos=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['stats']['photos'])" "$out/$name/plan/plan.json")
  awk -v name="$name" -v photos="$photos" '
    $1 ~ /^(plan|render|evaluate|ortho|report)$/ && $2 == "ran" { stage[$1] = $NF }
    /Elapsed \(wall clock\)/ { wall = $NF }
    /Maximum resident set size/ { rss = $NF / 1024 }
    END { printf "| %s | %s | %s | %.0f | %s | %s | %s | %s | %s |\n", name, photos, wall, rss,
          stage["plan"], stage["render"], stage["evaluate"], stage["ortho"], stage["report"] }' "$log"
done
