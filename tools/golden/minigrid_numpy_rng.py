#!/usr/bin/env python3
"""Golden values for neuromod's numpy-compatible RNG (core/random/numpy_generator.h).

Prints C++ initialiser snippets that src/neuromod/core/random/numpy_generator_test.cc embeds.
Run with the system numpy (developed against numpy 1.24.2):  /usr/bin/python3 this_file.py
CI never runs this script; it only documents where the test constants came from.
"""
import ctypes

import numpy as np

SEEDS = [0, 1, 42, 860, 861, 2**32 + 7, 2**64 - 1]


def words(seed):
    return "{" + ", ".join(f"0x{int(v):016x}ULL" for v in np.random.SeedSequence(seed).generate_state(4, np.uint64)) + "}"


def main():
    print("// SeedSequence(seed).generate_state(4, uint64)")
    for s in SEEDS:
        print(f"{{{s}ULL, {words(s)}}},")
    print("// SeedSequence([1, 2, 3, 4, 5, 6]).generate_state(8, uint32)")
    print("{" + ", ".join(f"0x{int(v):08x}U" for v in np.random.SeedSequence([1, 2, 3, 4, 5, 6]).generate_state(8, np.uint32)) + "}")
    print("// SeedSequence(7, spawn_key=(3,)).generate_state(4, uint32)")
    print("{" + ", ".join(f"0x{int(v):08x}U" for v in np.random.SeedSequence(7, spawn_key=(3,)).generate_state(4, np.uint32)) + "}")

    print("// PCG64(seed) state after seeding, then first 4 random_raw (next_uint64)")
    for s in SEEDS:
        bg = np.random.PCG64(s)
        st = bg.state["state"]
        raw = bg.random_raw(4)
        print(f"{{{s}ULL, 0x{st['state'] >> 64:016x}ULL, 0x{st['state'] & (2**64 - 1):016x}ULL, "
              f"0x{st['inc'] >> 64:016x}ULL, 0x{st['inc'] & (2**64 - 1):016x}ULL, "
              "{" + ", ".join(f"0x{int(v):016x}ULL" for v in raw) + "}},")

    print("// next_uint32 x 6 (buffered halves), seeds 860 and 861")
    for s in (860, 861):
        bg = np.random.PCG64(s)
        f = bg.ctypes.next_uint32
        vals = [f(bg.ctypes.state) for _ in range(6)]
        print(f"{{{s}ULL, {{" + ", ".join(f"0x{v:08x}U" for v in vals) + "}},")

    print("// interleaving, seed 5: next_uint32, next_uint64, next_uint32, next_uint32")
    bg = np.random.PCG64(5)
    c = bg.ctypes
    print("{" + f"0x{c.next_uint32(c.state):08x}ULL, 0x{c.next_uint64(c.state):016x}ULL, "
          f"0x{c.next_uint32(c.state):08x}ULL, 0x{c.next_uint32(c.state):08x}ULL" + "}")

    print("// Generator(PCG64(seed)).integers(0, n) for n in NS, one after the other")
    ns = [1, 2, 3, 5, 7, 1, 10, 100, 1000, 2**31 + 11, 2**32, 2**32 + 1, 2**62 + 3, 1, 6]
    print("NS = {" + ", ".join(f"{n}LL" for n in ns) + "}")
    for s in (0, 860, 861):
        g = np.random.default_rng(s)
        vals = [int(g.integers(0, n)) for n in ns]
        print(f"{{{s}ULL, {{" + ", ".join(f"{v}LL" for v in vals) + "}},")

    print("// integers(-5, 9) x 8, seed 3")
    g = np.random.default_rng(3)
    print("{" + ", ".join(str(int(g.integers(-5, 9))) for _ in range(8)) + "}")

    print("// shuffle(list(range(n))) for n = 0,1,2,6,10 in sequence, then choice(range(2, 7)), seeds")
    for s in (0, 860, 861):
        g = np.random.default_rng(s)
        out = []
        for n in (0, 1, 2, 6, 10):
            lst = list(range(n))
            g.shuffle(lst)
            out.append(lst)
        ch = [int(g.choice(range(2, 7))) for _ in range(5)]
        print(f"{{{s}ULL, " + ", ".join("{" + ", ".join(map(str, l)) + "}" for l in out) + ", {" + ", ".join(map(str, ch)) + "}},")

    print("// choice(range(a, a+1)) draws nothing: next raw after 3 such calls, seed 9")
    g = np.random.default_rng(9)
    for _ in range(3):
        assert int(g.choice(range(4, 5))) == 4
    print(f"0x{int(g.bit_generator.random_raw()):016x}ULL  // == first raw of PCG64(9): 0x{int(np.random.PCG64(9).random_raw()):016x}")

    print("// random() doubles, seed 860")
    g = np.random.default_rng(860)
    print("{" + ", ".join(repr(float(g.random())) for _ in range(3)) + "}")


if __name__ == "__main__":
    main()
