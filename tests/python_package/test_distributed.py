"""dynfts.distributed.invert_fleet on a LocalCluster of 2 workers: 200 generated records, a few
with bad rows; every good record inverted exactly as one-by-one `dynfts invert` runs, every bad
one reported in its row with the command line's message, nothing clobbered."""
import builtins
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from dynfts.distributed import invert_fleet

BIN = os.environ["DYNFTS_BIN"]
BAD = {17, 64, 151}


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    base = d / "base.csv"
    subprocess.run([BIN, "simulate", "--scenario", "hammer", "--duration", "0.25", "--csv", base], check=True,
                   capture_output=True)
    lines = base.read_text().splitlines()
    paths = []
    for i in range(200):
        rows = list(lines)
        if i in BAD:
            rows[40] = rows[40].replace(rows[40].split(",")[2], "not-a-number")
        scale = 1.0 + 0.01 * i
        head, *body = rows
        out = [head]
        for r in body:
            cells = r.split(",")
            if cells[2] != "not-a-number":
                cells[2] = repr(float(cells[2]) * scale)
                cells[1] = repr(float(cells[1]) * scale)
            out.append(",".join(cells))
        p = d / f"rec{i:03d}.csv"
        p.write_text("\n".join(out) + "\n")
        paths.append(p)
    # A result already beside record 0: it must not be overwritten.
    (d / "rec000.force.csv").write_text("keep me\n")
    return d, paths


def test_the_fleet_inverts_every_good_record_as_the_cli_does_and_reports_the_bad(fleet, tmp_path):
    d, paths = fleet
    rows = invert_fleet(str(d / "rec[0-9][0-9][0-9].csv"), local_workers=2, progress=False, estimator="seed", alpha=0.5)
    assert [r["record"] for r in rows] == sorted(map(str, paths))
    assert (d / "rec000.force.csv").read_text() == "keep me\n"
    for i, r in enumerate(rows):
        if i in BAD:
            assert r["status"] == "error" and "not-a-number" in r["error"], r
            continue
        assert r["status"] == "ok", r
        assert r["estimator"] == "seed" and r["seconds"] > 0 and r["rel_rms"] < 5, r
        if True:  # every good record against its own CLI run
            want = tmp_path / f"cli{i}.csv"
            subprocess.run([BIN, "invert", "--input", r["record"], "--output", want, "--estimator", "seed",
                            "--alpha", "0.5"], check=True, capture_output=True)
            assert open(r["output"]).read() == want.read_text(), i
    assert rows[0]["output"].endswith("rec000.force.1.csv")
    assert sum(r["status"] == "error" for r in rows) == len(BAD)


@pytest.mark.parametrize("flags", [  # two gauges: the pair grid's configurations are the tasks
    ["--beam", "unit", "--modes", "4", "--gauge-position", "0.2,0.5", "--points", "60"],
    ["--modes", "3", "--gauge-position", "0.05,0.12", "--strain-per-curvature", "0.001,-0.0015", "--points", "30",
     "--loads", "force,moment"],
])
def test_the_distributed_pair_search_equals_the_single_process_search(flags):
    import dynfts.distributed as dd
    want = subprocess.run([BIN, "design", *flags, "--json"], capture_output=True, text=True)
    assert want.returncode == 0, want.stderr
    got = subprocess.run([os.sys.executable, "-m", "dynfts.distributed", "design", *flags, "--local-workers", "2",
                          "--json"], capture_output=True, text=True)
    assert got.returncode == 0, got.stderr[-2000:]
    assert got.stdout == want.stdout
    # The function, with 7 uneven chunks.
    kwargs = {flags[i][2:].replace("-", "_"): flags[i + 1] for i in range(0, len(flags), 2)}
    assert dd.design(local_workers=2, chunks=7, progress=False, **kwargs) == json.loads(want.stdout)


def test_the_distributed_three_gauge_search_equals_the_single_process_search():
    # Coordinate ascent: its six starts are the tasks.
    import dynfts.distributed as dd
    flags = ["--modes", "4", "--gauge-position", "0.05,0.1,0.15", "--points", "25"]
    want = subprocess.run([BIN, "design", *flags, "--json"], capture_output=True, text=True)
    assert want.returncode == 0, want.stderr
    got = dd.design(local_workers=2, chunks=6, progress=False, modes=4, gauge_position=[0.05, 0.1, 0.15], points=25)
    assert got == json.loads(want.stdout)
    assert got["search"] == "coordinate ascent, 6 starts"


