"""The Foxglove layout (examples/foxglove-layout.json) in a real Foxglove Studio: the
open-source studio-base 1.48.0 bundle in headless Chromium opens a short demo log over HTTP
(range requests), selects the layout, and tests/foxglove/check.js asserts from the page that
every panel is there with its title, every series is in its legend and draws on its own, and
the log panel lists the FMU's messages. The test command installs Chromium and the npm
packages; without Chromium this test is skipped, saying so."""

import json
import re
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target/release/dynfts"))
FMU = os.path.join(ROOT, "target/fmu/DynamicForceSensor.fmu")
CHECK = os.path.join(ROOT, "tests/foxglove")
CHROMIUM = os.environ.get("CHROMIUM", shutil.which("chromium") or "/usr/bin/chromium")


# The demo log of each layout: the single gauge beside a Kalman twin, two gauges for force
# and moment with the Kalman filter, and the SensorOnBeam system.
SYSTEM = os.path.join(ROOT, "target/fmu/SensorOnBeam.ssp")
DEMOS = {
    "foxglove-layout-system.json": (
        ["--system", SYSTEM],
        {"Plot!force", "Plot!strain", "Plot!tip", "RosOut!log"}),
    "foxglove-layout.json": (
        ["--fmu", FMU, "--set", "estimator=0", "--compare-set", "estimator=1", "--compare-set", "gauge.noiseStd=6.5e-7",
         "--compare-set", "kalman.forceRateStd=1400"],
        {"Plot!force", "Plot!error", "Plot!strain", "Plot!modal", "RosOut!log"}),
    "foxglove-layout-force-torque.json": (
        ["--fmu", FMU, "--adc-bits", "16", "--set", "gauges=2", "--set", "loads=2", "--set", "gauge2.position=0.03",
         "--set", "estimator=1", "--set", "gauge.noiseStd=1.4e-7", "--set", "kalman.forceRateStd=1300"],
        {"Plot!force", "Plot!moment", "Plot!error", "Plot!strain", "RosOut!log"}),
}


def _check(source, layout, shot):
    """Runs check.js on `source` (a log or ws://) with `layout`. It gives up by itself after
    480 s, saying in which phase; the timeout here is a last resort that still shows its
    stderr, the phases it went through."""
    try:
        return subprocess.run(["node", os.path.join(CHECK, "check.js"), source,
                               os.path.join(ROOT, "examples", layout), shot],
                              capture_output=True, text=True, env={**os.environ, "CHROMIUM": CHROMIUM},
                              timeout=600)
    except subprocess.TimeoutExpired as e:
        err = e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        pytest.fail(f"check.js did not end in 600 s; its stderr:\n{err[-3000:]}")


@pytest.mark.parametrize("layout", sorted(DEMOS))
def test_the_layout_shows_every_panel_and_series_in_foxglove(tmp_path, layout):
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"Chromium is not installed ({CHROMIUM}): apt-get install chromium to run the Foxglove check")
    if not os.path.isdir(os.path.join(CHECK, "node_modules", "@foxglove", "studio-base")):
        pytest.skip("tests/foxglove has no node_modules: run npm ci there (the test command does)")
    flags, panels = DEMOS[layout]
    log = tmp_path / "demo.mcap"
    subprocess.run([BIN, "run", "--scenario", "hammer", "--duration", "3", "--debug-logging",
                    *flags, "--out", str(log)], check=True, capture_output=True)
    shot = os.path.join(ROOT, "target", "foxglove", layout.replace(".json", ".png"))
    os.makedirs(os.path.dirname(shot), exist_ok=True)
    res = _check(str(log), layout, shot)
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-2000:]
    report = json.loads(res.stdout)
    assert set(report["panels"]) == panels
    assert all(s["pixels"] >= 200 for p in report["panels"].values() for s in p.get("series", {}).values())
    assert report["panels"]["RosOut!log"]["rows"] >= 1
    assert os.path.getsize(shot) > 50_000


def test_foxglove_plots_a_live_run_with_the_layout(tmp_path):
    """Studio connected to `dynfts run --live` at real time (through tests/foxglove/proxy.js,
    which renames the subprotocol for Studio 1.48) plots the force, its estimate and the
    rest of the layout while the run goes on; Ctrl-C then finishes the run's file."""
    import signal
    import socket

    if not os.path.exists(CHROMIUM):
        pytest.skip(f"Chromium is not installed ({CHROMIUM}): apt-get install chromium to run the Foxglove check")
    if not os.path.isdir(os.path.join(CHECK, "node_modules", "@foxglove", "studio-base")):
        pytest.skip("tests/foxglove/node_modules is missing: run npm ci there (the test command does)")
    layout = "foxglove-layout.json"
    flags, panels = DEMOS[layout]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = tmp_path / "live.mcap"
    # The hammer's 2.3 s of impacts in slow motion (--realtime 0.02: 115 s), so that Studio,
    # slow to load on a busy machine, sees impacts come in; ended by Ctrl-C once it has looked.
    run = subprocess.Popen([BIN, "run", "--scenario", "hammer", "--duration", "10", "--realtime", "0.02",
                            "--live", f"127.0.0.1:{port}", *flags, "--out", str(log)],
                           stderr=subprocess.PIPE, text=True)
    try:
        shot = os.path.join(ROOT, "target", "foxglove", "foxglove-layout-live.png")
        os.makedirs(os.path.dirname(shot), exist_ok=True)
        res = _check(f"ws://127.0.0.1:{port}", layout, shot)
    finally:
        run.send_signal(signal.SIGINT)
        _, err = run.communicate(timeout=60)
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-2000:]
    report = json.loads(res.stdout)
    assert set(report["panels"]) == panels
    force = report["panels"]["Plot!force"]["series"]
    assert len(force) >= 2 and all(s["pixels"] >= 200 for s in force.values()), force
    assert all(s["pixels"] >= 200 for p in report["panels"].values() for s in p.get("series", {}).values())
    assert "interrupted by SIGINT" in err and "the file is finished" in err, err
    m = re.search(r"(\d+) messages sent to subscribed clients", err)
    assert m and int(m.group(1)) > 1000, err
