#!/usr/bin/env python3
"""The study's tables (docs/study.md, the README) from a `unisat bench` results file.

    python3 scripts/study_table.py docs/study/results-all.json [--family builtin|walking|all] [--steps T] [--compact]

Per scenario of the family (the built-ins: base ... random; walking: base-walking ...):

1. Final OSPA(2) on all tracks, mean +- the 95% margin (Student's t), of `unisat`,
   `unisat-paper` and the baselines, the ratio UniSaT / baseline beside the paper's Table 1
   ratio, and the paired differences (same seed, same world) of UniSaT against the baseline
   and against the paper's planner. Bold: an interval separated from the baseline's.
2. What the agents did: OSPA(2) on found tracks, objects found at the end (GM tracks) of the
   true ones, the share of plans that hover ("stay"), P(all found) at T, and the time until
   P(all found) first reaches 0.9, censored at T (a run that never reaches it counts T; the
   mean of min(t, T) with its margin, and how many runs reached it).

--compact prints one table instead (the README's): UniSaT, the paper's planner and the
baseline, the ratio beside the paper's, the paired difference, and UniSaT's found, stay,
P(all found) at T and time to 0.9.

A planner missing from the file is left out of the tables.
"""
import json
import sys
from collections import defaultdict

from study_stats import mean_ci

BUILTIN = ["base", "bimodal", "high-variance", "overestimate", "underestimate", "random"]
NAMES = {"base": "Base Config", "bimodal": "Bimodal", "high-variance": "High Variance",
         "overestimate": "Overestimate", "underestimate": "Underestimate", "random": "Random"}
# The paper's Table 1 (and its Random paragraph): UniSaT, baseline, final OSPA(2) in m.
PAPER = {"base": (25.01, 32.78), "bimodal": (20.56, 29.04), "high-variance": (28.15, 33.73),
         "overestimate": (29.98, 33.93), "underestimate": (22.35, 33.79), "random": (26.89, 31.14)}
PLANNERS = ["unisat", "unisat-paper", "multiobjective", "multiobjective-informed", "lawnmower"]
SHORT = {"unisat": "UniSaT", "unisat-paper": "UniSaT (paper's)", "multiobjective": "baseline",
         "multiobjective-informed": "informed", "lawnmower": "lawnmower"}




