"""The logger as a master of FMUs nobody here wrote: the FMI project's Reference-FMUs (FMI
2.0), built from ../shared/reference-fmus with the C compiler (their CMake build's sources
and flags), run with no drive on their DefaultExperiment, against their reference results.
Skipped when the sources are not beside the repository (as on a clone elsewhere)."""
import csv
import os
import subprocess
import zipfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REF = os.environ.get("REFERENCE_FMUS", os.path.join(ROOT, "..", "shared", "reference-fmus"))
BIN = os.environ.get("DYNFTS_BIN", os.path.join(ROOT, "target", "release", "dynfts"))

pytestmark = pytest.mark.skipif(not os.path.isdir(os.path.join(REF, "src")),
                                reason=f"no Reference-FMUs sources at {REF}")


def build(model, tmp_path):
    """The model's FMI 2.0 FMU: its model.c with the shared glue, as CMake builds it."""
    so = tmp_path / f"{model}.so"
    subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-DFMI_VERSION=2", "-DDISABLE_PREFIX",
                    "-I", os.path.join(REF, "include"), "-I", os.path.join(REF, model),
                    os.path.join(REF, model, "model.c"), os.path.join(REF, "src", "fmi2Functions.c"),
                    os.path.join(REF, "src", "cosimulation.c"), "-o", str(so), "-lm"], check=True)
    fmu = tmp_path / f"{model}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(REF, model, "FMI2.xml"), "modelDescription.xml")
        z.write(so, f"binaries/linux64/{model}.so")
    return fmu


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


@pytest.mark.parametrize("model", ["BouncingBall", "VanDerPol", "Dahlquist", "Stair"])
def test_an_fmu_without_inputs_runs_its_default_experiment_and_matches_its_reference(model, tmp_path):
    fmu = build(model, tmp_path)
    out = tmp_path / "run.csv"
    res = subprocess.run([BIN, "run", "--fmu", str(fmu), "--out", str(tmp_path / "run.mcap"), "--csv", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    names, rows = table(out)
    ref_names, ref = table(os.path.join(REF, model, f"{model}_out.csv"))
    # Every reference row at its time, every reference column, to the reference's digits.
    ours = {round(r[0], 9): r for r in rows}
    compared = 0
    for r in ref:
        got = ours.get(round(r[0], 9))
        assert got is not None, f"{model}: no row at t = {r[0]} (last {rows[-1][0]})"
        for name, want in zip(ref_names[1:], r[1:]):
            v = got[names.index(name)]
            assert abs(v - want) <= 1e-6 * max(1.0, abs(want)), (model, r[0], name, v, want)
            compared += 1
    assert compared >= len(ref)
    if model == "Stair":
        # Stair ends itself (fmi2Discard with fmi2Terminated): a normal end, said so.
        assert "ended the simulation at t = 9" in res.stderr, res.stderr
        assert rows[-1][0] == 9.0


def test_an_fmu_without_a_stop_time_asks_for_a_duration(tmp_path):
    fmu = build("Feedthrough", tmp_path)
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
