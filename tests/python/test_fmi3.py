"""The FMI 3.0 FMUs (DynamicForceSensor-fmi3.fmu, CantileverBeam-fmi3.fmu) in fmpy: its
validation is clean, and its simulate_fmu of each equals the FMI 2.0 twin's on the same
inputs to 1e-9 of the peak: the plant on hammer force pulses, the sensor on the plant's
hammer strain record, and the sensor with two gauges estimating force and moment (the
structural parameter `gauges` set in fmi3EnterConfigurationMode, the strains as one
array input). The FMU state serialised through fmpy restores a run exactly. An SSP that
mixes the FMI 2.0 plant with the FMI 3.0 sensor runs under `dynfts run --system` exactly as
the all-2.0 system.
"""
import os

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from test_plant import hammer

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU_DIR = os.path.join(ROOT, "target/fmu")
DT = 5e-4
N = 1000  # 0.5 s at 2 kHz: five impacts


def twin(model, fmi3):
    return os.path.join(FMU_DIR, f"{model}{'-fmi3' if fmi3 else ''}.fmu")


def signals(columns):
    t = np.arange(N) * DT
    names = [("time", np.float64)] + [(n, np.float64, np.shape(v)[1:]) for n, v in columns.items()]
    rows = np.zeros(N, dtype=[(n[0], n[1], n[2]) if len(n) > 2 and n[2] else n[:2] for n in names])
    rows["time"] = t
    for n, v in columns.items():
        rows[n] = v
    return rows


def run(fmu, inputs, outputs, start_values=None, **kw):
    return simulate_fmu(fmu, start_time=0.0, stop_time=(N - 1) * DT, step_size=DT, output_interval=DT,
                        input=inputs, output=outputs, start_values=start_values or {}, **kw)


def assert_twins(r2, r3, names):
    for n in names:
        a, b = np.asarray(r2[n], float), np.asarray(r3[n], float).reshape(np.shape(r2[n]))
        peak = np.max(np.abs(a))
        assert peak > 0, n
        err = np.max(np.abs(a - b))
        print(f"{n}: peak {peak:.4g}, largest difference {err:.3g}")
        assert err <= 1e-9 * peak, n


@pytest.mark.parametrize("model", ["DynamicForceSensor", "CantileverBeam"])
def test_fmpy_validate_is_clean_on_the_fmi3_fmus(model):
    md = read_model_description(twin(model, True))
    assert md.fmiVersion == "3.0"
    assert validate_fmu(twin(model, True)) == []


def plant_strains(gauges, moment=None):
    force = hammer(N, DT)
    cols = {"force": force}
    if moment is not None:
        cols["moment"] = moment
    out = ["strain"] + [f"gauge{k}.strain" for k in range(2, gauges + 1)]
    r = run(twin("CantileverBeam", False), signals(cols), out, {"gauges": gauges})
    return force, [np.asarray(r[n]) for n in out]


def test_the_fmi3_plant_equals_its_fmi2_twin_on_hammer_force_pulses():
    force = hammer(N, DT)
    inputs = signals({"force": force})
    names = ["strain", "tipDeflection", "tipSlope"]
    r2 = run(twin("CantileverBeam", False), inputs, names)
    r3 = run(twin("CantileverBeam", True), inputs, names)
    assert_twins(r2, r3, names)


@pytest.mark.parametrize("estimator", [1, 0], ids=["kalman", "eq12"])
def test_the_fmi3_sensor_equals_its_fmi2_twin_on_a_hammer_strain_record(estimator):
    _, (strain,) = plant_strains(1)
    inputs = signals({"strain": strain})
    names = ["force", "forceQuasiStatic"] + (["forceStd"] if estimator == 1 else [])
    r2 = run(twin("DynamicForceSensor", False), inputs, names, {"estimator": estimator})
    inputs3 = signals({"strain": strain[:, None]})
    r3 = run(twin("DynamicForceSensor", True), inputs3, names, {"estimator": estimator})
    assert_twins(r2, r3, names)


def configured_sensor3(tmp_path, gauges, loads):
    """An FMI 3.0 sensor instance with `gauges` set in Configuration Mode and `loads`."""
    fmu = twin("DynamicForceSensor", True)
    md = read_model_description(fmu)
    unzipped = extract(fmu, unzipdir=str(tmp_path / "fmi3"))
    s = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier)
    s.instantiate()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.enterConfigurationMode()
    s.setUInt64([vr["gauges"]], [gauges])
    s.exitConfigurationMode()
    s.setInt32([vr["loads"]], [loads])
    return md, s, vr


def test_the_fmi3_sensor_equals_its_fmi2_twin_with_two_gauges_force_and_moment(tmp_path):
    t = np.arange(N) * DT
    moment = 0.4 * np.sin(2 * np.pi * 3.0 * t)
    _, (s1, s2) = plant_strains(2, moment)
    names = ["force", "moment", "forceQuasiStatic", "momentQuasiStatic"]
    r2 = run(twin("DynamicForceSensor", False), signals({"strain": s1, "gauge2.strain": s2}), names,
             {"gauges": 2, "loads": 2})
    md, s, vr = configured_sensor3(tmp_path, 2, 2)
    assert list(s.getFloat64([vr["gauge.position"]], nValues=2)) == [0.1, 0.15]
    s.enterInitializationMode(startTime=0.0)
    s.setFloat64([vr["strain"]], [s1[0], s2[0]])
    s.exitInitializationMode()
    r3 = run(twin("DynamicForceSensor", True), signals({"strain": np.column_stack([s1, s2])}), names,
             model_description=md, fmu_instance=s, initialize=False)
    s.freeInstance()
    assert_twins(r2, r3, names)


