"""The `dynfts` Python package, installed from its manylinux2014 wheel in a fresh venv, against
the `dynfts` command line on the same inputs: each function equals its subcommand (JSON keys
and values, CSV columns as arrays, to the last bit), refusals raise ValueError with the
command line's message, random keyword arguments never crash the interpreter, and the
streaming class equals the batch estimate and continues bit for bit after save/restore."""
import csv
import json
import os
import random
import re
import subprocess
import sys

import numpy as np
import pytest

import dynfts

BIN = os.environ["DYNFTS_BIN"]


def cli(*args):
    res = subprocess.run([BIN, *map(str, args)], capture_output=True, text=True)
    return res


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(rows[0])}


@pytest.fixture(scope="module")
def hammer(tmp_path_factory):
    d = tmp_path_factory.mktemp("hammer")
    table = d / "hammer.csv"
    res = cli("simulate", "--scenario", "hammer", "--duration", "0.5", "--csv", table, "--json")
    assert res.returncode == 0, res.stderr
    return read_csv(table), json.loads(res.stdout), table


def test_the_package_is_the_installed_wheel_not_the_source_tree():
    assert "site-packages" in dynfts.__file__, dynfts.__file__


def test_invert_equals_the_cli_bit_for_bit(hammer, tmp_path):
    rec, _, table = hammer
    for flags in ([], ["--estimator", "seed", "--alpha", "0.5"], ["--modes", "2", "--estimator", "seed"]):
        out = tmp_path / "force.csv"
        res = cli("invert", "--input", table, "--output", out, *flags)
        assert res.returncode == 0, res.stderr
        want = read_csv(out)
        kwargs = {flags[i][2:].replace("-", "_"): flags[i + 1] for i in range(0, len(flags), 2)}
        got = dynfts.invert(strain=rec["strain"], time=rec["time"], **kwargs)
        assert set(got) == set(want)
        for k in want:
            assert got[k].dtype == np.float64 and got[k].ndim == 1
            assert np.array_equal(got[k], want[k]), (flags, k)


def test_the_issue_example_runs():
    y = 1e-4 * np.sin(np.arange(400) * 0.05)
    out = dynfts.invert(strain=y, dt=5e-4, beam="steel", gauge_position=[0.1], modes=3, estimator="seed",
                        alpha=0.5)
    assert {"force", "force_quasi_static"} <= set(out) and len(out["force"]) == 400


def test_design_evaluate_equals_the_cli_json():
    got = dynfts.design(beam="unit", modes=3, gauge_position=[0.2, 0.5], loads=["force"], evaluate=True)
    res = cli("design", "--beam", "unit", "--modes", "3", "--gauge-position", "0.2,0.5", "--loads", "force",
              "--evaluate", "--json")
    assert got == json.loads(res.stdout)
    got = dynfts.design(modes=3, points=50)
    assert got == json.loads(cli("design", "--modes", "3", "--points", "50", "--json").stdout)


def test_simulate_equals_the_cli(hammer):
    rec, summary, _ = hammer
    got = dynfts.simulate(scenario="hammer", duration=0.5)
    columns = got.pop("csv")
    assert got == summary
    for k in rec:
        assert np.array_equal(columns[k], rec[k]), k


def test_identify_equals_the_cli(hammer):
    rec, _, table = hammer
    got = dynfts.identify(force=rec["force"], strain=rec["strain"], time=rec["time"])
    want = json.loads(cli("identify", "--input", table, "--json").stdout)
    # The record's source: the arrays, or the CLI's file.
    assert got.pop("input") == "arrays" and want.pop("input") == str(table)
    assert got == want


def hammer_table(tmp_path):
    """A 1 s, 16-bit hammer record of the steel preset, as arrays and as a CSV."""
    sim = dynfts.simulate(scenario="hammer", duration=1.0, adc_bits=16)["csv"]
    table = tmp_path / "hammer.csv"
    with open(table, "w") as f:
        f.write("time,force,strain\n")
        for row in zip(sim["time"], sim["force"], sim["strain"]):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    return sim, table


