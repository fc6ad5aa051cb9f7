"""The logger as a master of FMI 3.0 FMUs nobody here wrote: the Reference-FMUs built with
-DFMI_VERSION=3 from ../shared/reference-fmus (their own CMake build; Resource fails there
under gcc's -Werror, so `-- -k` builds the rest, as SOURCE.md says), run with no drive on
their DefaultExperiment against their reference results (StateSpace's array output
element by element); Feedthrough driven by its own Feedthrough_in.csv echoes every integer
width exactly, extremes included; Clocks is refused before any MCAP. Skipped when the
sources are not beside the repository."""
import csv
import os
import shutil
import subprocess
import sys

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REF = os.environ.get("REFERENCE_FMUS", os.path.join(ROOT, "..", "shared", "reference-fmus"))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target", "release", "dynfts"))

pytestmark = pytest.mark.skipif(not os.path.isdir(os.path.join(REF, "src")),
                                reason=f"no Reference-FMUs sources at {REF}")


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    cmake = os.path.join(os.path.dirname(sys.executable), "cmake")
    cmake = cmake if os.path.exists(cmake) else shutil.which("cmake")
    assert cmake, "cmake is in tests/python/requirements.txt"
    build = tmp_path_factory.mktemp("reference-fmus-3")
    res = subprocess.run([cmake, "-S", REF, "-B", str(build), "-DFMI_VERSION=3", "-DCMAKE_BUILD_TYPE=Release"],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-4000:]
    # -k: Resource's -Werror failure must not stop the others.
    subprocess.run([cmake, "--build", str(build), "--parallel", "2", "--", "-k"], capture_output=True, text=True)
    out = build / "fmus"
    for model in ["BouncingBall", "VanDerPol", "Dahlquist", "Stair", "StateSpace", "Feedthrough", "Clocks"]:
        assert (out / f"{model}.fmu").exists(), f"{model}.fmu was not built"
    return out


def run(fmu, tmp_path, *extra):
    out = tmp_path / "run.csv"
    res = subprocess.run([BIN, "run", "--fmu", str(fmu), "--out", str(tmp_path / "run.mcap"), "--csv", str(out),
                          *extra], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return res, rows[0], rows[1:]


def reference(model):
    with open(os.path.join(REF, model, f"{model}_out.csv"), newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


@pytest.mark.parametrize("model", ["BouncingBall", "VanDerPol", "Dahlquist", "Stair", "StateSpace"])
def test_an_fmi3_fmu_without_inputs_matches_its_reference(model, fmus, tmp_path):
    res, names, rows = run(fmus / f"{model}.fmu", tmp_path)
    ours = {round(float(r[0]), 9): r for r in rows}
    ref_names, ref = reference(model)
    compared = 0
    for r in ref:
        got = ours.get(round(float(r[0]), 9))
        assert got is not None, f"{model}: no row at t = {r[0]} (last {rows[-1][0]})"
        for name, cell in zip(ref_names[1:], r[1:]):
            # An array column holds its elements space-separated: ours are name[1], name[2], ...
            values = [float(v) for v in cell.split()]
            columns = [name] if len(values) == 1 and name in names else [f"{name}[{i + 1}]" for i in range(len(values))]
            for column, want in zip(columns, values):
                v = float(got[names.index(column)])
                assert abs(v - want) <= 1e-9 * max(1.0, abs(want)), (model, r[0], column, v, want)
                compared += 1
    assert compared >= len(ref)
    if model == "StateSpace":
        assert {"y[1]", "y[2]", "y[3]"} <= set(names), names
    if model == "Stair":
        # Stair ends itself (terminateSimulation): a normal end, said so, at t = 9.
        assert "ended the simulation at t = 9" in res.stderr and "terminateSimulation" in res.stderr, res.stderr
        assert float(rows[-1][0]) == 9.0


def test_feedthrough_echoes_every_integer_width_exactly_from_its_own_input_file(fmus, tmp_path):
    inp = os.path.join(REF, "Feedthrough", "Feedthrough_in.csv")
    with open(inp, newline="") as f:
        given = list(csv.reader(f))
    _, names, rows = run(fmus / "Feedthrough.fmu", tmp_path, "--input", inp)
    assert len(rows) == len(given) - 1
    widths = [n[: -len("_input")] for n in given[0][1:]]
    assert len(widths) == 8
    for want, got in zip(given[1:], rows):
        for width, text in zip(widths, want[1:]):
            # As integers, not doubles: 2^63 - 1 and 2^64 - 1 are no doubles.
            assert int(got[names.index(f"{width}_output")]) == int(text), (width, got)


def test_feedthrough_echoes_the_float64_and_logs_string_and_binary(fmus, tmp_path):
    values = [0.0, -0.0, 1e-300, 3.141592653589793, -2.5e300, 5e-324]
    inp = tmp_path / "in.csv"
    with open(inp, "w") as f:
        f.write("time,Float64_continuous_input,Int64_input\n")
        for i, v in enumerate(values):
            f.write(f"{i * 0.5!r},{v!r},{-(2 ** 53) + i}\n")
    _, names, rows = run(fmus / "Feedthrough.fmu", tmp_path, "--input", str(inp))
    assert [float(r[names.index("Float64_continuous_output")]) for r in rows] == values
    assert [int(r[names.index("Int64_output")]) for r in rows] == [-(2 ** 53) + i for i in range(len(values))]
    with open(tmp_path / "run.mcap", "rb") as f:
        texts = [m.msg for _, c, _, m in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()
                 if c.topic == "/fmu/log"]
    assert "String_output = Set me!" in texts and "Binary_output = 3 bytes: 666f6f" in texts, texts


def test_clocks_is_refused_naming_its_clocks_and_leaves_no_mcap(fmus, tmp_path):
    out = tmp_path / "clocks.mcap"
    res = subprocess.run([BIN, "run", "--fmu", str(fmus / "Clocks.fmu"), "--out", str(out)],
                         capture_output=True, text=True)
    assert res.returncode != 0
    assert "clocks" in res.stderr and "inClock1" in res.stderr and "ScheduledExecution" in res.stderr, res.stderr
    assert not out.exists() and not list(tmp_path.iterdir())
