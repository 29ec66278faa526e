#!/usr/bin/env python3
"""Where UniSaT wins: Base Config on a grid of the world's two constants (issue 29, part 2).

    python3 scripts/study_grid.py [--binary build/unisat] [--runs 100] [--seed 1] [--jobs 2]
        [--planners unisat,unisat-paper,multiobjective] [--baseline multiobjective] [--steps T]
        [--out docs/study/results-grid.json] [--svg docs/study/grid.svg]
    python3 scripts/study_grid.py --from docs/study/results-grid.json [--svg FILE]

The cells: the objects' random-walk sigma in {0.1, 0.3, 1} m a step and their survival P_S in
{0.99, 0.999, 1} a step, world and model alike (each cell is data/scenarios/base.json with its
`motion.sigma` and `survival` changed; `prior_survival` follows `survival`, and the simulator
kills true objects at that rate). The same seeds in every cell and for every planner. The
script writes the nine scenario files to a temporary folder, runs one `unisat bench` over
them (or reads a results file with --from), and prints, per cell and planner: the final
OSPA(2) on all tracks with its 95% margin, the paired difference against the baseline with
its margin, the objects found at the end (GM tracks) of the true ones, the share of plans that
hover, and P(all found) at T. --svg draws the paired difference of each UniSaT planner as a
heat map (blue: below the baseline, red: above; a cell whose interval crosses 0 is hatched).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import defaultdict

from study_stats import mean_ci

SIGMAS = (0.1, 0.3, 1.0)
SURVIVALS = (0.99, 0.999, 1.0)
HERE = os.path.dirname(os.path.abspath(__file__))




def cell_name(sigma, ps):
    return f"base-s{sigma:g}-ps{ps:g}"


def write_cells(folder):
    base = json.load(open(os.path.join(HERE, "..", "data", "scenarios", "base.json")))
    paths = []
    for ps in SURVIVALS:
        for sigma in SIGMAS:
            s = json.loads(json.dumps(base))
            s["name"] = cell_name(sigma, ps)
            s["motion"]["sigma"] = sigma
            s["survival"] = ps
            s.pop("prior_survival", None)
            path = os.path.join(folder, s["name"] + ".json")
            json.dump(s, open(path, "w"), indent=1)
            paths.append(path)
    return paths


def run(args):
    with tempfile.TemporaryDirectory() as folder:
        cells = write_cells(folder)
        cmd = [args.binary, "bench", "--scenario", *cells, "--planners", args.planners, "--runs", str(args.runs),
               "--seed", str(args.seed), "--jobs", str(args.jobs), "--out", args.out]
        if args.steps:
            cmd += ["--steps", str(args.steps)]
        print("+", " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=sys.stderr)  # the bench's own table: not ours
    return json.load(open(args.out))


def table(data, baseline):
    runs = defaultdict(dict)
    planners = []
    for r in data["runs"]:
        runs[(r["scenario"], r["planner"])][r["run"]] = r
        if r["planner"] not in planners:
            planners.append(r["planner"])
    rows = []
    for ps in SURVIVALS:
        for sigma in SIGMAS:
            sc = cell_name(sigma, ps)
            b = runs.get((sc, baseline), {})
            for p in planners:
                a = runs.get((sc, p), {})
                if not a:
                    continue
                ks = sorted(a)
                err = mean_ci([a[k]["ospa2_all_final"] for k in ks])
                common = sorted(set(a) & set(b))
                paired = mean_ci([a[k]["ospa2_all_final"] - b[k]["ospa2_all_final"] for k in common]) if p != baseline and len(common) > 1 else None
                rows.append({
                    "sigma": sigma, "survival": ps, "planner": p, "runs": len(ks),
                    "ospa2": err, "paired": paired,
                    "found": sum(a[k]["found"] for k in ks) / len(ks),
                    "truth": sum(a[k]["truth"] for k in ks) / len(ks),
                    "stay": sum(a[k]["stay_fraction"] for k in ks) / len(ks),
                    "p_all": mean_ci([a[k]["p_all_found_final"] for k in ks]),
                })
    return rows, planners


def print_table(rows, baseline):
    print(f"| sigma (m/step) | P_S | planner | final OSPA(2) (m) | paired - {baseline} (m) | found / true at T | stay | P(all found) at T |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        paired = f"{r['paired'][0]:+.2f} +- {r['paired'][1]:.2f}" if r["paired"] else ""
        bold = r["paired"] and r["paired"][0] + r["paired"][1] < 0
        err = f"{r['ospa2'][0]:.2f} +- {r['ospa2'][1]:.2f}"
        print(f"| {r['sigma']:g} | {r['survival']:g} | {r['planner']} | {'**' + err + '**' if bold else err} | {paired} | "
              f"{r['found']:.2f} / {r['truth']:.2f} | {r['stay']:.2f} | {r['p_all'][0]:.3f} +- {r['p_all'][1]:.3f} |")


def svg(rows, planners, baseline, path):
    mine = [p for p in planners if p != baseline]
    cw, ch, left, top, gap = 92, 52, 70, 46, 40
    width = left + len(mine) * (3 * cw + gap)
    height = top + 3 * ch + 52
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
           '<defs><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)">'
           '<line x1="0" y1="0" x2="0" y2="6" stroke="#666" stroke-width="1"/></pattern></defs>']
    by = {(r["planner"], r["sigma"], r["survival"]): r for r in rows}
    worst = max((abs(r["paired"][0]) for r in rows if r["paired"]), default=1.0) or 1.0
    for i, p in enumerate(mine):
        x0 = left + i * (3 * cw + gap)
        out.append(f'<text x="{x0 + 1.5 * cw}" y="16" text-anchor="middle" font-weight="bold">{p} - {baseline}, final OSPA(2) (m)</text>')
        for j, sigma in enumerate(SIGMAS):
            out.append(f'<text x="{x0 + (j + 0.5) * cw}" y="{top - 8}" text-anchor="middle">sigma {sigma:g}</text>')
        for k, ps in enumerate(reversed(SURVIVALS)):
            if i == 0:
                out.append(f'<text x="{left - 6}" y="{top + (k + 0.55) * ch}" text-anchor="end">P_S {ps:g}</text>')
            for j, sigma in enumerate(SIGMAS):
                r = by.get((p, sigma, ps))
                x, y = x0 + j * cw, top + k * ch
                if not r or not r["paired"]:
                    out.append(f'<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="#eee" stroke="#fff"/>')
                    continue
                m, e = r["paired"]
                a = min(1.0, abs(m) / worst)
                colour = f"rgb({int(255 - 180 * a)},{int(255 - 120 * a)},255)" if m < 0 else f"rgb(255,{int(255 - 150 * a)},{int(255 - 180 * a)})"
                out.append(f'<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="{colour}" stroke="#fff"/>')
                if m - e <= 0 <= m + e:
                    out.append(f'<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="url(#hatch)" opacity="0.5"/>')
                out.append(f'<text x="{x + cw / 2}" y="{y + ch / 2 - 2}" text-anchor="middle">{m:+.1f}</text>')
                out.append(f'<text x="{x + cw / 2}" y="{y + ch / 2 + 13}" text-anchor="middle" font-size="10">+- {e:.1f}</text>')
    out.append(f'<text x="{left}" y="{height - 22}" font-size="11">Paired over the same worlds, 95% margins; hatched: the interval holds 0.</text>')
    out.append(f'<text x="{left}" y="{height - 8}" font-size="11">World and model share sigma (m a step) and P_S (a step).</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default=os.path.join(HERE, "..", "build", "unisat"))
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--planners", default="unisat,unisat-paper,multiobjective")
    ap.add_argument("--baseline", default="multiobjective")
    ap.add_argument("--steps", type=int, default=0, help="steps of every run (0: the scenario's 500)")
    ap.add_argument("--out", default="results-grid.json")
    ap.add_argument("--svg")
    ap.add_argument("--from", dest="source", help="a results file of an earlier run: no bench is run")
    args = ap.parse_args()
    data = json.load(open(args.source)) if args.source else run(args)
    rows, planners = table(data, args.baseline)
    if not rows:
        sys.exit("no runs of the grid's cells in the results")
    print_table(rows, args.baseline)
    if args.svg:
        svg(rows, planners, args.baseline, args.svg)


if __name__ == "__main__":
    main()
