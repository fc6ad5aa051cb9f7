"""SensorOnBeam.ssp in real system tools: Renault's fmu-manipulation-toolbox (fmucontainer)
builds one container FMU from the SSP and one from a JSON description, fmpy simulates them,
and `dynfts run --system` runs the same SSP as its own master.

fmucontainer 2.0's SSP reader (alpha) takes the structure and the connections but not the
ParameterBindings, so the SSD's parameter values (read here with ElementTree, independently
of dynfts) are given to the container as start values; in the JSON they are its "start"
list. The container steps both FMUs in parallel mode, each from the other's outputs at the
previous communication point, holding its inputs (it does not declare canInterpolateInputs,
so the SSD's plant ramps each force sample one step late, input.hold = 1): the Jacobi master
of `dynfts run --system --input-hold zero`, which must agree with it to round-off.
Gauss-Seidel puts the sensor one step earlier. With the default first-order hold (the
slopes sent) the system is the hammer rig (`dynfts simulate`, same plant, same hold)
without its noise; the containers are the same one step later.
"""
import json
import os
import subprocess
import tempfile
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from test_logger import decoded

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
SSP = os.path.join(ROOT, "target/fmu/SensorOnBeam.ssp")
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
DT = 5e-4


def ssd_parameters():
    """(component, parameter, value text) of every inline parameter value in the SSD."""
    with zipfile.ZipFile(SSP) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    out = []
    for comp in root.iter(f"{{{NS['ssd']}}}Component"):
        for p in comp.iter(f"{{{NS['ssv']}}}Parameter"):
            value = next(iter(p))
            out.append((comp.get("name"), p.get("name"), value.get("value")))
    return out


