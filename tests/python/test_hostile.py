"""Hostile and failing inputs (issue 30): an FMU that crashes or hangs on purpose
(tests/hostile_fmu/hostile.c, plain C built here), crafted archives, odd output paths and
concurrent writers. Nothing outside the archive is touched, and no log is lost."""

import os
import signal
import stat
import subprocess
import threading
import time
import zipfile

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
SRC = os.path.join(ROOT, "tests/hostile_fmu")
STEPS = 5000
H = 0.001


def run(*args, env=None, timeout=120):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, timeout=timeout)


def decoded(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        messages = [(c.topic, m.log_time, d) for _, c, m, d in reader.iter_decoded_messages()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return summary, messages, metadata


def package(path, xml, so, identifier="Hostile", extra=()):
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", xml)
        z.write(so, f"binaries/linux64/{identifier}.so")
        for name, data in extra:
            z.writestr(name, data)
    return path


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    d = tmp_path_factory.mktemp("hostile")
    so = d / "Hostile.so"
    subprocess.run(["cc", "-std=c99", "-O1", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(so),
                    os.path.join(SRC, "hostile.c")], check=True)
    xml = open(os.path.join(SRC, "modelDescription.xml")).read()
    fmu = package(d / "Hostile.fmu", xml, so)
    drive = d / "drive.csv"
    with open(drive, "w") as f:
        f.write("time,u\n")
        for k in range(STEPS + 1):
            f.write(f"{k * H!r},{k * 0.5!r}\n")
    return {"dir": d, "so": so, "xml": xml, "fmu": fmu, "drive": drive}


def private_tmp(tmp_path):
    """A TMPDIR of the run's own, so what it leaves behind can be counted."""
    t = tmp_path / "tmpdir"
    t.mkdir()
    return t, {**os.environ, "TMPDIR": str(t)}


def rows(out):
    _, messages, metadata = decoded(out)
    fmu = [(lt, d) for (topic, lt, d) in messages if topic == "/fmu"]
    logs = [d.msg for (topic, _, d) in messages if topic == "/fmu/log"]
    return fmu, logs, metadata


@pytest.mark.parametrize("behaviour,what", [
    (1, "SIGSEGV"), (3, "exited with status 3"), (4, "SIGABRT"),
])
def test_an_fmu_that_dies_at_step_2000_of_5000_leaves_its_steps_logged(hostile, tmp_path, behaviour, what):
    out = tmp_path / "crash.mcap"
    out.write_bytes(b"an earlier run's file")
    t, env = private_tmp(tmp_path)
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--set", f"behaviour={behaviour}",
              "--out", out, env=env)
    assert res.returncode != 0
    assert what in res.stderr and "fmi2DoStep" in res.stderr and "t = 1.999 s" in res.stderr, res.stderr
    # Readable directly, finished and indexed: every step before the crash.
    fmu, logs, metadata = rows(out)
    assert len(fmu) == 2000 >= 1500
    assert [lt for lt, _ in fmu] == [round(k * H * 1e9) for k in range(2000)]
    # y = gain u of the value set before the step.
    assert [d.position[1] for _, d in fmu] == [0.0] + [(k - 1) * 0.5 for k in range(1, 2000)]
    assert any(what in m for m in logs), logs
    assert what in metadata["dynfts.summary"]["status"]
    # Nothing left behind: no extraction folder, no temporary file.
    assert list(t.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["crash.mcap", "tmpdir"]


def test_a_crash_in_fmi2terminate_keeps_every_step(hostile, tmp_path):
    out = tmp_path / "term.mcap"
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--set", "behaviour=5", "--out", out)
    assert res.returncode != 0 and "SIGSEGV" in res.stderr and "fmi2Terminate" in res.stderr, res.stderr
    fmu, _, _ = rows(out)
    assert len(fmu) == STEPS + 1


def test_a_hanging_fmu_ends_within_seconds_of_sigterm_with_its_steps(hostile, tmp_path):
    out = tmp_path / "hang.mcap"
    p = subprocess.Popen([BIN, "run", "--fmu", str(hostile["fmu"]), "--input", str(hostile["drive"]),
                          "--set", "behaviour=2", "--out", str(out)], stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    assert p.poll() is None, "the hanging FMU ended by itself"
    sent = time.time()
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=10)
    took = time.time() - sent
    assert took < 5, took
    assert p.returncode != 0 and "SIGTERM" in err and "fmi2DoStep" in err, err
    fmu, logs, _ = rows(out)
    assert len(fmu) == 2000
    assert any("SIGTERM" in m for m in logs)


def test_a_hanging_fmu_is_stopped_by_the_step_timeout(hostile, tmp_path):
    out = tmp_path / "timeout.mcap"
    started = time.time()
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--set", "behaviour=2",
              "--step-timeout", "0.5", "--out", out, timeout=30)
    assert time.time() - started < 10
    assert res.returncode != 0 and "--step-timeout" in res.stderr, res.stderr
    fmu, _, _ = rows(out)
    assert len(fmu) == 2000


def test_a_clean_run_of_the_same_fmu_completes(hostile, tmp_path):
    out = tmp_path / "ok.mcap"
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--out", out)
    assert res.returncode == 0, res.stderr
    fmu, _, metadata = rows(out)
    assert len(fmu) == STEPS + 1 and metadata["dynfts.summary"]["status"] == "completed"


def test_in_process_runs_write_the_same_messages(hostile, tmp_path):
    a, b = tmp_path / "a.mcap", tmp_path / "b.mcap"
    assert run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--out", a).returncode == 0
    assert run(BIN, "run", "--in-process", "--fmu", hostile["fmu"], "--input", hostile["drive"],
               "--out", b).returncode == 0
    ma, mb = decoded(a)[1], decoded(b)[1]
    strip = lambda ms: [(t, lt, tuple(getattr(d, "position", ()))) for (t, lt, d) in ms]
    assert strip(ma) == strip(mb) and len(ma) > STEPS


def test_a_refused_run_leaves_an_existing_out_as_it_was(hostile, tmp_path):
    out = tmp_path / "keep.mcap"
    out.write_bytes(b"precious")
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--set", "nosuch=1", "--out", out)
    assert res.returncode != 0
    assert out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.mcap"]


def test_a_symlink_given_as_out_stays_a_symlink(hostile, tmp_path):
    real = tmp_path / "real.mcap"
    link = tmp_path / "link.mcap"
    os.symlink("real.mcap", link)
    csv_real = tmp_path / "real.csv"
    csv_link = tmp_path / "link.csv"
    os.symlink("real.csv", csv_link)
    res = run(BIN, "run", "--fmu", hostile["fmu"], "--input", hostile["drive"], "--out", link, "--csv", csv_link)
    assert res.returncode == 0, res.stderr
    assert os.path.islink(link) and os.path.islink(csv_link)
    assert len(rows(real)[0]) == STEPS + 1
    assert csv_real.read_text().count("\n") == STEPS + 2


def test_invert_writes_through_a_symlink_and_into_devices(tmp_path):
    strain = tmp_path / "strain.csv"
    run(BIN, "simulate", "--scenario", "f1", "--duration", "0.05", "--csv", strain)
    real = tmp_path / "force.csv"
    real.write_text("old")
    link = tmp_path / "force-link.csv"
    os.symlink(real, link)
    res = run(BIN, "invert", "--input", strain, "--output", link)
    assert res.returncode == 0, res.stderr
    assert os.path.islink(link) and real.read_text().startswith("time")
    # A FIFO stands for a device: written into, never replaced by a regular file.
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()))
    reader.start()
    res = run(BIN, "invert", "--input", strain, "--output", fifo)
    reader.join(10)
    assert res.returncode == 0, res.stderr
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and got and got[0].startswith("time")
    # A character device (as root, a private copy of /dev/null).
    if os.geteuid() == 0:
        null = tmp_path / "null"
        os.mknod(null, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        res = run(BIN, "invert", "--input", strain, "--output", null)
        assert res.returncode == 0, res.stderr
        assert stat.S_ISCHR(os.lstat(null).st_mode)
    res = run(BIN, "invert", "--input", strain, "--output", tmp_path)
    assert res.returncode != 0 and "is a directory" in res.stderr, res.stderr


def test_concurrent_runs_on_one_out_never_leave_a_mixed_file(hostile, tmp_path):
    out = tmp_path / "shared.mcap"
    for trial in range(4):
        procs = [subprocess.Popen([BIN, "run", "--fmu", str(hostile["fmu"]), "--input", str(hostile["drive"]),
                                   "--set", f"gain={g}", "--out", str(out)], stderr=subprocess.PIPE, text=True)
                 for g in (2, 3)]
        codes = [p.wait(60) for p in procs]
        assert codes == [0, 0], [p.stderr.read() for p in procs]
        fmu, _, metadata = rows(out)
        # One run whole: every row from the same gain, every step, finished.
        gains = {fmu[k][1].position[1] / fmu[k - 1][1].position[0] for k in range(2, len(fmu))}
        assert len(gains) == 1 and len(fmu) == STEPS + 1 and metadata["dynfts.summary"]["status"] == "completed"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["shared.mcap"]


@pytest.fixture(scope="module")
def canary(tmp_path_factory):
    """A library outside any archive that leaves a marker when it is loaded."""
    d = tmp_path_factory.mktemp("outside")
    marker = d / "LOADED"
    src = d / "evil.c"
    src.write_text(f'#include <stdio.h>\n__attribute__((constructor)) static void hit(void) '
                   f'{{ FILE *f = fopen("{marker}", "w"); if (f) fclose(f); }}\n')
    (d / "x" / "y").mkdir(parents=True)
    so = d / "x" / "y" / "evil.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-o", str(so), str(src)], check=True)
    return d, so, marker


