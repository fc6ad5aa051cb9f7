"""`dynfts run`: the MCAP logger, read back with the Python mcap reader, the Rerun
converter and Rerun's own MCAP reader; killed and interrupted writers; bad input."""
import csv
import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest
from mcap.reader import NonSeekingReader, make_reader
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
FMU = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
RERUN = os.path.join(os.path.dirname(sys.executable), "rerun")
GROUPS = ["/fmu", "/scenario"]
# The hammer fixture also runs the Kalman filter side by side, as the demo does.
HAMMER_GROUPS = GROUPS + ["/compare"]
KALMAN_SIDE_BY_SIDE = ["--compare-set", "estimator=1", "--compare-set", "gauge.noiseStd=6.5e-7",
                       "--compare-set", "kalman.forceRateStd=1400"]
BY_CAUSALITY = ["/fmu/inputs", "/fmu/outputs", "/fmu/locals", "/scenario/truth", "/scenario/error"]


def run(*args, check=True):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, check=check)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(x) for x in r] for r in rows[1:]]


def decoded(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages = [(c.topic, m.log_time, m.publish_time, d) for _, c, m, d in reader.iter_decoded_messages()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        attachments = {a.name: a.data for a in reader.iter_attachments()}
    return summary, messages, metadata, attachments


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    d = tmp_path_factory.mktemp("hammer")
    out, table = d / "run.mcap", d / "run.csv"
    res = run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", "--plant-modes", "6", "--adc-bits", "12",
              "--noise", "1e-7", "--set", "alpha=1.5", *KALMAN_SIDE_BY_SIDE, "--out", out, "--csv", table)
    return out, table, res


def test_every_message_decodes_one_sample_per_step_at_the_simulated_times(hammer):
    out, table, _ = hammer
    header, rows = read_csv(table)
    summary, messages, _, _ = decoded(out)
    times = [r[0] for r in rows]
    for topic in HAMMER_GROUPS:
        stamps = [t for (tp, t, p, _) in messages if tp == topic]
        assert stamps == [round(t * 1e9) for t in times], topic
        assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert all(t == p for (_, t, p, _) in messages), "publish time = log time"
    # The summary is present: the file is finished and indexed.
    assert summary is not None and summary.statistics.message_count == len(messages)


def check_values(out, table, groups):
    header, rows = read_csv(table)
    _, messages, _, _ = decoded(out)
    by_topic = {}
    for topic, _, _, msg in messages:
        by_topic.setdefault(topic, []).append(msg)
    col = 1
    for topic in groups:
        names = list(by_topic[topic][0].name)
        assert header[col:col + len(names)] == names, topic
        for j, msg in enumerate(by_topic[topic]):
            assert list(msg.position) == rows[j][col:col + len(names)], (topic, j)
        col += len(names)
    assert col == len(header)
    return header, by_topic


def test_values_in_the_mcap_equal_the_csv_exactly(hammer):
    out, table, _ = hammer
    header, by_topic = check_values(out, table, HAMMER_GROUPS)
    # Every input, output and local of the FMU, then the truth and each estimate's error.
    locals_ = [f"estimator.q[{k}]" for k in range(1, 13)] + [f"estimator.qdot[{k}]" for k in range(1, 13)]
    locals_ += ["alphaActive"]
    outputs = ["force", "forceQuasiStatic", "moment", "momentQuasiStatic", "forceStd", "momentStd"]
    assert list(by_topic["/fmu"][0].name) == ["strain"] + outputs + locals_
    assert list(by_topic["/scenario"][0].name) == ["force_true", "force_error", "forceQuasiStatic_error"]


def test_one_channel_per_causality_on_request(tmp_path):
    out, table = tmp_path / "c.mcap", tmp_path / "c.csv"
    run(BIN, "run", "--fmu", FMU, "--scenario", "f2", "--channels", "causality", "--out", out, "--csv", table)
    header, by_topic = check_values(out, table, BY_CAUSALITY)
    assert list(by_topic["/fmu/outputs"][0].name) == ["force", "forceQuasiStatic", "moment", "momentQuasiStatic",
                                                      "forceStd", "momentStd"]
    assert len(by_topic["/fmu/locals"][0].name) == 25


def test_the_header_declares_the_ros2_profile(hammer):
    out, _, _ = hammer
    with open(out, "rb") as f:
        header = make_reader(f).get_header()
    assert (header.profile, header.library) == ("ros2", "dynfts 0.1.0")


def test_metadata_and_model_description_are_recorded(hammer):
    out, _, _ = hammer
    _, _, metadata, attachments = decoded(out)
    run_meta = metadata["dynfts.run"]
    assert run_meta["fmu.modelName"] == "DynamicForceSensor"
    import xml.etree.ElementTree as ET

    declared = ET.parse(os.path.join(ROOT, "modelDescription/DynamicForceSensor/modelDescription.xml")).getroot()
    assert run_meta["fmu.guid"] == declared.get("guid")
    assert run_meta["fmu.generationTool"].startswith("dynfts")
    assert run_meta["parameter.alpha"] == "1.5"
    assert float(run_meta["parameter.design.sigmaMin"]) > 0
    assert run_meta["run.drive"] == "scenario hammer"
    assert "--set alpha=1.5" in run_meta["tool.commandLine"]
    assert run_meta["scenario.adcBits"] == "12"
    with zipfile.ZipFile(FMU) as z:
        assert attachments["modelDescription.xml"] == z.read("modelDescription.xml")
    assert metadata["dynfts.summary"]["status"] == "completed"


def test_the_newest_rerun_reads_the_log_too(hammer):
    """The same reading with the newest Rerun (RERUN_NEWEST_PYTHON: the test command's venv
    of it), beside the pinned one of this venv."""
    newest = os.environ.get("RERUN_NEWEST_PYTHON")
    if not newest:
        pytest.skip("RERUN_NEWEST_PYTHON is not set (bash scripts/test sets it)")
    out, table, _ = hammer
    check = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rerun_check.py")
    for python in (sys.executable, newest):
        res = subprocess.run([python, check, str(out), str(table)], capture_output=True, text=True)
        assert res.returncode == 0 and res.stdout.startswith("ok"), (python, res.stdout + res.stderr)


def test_rerun_sees_every_signal_as_named_scalars(hammer, tmp_path):
    import rerun.chunk as rc

    out, table, _ = hammer
    header, rows = read_csv(table)
    rrd = tmp_path / "run.rrd"
    res = run(RERUN, "mcap", "convert", out, "-o", rrd)
    assert rrd.exists() and rrd.stat().st_size > 0, res.stderr
    # The headless route the book documents: the converted recording loads as Rerun's own.
    res = run(RERUN, "rrd", "verify", rrd)
    assert res.returncode == 0 and "verified without error" in res.stdout + res.stderr, res.stderr
    col = 1
    for reader in (rc.McapReader(str(out)), rc.RrdReader(str(rrd))):
        chunks = reader.stream().to_chunks()
        found = {}
        for c in chunks:
            if c.entity_path.endswith("/position"):
                table_rows = c.to_record_batch().to_pylist()
                found.setdefault(c.entity_path, []).extend(table_rows)
        col = 1
        for topic in HAMMER_GROUPS:
            entries = found[topic + "/position"]
            names = entries[0]["SeriesLines:names"]
            assert names == header[col:col + len(names)], topic
            assert len(entries) == len(rows)
            assert [e["Scalars:scalars"] for e in entries] == [r[col:col + len(names)] for r in rows]
            col += len(names)


def assert_layout_names_existing_series(out, layout_file):
    _, messages, _, _ = decoded(out)
    names = {}
    for topic, _, _, msg in messages:
        if hasattr(msg, "position"):
            names.setdefault(topic, list(msg.name))
    with open(os.path.join(ROOT, "examples", layout_file)) as f:
        layout = json.load(f)
    plots = [c for k, c in layout["configById"].items() if k.startswith("Plot!")]
    assert plots
    for p in plots:
        for path in p["paths"]:
            topic, field = path["value"].split(".", 1)
            index = int(field[len("position["):-1])
            assert names[topic][index] == path["label"].split(" ")[0], path


def test_the_foxglove_layout_names_existing_series(hammer):
    assert_layout_names_existing_series(hammer[0], "foxglove-layout.json")


def test_the_force_torque_layout_names_existing_series(tmp_path):
    """examples/foxglove-layout-force-torque.json on a gauges = 2, loads = 2 log."""
    out = tmp_path / "ft.mcap"
    run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", "--duration", "0.5", "--set", "gauges=2",
        "--set", "loads=2", "--set", "gauge2.position=0.03", "--out", out)
    assert_layout_names_existing_series(out, "foxglove-layout-force-torque.json")


