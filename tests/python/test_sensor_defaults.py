"""The sensor FMU with its defaults in fmpy, as a new user runs it: no start values at all.

The loads are the test's own: the static strain of the beam's closed form, c (L - h) F / EI,
with the defaults read from the FMU's modelDescription.xml; and the plant FMU's strain
(its defaults) under test_plant.hammer's half-sine impacts of 2-5 ms and 5-40 N.
"""
import os

import numpy as np
from fmpy import read_model_description, simulate_fmu

from test_plant import hammer

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SENSOR = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
PLANT = os.path.join(ROOT, "target/fmu/CantileverBeam.fmu")
DT = 5e-4


def defaults(fmu):
    return {v.name: v.start for v in read_model_description(fmu).modelVariables}


def sense(t, strain):
    """The sensor FMU in fmpy on `strain` at times `t`, nothing set; the force estimate
    for each sample, aligned by the FMU's own estimator.delaySamples (fmpy's row j + 1
    follows the step from t_j, and the estimate is delaySamples later still)."""
    signal = np.array(list(zip(t, strain)), dtype=[("time", float), ("strain", float)])
    r = simulate_fmu(SENSOR, stop_time=t[-1], output_interval=DT, input=signal,
                     output=["force", "estimator.delaySamples"])
    delay = int(r["estimator.delaySamples"][0])
    return r["force"], delay


def test_a_held_static_strain_reads_the_load_from_the_second_output_on():
    d = defaults(SENSOR)
    assert d["estimator"] == "1", "the Kalman filter is the default"
    h, c = float(d["gauge.position"]), float(d["gauge.strainPerCurvature"])
    length, ei = float(d["beam.length"]), float(d["beam.EI"])
    strain = c * (length - h) * 10.0 / ei
    t = np.arange(200) * DT
    force, _ = sense(t, np.full(t.size, strain))
    worst = np.max(np.abs(force[1:] - 10.0)) / 10.0
    print(f"held 10 N with the defaults: worst relative error from the second output on {worst:.2e}")
    assert worst < 0.005, worst
    # The filter's static correction makes the static gain the beam's: exact, not 0.5 %.
    assert worst < 1e-9, worst


def test_the_plants_hammer_impacts_are_read_within_5_percent_in_impulse_and_20_in_peak():
    n = 2000
    t = np.arange(n) * DT
    force = hammer(n, DT)
    signal = np.array(list(zip(t, force)), dtype=[("time", float), ("force", float)])
    plant = simulate_fmu(PLANT, stop_time=t[-1], output_interval=DT, input=signal, output=["strain"])
    # Row j of the plant is its strain at t_j, which carries the forces up to sample j - 1.
    estimate, delay = sense(t, plant["strain"])
    est = estimate[1 + delay:]
    truth = force[: est.size]
    impulse_err, peak_err = [], []
    for t0 in np.arange(0.02, t[-1] - 0.06, 0.1):
        w = slice(int(round((t0 - 0.005) / DT)), int(round((t0 + 0.06) / DT)))
        true_impulse, true_peak = truth[w].sum() * DT, truth[w].max()
        impulse_err.append(abs(est[w].sum() * DT / true_impulse - 1))
        peak_err.append(abs(est[w].max() / true_peak - 1))
    print(f"{len(peak_err)} impacts with the defaults: worst impulse error {max(impulse_err):.4f}, "
          f"worst peak error {max(peak_err):.4f}")
    assert len(peak_err) >= 9
    assert max(impulse_err) < 0.05, impulse_err
    assert max(peak_err) < 0.20, peak_err
