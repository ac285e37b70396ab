#!/usr/bin/env python3
"""Modulatory neurons over a PENN-A run (issue 19 §4): for the best genome of every generation
(checkpoint/best_genomes.bin) and the final population (checkpoint/population.bin), the number of
standard and modulatory non-input neurons and of *effective* modulatory connections: outgoing links
with |W| = |10 g³| ≥ 0.1 (the phenotype's threshold) of modulatory neurons that have at least one
incoming standard link (otherwise their output is tanh(0) = 0). A network without any has no
plasticity at all.

Reads neuromod's genome files (evolution/genome_io.h: "NMGENOME", uint32 version, uint64 count,
per genome int32 num_inputs, num_outputs, rows, rows type bytes, rows × targets doubles, 5 rule
doubles). Usage: penna_genome_stats.py RUN/penna/seed0 [--every 25]
"""
import argparse
import struct
import sys
from pathlib import Path


def read_genomes(path):
    data = Path(path).read_bytes()
    if data[:8] != b"NMGENOME":
        raise SystemExit(f"{path}: not a neuromod genome file")
    (version,) = struct.unpack_from("<I", data, 8)
    (count,) = struct.unpack_from("<Q", data, 12)
    pos, genomes = 20, []
    for _ in range(count):
        n_in, n_out, rows = struct.unpack_from("<iii", data, pos)
        pos += 12
        types = list(data[pos:pos + rows])
        pos += rows
        targets = rows - n_in - 1
        weights = struct.unpack_from(f"<{rows * targets}d", data, pos)
        pos += 8 * rows * targets
        rule = struct.unpack_from("<5d", data, pos)
        pos += 40
        genomes.append((n_in, n_out, types, weights, rule))
    return version, genomes


def stats(genome):
    n_in, n_out, types, weights, _ = genome
    rows = len(types)
    targets = rows - n_in - 1
    mod_rows = [r for r in range(n_in + 1, rows) if types[r] == 1]

    def link(r, t):
        return abs(10 * weights[r * targets + t] ** 3) >= 0.1

    # A modulatory neuron with no incoming standard link outputs tanh(0) = 0 and modulates
    # nothing either.
    driven = [r for r in mod_rows
              if any(link(src, r - n_in - 1) for src in range(rows) if types[src] == 0)]
    effective = sum(1 for r in driven for t in range(targets) if link(r, t))
    return targets - len(mod_rows), len(mod_rows), effective


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--every", type=int, default=25)
    args = ap.parse_args()
    _, best = read_genomes(args.run / "checkpoint" / "best_genomes.bin")
    print("| generation | standard (incl. output) | modulatory | effective modulatory links |")
    print("|---|---|---|---|")
    for g, genome in enumerate(best):
        if g % args.every == 0 or g == len(best) - 1:
            s, m, e = stats(genome)
            print(f"| {g} | {s} | {m} | {e} |")
    with_mod = sum(1 for genome in best if stats(genome)[2] > 0)
    print(f"\nBest genomes with at least one effective modulatory link: {with_mod} of {len(best)}"
          " generations.")
    _, population = read_genomes(args.run / "checkpoint" / "population.bin")
    counts = {}
    effective = 0
    for genome in population:
        _, m, e = stats(genome)
        counts[m] = counts.get(m, 0) + 1
        effective += e > 0
    hist = ", ".join(f"{m}: {n}" for m, n in sorted(counts.items()))
    print(f"Final population ({len(population)}): modulatory neurons per genome {{{hist}}}; "
          f"{effective} genomes with an effective modulatory link.")


if __name__ == "__main__":
    sys.exit(main())
