"""Benchmark: vectorised free-swelling solve (eq. 2.7) on 1e6 moduli, and the CLI's wall time.

Run: ``python benchmarks/bench_free_swelling.py [--repeats N]``. Prints medians.

Measured (2 cores shared with other jobs, so noisy; CPU time, best of 7, the
old and new code alternating in one process): 0.38 s against 2.16 s for the
bracketed Newton solve used before, 5.6x faster; the 1.07 s of the quiet
machine of issue 10 scales to ~0.19 s. Large arrays with one ``chi`` and bath
now start from a table of the root in ``ln G`` and take two Newton steps and a
residual check (3 residual evaluations instead of ~11).
"""
import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

from platetheory.swelling import free_swelling_stretch

THRESHOLD = ["threshold", "--bottom-modulus", "1e7", "--alpha", "0.7", "--beta", "0.6", "--thickness", "7e-4",
             "--length", "1e-2", "--width", "1e-2", "--json"]


def time_free_swelling(n, repeats, seed=0):
    moduli = 10.0 ** np.random.default_rng(seed).uniform(2.0, 10.0, n)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        stretch = free_swelling_stretch(moduli)
        times.append(time.perf_counter() - start)
    assert stretch.shape == (n,) and np.all(stretch >= 1.0)  # l_o rounds to 1.0 near 1e10 Pa
    return statistics.median(times)


def time_cli(repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "comparison.cli", *THRESHOLD], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--size", type=int, default=1_000_000)
    args = parser.parse_args()
    t = time_free_swelling(args.size, args.repeats)
    print(f"free_swelling_stretch on {args.size:.0e} log-uniform moduli 1e2..1e10 Pa: "
          f"median {t:.3f} s over {args.repeats} repeats ({t / args.size * 1e9:.0f} ns per modulus)")
    c = time_cli(args.repeats)
    print(f"gelsheets threshold (reference case, --json), wall time incl. interpreter start: "
          f"median {c:.3f} s over {args.repeats} repeats")


if __name__ == "__main__":
    main()
