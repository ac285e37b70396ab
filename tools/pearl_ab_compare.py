#!/usr/bin/env python3
"""A/B of PEARL meta-training on the point robot: neuromod (`neuromod run pearl-point-robot-small`,
<run>/<policy>/seed<k>/eval.csv) against the authors' code (tools/golden/pearl_reference_run.py,
<dir>/progress.csv). Both files hold oyster's test metric per iteration (mean over the test tasks
of the last trajectory's return after two exploration trajectories).

Prints a markdown table (test return at every --every-th iteration, then the mean over windows of
iterations) and draws the curves into --plot.

  /usr/bin/python3 tools/pearl_ab_compare.py --ours results/pearl-point-robot-small \
      --reference spn=results/pearl-point-robot-small/reference/spn \
      --plot results/pearl-point-robot-small/reference/test_return_ab.png
"""
import argparse
import csv
import glob
import os


def read_column(path, column):
    with open(path) as f:
        return {int(r["iteration"]): float(r[column]) for r in csv.DictReader(f)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ours", required=True, help="a pearl run folder (<policy>/seed<k>/eval.csv)")
    ap.add_argument("--reference", action="append", default=[],
                    help="POLICY=DIR of a pearl_reference_run.py output (repeatable)")
    ap.add_argument("--every", type=int, default=10)
    ap.add_argument("--plot")
    args = ap.parse_args()

    curves = {}  # label -> {iteration: return}
    for path in sorted(glob.glob(os.path.join(args.ours, "*", "seed*", "eval.csv"))):
        policy = os.path.basename(os.path.dirname(os.path.dirname(path)))
        seed = os.path.basename(os.path.dirname(path))
        curves[f"neuromod {policy} {seed}"] = read_column(path, "test_return")
    for item in args.reference:
        policy, _, folder = item.partition("=")
        if not folder:
            ap.error(f"--reference {item!r}: expected POLICY=DIR")
        curves[f"reference {policy}"] = read_column(os.path.join(folder, "progress.csv"),
                                                    "test_return")
    if not curves:
        ap.error("no eval.csv under --ours and no --reference")

    labels = list(curves)
    last = max(max(c) for c in curves.values())
    print("| iteration | " + " | ".join(labels) + " |")
    print("|---:|" + "---:|" * len(labels))
    for it in list(range(0, last + 1, args.every)) + ([last] if last % args.every else []):
        cells = [f"{curves[l][it]:.1f}" if it in curves[l] else "" for l in labels]
        print(f"| {it} | " + " | ".join(cells) + " |")
    windows = [(0, 37), (38, 59), (60, 99)]
    for lo, hi in windows:
        cells = []
        for l in labels:
            values = [v for i, v in curves[l].items() if lo <= i <= hi]
            cells.append(f"{sum(values) / len(values):.1f} ({len(values)})" if values else "")
        print(f"| mean {lo}–{hi} (n) | " + " | ".join(cells) + " |")

    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for l in labels:
            its = sorted(curves[l])
            ax.plot(its, [curves[l][i] for i in its], label=l,
                    linestyle="--" if l.startswith("reference") else "-")
        ax.set_xlabel("iteration (1,000 gradient steps each)")
        ax.set_ylabel("test return (oyster's metric)")
        ax.set_title("PEARL, point robot, 64-unit networks: neuromod vs the authors' code")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
