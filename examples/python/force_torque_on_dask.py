"""Design a two-gauge force-and-moment sensor on a dask LocalCluster, simulate the rig with
both loads, invert the record, and plot it: the Python face of
examples/force_torque_sensor.rs.

Run (after `bash scripts/test`, which builds the wheel into target/wheel-venv):
    target/wheel-venv/bin/python examples/python/force_torque_on_dask.py [OUT.png] [POINTS]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dynfts  # noqa: E402
from dynfts.distributed import design  # noqa: E402


def main(out="force_torque_on_dask.png", points=80):
    # 1. Place two gauges for force and moment, N = 3, on a LocalCluster of 2 workers.
    best = design(local_workers=2, progress=False, modes=3, gauge_position=[0.03, 0.12],
                  loads=["force", "moment"], points=points)["best"]
    h = [g["position"] for g in best["gauges"]]
    print(f"best pair h = {h[0]:.4f} m, {h[1]:.4f} m, sigma_min = {best['sigma_min']:.4e}")
    # 2. The rig at that pair: hammer on the force, a slow moment with pulses, 12-mode truth.
    sim = dynfts.simulate(scenario="hammer", gauge_position=h, loads=["force", "moment"], adc_bits=16)
    rec = sim["csv"]
    # 3. Invert the two strains with the Kalman filter (maximum-likelihood tuning).
    est = dynfts.invert(strain=[rec["strain_1"], rec["strain_2"]], time=rec["time"], gauge_position=h,
                        loads=["force", "moment"])
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    a.plot(rec["time"], rec["force"], "k", lw=1, label="true force")
    a.plot(est["time"], est["force_quasi_static"], color="#d62728", lw=0.6, label="quasi-static")
    a.plot(est["time"], est["force"], color="#1f77b4", lw=1, label="Kalman filter")
    a.set_ylabel("force [N]")
    a.legend(loc="upper right")
    b.plot(rec["time"], rec["moment"], "k", lw=1, label="true moment")
    b.plot(est["time"], est["moment"], color="#2ca02c", lw=1, label="Kalman filter")
    b.set_ylabel("moment [N m]")
    b.set_xlabel("time [s]")
    b.legend(loc="upper right")
    fig.suptitle(f"two gauges at {h[0]:.3f} m and {h[1]:.3f} m (designed on dask), steel beam, 2 kHz")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return h, est


if __name__ == "__main__":
    main(*(sys.argv[1:2] or ["force_torque_on_dask.png"]), *(map(int, sys.argv[2:3])))