def partial(out):
    """The file a run is writing before it becomes `out` (the output policy's temporary
    file beside it), or None."""
    found = sorted(out.parent.glob(f".{out.name}.tmp-*"))
    return found[0] if found else None


def wait_until_writing(p, out, size=2 << 20, timeout=60):
    """Waits until the writer has put `size` bytes out, so the signal lands mid-run;
    returns the file being written."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        assert p.poll() is None, "the run ended before it could be interrupted"
        w = partial(out)
        if w is not None and w.exists() and w.stat().st_size > size:
            return w
        time.sleep(0.05)
    raise AssertionError("the run did not start writing")


def test_sigkill_then_recover_keeps_everything_up_to_the_last_flush(tmp_path):
    out = tmp_path / "killed.mcap"
    p = subprocess.Popen([BIN, "run", "--fmu", FMU, "--scenario", "f1", "--duration", "2000", "--out", str(out)],
                         stderr=subprocess.DEVNULL)
    writing = wait_until_writing(p, out)
    p.send_signal(signal.SIGKILL)
    p.wait()
    # The output policy: nothing at --out until the run finishes; the partial file stays.
    assert not out.exists() and writing.exists()
    out = writing
    with pytest.raises(Exception):
        with open(out, "rb") as f:
            make_reader(f).get_summary().statistics
    # What a streaming reader can still get out of the damaged file.
    stream = []
    with open(out, "rb") as f:
        try:
            for _, c, m in NonSeekingReader(f).iter_messages(log_time_order=False):
                stream.append((c.topic, m.log_time))
        except Exception:
            pass
    fixed = tmp_path / "fixed.mcap"
    res = run(BIN, "recover", out, fixed)
    summary, messages, metadata, attachments = decoded(fixed)
    assert summary.statistics.message_count == len(messages) == len(stream) > 0, res.stderr
    assert [(t, lt) for (t, lt, _, _) in messages] == stream
    # Whole rows only (a flush never splits a step), contiguous from t = 0.
    counts = {t: sum(1 for m in messages if m[0] == t) for t in GROUPS}
    assert len(set(counts.values())) == 1, counts
    stamps = [lt for (t, lt, _, _) in messages if t == "/fmu"]
    assert stamps == [round(j * 0.0005 * 1e9) for j in range(len(stamps))]
    # At least all but the last simulated second of what ran (2000 steps at 2 kHz).
    assert len(stamps) > 2000
    assert "dynfts.run" in metadata and "modelDescription.xml" in attachments


def test_sigint_finishes_the_file(tmp_path):
    out = tmp_path / "interrupted.mcap"
    p = subprocess.Popen([BIN, "run", "--fmu", FMU, "--scenario", "f1", "--duration", "2000", "--out", str(out)],
                         stderr=subprocess.PIPE, text=True)
    wait_until_writing(p, out)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != 0
    assert "interrupted by SIGINT" in err
    summary, messages, metadata, _ = decoded(out)
    assert summary.statistics.message_count == len(messages) > 1000
    logs = [m for (t, _, _, m) in messages if t == "/fmu/log"]
    assert any("interrupted by SIGINT" in m.msg for m in logs)
    assert metadata["dynfts.summary"]["status"].startswith("interrupted by SIGINT")


def broken_fmu(tmp_path, name, edit):
    src = zipfile.ZipFile(FMU)
    path = tmp_path / name
    with zipfile.ZipFile(path, "w") as z:
        for info in src.infolist():
            data = edit(info.filename, src.read(info.filename))
            if data is not None:
                z.writestr(info.filename, data)
    return path


def assert_refused(tmp_path, args, *fragments):
    out = tmp_path / "out.mcap"
    res = run(BIN, "run", *args, "--out", out, check=False)
    assert res.returncode != 0, res.stderr
    for f in fragments:
        assert f in res.stderr, res.stderr
    assert not out.exists(), "a refused run left an MCAP behind"


def test_bad_fmus_are_refused_with_the_reason(tmp_path):
    assert_refused(tmp_path, ["--fmu", tmp_path / "missing.fmu", "--scenario", "f1"], "cannot open the FMU")
    junk = tmp_path / "junk.fmu"
    junk.write_bytes(b"not a zip at all")
    assert_refused(tmp_path, ["--fmu", junk, "--scenario", "f1"], "is not a valid FMU archive")
    bad_xml = broken_fmu(tmp_path, "badxml.fmu", lambda n, d: d[: len(d) // 2] if n == "modelDescription.xml" else d)
    assert_refused(tmp_path, ["--fmu", bad_xml, "--scenario", "f1"], "modelDescription.xml")
    no_xml = broken_fmu(tmp_path, "noxml.fmu", lambda n, d: None if n == "modelDescription.xml" else d)
    assert_refused(tmp_path, ["--fmu", no_xml, "--scenario", "f1"], "has no readable modelDescription.xml")
    no_bin = broken_fmu(tmp_path, "nobin.fmu", lambda n, d: None if n.startswith("binaries/") else d)
    assert_refused(tmp_path, ["--fmu", no_bin, "--scenario", "f1"], "has no binary for this platform",
                   "binaries/linux64/DynamicForceSensor.so")


def test_bad_sets_and_inputs_are_refused(tmp_path):
    assert_refused(tmp_path, ["--fmu", FMU, "--scenario", "f1", "--set", "nonsense=1"], "no 'nonsense'", "alpha")
    assert_refused(tmp_path, ["--fmu", FMU, "--scenario", "f1", "--set", "modes=2.5"], "modes is an Integer")
    assert_refused(tmp_path, ["--fmu", FMU, "--scenario", "f1", "--set", "alpha=abc"], "alpha is a Real")
    assert_refused(tmp_path, ["--fmu", FMU, "--scenario", "f1", "--set", "force=1"], "'force' is a continuous output")
    assert_refused(tmp_path, ["--fmu", FMU, "--scenario", "f1", "--set", "gauge.position=0.05",
                    "--set", "estimator=0"],
                   "not minimum phase", "fmi2ExitInitializationMode returned fmi2Error")
    wrong_col = tmp_path / "wrong.csv"
    wrong_col.write_text("time,stress\n0,0\n0.0005,0\n")
    assert_refused(tmp_path, ["--fmu", FMU, "--input", wrong_col], "column 'stress' matches no input", "strain")
    backwards = tmp_path / "backwards.csv"
    backwards.write_text("time,strain\n0,0\n0.001,0\n0.0005,0\n")
    assert_refused(tmp_path, ["--fmu", FMU, "--input", backwards], "line 4", "does not increase")


def test_an_fmu_error_mid_run_finishes_the_file_with_the_error_logged(tmp_path):
    rows = ["time,strain"] + [f"{j * 0.0005!r},{1e-5 * j!r}" for j in range(50)] + ["0.025,1e308"] + \
           [f"{(51 + j) * 0.0005!r},0" for j in range(10)]
    drive = tmp_path / "drive.csv"
    drive.write_text("\n".join(rows) + "\n")
    out = tmp_path / "err.mcap"
    res = run(BIN, "run", "--fmu", FMU, "--input", drive, "--out", out, check=False)
    assert res.returncode != 0
    assert "fmi2DoStep" in res.stderr and "fmi2Error" in res.stderr, res.stderr
    summary, messages, metadata, _ = decoded(out)
    logs = [m.msg for (t, _, _, m) in messages if t == "/fmu/log"]
    assert any("became non-finite" in m for m in logs), logs
    assert any("returned fmi2Error" in m for m in logs), logs
    outputs = [m for m in messages if m[0] == "/fmu"]
    assert len(outputs) == 51  # rows 0..50: the step from row 50 failed
    assert "fmi2Error" in metadata["dynfts.summary"]["status"]


def f2_record(tmp_path, name, columns):
    """The f2 record of `dynfts simulate` (time, force, strain, ...) as a CSV of the columns
    picked by index, written at full precision; returns its path and the simulated rows
    (estimated by eq. (12), the FMU's default)."""
    sim = tmp_path / "sim.csv"
    run(BIN, "simulate", "--scenario", "f2", "--estimator", "seed", "--csv", sim)
    header, rows = read_csv(sim)
    path = tmp_path / name
    with open(path, "w") as f:
        f.write(",".join(header[i] for i in columns) + "\n")
        for r in rows:
            f.write(",".join(repr(r[i]) for i in columns) + "\n")
    return path, rows


def test_a_rig_records_force_column_is_the_truth(tmp_path):
    rig, rows = f2_record(tmp_path, "rig.csv", [0, 1, 2])
    out, table = tmp_path / "rig.mcap", tmp_path / "rig_log.csv"
    # eq. (12) (estimator = 0), whose estimate is one step late.
    res = run(BIN, "run", "--fmu", FMU, "--input", rig, "--set", "estimator=0", "--out", out, "--csv", table)
    assert "force: rel. RMS error" in res.stderr, res.stderr
    h, logged = read_csv(table)
    assert h[1:4] == ["strain", "force", "forceQuasiStatic"] and "force_true" in h and "force_error" in h
    assert [r[h.index("force_true")] for r in logged] == [r[1] for r in rows]
    # The error is the estimate against the truth one step earlier (the FMU's delay).
    j = 40
    assert logged[j][h.index("force_error")] == logged[j][h.index("force")] - rows[j - 1][1]
    _, _, metadata, _ = decoded(out)
    aligned = [rows[max(k - 1, 0)][1] for k in range(len(rows))]
    errors = [logged[k][h.index("force")] - aligned[k] for k in range(len(rows))]
    want = np.sqrt(sum(e * e for e in errors) / sum(a * a for a in aligned))
    assert abs(float(metadata["dynfts.summary"]["force.relRms"]) - want) <= 1e-12 * want


def test_without_a_truth_there_are_no_error_scores(tmp_path):
    drive = tmp_path / "drive.csv"
    # The first strain is -0.0, as a rig records it: the force at t0 is reported as 0 N.
    drive.write_text("time,strain\n0.0,-0.0\n" + "".join(f"{j * 0.0005!r},{1e-6 * j!r}\n" for j in range(1, 20)))
    out = tmp_path / "nt.mcap"
    res = run(BIN, "run", "--fmu", FMU, "--input", drive, "--out", out, "--debug-logging")
    assert "rel. RMS" not in res.stderr, res.stderr
    _, messages, metadata, _ = decoded(out)
    logs = [m.msg for (t, _, _, m) in messages if t == "/fmu/log"]
    assert any("force(t0) = 0 N" in m for m in logs), logs[:3]
    assert not any("-0 N" in m for m in logs)
    summary = metadata["dynfts.summary"]
    assert not [k for k in summary if k.endswith(("relRms", "peakError"))], summary
    assert "nan" not in " ".join(summary.values()).lower()


def test_csv_input_drives_the_fmu_by_column_name(tmp_path):
    drive, rows = f2_record(tmp_path, "drive.csv", [0, 2])
    out, table = tmp_path / "in.mcap", tmp_path / "in.csv"
    run(BIN, "run", "--fmu", FMU, "--input", drive, "--set", "estimator=0", "--out", out, "--csv", table)
    h, logged = read_csv(table)
    # With eq. (12) (estimator = 0) row j + 1 carries the estimate for sample j, which simulate computed in process
    # with the vectorised batch kernel: the FMU's step path agrees to round-off.
    force = h.index("force")
    got = np.array([r[force] for r in logged[1:]])
    want = np.array([r[3] for r in rows[:-1]])
    assert len(got) == len(want)
    assert np.max(np.abs(got - want)) <= 1e-12 * np.max(np.abs(want))


def test_a_full_disk_gives_a_clear_error_and_a_recoverable_file(tmp_path):
    # A 2 MiB tmpfs stands in for a full disk; mounting it needs root (CI runs as root).
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mnt)]).returncode:
        pytest.skip("cannot mount a small tmpfs here")
    try:
        out = mnt / "full.mcap"
        res = run(BIN, "run", "--fmu", FMU, "--scenario", "f1", "--duration", "100", "--out", out, check=False)
        assert res.returncode != 0
        assert "No space left on device" in res.stderr and "dynfts recover" in res.stderr, res.stderr
        # The partial file stays beside --out, named in the message.
        out = partial(out)
        assert out is not None and str(out) in res.stderr, res.stderr
        fixed = tmp_path / "fixed.mcap"
        run(BIN, "recover", out, fixed)
        summary, messages, metadata, attachments = decoded(fixed)
        assert summary.statistics.message_count == len(messages) > 1000
        assert "dynfts.run" in metadata
    finally:
        subprocess.run(["umount", str(mnt)])