def test_identify_of_the_grey_box_ends_equals_the_cli(tmp_path):
    # One gauge with its ends asked for (each where the record needs it), the tip body
    # given as none: the keywords are the flags, and the report the same.
    sim, table = hammer_table(tmp_path)
    got = dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"], boundary="auto",
                          tip_mass=0.0, tip_inertia=0.0)
    want = json.loads(cli("identify", "--input", table, "--boundary", "auto", "--tip-mass", "0", "--tip-inertia", "0",
                          "--json").stdout)
    assert got.pop("input") == "arrays" and want.pop("input") == str(table)
    assert got == want
    assert "boundary_fitted" in got["fit"] and "inseparable" in got["fit"]
    with pytest.raises(ValueError, match="clamp_rotation_stiffness"):
        dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"], clamp_rotation_stiffness=-1.0)


def test_identify_with_a_moment_calibration_equals_the_cli(tmp_path):
    # The modal model of one gauge, its moment commissioned by a static calibration given
    # as arrays (moment, strain) and as the CLI's file: the same report and moment.
    sim, table = hammer_table(tmp_path)
    modal = json.loads(cli("identify", "--input", table, "--model", "modal", "--json").stdout)["modal"]
    # A cantilever's static strain per N m is its strain per N over the lever arm L - h
    # (0.1 m on the steel preset), here with a zero offset and alternating noise.
    per_newton_metre = (sum(modal["static_gain"]) + modal["static_residual"]) / 0.1
    moment = np.array([0.0, 0.1, 0.2, 0.3, -0.1])
    strain = 2e-6 + per_newton_metre * moment + 1e-8 * np.array([1, -1, 1, -1, 1])
    cal = tmp_path / "cal.csv"
    with open(cal, "w") as f:
        f.write("moment [N m],strain\n")
        for m, s in zip(moment, strain):
            f.write(f"{float(m)!r},{float(s)!r}\n")
    got = dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"], model="modal",
                          moment_calibration=(moment, strain))
    res = cli("identify", "--input", table, "--model", "modal", "--moment-calibration", cal, "--json")
    assert res.returncode == 0, res.stderr
    want = json.loads(res.stdout)
    assert got.pop("input") == "arrays" and want.pop("input") == str(table)
    assert got["moment_commissioning"].pop("calibration") == "arrays"
    assert want["moment_commissioning"].pop("calibration") == str(cal)
    assert got == want
    # The least-squares line, by numpy.
    assert abs(got["modal"]["moment"]["static_gain"][0] / np.polyfit(moment, strain, 1)[0] - 1) < 1e-9
    with pytest.raises(ValueError, match=r"moment_calibration: arrays: moment\[1\] = NaN N m is not finite"):
        dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"], model="modal",
                        moment_calibration=(np.array([0.0, np.nan, 0.2]), strain[:3]))
    with pytest.raises(ValueError, match="moment_calibration: expected"):
        dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"], model="modal",
                        moment_calibration="cal.csv")


def test_compare_equals_the_cli():
    got = dynfts.compare(scenario="f1", no_sweep=True, duration=0.3)
    want = json.loads(cli("compare", "--scenario", "f1", "--no-sweep", "--duration", "0.3", "--json").stdout)
    assert got == want


@pytest.mark.parametrize("kwargs, argv", [
    ({"modes": 0}, ["--modes", "0"]),
    ({"gauge_position": [0.3]}, ["--gauge-position", "0.3"]),
    ({"beam": "granite"}, ["--beam", "granite"]),
    ({"tolerance": -1}, ["--tolerance", "-1"]),
    ({"points": 1}, ["--points", "1"]),
    ({"alpha": 0.5}, ["--alpha", "0.5"]),
])
def test_bad_arguments_raise_value_error_naming_the_keyword(kwargs, argv):
    # design calls the library: the command line's refusal, with its flags spelt as keywords
    # (the beam's name is checked by each front end's own parser, in its own words).
    res = cli("design", *argv, "--json")
    assert res.returncode != 0
    message = res.stderr.strip().removeprefix("error: ").strip()
    with pytest.raises(ValueError) as e:
        dynfts.design(**kwargs)
    (key,) = kwargs
    assert key in str(e.value) and "--" not in str(e.value), str(e.value)
    if key != "beam":
        first = re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), message.splitlines()[0])
        assert first in str(e.value), (str(e.value), message)


