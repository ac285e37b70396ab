#!/usr/bin/env python3
"""A hand-built PENN-A network for the double T-maze (issue 19 §4): can a network of the class
PENN-A evolves switch goals in our maze, and does it need modulatory neurons to do so?

Evolution in `penna-tmaze` settled on a fixed path (0.39x of the optimum; docs/results.md). This
tool builds, by hand, networks of the same class — the same neuron model, weight range (|W| <= 10,
|W| < 0.1 absent), 3 passes per step, transmission noise — that read the same inputs evolution had
(the transformed latent of the run's trained autoencoder for every view,
`plots/network_inputs.csv` written by `neuromod report`), and scores them with neuromod's own
evaluator (`neuromod report` re-evaluates best_genome.json on fresh trials).

The views of the four maze ends are identical (with and without the cue), so an end cannot be
told from another; a controller has to count. Controllers:

  fixed    one junction detector J and a constant memory: turn right at both junctions
           (always the same end; what evolution found);
  search   the systematic search, without modulatory neurons (no plasticity at all): three
           detectors fitted to the inputs — J (a junction ahead: the first or a second-level
           one), A (a maze end ahead), F (a maze end ahead without the teal cue: the failure) —
           and bistable latch neurons (self-excitation 10): K (past the first junction: set by
           J, reset by A), the turn memories T1, T2 (first and second junction; +1 = right)
           and their copies S1, S2. A failure loads S <- (T2, -T1) while F is on, and T <- S
           once F is off (a master-slave pair, so one failure advances the search by exactly
           one end: the rotation (T1, T2) -> (T2, -T1) visits the four ends 2, 0, 3, 1 in a
           cycle); gated loads are AND neurons of F (or not F) and the source's sign. The
           output turns at a junction by T1 before K is set, by T2 after.

The report's goal-switching summary tells whether the search behaves as designed (episodes to the
goal after a switch <= 4, every switch followed). A network in which one latch is replaced by
modulated plasticity is not built here: the search above needs none, which is the finding — the
network class can represent goal switching in this maze without modulation, so the fixed path is
a failure of the search through genomes, not of what the genomes can express.

Usage: penna_tmaze_controller.py --neuromod PATH --run DIR/penna/seed0 [--trials 64]
       [--inputs network_inputs.csv] [--keep DIR]
  RUN is a finished penna-tmaze run's seed directory with its checkpoint (the report reads the
  trained autoencoder from it). Prints the detectors' margins and one markdown table.
       penna_tmaze_controller.py --inputs network_inputs.csv --genomes-only DIR
  writes fixed.json and search.json (genome files, evolution/genome_io.h) to DIR without
  evaluating them (tests/penna_tmaze_controller_test.cc evaluates them on given inputs).
"""
import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

GOALS = 4
START, STEM, J1 = (0, 3, "S"), (1, 3, "S"), (2, 3, "S")
AFTER_J1 = [(2, 2, "W"), (2, 4, "E")]
J2 = [(2, 1, "W"), (2, 5, "E")]
APPROACH = {0: (3, 1, "S"), 1: (3, 5, "S"), 2: (1, 1, "N"), 3: (1, 5, "N")}  # end ahead
REACHABLE = [START, STEM, J1, *AFTER_J1, *J2, *APPROACH.values()]


def load_inputs(path):
    """{(row, col, orientation, goal): input vector} from network_inputs.csv."""
    import csv
    table = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            m = re.fullmatch(r"\((\d+),(\d+)\)([NESW]) g(\d)", row["label"])
            if m:
                key = (int(m[1]), int(m[2]), m[3], int(m[4]))
                table[key] = np.array([float(v) for k, v in row.items() if k.startswith("x")])
    missing = [(*v, g) for v in REACHABLE for g in range(GOALS) if (*v, g) not in table]
    if missing:
        raise SystemExit(f"{path}: no input row for the views {missing[:4]}...")
    return table


def fit_detector(table, positive):
    """Max-margin a = w.x + b (|w|, |b| <= 10) over the views a crash-free agent sees: a >= t on
    the positive views, a <= -t on the others. Returns (w, b, t)."""
    xs, ys = [], []
    for view in REACHABLE:
        for g in range(GOALS):
            xs.append(table[(*view, g)])
            ys.append(1.0 if positive(view, g) else -1.0)
    x, y = np.array(xs), np.array(ys)
    n = x.shape[1]
    c = np.zeros(n + 2)
    c[-1] = -1.0  # maximise t
    a_ub = np.hstack([-y[:, None] * x, -y[:, None], np.ones((len(y), 1))])
    res = linprog(c, A_ub=a_ub, b_ub=np.zeros(len(y)),
                  bounds=[(-10, 10)] * (n + 1) + [(None, 20)], method="highs")
    if not res.success:
        raise SystemExit(f"linear programme failed: {res.message}")
    return res.x[:n], res.x[n], res.x[-1]


