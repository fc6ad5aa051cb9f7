"""`dynfts run` on an FMU this project did not generate: tests/vendor_fmu/vendor.c, written
the way the classic FMU SDK writes models (it keeps the callbacks pointer, allocates through
it, logs inside fmi2DoStep, has Real, Integer, Boolean and String variables, and fails on
request). The expected trajectory comes from fmpy, a master of its own, and from a Python
transcription of the model."""

import os
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
SRC = os.path.join(ROOT, "tests/vendor_fmu")
H = 0.01
STEPS = 60


def run(*args):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def vendor_fmu(tmp_path_factory):
    d = tmp_path_factory.mktemp("vendor")
    so = d / "VendorLag.so"
    subprocess.run(["cc", "-std=c99", "-O1", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(so),
                    os.path.join(SRC, "vendor.c")], check=True)
    fmu = d / "VendorLag.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(SRC, "modelDescription.xml"), "modelDescription.xml")
        z.write(so, "binaries/linux64/VendorLag.so")
    return fmu


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """u: a step to 1 at t = 0.1 s, then to -0.5 at 0.4 s; enabled drops at 0.5 s."""
    d = tmp_path_factory.mktemp("drive")
    t = np.arange(STEPS + 1) * H
    u = np.where(t < 0.1 - 1e-9, 0.0, np.where(t < 0.4 - 1e-9, 1.0, -0.5))
    enabled = (t < 0.5 - 1e-9).astype(int)
    path = d / "drive.csv"
    with open(path, "w") as f:
        f.write("time,u,enabled\n")
        for row in zip(t, u, enabled):
            # A Boolean column as a master writes it: true/false (and 1/0 is read too).
            word = ["false", "true"][int(row[2])] if row[0] < 0.3 else ["0", "1"][int(row[2])]
            f.write(f"{float(row[0])!r},{float(row[1])!r},{word}\n")
    return path, t, u, enabled


def transcription(u, enabled, gain):
    """The model of vendor.c: explicit Euler of x' = (gain u - x) / 0.1, held while disabled;
    u and enabled are the values set before each step."""
    y = [gain * u[0]]
    for k in range(1, len(u)):
        prev = y[-1]
        y.append(prev + H * (gain * u[k - 1] - prev) / 0.1 if enabled[k - 1] else prev)
    return np.array(y)