def test_random_keyword_arguments_never_crash():
    rng = random.Random(7)
    names = ["modes", "tolerance", "points", "gauge_position", "beam", "length", "ei", "alpha", "h", "loads",
             "strain_per_curvature", "min_spacing", "evaluate", "junk"]
    values = [0, 1, 3, -1, 1e300, float("nan"), "x", "", [0.1, 0.2], [], True, "force,moment", 0.5, 2]
    outcomes = {"ok": 0, "refused": 0}
    for _ in range(150):
        kwargs = {rng.choice(names): rng.choice(values) for _ in range(rng.randint(1, 3))}
        try:
            dynfts.design(**kwargs)
            outcomes["ok"] += 1
        except ValueError:
            outcomes["refused"] += 1
    assert outcomes["refused"] > 0 and outcomes["ok"] > 0, outcomes


def test_the_stream_equals_the_batch_and_continues_bit_for_bit_after_restore(hammer):
    rec, _, _ = hammer
    y, dt = rec["strain"], rec["time"][1] - rec["time"][0]
    batch = dynfts.invert(strain=y, dt=dt, estimator="seed", alpha=0.5)["force"]
    s = dynfts.Stream(beam="steel", modes=3, estimator="seed", alpha=0.5)
    got = np.array([s.step(v, dt) for v in y[:300]])
    assert np.max(np.abs(got - batch[:300])) <= 1e-9 * np.max(np.abs(batch)), np.max(np.abs(got - batch[:300]))
    saved = s.save()
    rest = [s.step(v, dt) for v in y[300:]]
    again = dynfts.Stream(beam="steel", modes=3, estimator="seed", alpha=0.5)
    again.restore(saved)
    assert [again.step(v, dt) for v in y[300:]] == rest
    with pytest.raises(ValueError):
        again.restore(saved[:-8])
    k = dynfts.Stream(estimator="kalman", noise_std=1e-7)
    assert np.isfinite([k.step(v, dt) for v in y[:50]]).all()
    with pytest.raises(ValueError, match="noise_std"):
        dynfts.Stream(estimator="kalman")


def test_help_documents_every_keyword_with_its_unit():
    doc = dynfts.invert.__doc__
    for long, help_text, *_ in dynfts.flags("invert"):
        if long in {"input", "output"}:
            continue
        assert f"    {long.replace('-', '_')} [" in doc, long
    for unit in ("[m]", "[N m^2]", "[kg/m]", "[s]", "[N/s]"):
        assert unit in doc, unit
    text = subprocess.run([sys.executable, "-c", "import dynfts; help(dynfts.invert)"], capture_output=True,
                          text=True, env={**os.environ, "PAGER": "cat"}).stdout
    assert "gauge_position" in text and "[m]" in text


def test_the_cli_reports_go_to_logging_and_its_warnings_to_warnings(hammer, capfd, caplog):
    rec, _, _ = hammer
    import logging
    with caplog.at_level(logging.INFO, logger="dynfts"):
        dynfts.invert(strain=rec["strain"], time=rec["time"], estimator="seed")
    assert capfd.readouterr().err == ""
    assert any("inverted" in r.getMessage() for r in caplog.records)
    # A time column in milliseconds (0.5 per sample) reads as 2 Hz sampling: the CLI warns.
    with pytest.warns(UserWarning, match="milliseconds"):
        try:
            dynfts.invert(strain=rec["strain"][:200], dt=0.5, estimator="seed")
        except ValueError:
            pass


def test_the_multi_stream_equals_the_batch_for_two_gauges_and_both_loads(tmp_path):
    h = [0.1, 0.15]
    sim = dynfts.simulate(scenario="hammer", gauge_position=h, loads=["force", "moment"], duration=0.5,
                          adc_bits=16)["csv"]
    y = np.vstack([sim["strain_1"], sim["strain_2"]])
    dt = sim["time"][1] - sim["time"][0]
    for estimator, extra in (("seed", {"alpha": 2.0}),):
        batch = dynfts.invert(strain=y, time=sim["time"], gauge_position=h, loads=["force", "moment"],
                              estimator=estimator, **extra)
        s = dynfts.MultiStream(gauge_position=h, loads=["force", "moment"], estimator=estimator, **extra)
        got = np.array([s.step(list(col), dt) for col in y.T[:400]])
        for k, name in enumerate(("force", "moment")):
            ref = batch[name][:400]
            assert np.max(np.abs(got[:, k] - ref)) <= 1e-9 * np.max(np.abs(ref)), (estimator, name)
        saved = s.save()
        rest = [s.step(list(col), dt) for col in y.T[400:]]
        again = dynfts.MultiStream(gauge_position=h, loads=["force", "moment"], estimator=estimator, **extra)
        again.restore(saved)
        assert [again.step(list(col), dt) for col in y.T[400:]] == rest
    with pytest.raises(ValueError, match="strains for 2 gauges"):
        again.step([0.0], dt)
    k = dynfts.MultiStream(gauge_position=h, loads=["force", "moment"], estimator="kalman", noise_std=[1e-7],
                           rate_std=[1500, 10])
    assert np.isfinite([k.step(list(col), dt) for col in y.T[:50]]).all()