class Builder:
    """Genes of a network [inputs | bias | neurons]; the phenotype weight is W = 10 g^3."""

    def __init__(self, num_inputs):
        self.n_in, self.names, self.types, self.w = num_inputs, [], [], {}

    def neuron(self, name, kind="standard"):
        self.names.append(name)
        self.types.append(kind)

    def row(self, source):
        if isinstance(source, int):
            return source
        return self.n_in if source == "bias" else self.n_in + 1 + self.names.index(source)

    def connect(self, source, target, weight):
        """Neurons may be named before they are declared; rows are resolved in genome()."""
        if abs(weight) >= 0.1:  # below the phenotype threshold a connection is absent
            self.w[(source, target)] = float(np.clip(weight, -10, 10))

    def genome(self):
        rows = self.n_in + 1 + len(self.names)
        weights = [[0.0] * len(self.names) for _ in range(rows)]
        for (source, target), value in self.w.items():
            weights[self.row(source)][self.names.index(target)] = float(np.cbrt(value / 10.0))
        return {"num_inputs": self.n_in, "num_outputs": 1,
                "types": ["standard"] * (self.n_in + 1) + self.types, "weights": weights,
                "rule": {k: 0.0 for k in ("A", "B", "C", "D", "eta")}}


def add_detector(b, name, det, gain):
    """A neuron firing (+1) on the detector's views, -1 elsewhere: pre-activation s (w.x + b) with
    s = gain / t so that every view is `gain` from 0, or as near as the weight bound allows."""
    w, bias, t = det
    scale = min(gain / t, 10.0 / max(np.max(np.abs(w)), abs(bias)))
    b.neuron(name)
    for i, wi in enumerate(w):
        b.connect(i, name, wi * scale)
    b.connect("bias", name, bias * scale)


def and_gate(b, name, inputs, strength=4.0):
    """+1 when every (source, sign) has sign * source = +1, else -1 (sources are +-1 signals)."""
    b.neuron(name)
    for source, sign in inputs:
        b.connect(source, name, strength * sign)
    b.connect("bias", name, -strength * (len(inputs) - 1))


def latch(b, name, born, set_reset=None, drive=8.0):
    """Bistable neuron (self-excitation 10: tanh(5 o) keeps +-1); `born` (+1/-1) is the state the
    born activation 0 falls into; each (set, reset) pair of +-1 gates pushes it by +-drive."""
    b.neuron(name)
    b.connect(name, name, 10.0)
    b.connect("bias", name, 1.0 * born)
    for s, r in set_reset or []:
        b.connect(s, name, drive)
        b.connect(r, name, -drive)


def build(kind, dets, n_in):
    b = Builder(n_in)
    b.neuron("out")
    add_detector(b, "J", dets["J"], gain=8.0)
    if kind == "fixed":
        latch(b, "T1", born=+1)
        and_gate(b, "R", [("J", 1), ("T1", 1)])
        b.connect("R", "out", 4.0)
        b.connect("bias", "out", 4.0)  # R = -1 off: 0 pre-activation; on: 8 (right)
        return b.genome()
    add_detector(b, "A", dets["A"], gain=8.0)
    add_detector(b, "F", dets["F"], gain=8.0)
    # Gates are declared before the latches they drive (order does not matter: every pass
    # reads the previous pass's activations).
    for k, source, sign in (("1", "T2", 1), ("2", "T1", -1)):  # S <- (T2, -T1) while F
        and_gate(b, f"sS{k}", [("F", 1), (source, sign)])
        and_gate(b, f"rS{k}", [("F", 1), (source, -sign)])
    for k in ("1", "2"):  # T <- S while not F
        and_gate(b, f"sT{k}", [("F", -1), (f"S{k}", 1)])
        and_gate(b, f"rT{k}", [("F", -1), (f"S{k}", -1)])
    latch(b, "K", born=-1, set_reset=[("J", "A")])
    for k in ("1", "2"):
        latch(b, f"T{k}", born=+1, set_reset=[(f"sT{k}", f"rT{k}")])
        latch(b, f"S{k}", born=+1, set_reset=[(f"sS{k}", f"rS{k}")])
    # The output: right (+) or left (-) at a junction by T1 before K is set, by T2 after.
    for name, k_sign, memory, sign in (("R1", -1, "T1", 1), ("L1", -1, "T1", -1),
                                       ("R2", 1, "T2", 1), ("L2", 1, "T2", -1)):
        and_gate(b, name, [("J", 1), ("K", k_sign), (memory, sign)])
        b.connect(name, "out", 4.0 * sign)
    return b.genome()


