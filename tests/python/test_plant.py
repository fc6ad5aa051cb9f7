"""The CantileverBeam plant FMU in fmpy against an independent reference, and both FMUs
through fmpy validate and the FMI Compliance Checker.

The reference shares nothing with dynfts but PDE (1) and the errata: mpmath's textbook mode
shapes (test_reference_multi.modes: the roots of cos cosh = -1, mass normalisation by
quadrature, zeta_k = xi omega_k / EI), each mode's step from mpmath's matrix exponential of
the mode augmented with its input (held: zero-order hold; and with the input's rate: the
first-order hold), iterated at 40 digits. The FMU is stepped through fmpy's FMU2Slave with
the hammer sampled at 2 kHz: the value set before each step held over it, or, with
fmi2SetRealInputDerivatives, the slope to the next sample (fmpy's own
`set_input_derivatives=True` sends the slope of the segment before t, an extrapolation).
"""
import os
import subprocess
import sys

import mpmath as mp
import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from test_reference_multi import modes

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU = os.path.join(ROOT, "target/fmu/CantileverBeam.fmu")
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
# The defaults of modelDescription/CantileverBeam/modelDescription.xml (the steel strip).
L, EI, M, XI = mp.mpf("0.2"), mp.mpf("2.6666666666666665"), mp.mpf("0.314"), mp.mpf("5.205092280604698e-5")


def hammer(n, dt):
    """Half-sine impacts of 2-5 ms and 5-40 N every 0.1 s, sampled."""
    f = np.zeros(n)
    for i, t0 in enumerate(np.arange(0.02, n * dt, 0.1)):
        width, peak = 0.002 + 0.001 * (i % 4), 5.0 + 7.0 * (i % 6)
        t = np.arange(n) * dt - t0
        inside = (t >= 0) & (t <= width)
        f[inside] += peak * np.sin(np.pi * t[inside] / width)
    return f


def slopes(x, dt):
    """Each sample's slope to the next [per s] (0 after the last): the first-order hold."""
    return np.append(np.diff(x) / dt, 0.0)


def reference(force, moment, dt, n_modes, gauges, first_order=False):
    """Strains at `gauges` [(h, c)], tip deflection and slope after each step, from rest; the
    loads held over a step, or with `first_order` ramping to the next sample."""
    with mp.workdps(40):
        return _reference(force, moment, dt, n_modes, gauges, first_order)


def _reference(force, moment, dt, n_modes, gauges, first_order):
    md = modes(n_modes, L, EI, M, XI)
    tau = mp.mpf(dt)
    maps = []
    for k in md:
        w, z = k["omega"], k["zeta"]
        # (q, qdot, u, udot): u drives qdot, udot drives u.
        e = mp.expm(mp.matrix([[0, 1, 0, 0], [-w * w, -2 * z * w, 1, 0], [0, 0, 0, 1], [0, 0, 0, 0]]) * tau)
        maps.append((e, k["y"](L), k["y1"](L)))
    rates = (slopes(force, dt), slopes(moment, dt)) if first_order else (0 * force, 0 * moment)
    x = [[mp.mpf(0), mp.mpf(0)] for _ in md]
    out = []
    for f, t, fd, td in zip(force, moment, *rates):
        for i, (e, yl, y1l) in enumerate(maps):
            u, ud = yl * f + y1l * t, yl * fd + y1l * td
            q, v = x[i]
            x[i] = [e[0, 0] * q + e[0, 1] * v + e[0, 2] * u + e[0, 3] * ud,
                    e[1, 0] * q + e[1, 1] * v + e[1, 2] * u + e[1, 3] * ud]
        row = [sum(c * k["y2"](h) * xi[0] for k, xi in zip(md, x)) for h, c in gauges]
        row.append(sum(k["y"](L) * xi[0] for k, xi in zip(md, x)))
        row.append(sum(k["y1"](L) * xi[0] for k, xi in zip(md, x)))
        out.append([float(v) for v in row])
    return np.array(out)


def cosimulate(force, moment, dt, start, first_order=False):
    md = read_model_description(FMU)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(FMU)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="plant")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in start.items():
        if isinstance(value, int):
            fmu.setInteger([vr[name]], [value])
        else:
            fmu.setReal([vr[name]], [value])
    fmu.exitInitializationMode()
    names = ["strain", "gauge2.strain", "tipDeflection", "tipSlope"]
    out = []
    rates = (slopes(force, dt), slopes(moment, dt))
    for j, (f, t) in enumerate(zip(force, moment)):
        fmu.setReal([vr["force"], vr["moment"]], [f, t])
        if first_order:
            fmu.setRealInputDerivatives([vr["force"], vr["moment"]], [1, 1], [rates[0][j], rates[1][j]])
        fmu.doStep(currentCommunicationPoint=j * dt, communicationStepSize=dt)
        out.append(fmu.getReal([vr[n] for n in names]))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(out)


@pytest.mark.parametrize("first_order", [False, True], ids=["zero-order hold", "first-order hold"])
def test_the_plant_equals_the_mpmath_reference_for_hammer_impacts_at_2_khz(first_order):
    dt, n = 5e-4, 1200
    force = hammer(n, dt)
    moment = 0.3 * np.sin(2 * np.pi * 3.0 * np.arange(n) * dt)
    gauges = [(mp.mpf("0.1"), mp.mpf("0.001")), (mp.mpf("0.05"), mp.mpf("-0.0015"))]
    start = {"modes": 10, "gauges": 2, "gauge2.position": 0.05, "gauge2.strainPerCurvature": -0.0015}
    got = cosimulate(force, moment, dt, start, first_order)
    want = reference(force, moment, dt, 10, gauges, first_order)
    if first_order:
        # The holds differ by far more than the tolerance: the test tells them apart.
        held = reference(force, moment, dt, 10, gauges)
        assert np.max(np.abs(held[:, 0] - want[:, 0])) > 0.05 * np.max(np.abs(want[:, 0]))
    for col in range(4):
        peak = np.max(np.abs(want[:, col]))
        err = np.max(np.abs(got[:, col] - want[:, col]))
        assert err < 1e-6 * peak, (col, err, peak)
    # The impacts ring the beam: the strain is far from quasi-static.
    assert np.max(np.abs(want[:, 0])) > 1e-5