def fmt(m, ci, digits=2):
    return f"{m:.{digits}f} +- {ci:.{digits}f}"


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    family = "builtin"
    if "--family" in argv:
        family = argv[argv.index("--family") + 1]
    default_steps = 500  # the scenarios' own duration, when the runs carry no curve
    if "--steps" in argv:
        default_steps = int(argv[argv.index("--steps") + 1])
    data = json.load(open(argv[1]))
    steps = data["config"].get("steps", 0)
    runs = defaultdict(dict)  # (scenario, planner) -> run index -> run
    for r in data["runs"]:
        runs[(r["scenario"], r["planner"])][r["run"]] = r
    planners = [p for p in PLANNERS if any(k[1] == p for k in runs)]
    scenarios = []
    for base in BUILTIN:
        if family in ("builtin", "all"):
            scenarios.append(base)
        if family in ("walking", "all"):
            scenarios.append(base + "-walking")
    scenarios = [s for s in scenarios if any(k[0] == s for k in runs)]

    def values(s, p, key):
        return [r[key] for _, r in sorted(runs[(s, p)].items())]

    def paired(s, a, b, key):
        ra, rb = runs[(s, a)], runs[(s, b)]
        return mean_ci([ra[i][key] - rb[i][key] for i in sorted(ra) if i in rb])

    def name(s):
        base = s.removesuffix("-walking")
        return NAMES.get(base, base) + (" walking" if s.endswith("-walking") else "")

    if "--compact" in argv:
        compact(data, runs, scenarios, name, values, paired, default_steps)
        return
    has = lambda p: p in planners
    print(f"Final OSPA(2), all tracks (m), {data['config']['runs']} runs, seed {data['config']['seed']}\n")
    head = ["scenario"] + [SHORT[p] for p in planners] + ["UniSaT / baseline", "paper's ratio",
                                                          "paired UniSaT - baseline"]
    if has("unisat-paper"):
        head.append("paired UniSaT - paper's")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for s in scenarios:
        cells = [name(s)]
        stats = {p: mean_ci(values(s, p, "ospa2_all_final")) for p in planners}
        mb, cb = stats["multiobjective"]
        for p in planners:
            m, ci = stats[p]
            txt = fmt(m, ci)
            if p.startswith("unisat") and m + ci < mb - cb:
                txt = f"**{txt}**"
            cells.append(txt)
        cells.append(f"{stats['unisat'][0] / mb:.3f}")
        base = s.removesuffix("-walking")
        cells.append(f"{PAPER[base][0] / PAPER[base][1]:.3f}" if base in PAPER and s == base else "")
        cells.append(fmt(*paired(s, "unisat", "multiobjective", "ospa2_all_final")))
        if has("unisat-paper"):
            cells.append(fmt(*paired(s, "unisat", "unisat-paper", "ospa2_all_final")))
        print("| " + " | ".join(cells) + " |")

    T = steps
    print(f"\nWhat the agents did (found of true objects, stay share, P(all found) at T, "
          f"t to P(all found) 0.9 censored at T)\n")
    head = ["scenario", "planner", "found-tracks OSPA(2)", "found / true", "stay",
            "P(all found) at T", "t to 0.9, censored [runs reaching it]"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for s in scenarios:
        for p in planners:
            rs = [r for _, r in sorted(runs[(s, p)].items())]
            (m, ci), reached = t90_censored(rs, T, default_steps)
            cells = [name(s), SHORT[p], fmt(*mean_ci([r["ospa2_found_final"] for r in rs])),
                     f"{mean_ci([r['found'] for r in rs])[0]:.2f} / "
                     f"{mean_ci([r['truth'] for r in rs])[0]:.2f}",
                     f"{mean_ci([r['stay_fraction'] for r in rs])[0]:.2f}",
                     fmt(*mean_ci([r["p_all_found_final"] for r in rs]), digits=3),
                     f"{m:.0f} +- {ci:.0f} [{reached}]"]
            print("| " + " | ".join(cells) + " |")

def t90_censored(rs, steps, default_steps):
    """The mean and margin of the first t at which P(all found) reached 0.9, a run that never
    did counted at the mission's end (the study's steps, else its curves' length, else
    default_steps), and how many runs reached it."""
    horizon = steps or max(len(r.get("ospa2_curve", [])) for r in rs) or default_steps
    ts = [r["t_all_found_90"] for r in rs]
    return mean_ci([t if t >= 0 else horizon for t in ts]), sum(t >= 0 for t in ts)


def compact(data, runs, scenarios, name, values, paired, default_steps):
    head = ["scenario", "UniSaT", "paper's planner", "baseline", "ratio (paper's)",
            "paired UniSaT - baseline", "found / true", "stay", "P(all found) at T",
            "t to 0.9 [runs]"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for s in scenarios:
        st = {p: mean_ci(values(s, p, "ospa2_all_final")) for p in ("unisat", "unisat-paper", "multiobjective")}
        mb, cb = st["multiobjective"]
        cell = lambda p: (f"**{fmt(*st[p])}**" if st[p][0] + st[p][1] < mb - cb else fmt(*st[p]))
        base = s.removesuffix("-walking")
        ratio = f"{st['unisat'][0] / mb:.3f}"
        if base in PAPER and s == base:
            ratio += f" ({PAPER[base][0] / PAPER[base][1]:.3f})"
        rs = [r for _, r in sorted(runs[(s, "unisat")].items())]
        (cens, _), reached = t90_censored(rs, data["config"].get("steps", 0), default_steps)
        found = mean_ci([r["found"] for r in rs])[0]
        truth = mean_ci([r["truth"] for r in rs])[0]
        print("| " + " | ".join([
            name(s), cell("unisat"), cell("unisat-paper"), fmt(mb, cb), ratio,
            fmt(*paired(s, "unisat", "multiobjective", "ospa2_all_final")), f"{found:.2f} / {truth:.2f}",
            f"{mean_ci([r['stay_fraction'] for r in rs])[0]:.2f}",
            f"{mean_ci([r['p_all_found_final'] for r in rs])[0]:.3f}",
            f"{cens:.0f} [{reached}]"]) + " |")


if __name__ == "__main__":
    main(sys.argv)