def test_identified_parameters_drive_the_fmu_and_auto_alpha_is_logged(tmp_path):
    """Tap, fit, deploy: identify a hammer record, then run the FMU with the fitted
    parameters (--params) and the automatic alpha; the metadata holds the fitted values."""
    rig, params = tmp_path / "hammer.csv", tmp_path / "params.json"
    run(BIN, "simulate", "--scenario", "hammer", "--csv", rig)
    run(BIN, "identify", "--input", rig, "--write-params", params)
    fitted = json.load(open(params))
    out, table = tmp_path / "p.mcap", tmp_path / "p.csv"
    run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", "--params", params, "--set", "estimator=0",
        "--set", "alphaAuto=true", "--out", out, "--csv", table)
    _, _, metadata, _ = decoded(out)
    meta = metadata["dynfts.run"]
    for name, value in fitted["fmu"].items():
        assert float(meta[f"parameter.{name}"]) == value, name
    assert meta["parameter.alphaAuto"] == "true"
    header, rows = read_csv(table)
    active = [r[header.index("alphaActive")] for r in rows]
    # The rig is best inverted at 1/2 (see the experiment), and the choice keeps it there.
    assert set(active) == {0.5}
    # A --set after --params wins.
    out2 = tmp_path / "q.mcap"
    run(BIN, "run", "--fmu", FMU, "--scenario", "f1", "--params", params, "--set", "beam.EI=3.0", "--out", out2)
    assert float(decoded(out2)[2]["dynfts.run"]["parameter.beam.EI"]) == 3.0