def decoded(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages = [(c.topic, m.log_time, d) for _, c, m, d in reader.iter_decoded_messages()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return summary, messages, metadata


def test_a_classic_c_fmu_is_logged_completely(vendor_fmu, drive, tmp_path):
    path, t, u, enabled = drive
    out = tmp_path / "vendor.mcap"
    res = run(BIN, "run", "--fmu", vendor_fmu, "--input", path, "--set", "gain=2", "--set", "label=abc",
              "--out", out)
    assert res.returncode == 0, res.stderr
    summary, messages, metadata = decoded(out)
    assert summary is not None, "the file is finished and indexed"
    rows = [m for (topic, _, m) in messages if topic == "/fmu"]
    assert list(rows[0].name) == ["u", "enabled", "y", "steps", "positive"]
    got = np.array([list(m.position) for m in rows])
    assert len(got) == len(t)
    y = transcription(u, enabled, 2.0)
    np.testing.assert_allclose(got[:, 2], y, rtol=0, atol=1e-12)
    # Integer and Boolean outputs, as 0/1 and counts.
    assert list(got[:, 3]) == list(range(len(t)))
    assert list(got[:, 4]) == [float(v > 0) for v in y]
    assert list(got[:, 1]) == [float(e) for e in enabled]
    # What the FMU logged inside fmi2DoStep through the pointer it kept.
    logs = [m for (topic, _, m) in messages if topic == "/fmu/log"]
    steps = [m.msg for m in logs if "step" in m.msg]
    assert len(steps) == STEPS, [m.msg for m in logs][:5]
    assert steps[0].endswith("(abc)") and "step 1 to t = 0.01 s" in steps[0], steps[0]
    assert metadata["dynfts.run"]["parameter.failAt"] == "0"
    assert metadata["dynfts.run"]["parameter.label"] == "abc", "String parameters are in the metadata"
    # Each message is labelled with the call it was logged in.
    first = [m for m in logs if m.msg.startswith("[logEvents] instantiated")]
    assert [m.function for m in first] == ["fmi2Instantiate"], [(m.function, m.msg) for m in logs[:3]]
    assert {m.function for m in logs if "step" in m.msg} == {"fmi2DoStep"}
    # A String output is logged when it changes: at the start, and when enabled drops.
    modes = [(t, m.msg) for (topic, t, m) in messages if topic == "/fmu/log" and m.function == "fmi2GetString"]
    assert modes == [(0, "mode = tracking"), (round(0.5 * 1e9), "mode = holding")], modes
    assert metadata["dynfts.summary"]["status"] == "completed"


def test_fmpy_agrees_on_the_trajectory(vendor_fmu, drive):
    _, t, u, enabled = drive
    signals = np.array([(ti, ui, bool(ei)) for ti, ui, ei in zip(t, u, enabled)],
                       dtype=[("time", np.float64), ("u", np.float64), ("enabled", np.bool_)])
    result = simulate_fmu(str(vendor_fmu), start_time=0.0, stop_time=t[-1], step_size=H, output_interval=H,
                          input=signals, start_values={"gain": 2.0}, output=["y"])
    np.testing.assert_allclose(result["y"], transcription(u, enabled, 2.0), rtol=0, atol=1e-12)


def test_a_failure_mid_run_leaves_a_finished_file_with_the_reason(vendor_fmu, drive, tmp_path):
    path, t, _, _ = drive
    out = tmp_path / "fail.mcap"
    res = run(BIN, "run", "--fmu", vendor_fmu, "--input", path, "--set", "failAt=25", "--out", out)
    assert res.returncode == 1, res.stderr
    assert "fmi2DoStep from t = 0.24 s returned fmi2Error" in res.stderr, res.stderr
    summary, messages, metadata = decoded(out)
    assert summary is not None, "finished and indexed"
    assert len([1 for (topic, _, _) in messages if topic == "/fmu"]) == 25, "rows up to the failing step"
    logs = [m for (topic, _, m) in messages if topic == "/fmu/log"]
    reasons = [m.msg for m in logs if "failing on request" in m.msg]
    assert len(reasons) == 1 and "step 25 at t = 0.24 s" in reasons[0], [m.msg for m in logs][-3:]
    # The FMU's reason comes before the master's error that it caused.
    last = [m.msg for m in logs][-2:]
    assert "failing on request" in last[0] and "returned fmi2Error" in last[1], last
    assert "fmi2Error" in metadata["dynfts.summary"]["status"]


def test_a_refused_run_leaves_no_file(vendor_fmu, drive, tmp_path):
    path, _, _, _ = drive
    out = tmp_path / "refused.mcap"
    for bad in (["--csv", "/proc/x.csv"], ["--set", "nosuch=1"], ["--set", "gain=abc"]):
        res = run(BIN, "run", "--fmu", vendor_fmu, "--input", path, *bad, "--out", out)
        assert res.returncode == 1 and "error:" in res.stderr, res.stderr
        assert not out.exists(), bad
    assert sorted(os.listdir(tmp_path)) == []


def test_an_archive_that_unpacks_too_large_or_outside_is_refused(vendor_fmu, drive, tmp_path):
    path, _, _, _ = drive
    with zipfile.ZipFile(vendor_fmu) as z:
        description = z.read("modelDescription.xml")
        binary = z.read("binaries/linux64/VendorLag.so")
    before = set(os.listdir("/tmp"))
    bomb = tmp_path / "bomb.fmu"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        z.writestr("modelDescription.xml", description)
        z.writestr("binaries/linux64/VendorLag.so", binary)
        with z.open("resources/zeros.bin", "w", force_zip64=True) as f:
            block = bytes(1 << 24)
            for _ in range(65):  # 1040 MiB
                f.write(block)
    assert bomb.stat().st_size < 8 << 20, "a small archive"
    out = tmp_path / "bomb.mcap"
    res = run(BIN, "run", "--fmu", bomb, "--input", path, "--out", out)
    assert res.returncode == 1 and "unpacks to more than 1024 MiB" in res.stderr, res.stderr
    assert "resources/zeros.bin" in res.stderr and not out.exists()
    assert not [d for d in set(os.listdir("/tmp")) - before if d.startswith("dynfts-fmu")], "cleaned up"

    escape = tmp_path / "escape.fmu"
    with zipfile.ZipFile(escape, "w") as z:
        z.writestr("modelDescription.xml", description)
        z.writestr("binaries/linux64/VendorLag.so", binary)
        z.writestr("../../escaped.txt", b"outside")
    res = run(BIN, "run", "--fmu", escape, "--input", path, "--out", out)
    assert res.returncode == 1 and "points outside the archive" in res.stderr, res.stderr
    assert not os.path.exists("/tmp/escaped.txt") and not out.exists()