def test_a_serialized_fmi3_state_restores_the_run(tmp_path):
    _, (strain,) = plant_strains(1)
    md, s, vr = configured_sensor3(tmp_path, 1, 1)
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()

    def steps(i0, i1):
        out = []
        for i in range(i0, i1):
            s.setFloat64([vr["strain"]], [strain[i]])
            s.doStep(currentCommunicationPoint=i * DT, communicationStepSize=DT)
            out.append(s.getFloat64([vr["force"], vr["time"]]))
        return np.array(out)

    steps(0, 300)
    saved = s.serializeFMUState(s.getFMUState())
    first = steps(300, 400)
    s.setFMUState(s.deserializeFMUState(saved))
    again = steps(300, 400)
    s.terminate()
    s.freeInstance()
    assert np.array_equal(first, again)
    assert np.allclose(first[:, 1], (np.arange(300, 400) + 1) * DT, rtol=0, atol=1e-12)


def mixed_ssp(tmp_path):
    """SensorOnBeam.ssp with its sensor swapped for the FMI 3.0 one: the plant stays FMI 2.0,
    and the sensor's gauge connectors and parameters become the arrays' first elements."""
    import zipfile
    src = os.path.join(FMU_DIR, "SensorOnBeam.ssp")
    with zipfile.ZipFile(src) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    ssd = entries["SystemStructure.ssd"].decode()
    head, rest = ssd.split('<ssd:Component name="DynamicForceSensor"', 1)
    sensor, tail = rest.split("</ssd:Component>", 1)
    for name in ["strain", "gauge.position", "gauge.strainPerCurvature"]:
        sensor = sensor.replace(f'name="{name}"', f'name="{name}[1]"')
    tail = tail.replace('endElement="DynamicForceSensor" endConnector="strain"',
                        'endElement="DynamicForceSensor" endConnector="strain[1]"')
    assert tail.count("strain[1]") == 1
    entries["SystemStructure.ssd"] = (head + '<ssd:Component name="DynamicForceSensor"' + sensor
                                      + "</ssd:Component>" + tail).encode()
    with open(twin("DynamicForceSensor", True), "rb") as f:
        entries["resources/DynamicForceSensor.fmu"] = f.read()
    path = tmp_path / "Mixed.ssp"
    with zipfile.ZipFile(path, "w") as z:
        for n, data in entries.items():
            z.writestr(n, data)
    return path, src


def test_an_ssp_mixing_an_fmi2_plant_and_an_fmi3_sensor_runs_as_the_fmi2_system(tmp_path):
    import subprocess
    binary = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
    mixed, plain = mixed_ssp(tmp_path)
    tables = []
    for ssp, name in [(plain, "plain"), (mixed, "mixed")]:
        table = tmp_path / f"{name}.csv"
        res = subprocess.run([binary, "run", "--system", str(ssp), "--scenario", "hammer", "--out",
                              str(tmp_path / f"{name}.mcap"), "--csv", str(table)], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        tables.append(np.genfromtxt(table, delimiter=",", names=True))
    plain_rows, mixed_rows = tables
    assert len(plain_rows) == len(mixed_rows) > 1000
    common = [n for n in plain_rows.dtype.names if n in mixed_rows.dtype.names]
    assert {"systemforceEstimate", "systemforceQuasiStatic", "systemstrain"} <= set(common), common
    for n in common:
        assert np.array_equal(plain_rows[n], mixed_rows[n]), n
    assert np.max(np.abs(mixed_rows["systemforceEstimate"])) > 1.0
    # The FMI 3.0 sensor ran: its strain is an array's element (genfromtxt drops brackets).
    assert "DynamicForceSensorstrain1" in mixed_rows.dtype.names
    assert "DynamicForceSensorstrain1" not in plain_rows.dtype.names


def test_dynfts_run_drives_the_fmi3_sensor_on_a_scenario_as_its_fmi2_twin(tmp_path):
    """`--scenario` reads the FMU's beam and gauge from its parameters: under FMI 3.0 the gauge
    is element 1 of the arrays, and the run equals the FMI 2.0 twin's on every column."""
    import subprocess
    binary = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
    tables = {}
    for fmi3 in (False, True):
        table = tmp_path / f"run{int(fmi3)}.csv"
        res = subprocess.run([binary, "run", "--fmu", twin("DynamicForceSensor", fmi3), "--scenario", "hammer",
                              "--duration", "0.5", "--out", str(tmp_path / f"run{int(fmi3)}.mcap"), "--csv",
                              str(table)], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        with open(table) as f:
            header = f.readline().strip().split(",")
        tables[fmi3] = (header, np.loadtxt(table, delimiter=",", skiprows=1))
    (h2, r2), (h3, r3) = tables[False], tables[True]
    assert "strain[1]" in h3 and "strain" in h2
    assert r2.shape[0] == r3.shape[0] > 900
    for name in ["strain", "force", "forceQuasiStatic", "force_true", "force_error"]:
        col3 = "strain[1]" if name == "strain" else name
        assert np.array_equal(r2[:, h2.index(name)], r3[:, h3.index(col3)]), name
    assert np.max(np.abs(r3[:, h3.index("force_true")])) > 1.0