@pytest.fixture(scope="module")
def containers(tmp_path_factory):
    from fmu_manipulation_toolbox.assembly import Assembly
    work = tmp_path_factory.mktemp("containers")
    with zipfile.ZipFile(SSP) as z:
        z.extractall(work / "unpacked")
    # From the SSP, with the SSD's parameters as start values.
    ssp_dir = work / "ssp"
    ssp_dir.mkdir()
    (ssp_dir / "SensorOnBeam.ssp").write_bytes(open(SSP, "rb").read())
    assembly = Assembly("SensorOnBeam.ssp", fmu_directory=ssp_dir, default_step_size=DT)
    names = {os.path.basename(f).removesuffix(".fmu"): f for f in assembly.root.fmu_names_list}
    for comp, name, value in ssd_parameters():
        assembly.root.add_start_value(names[comp], name, value)
    assembly.make_fmu()
    from_ssp = ssp_dir / "SensorOnBeam.fmu"
    # From a JSON description of the same system.
    json_dir = work / "json"
    json_dir.mkdir()
    for f in ("CantileverBeam.fmu", "DynamicForceSensor.fmu"):
        (json_dir / f).write_bytes((work / "unpacked" / "resources" / f).read_bytes())
    description = {
        "name": "SensorOnBeamJson.fmu", "step_size": DT, "auto_link": False, "auto_input": False,
        "auto_output": False, "fmu": ["CantileverBeam.fmu", "DynamicForceSensor.fmu"],
        "input": [["force", "CantileverBeam.fmu", "force"]],
        "output": [["DynamicForceSensor.fmu", "force", "forceEstimate"],
                   ["DynamicForceSensor.fmu", "forceQuasiStatic", "forceQuasiStatic"],
                   ["CantileverBeam.fmu", "strain", "strain"]],
        "link": [["CantileverBeam.fmu", "strain", "DynamicForceSensor.fmu", "strain"]],
        "start": [[f"{comp}.fmu", name, value] for comp, name, value in ssd_parameters()],
    }
    (json_dir / "SensorOnBeamJson.json").write_text(json.dumps(description))
    res = subprocess.run([os.path.join(os.path.dirname(os.sys.executable), "fmucontainer"), "-container",
                          "SensorOnBeamJson.json", "-fmu-directory", str(json_dir)], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    return {"ssp": from_ssp, "json": json_dir / "SensorOnBeamJson.fmu"}


def container_run(fmu, force):
    t = np.arange(len(force)) * DT
    signal = np.array(list(zip(t, force)), dtype=[("time", float), ("force", float)])
    r = simulate_fmu(str(fmu), stop_time=t[-1], output_interval=DT, input=signal,
                     output=["forceEstimate", "forceQuasiStatic", "strain"])
    return r


def system_run(tmp_path, force, master="jacobi", hold="first"):
    csv_in, out, table = tmp_path / "in.csv", tmp_path / f"{master}.mcap", tmp_path / f"{master}.csv"
    t = np.arange(len(force)) * DT
    np.savetxt(csv_in, np.column_stack([t, force]), delimiter=",", header="time,force", comments="", fmt="%.17g")
    res = subprocess.run([BIN, "run", "--system", SSP, "--input", csv_in, "--master", master, "--out", out,
                          "--csv", table, "--input-hold", hold], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    rows = np.genfromtxt(table, delimiter=",", names=True)
    return rows, out, res.stdout




def test_a_held_10_n_is_read_back_within_1_percent_by_every_master(containers, tmp_path):
    force = np.full(2001, 10.0)
    for kind, fmu in containers.items():
        r = container_run(fmu, force)
        assert abs(r["forceEstimate"][-1] - 10.0) < 0.1, (kind, r["forceEstimate"][-1])
    rows, _, _ = system_run(tmp_path, force)
    assert abs(rows["systemforceEstimate"][-1] - 10.0) < 0.1, rows["systemforceEstimate"][-1]
    # The Kalman filter's static correction reads the full static strain; the quasi-static
    # solve sees the 12-mode plant's 0.18 % shortfall.
    assert abs(rows["systemforceEstimate"][-1] - rows["systemforceQuasiStatic"][-1]) < 1e-9


def hammer_force(tmp_path):
    """The hammer scenario's force, from dynfts itself (the system input it logs)."""
    table = tmp_path / "hammer.csv"
    res = subprocess.run([BIN, "run", "--system", SSP, "--scenario", "hammer", "--out", tmp_path / "hammer.mcap",
                          "--csv", table], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return np.genfromtxt(table, delimiter=",", names=True)["systemforce"]


def test_the_containers_and_the_jacobi_master_agree_on_the_hammer(containers, tmp_path):
    force = hammer_force(tmp_path)
    ours, _, stdout = system_run(tmp_path, force, hold="zero")
    # The impacts the containers read (they equal this run, below): within the rig's figures.
    summary = dict(line.strip().split(": ", 1) for line in stdout.splitlines()[1:])
    assert int(summary["forceEstimate.impacts"]) == 9
    assert float(summary["forceEstimate.worstImpulseError"]) < 0.013, summary
    assert float(summary["forceEstimate.worstPeakError"]) < 0.03, summary
    peak = np.max(np.abs(ours["systemforceEstimate"]))
    for kind, fmu in containers.items():
        r = container_run(fmu, force)
        n = min(len(r), len(ours))
        diff = np.abs(r["forceEstimate"][:n] - ours["systemforceEstimate"][:n])
        # The same arithmetic in the same order: equal from the first sample (measured: bit
        # for bit).
        assert np.max(diff) <= 1e-12 * peak, (kind, np.max(diff), np.argmax(diff))
        assert np.max(np.abs(r["strain"][:n] - ours["systemstrain"][:n])) < 1e-15
    # Gauss-Seidel: the sensor one step earlier.
    gs, _, _ = system_run(tmp_path, force, "gauss-seidel", hold="zero")
    assert np.max(np.abs(gs["systemforceEstimate"][1:-1] - ours["systemforceEstimate"][2:])) < 1e-9 * peak
    # The containers' plant ramps one step late: the first-order-hold system, one step later.
    sent, _, _ = system_run(tmp_path, force)
    assert np.max(np.abs(ours["systemforceEstimate"][1:] - sent["systemforceEstimate"][:-1])) < 1e-9 * peak


def test_a_plant_that_holds_each_force_sample_loses_the_peaks_not_the_impulses(tmp_path):
    # input.hold = 0 and no slopes: the zero-order hold, a staircase whose sampled model has
    # a zero near z = -1 (README: peaks within 9.8 %, impulses within 0.66 %).
    ssp = bad_ssp(tmp_path, lambda s: s.replace('<ssv:Parameter name="input.hold"><ssv:Integer value="1"/>',
                                                 '<ssv:Parameter name="input.hold"><ssv:Integer value="0"/>'))
    res = subprocess.run([BIN, "run", "--system", ssp, "--scenario", "hammer", "--input-hold", "zero",
                          "--out", tmp_path / "zoh.mcap"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    summary = dict(line.strip().split(": ", 1) for line in res.stdout.splitlines()[1:])
    assert float(summary["forceEstimate.worstImpulseError"]) < 0.013, summary
    assert float(summary["forceEstimate.worstPeakError"]) > 0.05, summary


def rig(*flags):
    """`dynfts simulate --scenario hammer --estimator kalman` with these flags: its JSON and CSV."""
    with tempfile.TemporaryDirectory() as d:
        table = os.path.join(d, "rig.csv")
        res = subprocess.run([BIN, "simulate", "--scenario", "hammer", "--estimator", "kalman", "--json",
                              "--csv", table, *flags], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout), np.genfromtxt(table, delimiter=",", names=True)


def test_the_ssd_sensor_carries_the_rigs_maximum_likelihood_tuning():
    tuned = rig()[0]["estimator"]["kalman"]
    values = {name: float(v) for comp, name, v in ssd_parameters() if comp == "DynamicForceSensor"}
    assert values["gauge.noiseStd"] == pytest.approx(tuned["noise_std"], rel=1e-12)
    assert values["kalman.forceRateStd"] == pytest.approx(tuned["force_rate_std"], rel=1e-12)


def test_with_the_first_order_hold_the_system_is_the_rig_without_its_noise(tmp_path):
    # The rig with no gauge noise and no A/D, its Kalman filter given the SSD's tuning.
    values = {name: v for comp, name, v in ssd_parameters() if comp == "DynamicForceSensor"}
    report, quiet = rig("--noise", "0", "--adc-bits", "0", "--force-adc-bits", "0",
                        "--noise-std", values["gauge.noiseStd"], "--force-rate-std", values["kalman.forceRateStd"])
    ours, _, stdout = system_run(tmp_path, quiet["force"])
    n = len(quiet)
    # The plant: the rig's 12 modes with the first-order hold, sample for sample.
    assert np.max(np.abs(ours["CantileverBeamstrain"][:n] - quiet["strain"])) < 1e-11 * np.max(np.abs(quiet["strain"]))
    # The sensor: the rig's estimate, two steps later (one Jacobi step, the filter's lag).
    peak = np.max(np.abs(quiet["force"]))
    assert np.max(np.abs(ours["systemforceEstimate"][2:n] - quiet["force_dynamic"][:n - 2])) < 1e-9 * peak
    # Without the slopes (fmucontainer's way) the plant ramps one step late: the rig's
    # strain one step later.
    late, _, _ = system_run(tmp_path, quiet["force"], hold="zero")
    assert np.max(np.abs(late["CantileverBeamstrain"][1:n] - quiet["strain"][:-1])) < 1e-11 * np.max(np.abs(quiet["strain"]))
    # The impacts, by the summary: within the rig's figures (README: every impact within 3 %
    # in peak and 2.2 % in impulse; the 2-5 ms pulses' impulses within 1.3 %).
    summary = dict(line.strip().split(": ", 1) for line in stdout.splitlines()[1:])
    assert int(summary["forceEstimate.impacts"]) == 9
    assert float(summary["forceEstimate.worstImpulseError"]) < 0.013, summary
    assert float(summary["forceEstimate.worstPeakError"]) < 0.03, summary
    # The noisy rig with the same sensor reads every impact's peak no better.
    worst_rig = max(abs(i["dynamic"]["peak_ratio"] - 1) for i in rig()[0]["impacts"])
    assert float(summary["forceEstimate.worstPeakError"]) <= worst_rig, (summary, worst_rig)


def test_the_noise_free_system_reads_the_long_pulses_as_well_as_the_typical_noisy_rig():
    # The system's estimate is the noise-free rig's (above), so the rig's own scorer gives
    # its impacts. The noisy rig's figure moves with the noise: over seeds 1-5, each with
    # its own maximum-likelihood tuning, the worst 2-5 ms peak error spreads (README:
    # 1.4-2.2 %); the noise-free system is no worse than their median.
    values = {name: v for comp, name, v in ssd_parameters() if comp == "DynamicForceSensor"}
    quiet = rig("--noise", "0", "--adc-bits", "0", "--force-adc-bits", "0",
                "--noise-std", values["gauge.noiseStd"], "--force-rate-std", values["kalman.forceRateStd"])[0]

    def long_pulses(report):
        return max(abs(i["dynamic"]["peak_ratio"] - 1) for i in report["impacts"] if 0.002 <= i["duration"] <= 0.005)

    noisy = [long_pulses(rig("--seed", str(seed))[0]) for seed in range(1, 6)]
    assert long_pulses(quiet) <= np.median(noisy), (long_pulses(quiet), noisy)


def test_the_system_log_has_a_channel_per_component_and_reads_in_the_mcap_reader(tmp_path):
    out = tmp_path / "s.mcap"
    subprocess.run([BIN, "run", "--system", SSP, "--scenario", "hammer", "--duration", "0.2", "--debug-logging",
                    "--out", out], check=True, capture_output=True)
    _, messages, metadata, attachments = decoded(out)
    topics = {t for t, *_ in messages}
    logged = [m for t, _, _, m in messages if t == "/fmu/log"]
    assert {m.name for m in logged} == {"CantileverBeam", "DynamicForceSensor"}
    assert all("initialised" in m.msg for m in logged)
    assert set(attachments) == {"CantileverBeam/modelDescription.xml", "DynamicForceSensor/modelDescription.xml"}
    assert {"/CantileverBeam", "/DynamicForceSensor", "/system", "/fmu/log"} <= topics, topics
    names = {t: list(m.name) for t, _, _, m in messages if hasattr(m, "position")}
    assert names["/system"] == ["force", "forceEstimate", "forceQuasiStatic", "strain"]
    assert "tipDeflection" in names["/CantileverBeam"] and "force" in names["/DynamicForceSensor"]
    assert metadata["dynfts.system"]["master"] == "jacobi"
    assert metadata["dynfts.system"]["DynamicForceSensor.estimator"] == "Integer(1)"
    assert metadata["dynfts.system"]["connectionOrder"] == "CantileverBeam,DynamicForceSensor"


def bad_ssp(tmp_path, edit, drop=None):
    with zipfile.ZipFile(SSP) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    entries["SystemStructure.ssd"] = edit(entries["SystemStructure.ssd"].decode()).encode()
    if drop:
        del entries[drop]
    path = tmp_path / "bad.ssp"
    with zipfile.ZipFile(path, "w") as z:
        for n, data in entries.items():
            z.writestr(n, data)
    return path


@pytest.mark.parametrize("edit, drop, message", [
    (lambda s: s.replace('endElement="DynamicForceSensor" endConnector="strain"',
                         'endElement="Sensor" endConnector="strain"'), None, "unknown component \"Sensor\""),
    (lambda s: s.replace('<ssd:Connection startElement="CantileverBeam" startConnector="strain" endConnector="strain"/>', ""),
     None, "the system's strain is declared as an output but no connection reaches it"),
    (lambda s: s.replace('startElement="CantileverBeam" startConnector="strain" endElement="DynamicForceSensor" endConnector="strain"',
                         'startElement="CantileverBeam" startConnector="strain" endElement="DynamicForceSensor" endConnector="estimator"'),
     None, "is not an input"),
    (lambda s: s.replace('<ssd:Connector name="strain" kind="input"><ssc:Real unit="1"/>',
                         '<ssd:Connector name="strain" kind="input"><ssc:Integer/>'), None, "declared Integer in the SSD"),
    (lambda s: s, "resources/CantileverBeam.fmu", "is not in the archive (a missing resource)"),
    (lambda s: s.replace('<ssv:Integer value="12"/>', '<ssv:Real value="12"/>'), None, "wrong type"),
])
def test_bad_systems_are_refused_before_any_log_exists(tmp_path, edit, drop, message):
    ssp = bad_ssp(tmp_path, edit, drop)
    out = tmp_path / "never.mcap"
    res = subprocess.run([BIN, "run", "--system", ssp, "--scenario", "hammer", "--out", out],
                         capture_output=True, text=True)
    assert res.returncode != 0
    assert message in res.stderr, res.stderr
    assert not out.exists()


def test_rerun_reads_every_component_channel_of_the_system_log(tmp_path):
    import rerun.chunk as rc
    from test_logger import RERUN
    out, table = tmp_path / "s.mcap", tmp_path / "s.csv"
    subprocess.run([BIN, "run", "--system", SSP, "--scenario", "hammer", "--duration", "0.1", "--out", out,
                    "--csv", table], check=True, capture_output=True)
    rrd = tmp_path / "s.rrd"
    res = subprocess.run([RERUN, "mcap", "convert", out, "-o", rrd], capture_output=True, text=True)
    assert rrd.exists() and rrd.stat().st_size > 0, res.stderr
    with open(table) as f:
        header = f.readline().strip().split(",")
    rows = np.genfromtxt(table, delimiter=",", skip_header=1)
    found = {}
    for c in rc.RrdReader(str(rrd)).stream().to_chunks():
        if c.entity_path.endswith("/position"):
            found.setdefault(c.entity_path, []).extend(c.to_record_batch().to_pylist())
    for topic, prefix in (("/system", "system."), ("/CantileverBeam", "CantileverBeam."),
                          ("/DynamicForceSensor", "DynamicForceSensor.")):
        entries = found[topic + "/position"]
        names = entries[0]["SeriesLines:names"]
        cols = [header.index(prefix + n) for n in names]
        assert len(entries) == len(rows), topic
        got = np.array([e["Scalars:scalars"] for e in entries])
        assert np.allclose(got, rows[:, cols], rtol=1e-12, atol=0), topic


def test_the_system_foxglove_layout_names_the_logs_series(tmp_path):
    from test_logger import assert_layout_names_existing_series
    out = tmp_path / "s.mcap"
    subprocess.run([BIN, "run", "--system", SSP, "--scenario", "hammer", "--duration", "0.05", "--out", out],
                   check=True, capture_output=True)
    assert_layout_names_existing_series(out, "foxglove-layout-system.json")


def ssp_copy(tmp_path, component):
    """The SSP's copy of `component`'s FMU, unpacked: (modelDescription root, start file)."""
    with zipfile.ZipFile(SSP) as z:
        (tmp_path / f"{component}.fmu").write_bytes(z.read(f"resources/{component}.fmu"))
    with zipfile.ZipFile(tmp_path / f"{component}.fmu") as f:
        md = ET.fromstring(f.read("modelDescription.xml"))
        starts = f.read("resources/startValues.txt").decode()
    return md, starts


def test_the_ssp_copies_carry_the_systems_values_and_no_unconnected_input(tmp_path):
    from fmpy.validation import validate_fmu
    expected = {}
    for comp, name, value in ssd_parameters():
        expected.setdefault(comp, {})[name] = value
    for comp, values in expected.items():
        md, starts = ssp_copy(tmp_path, comp)
        assert validate_fmu(str(tmp_path / f"{comp}.fmu")) == [], comp
        lines = dict(l.split(" = ") for l in starts.splitlines() if l and not l.startswith("#"))
        assert {k: float(v) for k, v in lines.items()} == {k: float(v) for k, v in values.items()}, comp
        for v in md.iter("ScalarVariable"):
            if v.get("name") in values:
                assert float(next(iter(v)).get("start")) == float(values[v.get("name")]), v.get("name")
        inputs = [v.get("name") for v in md.iter("ScalarVariable") if v.get("causality") == "input"]
        # Only the inputs the system drives: the plant's force, the sensor's gauge-1 strain.
        assert inputs == {"CantileverBeam": ["force"], "DynamicForceSensor": ["strain"]}[comp], inputs


def half_sine(t, start=0.1, width=0.002, peak=20.0):
    return np.where((t >= start) & (t < start + width), peak * np.sin(np.pi * (t - start) / width), 0.0)


def test_fmpy_simulate_ssp_runs_the_system_as_designed_with_nothing_passed():
    from fmpy.ssp.simulation import simulate_ssp
    r = simulate_ssp(SSP, stop_time=1.0, step_size=DT, input={"force": lambda t: 10.0})
    assert 9.9 <= r["forceEstimate"][-1] <= 10.1, r["forceEstimate"][-1]
    r = simulate_ssp(SSP, stop_time=0.3, step_size=DT, input={"force": lambda t: float(half_sine(np.array(t)))})
    assert abs(np.max(r["forceEstimate"]) / 20.0 - 1.0) < 0.10, np.max(r["forceEstimate"])


def test_an_fmucontainer_of_the_ssp_runs_as_designed_with_nothing_passed(tmp_path):
    (tmp_path / "SensorOnBeam.ssp").write_bytes(open(SSP, "rb").read())
    res = subprocess.run([os.path.join(os.path.dirname(os.sys.executable), "fmucontainer"), "-container",
                          f"SensorOnBeam.ssp:{DT}", "-fmu-directory", str(tmp_path)], capture_output=True, text=True)
    log = res.stdout + res.stderr
    assert res.returncode == 0 and (tmp_path / "SensorOnBeam.fmu").exists(), log
    assert "ERROR" not in log and not [l for l in log.splitlines() if "Input" in l and "not connected" in l], log
    r = container_run(tmp_path / "SensorOnBeam.fmu", np.full(2001, 10.0))
    assert 9.9 <= r["forceEstimate"][-1] <= 10.1, r["forceEstimate"][-1]
    r = container_run(tmp_path / "SensorOnBeam.fmu", half_sine(np.arange(600) * DT))
    assert abs(np.max(r["forceEstimate"]) / 20.0 - 1.0) < 0.10, np.max(r["forceEstimate"])