def test_the_stream_takes_the_automatic_alpha_for_any_gauges_and_loads():
    # alpha="auto" chooses among 0.5 sqrt(2)^k every 512 samples from the last 4096; the
    # first choice comes after 1024, so the record is 1.5 s at 2 kHz.
    h = [0.1, 0.15]
    sim = dynfts.simulate(scenario="hammer", gauge_position=h, loads=["force", "moment"], duration=1.5,
                          adc_bits=12)["csv"]
    y = np.vstack([sim["strain_1"], sim["strain_2"]])
    dt = sim["time"][1] - sim["time"][0]
    s = dynfts.Stream(gauge_position=h, loads=["force", "moment"], alpha="auto")
    got = np.array([s.step(list(col), dt) for col in y.T[:2000]])
    assert got.shape == (2000, 2) and np.isfinite(got).all()
    saved = s.save()
    rest = [s.step(list(col), dt) for col in y.T[2000:]]
    again = dynfts.Stream(gauge_position=h, loads=["force", "moment"], alpha="auto")
    assert again.alpha_active == 0.5 and again.delay == 0 and again.load_std is None
    again.restore(saved)
    assert [again.step(list(col), dt) for col in y.T[2000:]] == rest
    assert again.alpha_active == s.alpha_active and s.alpha_active != 0.5
    # The Kalman filter reports its delay and, once built, each load's std.
    k = dynfts.Stream(gauge_position=h, loads=["force", "moment"], estimator="kalman", noise_std=1e-7, lag=3)
    k.step(list(y.T[0]), dt)
    k.step(list(y.T[1]), dt)
    assert k.delay == 3 and k.alpha_active == 0.0
    assert len(k.load_std) == 2 and all(v > 0 for v in k.load_std)
    # One gauge: a number in, a number out; a word other than "auto" is refused by name.
    one = dynfts.Stream(alpha="auto", noise_std=1e-8)
    assert np.isfinite([one.step(v, dt) for v in sim["strain_1"][:1500]]).all()
    with pytest.raises(ValueError, match="alpha"):
        dynfts.Stream(alpha="best")
    with pytest.raises(ValueError, match="one for all"):
        dynfts.Stream(gauge_position=h, alpha="auto", noise_std=[1e-8, 2e-8])


def test_a_non_finite_first_sample_is_refused_and_the_stream_still_starts():
    s = dynfts.Stream(beam="steel", modes=3, estimator="seed", alpha=0.5)
    with pytest.raises(ValueError, match="first sample"):
        s.step(float("nan"), 0.0005)
    assert np.isfinite(s.step(1e-6, 0.0005)) and np.isfinite(s.step(1e-6, 0.0005))
    m = dynfts.MultiStream(gauge_position=[0.1, 0.15], loads=["force", "moment"], estimator="seed")
    with pytest.raises(ValueError, match=r"strains\[1\]"):
        m.step([0.0, float("inf")], 0.0005)
    assert np.isfinite(m.step([0.0, 0.0], 0.0005)).all()


def test_a_logged_run_leaves_the_interpreters_ctrl_c_working(tmp_path):
    import signal
    fmu = os.path.join(os.path.dirname(os.path.dirname(BIN)), "fmu", "DynamicForceSensor.fmu")
    if not os.path.exists(fmu):
        pytest.skip("the FMU is not packaged")
    before = signal.getsignal(signal.SIGINT)
    dynfts.run_cli(["run", "--fmu", fmu, "--scenario", "f1", "--duration", "0.2", "--out", str(tmp_path / "r.mcap")])
    assert (tmp_path / "r.mcap").exists()
    assert signal.getsignal(signal.SIGINT) is before
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        time_out = 100
        while time_out:
            time_out -= 1
            __import__("time").sleep(0.01)


