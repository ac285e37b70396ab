#!/usr/bin/env python3
"""Golden rollouts for neuromod's native Minigrid CrossingEnv (envs/minigrid/crossing.h).

An independent, literal Python re-implementation of Farama Minigrid's CrossingEnv written from
the facts in docs/reference/minigrid.md §1 (layout, step, gen_obs_grid with slice / rotate_left /
process_vis / encode; upstream Farama-Foundation/Minigrid 9092872, v3.1.0:
`minigrid/envs/crossing.py`, `minigrid/minigrid_env.py`, `minigrid/core/grid.py`), seeded like
Gymnasium with numpy's Generator(PCG64(SeedSequence(seed))). Actions are drawn with
np.random.default_rng(action_seed).integers(0, num_actions), which the C++ test reproduces with
its own numpy-compatible generator. After an episode ends, reset() continues the stream.
Prints per rollout: the FNV-1a 64 hash of every observation byte (reset observations included),
the number of episodes, the summed reward and a list of (t, reward*1e6 rounded, term, trunc)
for the episode ends, as C++ initialisers for crossing_test.cc.

Run with numpy 1.24:  /usr/bin/python3 tools/golden/minigrid_rollouts.py
"""
import numpy as np

OBJECT_TO_IDX = {"unseen": 0, "empty": 1, "wall": 2, "goal": 8, "lava": 9}
COLOR_TO_IDX = {"red": 0, "green": 1, "grey": 5}
DIR_TO_VEC = [(1, 0), (0, 1), (-1, 0), (0, -1)]


class Obj:
    def __init__(self, type_, color):
        self.type, self.color = type_, color

    def see_behind(self):
        return self.type != "wall"

    def can_overlap(self):
        return self.type in ("goal", "lava")

    def encode(self):
        return (OBJECT_TO_IDX[self.type], COLOR_TO_IDX[self.color], 0)


def Wall():
    return Obj("wall", "grey")


def Lava():
    return Obj("lava", "red")


def Goal():
    return Obj("goal", "green")


class Grid:
    def __init__(self, w, h):
        self.width, self.height = w, h
        self.grid = [None] * (w * h)

    def get(self, i, j):
        return self.grid[j * self.width + i]

    def set(self, i, j, v):
        self.grid[j * self.width + i] = v

    def slice(self, top_x, top_y, w, h):
        g = Grid(w, h)
        for j in range(h):
            for i in range(w):
                x, y = top_x + i, top_y + j
                if 0 <= x < self.width and 0 <= y < self.height:
                    v = self.get(x, y)
                else:
                    v = Wall()
                g.set(i, j, v)
        return g

    def rotate_left(self):
        g = Grid(self.height, self.width)
        for i in range(self.width):
            for j in range(self.height):
                g.set(j, g.height - 1 - i, self.get(i, j))
        return g

    def process_vis(self, agent_pos):
        mask = np.zeros((self.width, self.height), dtype=bool)
        mask[agent_pos[0], agent_pos[1]] = True
        for j in reversed(range(0, self.height)):
            for i in range(0, self.width - 1):
                if not mask[i, j]:
                    continue
                cell = self.get(i, j)
                if cell and not cell.see_behind():
                    continue
                mask[i + 1, j] = True
                if j > 0:
                    mask[i + 1, j - 1] = True
                    mask[i, j - 1] = True
            for i in reversed(range(1, self.width)):
                if not mask[i, j]:
                    continue
                cell = self.get(i, j)
                if cell and not cell.see_behind():
                    continue
                mask[i - 1, j] = True
                if j > 0:
                    mask[i - 1, j - 1] = True
                    mask[i, j - 1] = True
        for j in range(self.height):
            for i in range(self.width):
                if not mask[i, j]:
                    self.set(i, j, None)
        return mask

    def encode(self, vis_mask):
        a = np.zeros((self.width, self.height, 3), dtype="uint8")
        for i in range(self.width):
            for j in range(self.height):
                if vis_mask[i, j]:
                    v = self.get(i, j)
                    a[i, j, :] = (1, 0, 0) if v is None else v.encode()
        return a


