#!/usr/bin/env python3
"""Team sizes against each other in a study run with `unisat bench --team 1,2,3`.

    python3 scripts/study_teams.py RESULTS.json [PLANNER] [--steps T] [--bound 0.9|0.95] [--levels]

--steps T: the runs' number of steps, for results written without their curves (the
committed docs/study files) whose config says steps 0 (each scenario's own duration).

--bound: the P(all found) bound whose time is paired (default 0.95; the runs record 0.9 too).

--levels: first a markdown table of each scenario and team size on its own: the final OSPA(2)
on all tracks, objects found at the end of the true ones, the stay share, P(all found) at T,
and the time to the bound censored at T (how many runs reached it in brackets).

For each scenario and each team size n > 1 against n - 1 (and 1): the paired difference
(same seed, same world) of the final OSPA(2) on all tracks and of the time until P(all found)
first reached the bound, a run that never did counted at its number of steps (censored: the
difference is then a bound, and the count of runs that reached 0.95 is printed), and of
P(all found) at the end of the run (results written before runs carried it print "-"), each with
its 95% margin (Student's t). Then the same pooled over every scenario. A margin that does not
reach 0 separates the two team sizes on the same worlds.
"""
import json
import re
import sys
from collections import defaultdict

from study_stats import mean_ci





KEY = "t_all_found_95"


def t95(r, steps):
    if r[KEY] >= 0:
        return r[KEY]
    if "ospa2_curve" in r:
        return len(r["ospa2_curve"])
    if steps > 0:
        return steps
    sys.exit("the runs have no curves and the config no steps: give --steps T")


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    args = list(argv[1:])
    global KEY
    steps = 0
    levels = "--levels" in args
    if levels:
        args.remove("--levels")
    if "--bound" in args:
        i = args.index("--bound")
        KEY = {"0.9": "t_all_found_90", "0.95": "t_all_found_95"}.get(args[i + 1]) or sys.exit("--bound is 0.9 or 0.95")
        del args[i:i + 2]
    if "--steps" in args:
        i = args.index("--steps")
        steps = int(args[i + 1])
        del args[i:i + 2]
    data = json.load(open(args[0]))
    me = args[1] if len(args) > 1 else "unisat"
    steps = steps or data["config"].get("steps", 0)
    runs = defaultdict(dict)  # (base scenario, team) -> run -> result
    bases = []
    for r in data["runs"]:
        if r["planner"] != me:
            continue
        m = re.fullmatch(r"(.*)/(\d+) agents", r["scenario"])
        base, team = (m.group(1), int(m.group(2))) if m else (r["scenario"], 1)
        runs[(base, team)][r["run"]] = r
        if base not in bases:
            bases.append(base)
    teams = sorted({t for (_, t) in runs})
    if levels:
        print(f"| scenario | aircraft | OSPA(2) all (m) | found / true | stay | P(all found) at T | t to {KEY[-2:]}% censored [runs] |")
        print("|---|---|---|---|---|---|---|")
        for base in bases:
            for n in teams:
                rs = [r for _, r in sorted(runs.get((base, n), {}).items())]
                if len(rs) < 2:
                    continue
                o, p = (mean_ci([r[k] for r in rs]) for k in ("ospa2_all_final", "p_all_found_final"))
                t = mean_ci([t95(r, steps) for r in rs])
                found = sum(r["found"] for r in rs) / len(rs)
                truth = sum(r["truth"] for r in rs) / len(rs)
                stay = sum(r["stay_fraction"] for r in rs) / len(rs)
                print(f"| {base} | {n} | {o[0]:.2f} +- {o[1]:.2f} | {found:.2f} / {truth:.2f} | {stay:.2f} | "
                      f"{p[0]:.3f} +- {p[1]:.3f} | {t[0]:.0f} +- {t[1]:.0f} [{sum(r[KEY] >= 0 for r in rs)}] |")
        print()
    pairs = [(n, k) for n in teams for k in teams if k < n and (k == n - 1 or k == 1)]
    bound = ".9" if KEY == "t_all_found_90" else ".95"
    print(f"{'scenario':16s} {'teams':7s} {'OSPA(2) all, paired (m)':>24s} {'t to P(all)>=' + bound + ', paired':>26s} {'reached':>9s}"
          f" {'P(all) at T, paired':>20s}")
    pooled = defaultdict(lambda: ([], [], []))
    for base in bases + ["(pooled)"]:
        for n, k in pairs:
            if base == "(pooled)":
                d_ospa, d_t, d_p = pooled[(n, k)]
                reached = ""
            else:
                a, b = runs.get((base, n), {}), runs.get((base, k), {})
                common = sorted(set(a) & set(b))
                if len(common) < 2:
                    continue
                d_ospa = [a[i]["ospa2_all_final"] - b[i]["ospa2_all_final"] for i in common]
                d_t = [t95(a[i], steps) - t95(b[i], steps) for i in common]
                has_p = all("p_all_found_final" in a[i] and "p_all_found_final" in b[i] for i in common)
                d_p = [a[i]["p_all_found_final"] - b[i]["p_all_found_final"] for i in common] if has_p else []
                pooled[(n, k)][0].extend(d_ospa)
                pooled[(n, k)][1].extend(d_t)
                pooled[(n, k)][2].extend(d_p)
                reached = f"{sum(a[i][KEY] >= 0 for i in common)}/{sum(b[i][KEY] >= 0 for i in common)}"
            if len(d_ospa) < 2:
                continue
            mo, co = mean_ci(d_ospa)
            mt, ct = mean_ci(d_t)
            if len(d_p) == len(d_ospa):
                mp, cp = mean_ci(d_p)
                p_col = f"{mp:+12.3f} +- {cp:5.3f}"
            else:
                p_col = f"{'-':>20s}"
            print(f"{base:16s} {n} vs {k}  {mo:+12.2f} +- {co:5.2f}    {mt:+14.1f} +- {ct:6.1f}   {reached:>9s} {p_col}")


if __name__ == "__main__":
    main(sys.argv)