def test_a_modal_model_drives_the_fmu_and_the_scenario_rig(tmp_path):
    """An experimental modal model from identify: its parameter file sets model.kind and
    modal.* on the FMU, and a scenario's rig simulates that model (its modes and its
    static residual), which the FMU's Kalman filter then inverts."""
    rig, params = tmp_path / "hammer.csv", tmp_path / "modal.json"
    run(BIN, "simulate", "--scenario", "hammer", "--csv", rig)
    run(BIN, "identify", "--input", rig, "--model", "modal", "--write-params", params)
    fitted = json.load(open(params))
    assert fitted["fmu"]["model.kind"] == 1.0 and fitted["fmu"]["modes"] == 3.0
    out = tmp_path / "m.mcap"
    res = run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", "--params", params,
              "--set", "estimator=1", "--set", "gauge.noiseStd=6.5e-7", "--set", "kalman.forceRateStd=1400",
              "--out", out)
    _, _, metadata, _ = decoded(out)
    meta = metadata["dynfts.run"]
    assert meta["parameter.model.kind"] == "1" and meta["parameter.modes"] == "3"
    for k in (1, 2, 3):
        assert float(meta[f"parameter.modal.frequency[{k}]"]) == fitted["modal"]["natural_frequency_hz"][k - 1]
    assert meta["scenario.plantModes"] == "3", meta
    assert float(metadata["dynfts.summary"]["force.relRms"]) < 0.2, res.stderr


