"""`advance` through Python against the Rust `Fitter::advance` on the same crowd.

    python python/bench.py [--quick]

A crowd walks a large area at the store-front's density (12 m² a person), over a graph of
the built-in store-front scene (240 s). For 1,000 and 10,000 agents, the same frames are
stepped by `crowdfit.Fitter.advance` in a Python loop and by the Rust fitter in a loop
entirely in Rust (`_crowdfit.time_rust_advance`); the table gives the median of 3 runs of
each and their ratio (target: at most 1.15). docs/results.md, "Python", holds its output.
"""

import os
import statistics
import sys
import tempfile
import time

import numpy as np

# The installed package, not the source folder beside this script.
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]

import crowdfit  # noqa: E402
from crowdfit import _crowdfit  # noqa: E402


def crowd(n, frames, dt, seed=7):
    rng = np.random.default_rng(seed)
    side = np.sqrt(12.0 * n)
    start = rng.uniform(0, side, size=(n, 2))
    angle = rng.uniform(0, 2 * np.pi, size=n)
    speed = rng.uniform(1.0, 1.4, size=n)
    vel = np.stack([np.cos(angle), np.sin(angle)], axis=1) * speed[:, None]
    t = np.arange(frames)[:, None, None] * dt
    pos = (start[None] + vel[None] * t) % side
    return np.arange(n, dtype=np.int64), np.ascontiguousarray(pos)


def main():
    quick = "--quick" in sys.argv
    graph = crowdfit.preprocess(
        crowdfit.storefront(seconds=60 if quick else 240, seed=1), tempfile.mkdtemp()
    )
    dt = 1.0 / graph.fps
    rows = []
    for n, frames in ([(200, 25)] if quick else [(1000, 250), (10000, 100)]):
        ids, pos = crowd(n, frames, dt)
        py_t, rs_t = [], []
        for rep in range(1 if quick else 3):
            f = crowdfit.Fitter(graph, seed=1)
            start = time.perf_counter()
            for k in range(frames):
                f.advance(dt, ids, pos[k])
            py_t.append(time.perf_counter() - start)
            rs_t.append(_crowdfit.time_rust_advance(graph, dt, ids, pos, 1))
        p, r = statistics.median(py_t), statistics.median(rs_t)
        rows.append((n, frames, p, r, p / r))
    print("| agents | frames | Python advance s | Rust advance s | Python / Rust |")
    print("|---:|---:|---:|---:|---:|")
    for n, frames, p, r, x in rows:
        print(f"| {n} | {frames} | {p:.3f} | {r:.3f} | {x:.3f} |")


if __name__ == "__main__":
    main()