def test_invert_of_two_gauges_equals_the_cli_bit_for_bit(tmp_path):
    h, c = "0.03,0.15", "1e-3,-0.8e-3"
    table, out = tmp_path / "sim.csv", tmp_path / "inv.csv"
    assert cli("simulate", "--scenario", "hammer", "--duration", "0.3", "--gauge-position", h,
               "--strain-per-curvature", c, "--loads", "force,moment", "--csv", table).returncode == 0
    res = cli("invert", "--input", table, "--output", out, "--gauge-position", h, "--strain-per-curvature", c,
              "--loads", "force,moment")
    assert res.returncode == 0, res.stderr
    rec, want = read_csv(table), read_csv(out)
    got = dynfts.invert(strain=np.vstack([rec["strain_1"], rec["strain_2"]]), time=rec["time"],
                        gauge_position=[0.03, 0.15], strain_per_curvature=[1e-3, -0.8e-3],
                        loads=["force", "moment"])
    assert set(got) == set(want) == {"time", "force", "moment", "force_quasi_static", "moment_quasi_static",
                                     "force_std", "moment_std"}
    for k in want:
        assert np.array_equal(got[k], want[k]), k


def test_allow_unstable_takes_two_gauges_as_the_cli_does(tmp_path):
    # The steel strip's gauges at 0.05 and 0.12 m with N = 4, force and moment, are not
    # minimum phase. Refused, naming the keyword; inverted with it, as the CLI does (a
    # 0.1 s record, whose estimate grows but stays finite).
    h = "0.05,0.12"
    table, out = tmp_path / "sim.csv", tmp_path / "inv.csv"
    assert cli("simulate", "--scenario", "hammer", "--duration", "0.1", "--gauge-position", h,
               "--loads", "force,moment", "--estimator", "kalman", "--csv", table).returncode == 0
    rec = read_csv(table)
    args = dict(strain=np.vstack([rec["strain_1"], rec["strain_2"]]), time=rec["time"],
                gauge_position=[0.05, 0.12], loads=["force", "moment"], modes=4, estimator="seed")
    with pytest.raises(ValueError, match=r"not minimum phase.*allow_unstable"):
        dynfts.invert(**args)
    res = cli("invert", "--input", table, "--output", out, "--gauge-position", h, "--loads",
              "force,moment", "--modes", "4", "--estimator", "seed", "--allow-unstable")
    assert res.returncode == 0, res.stderr
    got, want = dynfts.invert(**args, allow_unstable=True), read_csv(out)
    for k in want:
        assert np.array_equal(got[k], want[k]), k


def test_invert_errors_name_the_argument_and_the_index_not_files_or_flags():
    y = 1e-5 * np.sin(np.arange(300) * 0.05)
    bad = y.copy()
    bad[10] = np.nan
    t = np.arange(300) * 5e-4
    t[5] = t[4]
    cases = [
        (dict(strain=bad, dt=5e-4), r"strain\[10\] = NaN is not finite"),
        (dict(strain=np.vstack([y, bad]), dt=5e-4, gauge_position=[0.05, 0.1]), r"strain\[1, 10\]"),
        (dict(strain=y, time=t), r"time\[5\] = .* does not increase"),
        (dict(strain=y, time=t[:100]), "time has 100 samples and strain 300"),
        (dict(strain=y), "give dt"),
        (dict(strain=y, dt=-1.0), "dt = -1 s is out of range"),
        (dict(strain=y, dt=5e-4, alhpa=2), "unexpected keyword alhpa; did you mean alpha"),
        (dict(strain=y, dt=5e-4, modes="x"), r"modes = 'x' \(str\): expected an integer"),
        (dict(strain=y, dt=5e-4, gauge_position=0.3), "gauge_position = 0.3 is out of range"),
        (dict(strain=y, dt=5e-4, estimator="kalman", alpha=1.0), "estimator='kalman' was asked for"),
        (dict(strain=y, dt=5e-4, loads="torque"), "loads"),
        (dict(strain=np.vstack([y, y]), dt=5e-4), "2 strain column"),
    ]
    for kwargs, pattern in cases:
        with pytest.raises(ValueError, match=pattern) as e:
            dynfts.invert(**kwargs)
        text = str(e.value)
        assert "--" not in text and ".csv" not in text and "line " not in text, text


