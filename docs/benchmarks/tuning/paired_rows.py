"""Row statistics of two ensembles of the same pours stopped at different times, paired.

    python3 docs/benchmarks/tuning/paired_rows.py REF NEW [PATCHED]

REF and NEW are `mesogeo ensemble` folders of the same scene and experiments (so the same
trajectories, stopped by two rest criteria); their parts need samples.parquet and
summary.parquet. PATCHED, optional, is a file of experiment numbers (whitespace apart):
the statistics are then also given for those experiments and for the others.

Printed: the paired difference NEW - REF of each summary quantity (95 % t interval over
the experiments), and per row and component (S_zz, S_xx) the pooled mean (relative), CV
and P(S > 2 mean), P(S > 3 mean), with a 95 % percentile bootstrap that draws whole
experiments, the same draw for both ensembles; and how many samples moved by over 1 %.
"""

import glob
import math
import random
import statistics
import sys

import run_tables

DRAWS = 2000
SUMMARY = ["steps", "sim_time", "coordination", "rattler_fraction", "porosity", "k0", "height"]


def parts(folder):
    """Experiment number -> (part folder, its summary table)."""
    out = {}
    for part in glob.glob(f"{folder}/parts/e*"):
        (s,) = run_tables.read(part, "summary")
        out[s["experiment"][0]] = (part, s)
    return out


def row_stats(values):
    m = statistics.fmean(values)
    return {
        "mean": m,
        "cv": statistics.stdev(values) / m,
        "p2": sum(v > 2 * m for v in values) / len(values),
        "p3": sum(v > 3 * m for v in values) / len(values),
    }


def t95(n):
    """Student's t quantile for a 95 % interval, n - 1 degrees of freedom (n >= 2)."""
    table = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31,
             9: 2.26, 10: 2.23, 15: 2.13, 20: 2.09, 30: 2.04, 40: 2.02}
    return table[max(k for k in table if k <= n - 1)]


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    ref, new = parts(sys.argv[1]), parts(sys.argv[2])
    common = sorted(set(ref) & set(new))
    if len(common) < 3:
        sys.exit(f"{len(common)} experiments in both folders: at least 3 are needed")
    subsets = {"all": common}
    if len(sys.argv) == 4:
        patched = {int(x) for x in open(sys.argv[3]).read().split()}
        subsets["listed"] = [e for e in common if e in patched]
        subsets["not listed"] = [e for e in common if e not in patched]

    summary = {e: (ref[e][1], new[e][1]) for e in common}
    print(f"{len(common)} experiments; NEW - REF, paired, 95 % t interval:")
    for k in SUMMARY:
        d = [b[k][0] - a[k][0] for a, b in summary.values()]
        m, h = statistics.fmean(d), t95(len(d)) * statistics.stdev(d) / math.sqrt(len(d))
        base = statistics.fmean(a[k][0] for a, _ in summary.values())
        print(f"  {k}: REF {base:.6g}, difference {m:.4g} [{m - h:.4g}, {m + h:.4g}]")

    samples = {e: (run_tables.read(ref[e][0], "samples")[0],
                   run_tables.read(new[e][0], "samples")[0]) for e in common}
    rows = sorted(set(samples[common[0]][0]["row"]), key=lambda r: float(r.split("@")[1]))
    rng = random.Random(1)
    for name, es in subsets.items():
        if len(es) < 3:
            continue
        print(f"\n## {name} ({len(es)} experiments)\n")
        print("| row | component | statistic | REF | NEW - REF [95 %] | samples moved > 1 % |")
        print("|---|---|---|---|---|---|")
        draws = [[rng.choice(es) for _ in es] for _ in range(DRAWS)]
        for row in rows:
            for comp in ["szz", "sxx"]:
                def values(e, k):
                    t = samples[e][k]
                    return [v for r, v in zip(t["row"], t[comp]) if r == row]
                va = {e: values(e, 0) for e in es}
                vb = {e: values(e, 1) for e in es}
                moved = sum(abs(y - x) > 0.01 * abs(x) for e in es for x, y in zip(va[e], vb[e]))
                total = sum(len(va[e]) for e in es)
                a = row_stats([v for e in es for v in va[e]])
                b = row_stats([v for e in es for v in vb[e]])
                boot = []
                for pick in draws:
                    x = row_stats([v for e in pick for v in va[e]])
                    y = row_stats([v for e in pick for v in vb[e]])
                    boot.append({k: y[k] - x[k] for k in x})
                for k in ["mean", "cv", "p2", "p3"]:
                    ds = sorted(d[k] for d in boot)
                    lo, hi = ds[int(0.025 * DRAWS)], ds[int(0.975 * DRAWS) - 1]
                    # The mean's difference relative to REF's mean.
                    s = a["mean"] if k == "mean" else 1.0
                    label = "mean (relative)" if k == "mean" else k
                    extra = f"{moved} of {total}" if k == "mean" else ""
                    print(f"| {row} | {comp} | {label} | {a[k]:.4g} | {(b[k] - a[k]) / s:+.4f} "
                          f"[{lo / s:+.4f}, {hi / s:+.4f}] | {extra} |")


if __name__ == "__main__":
    main()
