"""Reads a dynfts MCAP log with the Rerun next to this interpreter, as its viewer would, and
checks it against the run's CSV: `python rerun_check.py run.mcap run.csv`. The log goes
through Rerun's MCAP reader and through `rerun mcap convert` to an .rrd (then `rerun rrd
verify`); in both, every `/position` entity names its series after the CSV's columns and
holds their values, row for row. Run by tests/python/test_logger.py with the newest Rerun,
which lives in a venv of its own beside the pinned one. `python rerun_check.py --components
x.mcap` prints each entity's components instead (the schema comparison of test_logger.py)."""
import csv
import os
import subprocess
import sys
import tempfile

import rerun.chunk as rc


def main(mcap, table):
    with open(table) as f:
        rows = list(csv.reader(f))
    header, values = rows[0], [[float(v) for v in r] for r in rows[1:]]
    assert len(set(header)) == len(header), "the CSV's columns are named once each"
    rerun = os.path.join(os.path.dirname(sys.executable), "rerun")
    with tempfile.TemporaryDirectory() as d:
        rrd = os.path.join(d, "run.rrd")
        subprocess.run([rerun, "mcap", "convert", mcap, "-o", rrd], check=True, capture_output=True)
        verify = subprocess.run([rerun, "rrd", "verify", rrd], capture_output=True, text=True)
        assert verify.returncode == 0, verify.stderr
        for reader in (rc.McapReader(mcap), rc.RrdReader(rrd)):
            found = {}
            for c in reader.stream().to_chunks():
                if c.entity_path.endswith("/position"):
                    found.setdefault(c.entity_path, []).extend(c.to_record_batch().to_pylist())
            assert found, "no /position entity"
            seen = 0
            for path, entries in found.items():
                names = entries[0]["SeriesLines:names"]
                assert len(entries) == len(values), (path, len(entries), len(values))
                for k, name in enumerate(names):
                    col = header.index(name)
                    assert [e["Scalars:scalars"][k] for e in entries] == [r[col] for r in values], (path, name)
                    seen += 1
            assert seen == len(header) - 1, (seen, header)
    print("ok", rc.__name__, len(values), "rows")


def components(mcap):
    """Each entity's components as this Rerun's MCAP reader gives them, as JSON, and
    whether each holds any value (an empty list counts as none)."""
    import json

    found = {}
    for c in rc.McapReader(mcap).stream().to_chunks():
        for row in c.to_record_batch().to_pylist():
            for name, value in row.items():
                if not isinstance(value, list):  # the row id and the timelines
                    continue
                seen = found.setdefault(c.entity_path, {})
                seen[name] = seen.get(name, False) or any(v not in (None, []) for v in (value or []))
    print(json.dumps(found))


if __name__ == "__main__":
    if sys.argv[1] == "--components":
        components(sys.argv[2])
    else:
        main(sys.argv[1], sys.argv[2])