def test_an_unknown_keyword_names_the_nearest_one_not_a_usage_line():
    for fn in (dynfts.design, dynfts.simulate, dynfts.compare):
        with pytest.raises(ValueError, match="unexpected keyword gauge_postion; did you mean gauge_position") as e:
            fn(gauge_postion=0.1)
        assert "Usage" not in str(e.value) and "--" not in str(e.value)
    with pytest.raises(ValueError, match="unexpected keyword zzz; it takes"):
        dynfts.design(zzz=1)


def test_subcommands_in_threads_keep_their_reports_apart_and_touch_no_descriptor(capfd):
    import threading
    want = dynfts.design(modes=3, points=50)
    got, errors = [], []

    def work():
        try:
            got.append(dynfts.design(modes=3, points=50))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    print("main thread output")
    for t in threads:
        t.join()
    assert not errors and got == [want] * 4
    captured = capfd.readouterr()
    assert captured.out == "main thread output\n" and captured.err == ""


def test_records_travel_in_memory_not_through_temporary_files(tmp_path, monkeypatch):
    import tempfile
    empty = tmp_path / "tmp"
    empty.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(empty))
    monkeypatch.setenv("TMPDIR", str(empty))
    monkeypatch.chdir(tmp_path)
    sim = dynfts.simulate(scenario="hammer", duration=0.3)["csv"]
    fit = dynfts.identify(force=sim["force"], strain=sim["strain"], time=sim["time"])
    assert fit["model"] == "beam"
    assert os.listdir(empty) == [] and sorted(os.listdir(tmp_path)) == ["tmp"]


def _write_record(path, time, strain):
    with open(path, "w") as f:
        f.write("time,strain\n")
        for t, y in zip(time, strain):
            f.write(f"{float(t)!r},{float(y)!r}\n")


def test_tare_and_fill_gaps_equal_the_cli_and_the_offset_is_warned_of(hammer, tmp_path):
    rec, _, _ = hammer
    t = rec["time"]
    y = rec["strain"] + 2e-6
    y_gap = y.copy()
    y_gap[50] = np.nan
    for strain, flags, kwargs in (
        (y, ["--tare", "0.01"], dict(tare=0.01)),
        (y_gap, ["--fill-gaps", "1", "--tare", "0.01"], dict(fill_gaps=1, tare=0.01)),
    ):
        table = tmp_path / "offset.csv"
        _write_record(table, t, strain)
        out = tmp_path / "force.csv"
        res = cli("invert", "--input", table, "--output", out, "--alpha", "0.5", *flags)
        assert res.returncode == 0, res.stderr
        want = read_csv(out)
        got = dynfts.invert(strain=strain, time=t, alpha=0.5, **kwargs)
        for k in want:
            assert np.array_equal(got[k], want[k]), (flags, k)
    with pytest.warns(UserWarning, match=r"starts at rest at strain 1\.9.*tare=0\.008"):
        dynfts.invert(strain=y, time=t, alpha=0.5)
    with pytest.raises(ValueError, match=r"strain has 2 missing samples in a row .* fill_gaps 2"):
        y_gap[51] = np.nan
        dynfts.invert(strain=y_gap, time=t, alpha=0.5, fill_gaps=1)


@pytest.mark.parametrize("kwargs, key", [
    ({"scenario": "hammer", "dt": -1}, "dt"),
    ({"scenario": "hammer", "plant_modes": 0}, "plant_modes"),
    ({"scenario": "hammer", "duration": 1e9}, "duration / dt"),
    ({"scenario": "hammer", "gauge_position": [0.03, 0.12], "noise": -1e-9}, "noise"),
    ({"scenario": "thunder"}, "scenario"),
    ({}, "scenario"),
])
def test_simulate_refusals_name_the_keyword_not_a_flag(kwargs, key):
    # simulate calls the library directly: its messages speak of keywords.
    with pytest.raises(ValueError) as e:
        dynfts.simulate(**kwargs)
    assert key in str(e.value) and "--" not in str(e.value), str(e.value)


def test_simulate_of_two_gauges_equals_the_cli(tmp_path):
    table = tmp_path / "two.csv"
    args = ["--scenario", "hammer", "--duration", "0.3", "--gauge-position", "0.03,0.12", "--loads", "force,moment"]
    want = json.loads(cli("simulate", *args, "--json", "--csv", str(table)).stdout)
    got = dynfts.simulate(scenario="hammer", duration=0.3, gauge_position=[0.03, 0.12], loads=["force", "moment"])
    columns = got.pop("csv")
    assert got == want
    with open(table) as f:
        rows = list(csv.reader(f))
    assert list(columns) == rows[0]
    for i, name in enumerate(rows[0]):
        assert np.array_equal(columns[name], np.array([float(r[i]) for r in rows[1:]])), name


