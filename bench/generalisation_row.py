"""One row of the generalisation suite's table (bench/generalisation_suite.sh).

Usage: generalisation_row.py INSTANCE_DIR KIND STATUS
Reads INSTANCE_DIR/plan_KIND/plan.json, eval_KIND/coverage.json, mission_KIND.json and the
baselines' evaluations; "BEATEN" marks a plan that a baseline matches in coverage with no more
photos or no more flight time.
"""
import glob
import json
import os
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    instance, kind, status = sys.argv[1], sys.argv[2], sys.argv[3]
    plan = load(os.path.join(instance, "plan_" + kind, "plan.json"))
    coverage = load(os.path.join(instance, "eval_" + kind, "coverage.json"))
    mission = load(os.path.join(instance, "mission_" + kind + ".json"))
    terrain = "sloping" if mission["flight"]["takeoff_m"][2] != 0 else "flat"
    stats = plan["stats"]
    fraction = coverage["coverage"]["fraction"]
    # What gap filling shows no camera can reach (a low eave's soffit, a slot), and the coverage of the rest.
    unreachable = sum(stats.get("gap_filling", {}).get("unreachable_area_m2_by_reason", {}).values())
    target = coverage["coverage"]["target_area_m2"]
    reachable = coverage["coverage"]["covered_area_m2"] / (target - unreachable) if target > unreachable else 1.0
    best, beaten = None, False
    for path in sorted(glob.glob(os.path.join(instance, "baselines", "*", "eval", "coverage.json"))):
        base_dir = os.path.dirname(os.path.dirname(path))
        if os.path.basename(base_dir) == "nook":  # `nook baseline all` writes nook's own plan beside them
            continue
        base_fraction = load(path)["coverage"]["fraction"]
        base_stats = load(os.path.join(base_dir, "plan.json"))["stats"]
        if best is None or base_fraction > best[3]:
            best = (os.path.basename(base_dir), base_stats["photos"], base_stats["time_s"] / 60, base_fraction)
        if base_fraction >= fraction - 1e-9 and (base_stats["photos"] <= stats["photos"] or
                                                 base_stats["time_s"] <= stats["time_s"]):
            beaten = True
    baseline = "-" if best is None else "%s %d, %.1f, %.1f %%" % (best[0], best[1], best[2], 100 * best[3])
    print("| %s | %s | %s | %d | %.1f | %.1f %% | %.0f | %.1f %% | %.2f | %s | %s%s |" %
          (os.path.basename(instance), terrain, kind, stats["photos"], stats["time_s"] / 60, 100 * fraction,
           unreachable, 100 * reachable, 1000 * coverage["median_gsd_m"]["p50"], status, baseline,
           " BEATEN" if beaten else ""))


if __name__ == "__main__":
    main()
