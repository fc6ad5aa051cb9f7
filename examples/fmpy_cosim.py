"""Drive the DynamicForceSensor FMU in fmpy with a simulated hammer strain record.

    cargo run --release -p fmu_build                      # builds target/fmu/DynamicForceSensor.fmu
    .venv/bin/python examples/fmpy_cosim.py               # (the venv that scripts/test creates)

The strain comes from `dynfts simulate` (an 8-mode plant of the steel beam at 2 kHz with
12-bit A/D). The FMU runs with its defaults: the Kalman filter, whose `force` after the
step from t_j estimates the sample `estimator.delaySamples` (1) periods before t_j, so the
FMU's output at t_(j+1+delay) is compared with the true force at t_j.
"""
import os
import subprocess
import tempfile

import fmpy
import numpy as np

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
fmu = os.path.join(root, "target/fmu/DynamicForceSensor.fmu")
dynfts = os.path.join(root, "target/release/dynfts")

with tempfile.TemporaryDirectory() as tmp:
    csv = os.path.join(tmp, "rig.csv")
    subprocess.run([dynfts, "simulate", "--scenario", "hammer", "--plant-modes", "8", "--adc-bits", "12",
                    "--amplitude", "10", "--duration", "0.1", "--csv", csv], check=True, capture_output=True)
    rig = np.genfromtxt(csv, delimiter=",", names=True)

t, strain, true_force = rig["time"], rig["strain"], rig["force"]
signal = np.array(list(zip(t, strain)), dtype=[("time", np.float64), ("strain", np.float64)])
# For Co-Simulation fmpy steps at output_interval (step_size is for Model Exchange solvers);
# without it fmpy doubles the DefaultExperiment step until a run has at most 1,000 steps.
result = fmpy.simulate_fmu(fmu, start_time=0.0, stop_time=t[-1], output_interval=t[1] - t[0], input=signal,
                           output=["force", "forceQuasiStatic", "design.sigmaMin", "design.firstNaturalFrequency",
                                   "estimator.delaySamples"])

# Result row j + 1 + delay is the estimate for sample j (the quasi-static force has no delay).
delay = int(result["estimator.delaySamples"][0])
estimate = result["force"][1 + delay:]
quasi = result["forceQuasiStatic"][1:1 + estimate.size]
truth = true_force[:estimate.size]
impulse = lambda f: np.trapezoid(f, dx=t[1] - t[0])
print(f"first natural frequency {result['design.firstNaturalFrequency'][0]:.1f} Hz, "
      f"sigma_min(M(h)) {result['design.sigmaMin'][0]:.4g}")
print(f"peak force: true {truth.max():.3f} N, dynamic {estimate.max():.3f} N, quasi-static {quasi.max():.3f} N")
print(f"impulse:    true {impulse(truth):.5f} N s, dynamic {impulse(estimate):.5f} N s, "
      f"quasi-static {impulse(quasi):.5f} N s")