def test_compare_of_two_gauges_equals_the_cli_and_names_keywords():
    got = dynfts.compare(scenario="hammer", duration=0.3, gauge_position=[0.03, 0.12], loads=["force", "moment"],
                         no_sweep=True)
    want = json.loads(cli("compare", "--scenario", "hammer", "--duration", "0.3", "--gauge-position", "0.03,0.12",
                          "--loads", "force,moment", "--no-sweep", "--json").stdout)
    assert json.dumps(got, sort_keys=True) == json.dumps(want, sort_keys=True)
    with pytest.raises(ValueError) as e:
        dynfts.compare(scenario="hammer", gauge_position=[0.03, 0.12], noise=-1e-9, no_sweep=True)
    assert "noise" in str(e.value) and "--" not in str(e.value), str(e.value)


def test_identify_of_two_gauges_writes_params_that_invert_deploys(tmp_path):
    h = [0.05, 0.12]
    sim = dynfts.simulate(scenario="hammer", duration=1.0, gauge_position=h, strain_per_curvature=[1e-3, -0.8e-3],
                          adc_bits=16)["csv"]
    y = np.vstack([sim["strain_1"], sim["strain_2"]])
    params = tmp_path / "two.json"
    fit = dynfts.identify(force=sim["force"], strain=y, time=sim["time"], gauge_position=h, model="modal",
                          write_params=str(params))
    table = tmp_path / "two.csv"
    with open(table, "w") as f:
        f.write("time,force,strain_1,strain_2\n")
        for row in zip(sim["time"], sim["force"], y[0], y[1]):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    want = json.loads(cli("identify", "--input", str(table), "--gauge-position", "0.05,0.12", "--model", "modal",
                          "--json").stdout)
    assert fit.pop("input") == "arrays" and want.pop("input") == str(table)
    assert fit == want
    # The file deploys: invert with it reads the record's force back.
    out = dynfts.invert(strain=y, time=sim["time"], params=str(params), estimator="kalman")
    assert np.all(np.isfinite(out["force"]))
    with pytest.raises(ValueError) as e:
        dynfts.identify(force=sim["force"][:-1], strain=y, time=sim["time"], gauge_position=h)
    assert "force has" in str(e.value)
    bad = sim["force"].copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match=r"force\[7\] = NaN is not finite"):
        dynfts.identify(force=bad, strain=y, time=sim["time"], gauge_position=h)
    with pytest.raises(ValueError) as e:
        dynfts.identify(force=sim["force"], strain=y, time=sim["time"], gauge_position=h, model="modal", start_ei=1)
    assert "start_ei" in str(e.value) and "--" not in str(e.value), str(e.value)


def test_one_stream_class_serves_one_gauge_and_several():
    # The same class: one gauge with the force takes and gives numbers, several give lists,
    # and MultiStream (the earlier signature) is that class with lists always.
    h = [0.1, 0.15]
    sim = dynfts.simulate(scenario="hammer", gauge_position=h, loads=["force", "moment"], duration=0.2,
                          adc_bits=16)["csv"]
    y = np.vstack([sim["strain_1"], sim["strain_2"]])
    dt = sim["time"][1] - sim["time"][0]
    s = dynfts.Stream(gauge_position=h, loads="force,moment", alpha=2.0)
    m = dynfts.MultiStream(h, loads=["force", "moment"], alpha=2.0)
    assert isinstance(m, dynfts.Stream)
    for col in y.T[:100]:
        assert s.step(list(col), dt) == m.step(list(col), dt)
    one = dynfts.Stream()
    assert isinstance(one.step(1e-6, dt), float)
    assert isinstance(dynfts.MultiStream([0.1]).step([1e-6], dt), list)
    with pytest.raises(ValueError, match="strain_per_curvature has 3 values"):
        dynfts.Stream(gauge_position=h, strain_per_curvature=[1e-3, 1e-3, 1e-3])
    k = dynfts.Stream(gauge_position=h, loads=["force", "moment"], estimator="kalman", noise_std=1e-7)
    assert np.isfinite([k.step(list(col), dt) for col in y.T[:50]]).all()
