"""dynfts.invert (the Python package, called on numpy arrays) against scipy.signal.lfilter of
a 6th-order IIR on the same array, timed in the same invocation. Best of 5 runs each.

Run with a Python that has the dynfts wheel and scipy installed, for example the test
command's wheel venv:

    target/wheel-venv/bin/python benches/python_invert.py [SAMPLES]

It prints the seconds of each, and the ratio dynfts / lfilter.
"""
import os
import sys
import time

# OpenBLAS's worker threads (started by numpy and scipy, unused by lfilter and by dynfts)
# spin on a core after each call; on a small machine they take it from whichever side runs
# next. One thread for both sides keeps the comparison about the two filters.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

import dynfts  # noqa: E402


def best(f, runs=5):
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10**6
    dt = 5e-4
    rng = np.random.default_rng(1)
    # A plausible strain record: a 1 N-scale oscillation plus gauge noise.
    y = 5e-5 * np.sin(2 * np.pi * 40.0 * dt * np.arange(n)) + 1e-7 * rng.standard_normal(n)
    b, a = scipy.signal.butter(6, 0.1)
    peer = best(lambda: scipy.signal.lfilter(b, a, y))
    seed = best(lambda: dynfts.invert(strain=y, dt=dt, estimator="seed", alpha=0.5))
    kalman = best(lambda: dynfts.invert(strain=y, dt=dt), runs=3)
    print(f"{n} samples")
    print(f"{'scipy.signal.lfilter, 6th-order IIR':<44} {peer:8.4f} s  ratio 1.00")
    print(f"{'dynfts.invert, eq. (12)':<44} {seed:8.4f} s  ratio {seed / peer:.2f}")
    print(f"{'dynfts.invert, Kalman (tuning included)':<44} {kalman:8.4f} s  ratio {kalman / peer:.2f}")


if __name__ == "__main__":
    main()