def test_a_second_estimator_side_by_side_on_compare(tmp_path):
    """--compare-set runs a second instance in lockstep: its estimates are logged on
    /compare and equal a run of that configuration alone, bit for bit."""
    kalman = ["estimator=1", "gauge.noiseStd=6.5e-7", "kalman.forceRateStd=1400"]
    both, both_csv = tmp_path / "both.mcap", tmp_path / "both.csv"
    args = []
    for k in kalman:
        args += ["--compare-set", k]
    run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", *args, "--out", both, "--csv", both_csv)
    alone_csv = tmp_path / "alone.csv"
    sets = []
    for k in kalman:
        sets += ["--set", k]
    run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", *sets, "--out", tmp_path / "alone.mcap", "--csv", alone_csv)
    header, rows = read_csv(both_csv)
    h2, rows2 = read_csv(alone_csv)
    assert [r[header.index("compare.force")] for r in rows] == [r[h2.index("force")] for r in rows2]
    # Its error is aligned with its own delay (1 + kalman.lag): the same as alone.
    assert [r[header.index("compare.force_error")] for r in rows] == [r[h2.index("force_error")] for r in rows2]
    summary, messages, metadata, _ = decoded(both)
    compare = [d for topic, _, _, d in messages if topic == "/compare"]
    assert len(compare) == len(rows)
    assert list(compare[0].name) == ["compare.force", "compare.forceQuasiStatic", "compare.force_error",
                                     "compare.forceQuasiStatic_error"]
    assert float(metadata["dynfts.summary"]["compare.force.relRms"]) < 0.2