@pytest.mark.parametrize("hold", ["first", "zero"])
def test_the_logger_drives_the_plant_from_a_csv_with_either_hold(hold, tmp_path):
    # `dynfts run --fmu` as the master: with the first-order hold it sends each sample's
    # slope to the next (the plant declares canInterpolateInputs), with zero it holds.
    dt, n = 5e-4, 400
    force, moment = hammer(n, dt), np.zeros(n)
    csv_in, table = tmp_path / "in.csv", tmp_path / "out.csv"
    np.savetxt(csv_in, np.column_stack([np.arange(n) * dt, force]), delimiter=",", header="time,force",
               comments="", fmt="%.17g")
    res = subprocess.run([BIN, "run", "--fmu", FMU, "--input", csv_in, "--input-hold", hold, "--set", "modes=10",
                          "--out", tmp_path / "plant.mcap", "--csv", table], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    rows = np.genfromtxt(table, delimiter=",", names=True)
    want = reference(force, moment, dt, 10, [(mp.mpf("0.1"), mp.mpf("0.001"))], hold == "first")
    # Row j is the state at t_j, after the step from t_{j-1}: the reference's row j - 1.
    got = rows["strain"]
    peak = np.max(np.abs(want[:, 0]))
    assert np.max(np.abs(got[1:] - want[:-1, 0])) < 1e-6 * peak


def test_in_fmpys_simulate_fmu_input_hold_1_is_the_first_order_hold_one_step_late():
    # fmpy holds inputs unless asked for derivatives (which its 0.3.32 cannot send to a
    # two-input FMU); the plant's own input.hold = 1 gives the straight lines, one step late.
    from fmpy import simulate_fmu
    dt, n = 5e-4, 400
    force = hammer(n, dt)
    t = np.arange(n) * dt
    signal = np.array(list(zip(t, force)), dtype=[("time", float), ("force", float)])
    r = simulate_fmu(FMU, stop_time=t[-1], output_interval=dt, input=signal, output=["strain"],
                     start_values={"modes": 10, "input.hold": 1})
    want = reference(force, np.zeros(n), dt, 10, [(mp.mpf("0.1"), mp.mpf("0.001"))], True)
    # fmpy's row j is t_j; one step late, it is the reference after step j - 2.
    assert np.max(np.abs(r["strain"][2:] - want[:n - 2, 0])) < 1e-6 * np.max(np.abs(want[:, 0]))


def test_the_static_strain_is_c_l_minus_h_f_over_ei_but_for_the_left_out_modes():
    # A held 10 N from the start: the FMU's static strain against c (L - h) F / EI. The known
    # truncation error is the exact value minus the N modes' static strains
    # c phi_k''(h) phi_k(L) F / omega_k^2, summed in mpmath; it shrinks as N grows.
    exact = 0.001 * (0.2 - 0.1) * 10.0 / float(EI)
    errors = []
    with mp.workdps(160):
        every = modes(50, L, EI, M, XI)
        kept_of = {n: sum(mp.mpf("0.001") * k["y2"](mp.mpf("0.1")) * k["y"](L) * 10 / k["omega"] ** 2
                          for k in every[:n]) for n in (3, 12, 50)}
    for n_modes in (3, 12, 50):
        got = cosimulate([10.0] * 4, [0.0] * 4, 5e-4, {"modes": n_modes, "force": 10.0})[-1, 0]
        kept = kept_of[n_modes]
        known = exact - float(kept)
        assert abs((exact - got) - known) < 1e-10 * exact, (n_modes, got, exact, known)
        errors.append(abs(known) / exact)
    print("static strain's truncation error for N = 3, 12, 50:", errors)
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3, errors


FMUS = ["DynamicForceSensor", "CantileverBeam"]
CHECKER = os.environ.get("FMUCHECK", os.path.join(ROOT, "..", "shared", "tools", "fmucheck", "fmuCheck.linux64"))


@pytest.mark.parametrize("model", FMUS)
def test_fmpy_validate_and_the_fmi_compliance_checker_find_no_problem(model, tmp_path):
    fmu = os.path.join(ROOT, "target", "fmu", f"{model}.fmu")
    fmpy_cli = os.path.join(os.path.dirname(sys.executable), "fmpy")
    out = subprocess.run([fmpy_cli, "validate", fmu], capture_output=True, text=True)
    assert "No problems found." in out.stdout, out.stdout + out.stderr
    if not os.path.exists(CHECKER):
        pytest.skip(f"the FMI Compliance Checker is not at {CHECKER} (set FMUCHECK)")
    res = subprocess.run([CHECKER, "-h", "0.0005", "-s", "0.2", "-l", "3", "-o", str(tmp_path / "out.csv"), fmu],
                         capture_output=True, text=True, timeout=300)
    text = res.stdout + res.stderr
    assert "FMU reported:\n\t0 warning(s) and error(s)" in text, text[-2000:]
    assert "0 Warning(s)\n\t0 Error(s)" in text, text[-2000:]
