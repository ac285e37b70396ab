#!/usr/bin/env python3
"""A/B of PENN-A runs: the authors' code (dlpbc/penn-a train_ctgraph.py summary.csv files) vs
neuromod (penna run directories, <dir>/penna/seed<k>/generations.csv).

Prints, per implementation, the best and mean fitness per generation (mean and standard
deviation over seeds) at every `--every`-th generation as a markdown table, and draws both
curves with ±1 sd bands into --plot.

  /usr/bin/python3 tools/penna_ab_compare.py --reference runs/penna/ref-* \
      --ours runs/penna/ours-p100-g30 --plot results/penna-ab/curves.png
"""
import argparse
import csv
import glob
import os

import numpy as np


def ReadReference(dirs):
    runs = []
    for d in dirs:
        # A train_ctgraph.py output folder (log/<run>/<date>/summary.csv) or a copy of one
        # run's files (results/penna-ab/reference-*/summary.csv).
        paths = sorted(glob.glob(os.path.join(d, "log", "*", "*", "summary.csv")))
        if not paths and os.path.exists(os.path.join(d, "summary.csv")):
            paths = [os.path.join(d, "summary.csv")]
        for path in paths:
            with open(path) as f:
                rows = [r for r in csv.reader(f)][1:]
            runs.append((path, np.array([[float(r[1]), float(r[3])] for r in rows if r])))
    return runs


def ReadOurs(dirs):
    runs = []
    for d in dirs:
        for path in sorted(glob.glob(os.path.join(d, "penna", "seed*", "generations.csv"))):
            with open(path) as f:
                rows = list(csv.DictReader(f))
            runs.append((path, np.array([[float(r["best_fitness"]), float(r["mean_fitness"])]
                                         for r in rows])))
    return runs


def Stack(runs):
    n = min(len(r) for _, r in runs)
    return np.stack([r[:n] for _, r in runs])  # seeds x generations x (best, mean)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--reference", nargs="+", default=[])
    parser.add_argument("--ours", nargs="+", default=[])
    parser.add_argument("--every", type=int, default=5)
    parser.add_argument("--plot")
    args = parser.parse_args()
    sets = [("reference (dlpbc/penn-a)", ReadReference(args.reference)),
            ("neuromod", ReadOurs(args.ours))]
    sets = [(name, runs) for name, runs in sets if runs]
    for name, runs in sets:
        a = Stack(runs)
        print("\n%s: %d seeds, %d generations" % (name, a.shape[0], a.shape[1]))
        print("| generation | best (mean ± sd) | mean fitness (mean ± sd) |\n|---|---|---|")
        gens = list(range(0, a.shape[1], args.every))
        if gens[-1] != a.shape[1] - 1:
            gens.append(a.shape[1] - 1)
        for g in gens:
            print("| %d | %.1f ± %.1f | %.1f ± %.1f |" % (
                g, a[:, g, 0].mean(), a[:, g, 0].std(ddof=1) if a.shape[0] > 1 else 0,
                a[:, g, 1].mean(), a[:, g, 1].std(ddof=1) if a.shape[0] > 1 else 0))
        print("final best per seed:", " ".join("%.1f" % v for v in a[:, -1, 0]))
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for (name, runs), colour in zip(sets, ["tab:red", "tab:blue"]):
            a = Stack(runs)
            x = np.arange(a.shape[1])
            for k, title in enumerate(["best fitness", "population mean fitness"]):
                m = a[:, :, k].mean(0)
                s = a[:, :, k].std(0, ddof=1) if a.shape[0] > 1 else np.zeros_like(m)
                axes[k].plot(x, m, color=colour, label="%s (%d seeds)" % (name, a.shape[0]))
                axes[k].fill_between(x, m - s, m + s, color=colour, alpha=0.2)
                axes[k].set_title(title)
                axes[k].set_xlabel("generation")
        axes[0].axhline(96.5, color="grey", linestyle="--", label="optimum 96.5")
        axes[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print("wrote", args.plot)


if __name__ == "__main__":
    main()