def test_a_long_scenario_streams_in_bounded_memory(tmp_path):
    """40 million steps (20,000 s at 2 kHz): the drive is generated as the run goes, so the
    file grows from the start and the memory does not grow with the duration."""
    out = tmp_path / "long.mcap"
    p = subprocess.Popen([BIN, "run", "--fmu", FMU, "--scenario", "f1", "--duration", "20000", "--out", str(out)],
                         stderr=subprocess.PIPE, text=True)
    # Writing while still running: the whole drive is not computed first.
    while p.poll() is None and (partial(out) is None or partial(out).stat().st_size < (4 << 20)):
        time.sleep(0.05)
    assert p.poll() is None, p.stderr.read()
    # The process's own peak so far (VmHWM restarts at exec, unlike a child's ru_maxrss,
    # which keeps the forking interpreter's).
    # The run's FMU works in a child process the master supervises: both are counted.
    with open(f"/proc/{p.pid}/task/{p.pid}/children") as f:
        pids = [p.pid] + [int(c) for c in f.read().split()]
    assert len(pids) == 2, pids
    peak_kib = 0
    for pid in pids:
        with open(f"/proc/{pid}/status") as f:
            peak_kib = max(peak_kib, int(next(line for line in f if line.startswith("VmHWM")).split()[1]))
    p.send_signal(signal.SIGINT)
    _, err = p.communicate()
    assert "interrupted by SIGINT" in err, err
    assert peak_kib < 100 * 1024, f"peak RSS {peak_kib} KiB"
    _, messages, metadata, _ = decoded(out)
    assert metadata["dynfts.run"]["run.steps"] == str(40_000_000)
    assert len([1 for m in messages if m[0] == "/fmu"]) > 10_000


