"""Peers of the dynfts inverter, timed in the same invocation:

  numpy   eq. (12) as a per-sample Python loop over the dense (2N+1)-square map,
  scipy   scipy.signal.lfilter on the equivalent transfer function (vectorised; the
          polynomial form is only usable for a few modes),
  fmpy    simulate_fmu on our FMU, per step,
  dynfts  our batch inversion (modal kernel) and one FMU step through the C ABI.

Run (from the repository root, after `bash scripts/test` made the venv):

    .venv/bin/python benches/peers.py

It prints ns per sample, the ratios to ours, and the agreement of each peer's output.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.signal

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cargo_bench(*args):
    out = subprocess.run(["cargo", "bench", "--quiet", "--bench", "perf", "--", *args], cwd=ROOT,
                         check=True, capture_output=True, text=True)
    return out.stdout


def main():
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "dense.json")
        cargo_bench("--export", path)
        with open(path) as f:
            d = json.load(f)
    n = len(d["q"])
    P = np.array(d["p"]).reshape(n, n)
    q = np.array(d["q"])
    theta = d["theta"]
    y = np.array(d["strain"])
    ours = np.array(d["force"])
    scale = np.max(np.abs(ours))
    rows = []

    # numpy: one step per Python loop iteration.
    m = 20_000
    w = np.array(d["w0"])
    out = np.empty(m)
    out[0] = w[-1]
    t = time.perf_counter()
    for j in range(1, m):
        w = P @ w + q * (theta * (y[j] - y[j - 1]) + y[j - 1])
        out[j] = w[-1]
    numpy_ns = (time.perf_counter() - t) / (m - 1) * 1e9
    rows.append(("numpy per-sample loop, eq. (12)", numpy_ns, np.max(np.abs(out - ours[:m])) / scale))

    # scipy: the transfer function y -> u, (theta z + 1 - theta) e^T (zI - P)^-1 q, in lfilter.
    e = np.zeros((1, n))
    e[0, -1] = 1.0
    num, den = scipy.signal.ss2tf(P, q.reshape(n, 1), e, np.zeros((1, 1)))
    b = np.polymul(num[0], [theta, 1.0 - theta])
    a = den
    b, a = b[-len(a):] if len(b) > len(a) else b, a
    # Start from rest on both sides, so compare the response to the record's changes.
    zi = scipy.signal.lfiltic(b, a, [ours[0]] * (len(a) - 1), [y[0]] * (len(b) - 1))
    lf, _ = scipy.signal.lfilter(b, a, y[1:], zi=zi)
    # Timed on 10^7 samples, like our batch figure.
    big = np.tile(y, 100)
    runs = []
    for _ in range(3):
        t = time.perf_counter()
        scipy.signal.lfilter(b, a, big[1:], zi=zi)
        runs.append(time.perf_counter() - t)
    scipy_ns = np.median(runs) / (len(big) - 1) * 1e9
    rows.append(("scipy.signal.lfilter on the transfer function", scipy_ns, np.max(np.abs(lf - ours[1:])) / scale))

    # fmpy: simulate_fmu per step.
    import fmpy
    fmu = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
    k = 20_000
    tt = np.arange(k) * d["tau"]
    signal = np.array(list(zip(tt, y[:k])), dtype=[("time", np.float64), ("strain", np.float64)])
    t = time.perf_counter()
    res = fmpy.simulate_fmu(fmu, start_time=0.0, stop_time=tt[-1], step_size=d["tau"], output_interval=d["tau"],
                            input=signal, output=["force"])
    fmpy_ns = (time.perf_counter() - t) / (k - 1) * 1e9
    rows.append(("fmpy simulate_fmu, per step", fmpy_ns, np.max(np.abs(res["force"][1:] - ours[: k - 1])) / scale))

    figures = json.loads(cargo_bench("--json").strip().splitlines()[-1])
    batch, step = figures["batch_invert"], figures["fmu_step"]
    print(f"{'peer':<52} {'ns/sample':>11} {'x ours':>8} {'max |diff| / peak':>18}")
    print(f"{'dynfts batch invert (modal kernel), 10^7 samples':<52} {batch:>11.2f} {1.0:>8.2f} {'-':>18}")
    print(f"{'dynfts FMU step via C ABI':<52} {step:>11.2f} {step / batch:>8.2f} {'-':>18}")
    for name, ns, err in rows:
        ref = step if name.startswith("fmpy") else batch
        print(f"{name:<52} {ns:>11.2f} {ns / ref:>8.1f} {err:>18.2e}")
    print("ratios: numpy and scipy against our batch invert, fmpy against our FMU step")


if __name__ == "__main__":
    sys.exit(main())
