"""One fmpy case per process (fmpy was seen to crash when a failed instantiation and a
later run shared a process). Usage:

    python fmpy_case.py simulate FMU STRAIN_CSV OUT_CSV [name=value ...]
    python fmpy_case.py simulate2 FMU STRAIN_CSV OUT_CSV [name=value ...]   (two gauges, force and moment)
    python fmpy_case.py expect-error FMU [name=value ...]
"""
import sys

import fmpy
import numpy as np


def start_values(args):
    out = {}
    for a in args:
        name, value = a.split("=", 1)
        if name in ("modes", "estimator", "kalman.lag", "gauges", "loads"):
            out[name] = int(value)
        elif name in ("alphaAuto",):
            out[name] = value not in ("0", "false")
        else:
            out[name] = float(value)
    return out


def simulate(fmu, strain_csv, out_csv, *rest):
    rec = np.genfromtxt(strain_csv, delimiter=",", names=True)
    t, y = rec["time"], rec["strain"]
    inputs = np.array(list(zip(t, y)), dtype=[("time", np.float64), ("strain", np.float64)])
    res = fmpy.simulate_fmu(
        fmu,
        start_time=t[0],
        stop_time=t[-1],
        step_size=t[1] - t[0],
        output_interval=t[1] - t[0],
        input=inputs,
        start_values=start_values(rest),
        output=["force", "forceQuasiStatic", "estimator.q[1]"],
    )
    np.savetxt(out_csv, np.column_stack([res["time"], res["force"], res["forceQuasiStatic"]]),
               delimiter=",", header="time,force,force_quasi_static", comments="", fmt="%.17g")


def simulate2(fmu, strain_csv, out_csv, *rest):
    rec = np.genfromtxt(strain_csv, delimiter=",", names=True)
    t = rec["time"]
    inputs = np.array(list(zip(t, rec["strain_1"], rec["strain_2"])),
                      dtype=[("time", np.float64), ("strain", np.float64), ("gauge2.strain", np.float64)])
    res = fmpy.simulate_fmu(
        fmu,
        start_time=t[0],
        stop_time=t[-1],
        step_size=t[1] - t[0],
        output_interval=t[1] - t[0],
        input=inputs,
        start_values=start_values(rest),
        output=["force", "moment", "forceQuasiStatic", "momentQuasiStatic"],
    )
    np.savetxt(out_csv, np.column_stack([res["time"], res["force"], res["moment"], res["forceQuasiStatic"],
                                         res["momentQuasiStatic"]]),
               delimiter=",", header="time,force,moment,force_quasi_static,moment_quasi_static", comments="",
               fmt="%.17g")


def expect_error(fmu, *rest):
    try:
        fmpy.simulate_fmu(fmu, stop_time=0.01, start_values=start_values(rest))
    except Exception as e:  # fmpy raises FMICallException on fmi2Error
        print("raised:", e)
        return
    sys.exit("the FMU accepted the invalid start values")


if __name__ == "__main__":
    {"simulate": simulate, "simulate2": simulate2, "expect-error": expect_error}[sys.argv[1]](*sys.argv[2:])