def evaluate(neuromod, run, genome, trials, workdir, name):
    """Re-evaluates `genome` as the run's best genome with `neuromod report`."""
    root = Path(workdir) / name
    seed_dir = root / "penna" / run.name
    shutil.copytree(run, seed_dir, ignore=shutil.ignore_patterns("plots"))
    experiment = run.parent.parent / "experiment.yaml"
    if experiment.exists():
        shutil.copy(experiment, root / "experiment.yaml")
    config = (seed_dir / "config.yaml").read_text()
    (seed_dir / "config.yaml").write_text(re.sub(r"(?m)^trials: .*$", f"trials: {trials}", config))
    (seed_dir / "best_genome.json").write_text(
        json.dumps({"generation": -1, "fitness": None, "genome": genome}, indent=1))
    out = subprocess.run([neuromod, "report", str(root)], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{name}: neuromod report failed:\n{out.stderr}")
    md = (root / "report.md").read_text()
    m = re.search(r"fitness ([-0-9.e]+) \(optimal ([-0-9.e]+)\)", md)
    if not m:
        raise SystemExit(f"{name}: no re-evaluated fitness in the report:\n{md}")
    start = md.find("Goal switching")
    return float(m[1]), float(m[2]), md[start:] if start >= 0 else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--neuromod")
    ap.add_argument("--run", type=Path, help="a penna-tmaze run's seed directory")
    ap.add_argument("--genomes-only", type=Path, help="write the genomes here; no evaluation")
    ap.add_argument("--inputs", type=Path,
                    help="network_inputs.csv (default: RUN/../../plots/network_inputs.csv)")
    ap.add_argument("--trials", type=int, default=64)
    ap.add_argument("--keep", type=Path, help="keep the evaluated copies and genomes here")
    args = ap.parse_args()
    if args.genomes_only is None and (args.neuromod is None or args.run is None):
        ap.error("--neuromod and --run are required unless --genomes-only is given")
    if args.genomes_only is not None and args.inputs is None:
        ap.error("--genomes-only needs --inputs")
    table = load_inputs(args.inputs or args.run.parent.parent / "plots" / "network_inputs.csv")
    n_in = len(next(iter(table.values())))
    dets = {
        "J": fit_detector(table, lambda v, g: v == J1 or v in J2),
        "A": fit_detector(table, lambda v, g: v in APPROACH.values()),
        "F": fit_detector(table, lambda v, g: v in APPROACH.values() and v != APPROACH[g]),
    }
    print("| detector | fires on | margin of w.x + b (|w| <= 10) |\n|---|---|---|")
    fires = {"J": "the 3 junction views", "A": "the 4 views of a maze end ahead",
             "F": "a maze end ahead without the teal cue"}
    for k, (_, _, t) in dets.items():
        print(f"| {k} | {fires[k]} | {t:.3f} |")
    bad = [k for k, (_, _, t) in dets.items() if t <= 0]
    if bad:
        raise SystemExit(f"not linearly separable in these inputs: {', '.join(bad)}")
    if args.genomes_only is not None:
        args.genomes_only.mkdir(parents=True, exist_ok=True)
        for kind in ("fixed", "search"):
            (args.genomes_only / f"{kind}.json").write_text(
                json.dumps({"genome": build(kind, dets, n_in)}, indent=1))
        return 0
    work = args.keep or Path(tempfile.mkdtemp(prefix="tmaze_controller_"))
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for kind in ("fixed", "search"):
        genome = build(kind, dets, n_in)
        (work / f"{kind}.json").write_text(json.dumps({"genome": genome}, indent=1))
        fitness, optimum, behaviour = evaluate(args.neuromod, args.run, genome, args.trials, work,
                                               kind)
        rows.append((kind, len(genome["types"]) - n_in - 1, fitness, optimum, behaviour))
    print(f"\n| controller | neurons (non-input) | modulatory | fitness ({args.trials} trials) | "
          "optimum | / optimum |\n|---|---|---|---|---|---|")
    for kind, n, fitness, optimum, _ in rows:
        print(f"| {kind} | {n} | 0 | {fitness:.2f} | {optimum:.2f} | {fitness / optimum:.2f} |")
    for kind, *_, behaviour in rows:
        print(f"\n{kind}:\n{behaviour.strip()}")
    if not args.keep:
        shutil.rmtree(work)


if __name__ == "__main__":
    sys.exit(main())
