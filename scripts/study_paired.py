#!/usr/bin/env python3
"""Paired differences of a study's runs (same seed, same world, one planner against another).

    python3 scripts/study_paired.py docs/study/results-all.json [PLANNER [OTHER ...]]
    python3 scripts/study_paired.py A.json --against B.json [PLANNER]

For each scenario and each OTHER planner (default: every planner but PLANNER, default
unisat): the mean of PLANNER's final OSPA(2) minus OTHER's over the runs both flew, with the
95% margin (Student's t), on all tracks and on found tracks, and the ratio of the means.
A margin that does not reach 0 separates the two planners on the same worlds. With
--against, PLANNER's runs in A.json against its runs in B.json (the same study with another
option, e.g. --smc-entropy histogram).
"""
import json
import sys
from collections import defaultdict

from study_stats import mean_ci




def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    data = json.load(open(argv[1]))
    against = None
    if len(argv) > 3 and argv[2] == "--against":
        against = json.load(open(argv[3]))
        argv = argv[:2] + argv[4:]
    me = argv[2] if len(argv) > 2 else "unisat"
    runs = defaultdict(dict)
    scenarios, planners = [], []
    for r in data["runs"]:
        runs[(r["scenario"], r["planner"])][r["run"]] = r
        if r["scenario"] not in scenarios:
            scenarios.append(r["scenario"])
        if r["planner"] not in planners:
            planners.append(r["planner"])
    others = argv[3:] or [p for p in planners if p != me]
    if against is not None:
        for r in against["runs"]:
            if r["planner"] == me:
                runs[(r["scenario"], "other:" + me)][r["run"]] = r
        others = ["other:" + me]
    print(f"{'scenario':16s} {'against':24s} {'metric':7s} {'paired diff (m)':>18s} {'ratio':>6s}")
    for sc in scenarios:
        a = runs.get((sc, me), {})
        for other in others:
            b = runs.get((sc, other), {})
            common = sorted(set(a) & set(b))
            if len(common) < 2:
                continue
            for key, name in (("ospa2_all_final", "all"), ("ospa2_found_final", "found")):
                m, ci = mean_ci([a[k][key] - b[k][key] for k in common])
                ratio = sum(a[k][key] for k in common) / sum(b[k][key] for k in common)
                print(f"{sc:16s} {other:24s} {name:7s} {m:+8.2f} +- {ci:5.2f}  {ratio:6.3f}")


if __name__ == "__main__":
    main(sys.argv)
