"""The logger as a master of FMUs nobody here wrote: the FMI project's Reference-FMUs (FMI
2.0), built from ../shared/reference-fmus with their own CMake build (cmake from the venv),
run with no drive on their DefaultExperiment, against their reference results; Feedthrough
driven from a CSV must echo its Real, Integer, Boolean and Enumeration inputs. Skipped when
the sources are not beside the repository (as on a clone elsewhere)."""
import csv
import os
import shutil
import subprocess
import sys
import zipfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REF = os.environ.get("REFERENCE_FMUS", os.path.join(ROOT, "..", "shared", "reference-fmus"))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target", "release", "dynfts"))

pytestmark = pytest.mark.skipif(not os.path.isdir(os.path.join(REF, "src")),
                                reason=f"no Reference-FMUs sources at {REF}")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """The FMI 2.0 FMUs as the project's CMake build makes them (SOURCE.md's recipe)."""
    cmake = os.path.join(os.path.dirname(sys.executable), "cmake")
    cmake = cmake if os.path.exists(cmake) else shutil.which("cmake")
    assert cmake, "cmake is in tests/python/requirements.txt"
    build = tmp_path_factory.mktemp("reference-fmus")
    for args in ([cmake, "-S", REF, "-B", str(build), "-DFMI_VERSION=2", "-DCMAKE_BUILD_TYPE=Release"],
                 [cmake, "--build", str(build), "--parallel", "2"]):
        res = subprocess.run(args, capture_output=True, text=True)
        assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-4000:]
    return build / "fmus"


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


@pytest.mark.parametrize("model", ["BouncingBall", "VanDerPol", "Dahlquist", "Stair", "Resource"])
def test_an_fmu_without_inputs_runs_its_default_experiment_and_matches_its_reference(model, fmus, tmp_path):
    fmu = fmus / f"{model}.fmu"
    out = tmp_path / "run.csv"
    res = subprocess.run([BIN, "run", "--fmu", str(fmu), "--out", str(tmp_path / "run.mcap"), "--csv", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    names, rows = table(out)
    ref_names, ref = table(os.path.join(REF, model, f"{model}_out.csv"))
    # Every reference row at its time, every reference column, to 1e-9.
    ours = {round(r[0], 9): r for r in rows}
    compared = 0
    for r in ref:
        got = ours.get(round(r[0], 9))
        assert got is not None, f"{model}: no row at t = {r[0]} (last {rows[-1][0]})"
        for name, want in zip(ref_names[1:], r[1:]):
            v = got[names.index(name)]
            assert abs(v - want) <= 1e-9 * max(1.0, abs(want)), (model, r[0], name, v, want)
            compared += 1
    assert compared >= len(ref)
    if model == "Stair":
        # Stair ends itself (fmi2Discard with fmi2Terminated): a normal end, said so.
        assert "ended the simulation at t = 9" in res.stderr, res.stderr
        assert rows[-1][0] == 9.0


def test_an_fmu_without_a_stop_time_asks_for_a_duration(fmus, tmp_path):
    fmu = fmus / "Feedthrough.fmu"
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
    if "stopTime" in xml:
        stripped = tmp_path / "NoStop.fmu"
        import re
        with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(stripped, "w") as dst:
            for item in src.infolist():
                data = src.read(item)
                if item.filename == "modelDescription.xml":
                    data = re.sub(rb'\s*<DefaultExperiment[^>]*/>', b"", data)
                dst.writestr(item, data)
        fmu = stripped
    res = subprocess.run([BIN, "run", "--fmu", str(fmu), "--out", str(tmp_path / "x.mcap")],
                         capture_output=True, text=True)
    assert res.returncode != 0 and "give --duration" in res.stderr, res.stderr
    res = subprocess.run([BIN, "run", "--fmu", str(fmu), "--out", str(tmp_path / "x.mcap"), "--duration", "1",
                          "--dt", "0.1"], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


def test_feedthrough_echoes_its_real_integer_boolean_and_enumeration_inputs(fmus, tmp_path):
    rows = [(0.0, 1.5, -2.0, 7, "true", 2), (0.1, 2.5, 3.0, -8, "false", 1),
            (0.2, -3.25, 4.5, 2147483647, "true", 2), (0.3, 0.0, 1e-300, -2147483648, "false", 1)]
    names = ["Float64_continuous", "Float64_discrete", "Int32", "Boolean", "Enumeration"]
    inp = tmp_path / "in.csv"
    with open(inp, "w") as f:
        f.write("time," + ",".join(f"{n}_input" for n in names) + "\n")
        for r in rows:
            f.write(",".join(repr(v) if isinstance(v, float) else str(v) for v in r) + "\n")
    out = tmp_path / "out.csv"
    res = subprocess.run([BIN, "run", "--fmu", str(fmus / "Feedthrough.fmu"), "--input", str(inp),
                          "--out", str(tmp_path / "ft.mcap"), "--csv", str(out)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    got_names, got = table(out)
    assert len(got) == len(rows)
    for want, row in zip(rows, got):
        for n, v in zip(names, want[1:]):
            expected = {"true": 1.0, "false": 0.0}.get(v, v)
            assert row[got_names.index(f"{n}_output")] == expected, (n, row)