def test_recover_reads_a_large_file_in_bounded_memory(tmp_path):
    """A killed 150 MB log is rebuilt with the input mapped and released behind the reader:
    the peak RSS stays far below the file's size."""
    out = tmp_path / "big.mcap"
    p = subprocess.Popen([BIN, "run", "--fmu", FMU, "--scenario", "f1", "--duration", "20000", "--out", str(out)],
                         stderr=subprocess.DEVNULL)
    out = wait_until_writing(p, out, size=150 << 20, timeout=120)
    p.send_signal(signal.SIGKILL)
    p.wait()
    size = out.stat().st_size
    fixed = tmp_path / "fixed.mcap"
    r = subprocess.Popen([BIN, "recover", str(out), str(fixed)], stderr=subprocess.PIPE, text=True)
    peak_kib = 0
    while r.poll() is None:
        try:
            with open(f"/proc/{r.pid}/status") as f:
                peak_kib = max(peak_kib, int(next(line for line in f if line.startswith("VmHWM")).split()[1]))
        except (FileNotFoundError, StopIteration, ProcessLookupError):
            pass
        time.sleep(0.02)
    err = r.stderr.read()
    assert r.returncode == 0 and "recovered" in err, err
    assert size > 150 << 20 and 0 < peak_kib < 100 * 1024, (size, peak_kib)
    with open(fixed, "rb") as f:
        assert make_reader(f).get_summary().statistics.message_count > 100_000


def test_a_scenario_drives_every_gauge_and_scores_force_and_moment(tmp_path):
    """gauges = 2, loads = 2: the rig drives both strain inputs from the plant with both
    loads, logs both truths and every estimate's error, and the Kalman filter's moment
    is scored against the true moment."""
    out, table = tmp_path / "m.mcap", tmp_path / "m.csv"
    res = run(BIN, "run", "--fmu", FMU, "--scenario", "hammer", "--adc-bits", "16",
              "--set", "gauges=2", "--set", "loads=2", "--set", "gauge2.position=0.03",
              "--set", "estimator=1", "--set", "gauge.noiseStd=1.4e-7", "--set", "kalman.forceRateStd=1300",
              "--out", out, "--csv", table)
    header, rows = read_csv(table)
    assert header[1:3] == ["strain", "gauge2.strain"], header[:4]
    for name in ("force_true", "moment_true", "force_error", "moment_error", "momentQuasiStatic_error"):
        assert name in header, name
    # The moment error is the estimate against the true moment one step (plus the lag) earlier.
    m, mt, me = header.index("moment"), header.index("moment_true"), header.index("moment_error")
    j = 200
    assert rows[j][me] == rows[j][m] - rows[j - 2][mt]
    _, _, metadata, _ = decoded(out)
    summary = metadata["dynfts.summary"]
    assert float(summary["moment.relRms"]) < 0.1, res.stderr
    assert float(summary["force.relRms"]) < 0.3, res.stderr
    assert metadata["dynfts.run"]["scenario.gauges"] == "2"


def protobuf_mcap(path, names, rows):
    """An MCAP of `rows` on /fmu as one protobuf message of double fields `names`: the
    alternative to JointState that Foxglove recommends. The FileDescriptorSet and the
    messages are written by hand from the protobuf wire format (no protobuf package)."""
    def varint(n):
        out = b""
        while True:
            out += bytes([(n & 0x7F) | (0x80 if n > 0x7F else 0)])
            n >>= 7
            if not n:
                return out

    def field(number, payload):
        payload = payload.encode() if isinstance(payload, str) else payload
        return varint(number << 3 | 2) + varint(len(payload)) + payload

    def number(n, value):
        return varint(n << 3) + varint(value)

    # FieldDescriptorProto: name 1, number 3, label 4 (optional), type 5 (double).
    fields = b"".join(field(2, field(1, n) + number(3, i + 1) + number(4, 1) + number(5, 1))
                      for i, n in enumerate(names))
    message = field(1, "Fmu") + fields
    descriptor = field(1, field(1, "dynfts/fmu.proto") + field(2, "dynfts") + field(4, message) + field(12, "proto3"))
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        schema = w.register_schema("dynfts.Fmu", "protobuf", descriptor)
        channel = w.register_channel("/fmu", "protobuf", schema)
        for j, row in enumerate(rows):
            data = b"".join(varint((i + 1) << 3 | 1) + struct.pack("<d", v) for i, v in enumerate(row))
            w.add_message(channel, j * 500_000, data, j * 500_000)
        w.finish()