class Crossing:
    def __init__(self, n, lava):
        self.size, self.n, self.obstacle = 9, n, (Lava if lava else Wall)
        self.max_steps = 4 * 9 * 9
        self.rng = None

    def gen_grid(self):
        w = h = self.size
        self.grid = Grid(w, h)
        for x in range(w):
            self.grid.set(x, 0, Wall())
            self.grid.set(x, h - 1, Wall())
        for y in range(h):
            self.grid.set(0, y, Wall())
            self.grid.set(w - 1, y, Wall())
        self.agent_pos, self.agent_dir = (1, 1), 0
        self.grid.set(w - 2, h - 2, Goal())
        v, hz = object(), object()
        rivers = [(v, i) for i in range(2, h - 2, 2)] + [(hz, j) for j in range(2, w - 2, 2)]
        self.rng.shuffle(rivers)
        rivers = rivers[: self.n]
        rivers_v = sorted(p for d, p in rivers if d is v)
        rivers_h = sorted(p for d, p in rivers if d is hz)
        for j in rivers_h:
            for i in range(1, w - 1):
                self.grid.set(i, j, self.obstacle())
        for i in rivers_v:
            for j in range(1, h - 1):
                self.grid.set(i, j, self.obstacle())
        path = [hz] * len(rivers_v) + [v] * len(rivers_h)
        self.rng.shuffle(path)
        limits_v = [0] + rivers_v + [h - 1]
        limits_h = [0] + rivers_h + [w - 1]
        ri = rj = 0
        for d in path:
            if d is hz:
                i = limits_v[ri + 1]
                j = self.rng.choice(range(limits_h[rj] + 1, limits_h[rj + 1]))
                ri += 1
            else:
                i = self.rng.choice(range(limits_v[ri] + 1, limits_v[ri + 1]))
                j = limits_h[rj + 1]
                rj += 1
            self.grid.set(i, j, None)

    def reset(self, seed=None):
        if seed is not None:
            self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))
        self.gen_grid()
        self.step_count = 0
        return self.gen_obs()

    def gen_obs(self):
        ax, ay = self.agent_pos
        d = self.agent_dir
        tx, ty = [(ax, ay - 3), (ax - 3, ay), (ax - 6, ay - 3), (ax - 3, ay - 6)][d]
        g = self.grid.slice(tx, ty, 7, 7)
        for _ in range(d + 1):
            g = g.rotate_left()
        mask = g.process_vis(agent_pos=(3, 6))
        g.set(3, 6, None)
        return g.encode(mask)

    def step(self, action):
        self.step_count += 1
        reward, terminated = 0.0, False
        dx, dy = DIR_TO_VEC[self.agent_dir]
        fwd = (self.agent_pos[0] + dx, self.agent_pos[1] + dy)
        cell = self.grid.get(*fwd)
        if action == 0:
            self.agent_dir = (self.agent_dir - 1) % 4
        elif action == 1:
            self.agent_dir = (self.agent_dir + 1) % 4
        elif action == 2:
            if cell is None or cell.can_overlap():
                self.agent_pos = fwd
            if cell is not None and cell.type == "goal":
                terminated = True
                reward = 1 - 0.9 * (self.step_count / self.max_steps)
            if cell is not None and cell.type == "lava":
                terminated = True
        truncated = self.step_count >= self.max_steps
        return self.gen_obs(), reward, terminated, truncated


def fnv(h, data):
    for b in data:
        h ^= int(b)
        h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


ROLLOUTS = [  # (name, n, lava, env seed, action seed, num actions, steps)
    ("SimpleCrossingS9N1", 1, False, 860, 1, 3, 1500),
    ("SimpleCrossingS9N2", 2, False, 861, 2, 7, 1500),
    ("SimpleCrossingS9N3", 3, False, 5, 3, 3, 1500),
    ("LavaCrossingS9N1", 1, True, 861, 4, 3, 1500),
    ("LavaCrossingS9N2", 2, True, 860, 5, 3, 1500),
    ("LavaCrossingS9N3", 3, True, 7, 6, 7, 1500),
]


def main():
    for name, n, lava, seed, aseed, na, steps in ROLLOUTS:
        env = Crossing(n, lava)
        arng = np.random.default_rng(aseed)
        h = fnv(0xCBF29CE484222325, env.reset(seed).tobytes())
        ends, total = [], 0.0
        for t in range(steps):
            a = int(arng.integers(0, na))
            obs, r, term, trunc = env.step(a)
            h = fnv(h, obs.tobytes())
            total += r
            if term or trunc:
                ends.append((t, int(round(r * 1e6)), int(term), int(trunc)))
                h = fnv(h, env.reset().tobytes())
        print(f'    {{"{name}", {seed}ULL, {aseed}ULL, {na}, {steps}, 0x{h:016x}ULL, {len(ends)}, {total!r},')
        print("     {" + ", ".join("{%d, %d, %d, %d}" % e for e in ends) + "}},")


if __name__ == "__main__":
    main()
