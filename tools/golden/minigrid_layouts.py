#!/usr/bin/env python3
"""Golden Minigrid CrossingEnv layouts for neuromod's C++ port (envs/minigrid/crossing.h).

This is our own re-implementation of Farama Minigrid's CrossingEnv._gen_grid (v3.x), written
from the facts in docs/reference/minigrid.md §1.2 (upstream Farama-Foundation/Minigrid 9092872,
`minigrid/envs/crossing.py`), but drawing from numpy's real `Generator(PCG64(SeedSequence(seed)))`
exactly as Gymnasium's `reset(seed=...)` builds it.
It prints, for each variant and seed, the layout as strings ('#' wall, 'L' lava, 'G' goal,
'.' empty; row y, column x), then the layout of the *next* reset (Gymnasium: later resets
continue the stream), as a C++ initialiser for src/neuromod/envs/minigrid/crossing_test.cc.

Run with numpy 1.24:  /usr/bin/python3 tools/golden/minigrid_layouts.py
"""
import numpy as np

VARIANTS = [
    ("SimpleCrossingS9N1", 9, 1, "#"),
    ("SimpleCrossingS9N2", 9, 2, "#"),
    ("SimpleCrossingS9N3", 9, 3, "#"),
    ("LavaCrossingS9N1", 9, 1, "L"),
    ("LavaCrossingS9N2", 9, 2, "L"),
    ("LavaCrossingS9N3", 9, 3, "L"),
]
SEEDS = [0, 1, 42, 860, 861, 12345]


def gen_layout(rng, size, num_crossings, obstacle):
    width = height = size
    grid = [["." for _ in range(width)] for _ in range(height)]  # grid[y][x]
    for x in range(width):
        grid[0][x] = grid[height - 1][x] = "#"
    for y in range(height):
        grid[y][0] = grid[y][width - 1] = "#"
    grid[height - 2][width - 2] = "G"  # goal at (W-2, H-2); agent at (1, 1) facing right
    v, h = object(), object()
    rivers = [(v, i) for i in range(2, height - 2, 2)]
    rivers += [(h, j) for j in range(2, width - 2, 2)]
    rng.shuffle(rivers)
    rivers = rivers[:num_crossings]
    rivers_v = sorted(pos for d, pos in rivers if d is v)
    rivers_h = sorted(pos for d, pos in rivers if d is h)
    for j in rivers_h:
        for i in range(1, width - 1):
            grid[j][i] = obstacle
    for i in rivers_v:
        for j in range(1, height - 1):
            grid[j][i] = obstacle
    path = [h] * len(rivers_v) + [v] * len(rivers_h)
    rng.shuffle(path)
    limits_v = [0] + rivers_v + [height - 1]
    limits_h = [0] + rivers_h + [width - 1]
    room_i, room_j = 0, 0
    for d in path:
        if d is h:
            i = limits_v[room_i + 1]
            j = rng.choice(range(limits_h[room_j] + 1, limits_h[room_j + 1]))
            room_i += 1
        else:
            i = rng.choice(range(limits_v[room_i] + 1, limits_v[room_i + 1]))
            j = limits_h[room_j + 1]
            room_j += 1
        grid[j][i] = "."
    return ["".join(row) for row in grid]


def main():
    for name, size, n, obstacle in VARIANTS:
        for seed in SEEDS:
            rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
            first = gen_layout(rng, size, n, obstacle)
            second = gen_layout(rng, size, n, obstacle)
            print(f'    {{"{name}", {seed},')
            print("     {" + ", ".join(f'"{r}"' for r in first) + "},")
            print("     {" + ", ".join(f'"{r}"' for r in second) + "}},")


if __name__ == "__main__":
    main()
