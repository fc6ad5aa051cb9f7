"""The packaged FMU in fmpy: validation, and co-simulation against `dynfts invert`."""
import os
import subprocess
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
FMU = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
CASE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fmpy_case.py")


def run(*args, check=True):
    return subprocess.run([str(a) for a in args], check=check, capture_output=True, text=True)


def test_fmpy_validate_finds_no_problems():
    fmpy_cli = os.path.join(os.path.dirname(sys.executable), "fmpy")
    out = run(fmpy_cli, "validate", FMU, check=False)
    assert "No problems found." in out.stdout, out.stdout + out.stderr


def strain_record(tmp_path, *flags):
    sim = tmp_path / "sim.csv"
    run(BIN, "simulate", "--csv", sim, *flags)
    rec = np.genfromtxt(sim, delimiter=",", names=True)
    strain = tmp_path / "strain.csv"
    with open(strain, "w") as f:
        f.write("time,strain\n")
        for t, y in zip(rec["time"], rec["strain"]):
            f.write(f"{float(t)!r},{float(y)!r}\n")
    return strain


KALMAN = ["--estimator", "kalman", "--noise-std", "6.5e-7", "--force-rate-std", "1400", "--lag", "2"]


@pytest.mark.parametrize(
    "flags, start, delay",
    [
        (["--scenario", "hammer", "--plant-modes", "8", "--noise", "1e-7", "--adc-bits", "12",
          "--estimator", "seed"], ["estimator=0"], 0),
        (["--scenario", "f2", "--alpha", "2", "--modes", "2", "--gauge-position", "0.12", "--estimator", "seed"],
         ["estimator=0", "alpha=2", "modes=2", "gauge.position=0.12"], 0),
        (["--scenario", "hammer"] + KALMAN,
         ["estimator=1", "gauge.noiseStd=6.5e-7", "kalman.forceRateStd=1400", "kalman.lag=2"], 2),
    ],
)
def test_fmpy_cosimulation_reproduces_dynfts_invert(tmp_path, flags, start, delay):
    strain = strain_record(tmp_path, *flags)
    model_flags = ("--alpha", "--modes", "--gauge-position", "--estimator", "--noise-std", "--force-rate-std", "--lag")
    cli = []
    for i, f in enumerate(flags):
        if f in model_flags:
            cli += [f, flags[i + 1]]
    inverted = tmp_path / "force.csv"
    run(BIN, "invert", "--input", strain, "--output", inverted, *cli)
    cosim = tmp_path / "cosim.csv"
    run(sys.executable, CASE, "simulate", FMU, strain, cosim, *start)
    ref = np.genfromtxt(inverted, delimiter=",", names=True)
    got = np.genfromtxt(cosim, delimiter=",", names=True)
    # One-step alignment: the row at t_(j+1) holds the estimate for the sample at t_j;
    # the first row (after initialisation) is the estimate for sample 0 as well.
    # With the Kalman filter the FMU's estimate is `delay` samples later still; the CLI's
    # last `delay` rows are extrapolations that the FMU never reports.
    n = len(ref)
    assert len(got) == n
    scale = np.max(np.abs(ref["force"]))
    if delay == 0:
        assert got["force"][0] == ref["force"][0]
    err = np.max(np.abs(got["force"][1 + delay:] - ref["force"][: n - 1 - delay])) / scale
    assert err < 1e-9, err
    qs = np.max(np.abs(got["force_quasi_static"][1:] - ref["force_quasi_static"][: n - 1]))
    assert qs <= 1e-12 * np.max(np.abs(ref["force_quasi_static"]))


@pytest.mark.parametrize(
    "start, message",
    [
        (["gauge.position=0.05", "estimator=0"], "Admissible gauge.position for modes = 3"),
        (["alphaAuto=1"], "alphaAuto = true chooses eq. (12)'s alpha"),
        (["beam.EI=-1"], "beam.EI = -1 is out of range"),
        (["modes=0"], "modes = 0 is out of range"),
    ],
)
def test_fmpy_reports_invalid_parameters(start, message):
    out = run(sys.executable, CASE, "expect-error", FMU, *start)
    assert message in out.stdout + out.stderr, out.stdout + out.stderr


def test_fmpy_cosimulation_with_two_gauges_and_the_moment_reproduces_dynfts_invert(tmp_path):
    """gauges = 2, loads = 2 with eq. (12) at alpha 2: fmpy's run of the FMU equals
    `dynfts invert` on the same two strain columns, one step later, to 1e-9."""
    sim = tmp_path / "sim.csv"
    flags = ["--gauge-position", "0.1,0.15", "--loads", "force,moment"]
    run(BIN, "simulate", "--scenario", "hammer", "--duration", "0.5", "--adc-bits", "16", "--csv", sim, *flags)
    rec = np.genfromtxt(sim, delimiter=",", names=True)
    strain = tmp_path / "strain.csv"
    with open(strain, "w") as f:
        f.write("time,strain_1,strain_2\n")
        for t, a, b in zip(rec["time"], rec["strain_1"], rec["strain_2"]):
            f.write(f"{float(t)!r},{float(a)!r},{float(b)!r}\n")
    inverted = tmp_path / "loads.csv"
    run(BIN, "invert", "--input", strain, "--output", inverted, "--estimator", "seed", "--alpha", "2", *flags)
    cosim = tmp_path / "cosim.csv"
    run(sys.executable, CASE, "simulate2", FMU, strain, cosim, "estimator=0", "gauges=2", "loads=2", "alpha=2",
        "gauge2.position=0.15")
    ref = np.genfromtxt(inverted, delimiter=",", names=True)
    got = np.genfromtxt(cosim, delimiter=",", names=True)
    n = len(ref)
    assert len(got) == n
    for name in ("force", "moment"):
        scale = np.max(np.abs(ref[name]))
        assert got[name][0] == ref[name][0], name
        err = np.max(np.abs(got[name][1:] - ref[name][: n - 1])) / scale
        assert err < 1e-9, (name, err)
        qs = np.max(np.abs(got[name + "_quasi_static"][1:] - ref[name + "_quasi_static"][: n - 1]))
        assert qs <= 1e-12 * np.max(np.abs(ref[name + "_quasi_static"])), name