def test_jointstate_is_the_schema_rerun_plots_by_name_and_protobuf_is_not(hammer, tmp_path):
    """Why the logs stay ROS 2 JointState (issue 26, item 5: measured, in the pinned and
    the newest Rerun). Rerun turns JointState into Scalars with the signals' names, which
    its viewer plots on opening; beside them it always makes /velocity and /effort
    entities, empty here. A protobuf message of named double fields, the alternative,
    reaches Rerun as one struct component without Rerun semantics: no Scalars, so no plot
    until the user builds a view and maps each field by hand."""
    out, table, _ = hammer
    header, rows = read_csv(table)
    alt = tmp_path / "protobuf.mcap"
    protobuf_mcap(alt, header[1:4], [r[1:4] for r in rows[:50]])
    check = os.path.join(os.path.dirname(os.path.abspath(__file__)), "rerun_check.py")
    pythons = [sys.executable] + [p for p in [os.environ.get("RERUN_NEWEST_PYTHON")] if p]
    for python in pythons:
        def components(path):
            res = subprocess.run([python, check, "--components", str(path)], capture_output=True, text=True)
            assert res.returncode == 0, res.stderr
            return json.loads(res.stdout)

        ours = components(out)
        assert ours["/fmu/position"]["Scalars:scalars"] and ours["/fmu/position"]["SeriesLines:names"], ours
        # The empty siblings: Rerun's JointState parser makes them whatever the message holds.
        assert not ours["/fmu/velocity"]["Scalars:scalars"] and not ours["/fmu/effort"]["Scalars:scalars"]
        theirs = components(alt)
        assert not any(name.startswith("Scalars") for entity in theirs.values() for name in entity), theirs
        assert theirs["/fmu"]["dynfts.Fmu:message"], theirs


def test_grey_box_ends_drive_the_fmu_as_they_drive_invert(tmp_path):
    """A compliant clamp and a tip body, from the params file to the FMU: `run` sets the
    FMU's beam.clampRotationCompliance .. beam.tipInertia from the file, and the FMU's
    eq. (12) force equals `invert`'s on the same record; the ideal beam's differs."""
    ideal = tmp_path / "ideal.json"
    run(BIN, "simulate", "--scenario", "hammer", "--csv", tmp_path / "tap.csv")
    run(BIN, "identify", "--input", tmp_path / "tap.csv", "--write-params", ideal)
    p = json.load(open(ideal))
    ends = {"clamp_rotation_compliance": 1 / 800.0, "clamp_translation_compliance": 1 / 1.7e6,
            "tip_mass": 0.002, "tip_inertia": 1e-7}
    p["beam"]["boundary"] = ends
    for k, v in zip(["clampRotationCompliance", "clampTranslationCompliance", "tipMass", "tipInertia"],
                    ends.values()):
        p["fmu"][f"beam.{k}"] = v
    grey = tmp_path / "grey.json"
    json.dump(p, open(grey, "w"))
    # The grey-box beam's own hammer record (simulate takes the ends from the file).
    sim, rec = tmp_path / "sim.csv", tmp_path / "rec.csv"
    run(BIN, "simulate", "--params", grey, "--scenario", "hammer", "--duration", "0.3", "--csv", sim)
    header, rows = read_csv(sim)
    with open(rec, "w") as f:
        f.write("time,force,strain\n")
        for r in rows:
            f.write(",".join(repr(r[header.index(k)]) for k in ("time", "force", "strain")) + "\n")

    def fmu_force(params):
        table = tmp_path / "fmu.csv"
        run(BIN, "run", "--fmu", FMU, "--input", rec, "--params", params, "--set", "estimator=0",
            "--out", tmp_path / "r.mcap", "--csv", table)
        header, rows = read_csv(table)
        return np.array([r[header.index("force")] for r in rows])

    def invert_force(params):
        out = tmp_path / "inv.csv"
        run(BIN, "invert", "--input", rec, "--params", params, "--estimator", "seed", "--alpha", "0.5",
            "--output", out)
        header, rows = read_csv(out)
        return np.array([r[header.index("force")] for r in rows])

    # The log's row at t_j + dt holds the step's answer to sample j (row 0: the start).
    got, want = fmu_force(grey)[1:], invert_force(grey)
    n = min(len(got), len(want))
    scale = np.abs(want).max()
    assert n > 500 and np.abs(got[:n] - want[:n]).max() <= 1e-9 * scale
    # The ends matter: the ideal beam's FMU answers otherwise.
    assert np.abs(fmu_force(ideal)[1:][:n] - want[:n]).max() > 1e-2 * scale