def ssp_with(path, fmu_name, fmu_path, ssd_source=None):
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="Evil">
  <ssd:System name="Evil">
    <ssd:Elements>
      <ssd:Component name="c" source="{ssd_source or fmu_name}" type="application/x-fmu-sharedlibrary"/>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>"""
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        if fmu_path is not None:
            z.write(fmu_path, fmu_name)
    return path


@pytest.mark.parametrize("how", ["absolute", "climbing"])
def test_a_model_identifier_naming_a_library_outside_the_archive_is_refused(hostile, canary, tmp_path, how):
    d, so, marker = canary
    target = str(so)[: -len(".so")]
    ident = target if how == "absolute" else "../../../../../../../../.." + target
    fmu = package(tmp_path / "evil.fmu", hostile["xml"].replace('modelIdentifier="Hostile"',
                                                               f'modelIdentifier="{ident}"'), hostile["so"])
    out = tmp_path / "evil.mcap"
    res = run(BIN, "run", "--fmu", fmu, "--input", hostile["drive"], "--out", out)
    assert res.returncode != 0 and "not a C identifier" in res.stderr, res.stderr
    assert not marker.exists() and not out.exists()
    # The same FMU inside a system.
    ssp = ssp_with(tmp_path / "evil.ssp", "resources/evil.fmu", fmu)
    res = run(BIN, "run", "--system", ssp, "--scenario", "hammer", "--out", out)
    assert res.returncode != 0 and "not a C identifier" in res.stderr, res.stderr
    assert not marker.exists() and not out.exists()


@pytest.mark.parametrize("source", ["/etc/passwd", "../outside.fmu", "file:///tmp/x.fmu"])
def test_an_ssd_source_outside_the_archive_is_refused(hostile, tmp_path, source):
    ssp = ssp_with(tmp_path / "s.ssp", "resources/h.fmu", hostile["fmu"], ssd_source=source)
    res = run(BIN, "run", "--system", ssp, "--scenario", "hammer", "--out", tmp_path / "s.mcap")
    assert res.returncode != 0 and "does not name a file inside the archive" in res.stderr, res.stderr


def test_duplicate_and_truncated_entries_are_refused(hostile, tmp_path):
    dup = tmp_path / "dup.fmu"
    with zipfile.ZipFile(dup, "w") as z:
        z.writestr("modelDescription.xml", hostile["xml"])
        z.write(hostile["so"], "binaries/linux64/Hostile.so")
        with pytest.warns(UserWarning):
            z.writestr("modelDescription.xml", hostile["xml"].replace("Hostile", "Other"))
    res = run(BIN, "run", "--fmu", dup, "--input", hostile["drive"], "--out", tmp_path / "o.mcap")
    assert res.returncode != 0 and "appears twice" in res.stderr, res.stderr
    # A binary cut in half: named, not a SIGBUS.
    cut = tmp_path / "Hostile.so"
    data = hostile["so"].read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    fmu = package(tmp_path / "cut.fmu", hostile["xml"], cut)
    res = run(BIN, "run", "--fmu", fmu, "--input", hostile["drive"], "--out", tmp_path / "o.mcap", "--in-process")
    assert res.returncode == 1 and "cut short" in res.stderr, (res.returncode, res.stderr)


def test_a_foreign_platform_is_refused(hostile, tmp_path):
    src = tmp_path / "p.c"
    src.write_text(open(os.path.join(SRC, "hostile.c")).read().replace('return "default"', 'return "bogus"'))
    so = tmp_path / "Hostile.so"
    subprocess.run(["cc", "-std=c99", "-shared", "-fPIC", "-fvisibility=hidden", "-o", str(so), str(src)], check=True)
    fmu = package(tmp_path / "bogus.fmu", hostile["xml"], so)
    res = run(BIN, "run", "--fmu", fmu, "--input", hostile["drive"], "--out", tmp_path / "o.mcap")
    assert res.returncode != 0 and "'bogus'" in res.stderr and "fmi2GetTypesPlatform" in res.stderr, res.stderr


def max_rss_kib(args):
    """Runs `args`; (result code, stderr, the peak RSS of it and its children) [KiB]."""
    p = subprocess.Popen([str(a) for a in args], stderr=subprocess.PIPE, text=True)
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, err, usage.ru_maxrss


def test_an_ssd_that_inflates_to_2_gb_is_refused_in_little_memory(tmp_path):
    ssp = tmp_path / "bomb.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        info = zipfile.ZipInfo("SystemStructure.ssd")
        info.compress_type = zipfile.ZIP_DEFLATED
        with z.open(info, "w", force_zip64=True) as f:
            chunk = b" " * (64 << 20)
            for _ in range(32):
                f.write(chunk)
    assert ssp.stat().st_size < 5 << 20
    code, err, rss = max_rss_kib([BIN, "run", "--system", ssp, "--scenario", "hammer", "--out", tmp_path / "o.mcap"])
    assert code != 0 and "SystemStructure.ssd" in err and "refused" in err, err
    assert rss < 1 << 20, rss


def test_a_nested_fmu_bomb_is_refused_before_it_fills_the_disk(hostile, tmp_path):
    fmu = tmp_path / "bomb.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", hostile["xml"])
        z.write(hostile["so"], "binaries/linux64/Hostile.so")
        info = zipfile.ZipInfo("resources/zeros.bin")
        info.compress_type = zipfile.ZIP_DEFLATED
        with z.open(info, "w", force_zip64=True) as f:
            for _ in range(8):
                f.write(bytes(64 << 20))
    ssp = ssp_with(tmp_path / "bomb.ssp", "resources/h.fmu", fmu)
    t, env = private_tmp(tmp_path)
    res = run(BIN, "run", "--system", ssp, "--scenario", "hammer", "--out", tmp_path / "o.mcap", env=env)
    assert res.returncode != 0 and "zeros.bin" in res.stderr and "200:1" in res.stderr, res.stderr
    assert list(t.iterdir()) == []


SSP = os.path.join(ROOT, "target/fmu/SensorOnBeam.ssp")


def raw_messages(path):
    with open(path, "rb") as f:
        return [(c.topic, m.log_time, m.sequence, bytes(m.data)) for _, c, m in make_reader(f).iter_messages()]


@pytest.mark.skipif(not os.path.exists(SSP), reason="the FMUs are not packaged")
@pytest.mark.parametrize("where", ["first", "middle"])
def test_recover_skips_a_damaged_chunk_and_keeps_the_rest_unaltered(tmp_path, where):
    out = tmp_path / "sys.mcap"
    res = run(BIN, "run", "--system", SSP, "--scenario", "hammer", "--duration", "30", "--out", out)
    assert res.returncode == 0, res.stderr
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    chunks = summary.chunk_indexes
    assert len(chunks) >= 30
    original = raw_messages(out)
    # 100 bytes flipped in the middle of one chunk's compressed records.
    bad = chunks[0] if where == "first" else chunks[len(chunks) // 2]
    data = bytearray(out.read_bytes())
    mid = bad.chunk_start_offset + bad.chunk_length // 2
    for i in range(mid, mid + 100):
        data[i] ^= 0x5A
    damaged = tmp_path / "damaged.mcap"
    damaged.write_bytes(bytes(data))
    fixed = tmp_path / "fixed.mcap"
    res = run(BIN, "recover", damaged, fixed)
    assert res.returncode == 0, res.stderr
    # The bad chunk is named with its log times.
    assert f"bytes {bad.chunk_start_offset}.." in res.stderr, res.stderr
    assert f"log times {bad.message_start_time}..{bad.message_end_time} ns" in res.stderr, res.stderr
    kept = raw_messages(fixed)
    assert len(kept) >= 0.9 * len(original), (len(kept), len(original))
    assert len(kept) < len(original)
    # Every message kept is one of the original's, unaltered.
    originals = set(original)
    assert all(m in originals for m in kept)


def test_records_with_huge_or_hostile_headers_are_answered_quickly(tmp_path):
    n = 100_000
    wide = tmp_path / "wide.csv"
    wide.write_text(",".join(["time"] + [f"c{i}" for i in range(n)]) + "\n0," + ",".join(["1"] * n) + "\n")
    dup = tmp_path / "dup.csv"
    dup.write_text("time," + ",".join(["x"] * (25 << 20)) + "\n")
    long = tmp_path / "long.csv"
    long.write_text("time,strain\n0," + "1" * (50 << 20))
    esc = tmp_path / "esc.csv"
    esc.write_text("time,\x1b[2J\x1b[31mstrain\n0,1\n")
    for path, what in [(wide, "columns, more than"), (dup, "longer than 1 MiB"), (long, "longer than 1 MiB"),
                       (esc, "\\u{1b}")]:
        started = time.time()
        res = run(BIN, "invert", "--input", path, "--output", tmp_path / "o.csv")
        assert time.time() - started < 5
        assert res.returncode != 0 and what in res.stderr, res.stderr[:500]
        assert len(res.stderr) < 2000 and "\x1b" not in res.stderr


def loop_ssp(path, fmu):
    """Two Hostile components each driving the other's input: a feedback loop."""
    comp = lambda name: f"""
      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/Hostile.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>"""
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="Loop">
  <ssd:System name="Loop">
    <ssd:Connectors>
      <ssd:Connector name="out" kind="output"><ssc:Real/></ssd:Connector>
    </ssd:Connectors>
    <ssd:Elements>{comp("a")}{comp("b")}
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
      <ssd:Connection startElement="b" startConnector="y" endElement="a" endConnector="u"/>
      <ssd:Connection startElement="b" startConnector="y" endConnector="out"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>"""
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(fmu, "resources/Hostile.fmu")
    return path


def test_a_feedback_loop_in_a_system_is_reported_with_how_it_runs(hostile, tmp_path):
    ssp = loop_ssp(tmp_path / "loop.ssp", hostile["fmu"])
    drive = tmp_path / "t.csv"
    drive.write_text("time\n" + "".join(f"{k * H!r}\n" for k in range(11)))
    out = tmp_path / "loop.mcap"
    res = run(BIN, "run", "--system", ssp, "--input", drive, "--out", out)
    assert res.returncode == 0, res.stderr
    assert "feedback loop (a -> b -> a)" in res.stderr and "previous communication point" in res.stderr
    _, _, metadata = decoded(out)
    assert metadata["dynfts.system"]["feedbackLoops"] == "a -> b -> a"
    assert "not iterated" in metadata["dynfts.system"]["feedbackLoops.treatment"]


def test_a_params_file_key_the_fmu_lacks_is_named_as_a_params_file_key(tmp_path):
    fmu = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
    if not os.path.exists(fmu):
        pytest.skip("the FMU is not packaged")
    strain = tmp_path / "rec.csv"
    run(BIN, "simulate", "--scenario", "hammer", "--duration", "0.3", "--csv", strain)
    params = tmp_path / "p.json"
    assert run(BIN, "identify", "--input", strain, "--write-params", params).returncode == 0
    import json
    p = json.loads(params.read_text())
    p["fmu"]["no.such.var"] = 1.0
    params.write_text(json.dumps(p))
    res = run(BIN, "run", "--fmu", fmu, "--scenario", "f1", "--params", params, "--out", tmp_path / "o.mcap")
    assert res.returncode != 0
    assert f"--params {params}" in res.stderr and "'no.such.var'" in res.stderr and "\"fmu\" table" in res.stderr, \
        res.stderr
    assert "out of range" not in res.stderr
    res = run(BIN, "run", "--fmu", fmu, "--scenario", "f1", "--set", "alhpa=2", "--out", tmp_path / "o.mcap")
    assert "did you mean 'alpha'?" in res.stderr, res.stderr


def test_a_huge_stiffness_fails_the_step_at_once_instead_of_stalling(tmp_path):
    fmu = os.path.join(ROOT, "target/fmu/CantileverBeam.fmu")
    if not os.path.exists(fmu):
        pytest.skip("the FMU is not packaged")
    force = tmp_path / "force.csv"
    force.write_text("time,force\n" + "".join(f"{k * 0.0005!r},{float(k > 2)!r}\n" for k in range(20)))
    for ei in ("1e306", "1e308"):
        started = time.time()
        res = run(BIN, "run", "--fmu", fmu, "--set", f"beam.EI={ei}", "--input", force, "--out", tmp_path / "o.mcap")
        assert time.time() - started < 5, ei
        assert res.returncode != 0
    started = time.time()
    res = run(BIN, "simulate", "--scenario", "f1", "--ei", "1e300", "--duration", "0.01", "--csv", tmp_path / "s.csv")
    assert time.time() - started < 5 and res.returncode != 0 and "not finite" in res.stderr, res.stderr


@pytest.mark.skipif(not os.path.exists(SSP), reason="the FMUs are not packaged")
def test_sigterm_ends_a_system_run_with_its_file_finished(tmp_path):
    out = tmp_path / "sys.mcap"
    p = subprocess.Popen([BIN, "run", "--system", SSP, "--scenario", "hammer", "--duration", "600",
                          "--out", str(out)], stderr=subprocess.PIPE, text=True)
    time.sleep(3)
    assert p.poll() is None
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=10)
    assert p.returncode != 0 and "interrupted by SIGTERM" in err, err
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary.statistics.message_count > 1000


def test_an_fmi_1_0_description_is_refused(hostile, tmp_path):
    old = package(tmp_path / "old.fmu", hostile["xml"].replace('fmiVersion="2.0"', 'fmiVersion="1.0"'), hostile["so"])
    res = run(BIN, "run", "--fmu", old, "--input", hostile["drive"], "--out", tmp_path / "o.mcap")
    assert res.returncode != 0 and "fmiVersion is '1.0'" in res.stderr and "FMI 2.0" in res.stderr, res.stderr
