#!/usr/bin/env bash
# The generalisation suite (issue #13): seeded heritage-like buildings the planner was not tuned
# on (`nook asset suite`), each planned with `auto` and with hand-written objects, evaluated, and
# checked by `nook check` (the independent preflight, no planner safety code), next to the
# conventional baselines (`nook baseline all`). Prints a Markdown table (docs/generalisation.md)
# and summary lines; exit 1 when a plan fails its preflight.
#   bench/generalisation_suite.sh [COUNT] [SEED] [OUT]     defaults: 40, 1, build/suite
set -euo pipefail
cd "$(dirname "$0")/.."
count=${1:-40}
seed=${2:-1}
out=${3:-build/suite}
nook=${NOOK_BINARY:-build/apps/nook}
rm -rf "$out"
"$nook" asset suite --out "$out" --count "$count" --seed "$seed" >/dev/null
echo "| instance | terrain | objects | photos | flight min | coverage | unreachable m2 | of reachable | GSD p50 mm | preflight | best baseline: photos, min, coverage |"
echo "|---|---|---|---:|---:|---:|---:|---:|---:|---|---|"
failed=0
for dir in "$out"/*/; do
  dir=${dir%/}
  name=$(basename "$dir")
  "$nook" baseline all "$dir/mission_auto.json" --out "$dir/baselines" -q >/dev/null 2>&1 || true
  for b in "$dir"/baselines/*/; do
    if [ -f "$b/plan.json" ]; then "$nook" evaluate "$b/plan.json" --out "$b/eval" -q >/dev/null 2>&1 || true; fi
  done
  for kind in auto objects; do
    plan_dir="$dir/plan_$kind"
    status=ok
    "$nook" plan "$dir/mission_$kind.json" --out "$plan_dir" -q >"$dir/plan_$kind.log" 2>&1 || status="plan exit $?"
    "$nook" evaluate "$plan_dir/plan.json" --out "$dir/eval_$kind" -q >/dev/null 2>&1 || status="evaluate failed"
    if ! "$nook" check "$plan_dir/plan.json" >"$dir/check_$kind.log" 2>&1; then status="violations"; failed=1; fi
    python3 bench/generalisation_row.py "$dir" "$kind" "$status" | tee -a "$out/rows.md"
  done
done
python3 - "$out/rows.md" <<'PY'
import statistics, sys
rows = [line.split("|") for line in open(sys.argv[1]) if line.startswith("|")]
v = sorted(float(r[6].strip().rstrip("%").strip()) for r in rows)
reach = sorted(float(r[8].strip().rstrip("%").strip()) for r in rows)
beaten = sum("BEATEN" in r[11] for r in rows)
print()
print("%d plans: coverage min %.1f %%, median %.1f %%, >= 95 %%: %d of %d; of the reachable target min %.1f %%, "
      ">= 95 %%: %d; a baseline as good with fewer photos or less flight time: %d" %
      (len(v), v[0], statistics.median(v), sum(x >= 95 for x in v), len(v), reach[0], sum(x >= 95 for x in reach),
       beaten))
PY
exit $failed
