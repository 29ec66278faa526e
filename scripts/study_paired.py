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
import math
import sys
from collections import defaultdict

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 10: 2.228, 20: 2.086, 30: 2.042, 60: 2.000, 120: 1.980}


def t975(dof):
    keys = sorted(T975)
    for k in keys:
        if dof <= k:
            return T975[k]
    return 1.960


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
                d = [a[k][key] - b[k][key] for k in common]
                n = len(d)
                m = sum(d) / n
                sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1))
                ratio = sum(a[k][key] for k in common) / sum(b[k][key] for k in common)
                print(f"{sc:16s} {other:24s} {name:7s} {m:+8.2f} +- {t975(n - 1) * sd / math.sqrt(n):5.2f}  {ratio:6.3f}")


if __name__ == "__main__":
    main(sys.argv)