def test_the_python_example_designs_simulates_inverts_and_plots(tmp_path):
    import importlib.util
    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "force_torque_on_dask.py")
    spec = importlib.util.spec_from_file_location("example", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    out = tmp_path / "ft.png"
    h, est = example.main(str(out), 30)
    assert out.stat().st_size > 20_000
    assert 0 < h[0] < h[1] < 0.2 and {"force", "moment"} <= set(est)


def test_the_fleet_can_commission_each_record_before_inverting_it(tmp_path):
    # Four hammer records of 1 s with different seeds (the fit needs a few impacts).
    records = []
    for seed in range(4):
        p = tmp_path / f"tap{seed}.csv"
        subprocess.run([BIN, "simulate", "--scenario", "hammer", "--duration", "1", "--seed", str(seed + 1),
                        "--csv", p], check=True, capture_output=True)
        records.append(str(p))
    out_dir = tmp_path / "out"
    rows = invert_fleet(records, output_dir=str(out_dir), local_workers=2, progress=False, identify={},
                        estimator="seed", alpha=0.5)
    for r in rows:
        assert r["status"] == "ok", r
        assert abs(r["identified"]["beam"]["ei"] / 2.6666666666666665 - 1) < 0.01, r["identified"]
        params = r["output"][:-len(".csv")] + ".params.json"
        want = tmp_path / "cli.csv"
        subprocess.run([BIN, "invert", "--input", r["record"], "--output", want, "--params", params,
                        "--estimator", "seed", "--alpha", "0.5"], check=True, capture_output=True)
        assert open(r["output"]).read() == want.read_text()


def test_the_fleet_reads_mcap_logs_of_dynfts_run(tmp_path):
    fmu = os.path.join(os.path.dirname(BIN), "..", "fmu", "DynamicForceSensor.fmu")
    logs = []
    for seed in (1, 2):
        log, table = tmp_path / f"run{seed}.mcap", tmp_path / f"run{seed}.csv"
        subprocess.run([BIN, "run", "--fmu", fmu, "--scenario", "hammer", "--duration", "0.5", "--seed", str(seed),
                        "--out", log, "--csv", table], check=True, capture_output=True)
        logs.append((log, table))
    rows = invert_fleet([str(l) for l, _ in logs], local_workers=2, progress=False, estimator="seed", alpha=0.5)
    for (log, table), r in zip(logs, rows):
        assert r["status"] == "ok", r
        assert r["rel_rms"] is not None and r["rel_rms"] < 10, r  # the log's force_true is the truth
        want = tmp_path / "cli.csv"
        subprocess.run([BIN, "invert", "--input", table, "--output", want, "--estimator", "seed", "--alpha", "0.5"],
                       check=True, capture_output=True)
        got, ref = np.genfromtxt(r["output"], delimiter=",", names=True), np.genfromtxt(want, delimiter=",", names=True)
        assert np.allclose(got["force"], ref["force"], rtol=0, atol=1e-9 * np.max(np.abs(ref["force"])))


def test_without_dask_the_error_says_how_to_install_it(monkeypatch):
    real = builtins.__import__
    def no_dask(name, *a, **k):
        if name.startswith("dask"):
            raise ImportError(f"No module named '{name}'")
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", no_dask)
    import dynfts.distributed as dd
    with pytest.raises(ImportError, match=r"pip install 'dynfts\[dask\]'"):
        with dd._cluster(None, None, 1):
            pass


def test_the_books_python_snippet_runs_as_a_script(tmp_path):
    """docs/src/python.md's first Python block, pasted into a script as a reader would."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    text = open(os.path.join(root, "docs", "src", "python.md")).read()
    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    (tmp_path / "records").mkdir()
    subprocess.run([os.environ["DYNFTS_BIN"], "simulate", "--scenario", "hammer", "--duration", "0.2",
                    "--csv", str(tmp_path / "records" / "a.csv")], check=True, capture_output=True)
    (tmp_path / "snippet.py").write_text(code + "\n    print(best, len(rows))\n")
    res = subprocess.run([sys.executable, "snippet.py"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert res.stdout.strip().endswith(" 1"), res.stdout
