"""dynfts on dask.distributed: the placement search and fleets of records on a cluster.

``design(...)`` splits the placement search of ``dynfts design --gauge-position h1,h2,...``
into tasks (two gauges: the pair grid's configurations, about points^2/2 of them; three or
more: the coordinate ascent's 6 starts), evaluates chunks of them on the cluster and reduces
them to exactly the single-process result (its JSON equals ``dynfts design ... --json``); ``python -m dynfts.distributed design [the design flags] [--scheduler ADDRESS |
--local-workers K] [--chunks C] [--json]`` is the same from a shell.

``invert_fleet(records, ...)`` maps ``dynfts invert`` (the command line itself, in each worker,
through ``dynfts.run_cli``) over a list or glob of CSV records with one parameter set, on a
``dask.distributed`` cluster: a ``Client`` you pass, a scheduler address, or a LocalCluster of
``local_workers`` processes. Each result is written beside its record (``NAME.force.csv``) or
into ``output_dir``, never over an existing file (``NAME.force.1.csv``, ...). It returns one
row per record, in the order given: the record, the output, ``status`` ("ok" or "error"),
the command line's message for a failure (one bad record never stops the batch), the
estimator, the seconds taken, and with a ``force`` truth column in the record its
``rel_rms`` and ``peak_error`` [1].
"""
import contextlib
import glob as _glob
import json
import math
import os
import sys
import tempfile
import time

import numpy as np

from . import _argv, _read_record, run_cli

__all__ = ["design", "invert_fleet"]


def _target(record, output_dir):
    base = os.path.splitext(os.path.basename(record))[0]
    folder = output_dir or os.path.dirname(os.path.abspath(record))
    path = os.path.join(folder, f"{base}.force.csv")
    k = 1
    while os.path.exists(path):
        path = os.path.join(folder, f"{base}.force.{k}.csv")
        k += 1
    return path


def _mcap_to_csv(record, path):
    """A `dynfts run` log as the CSV `dynfts invert` reads: time, the strain inputs of the
    FMU channel (strain, gauge2.strain, ... as strain_1, strain_2, ...), and the rig's
    force_true as the force truth when the log has a /scenario channel."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    times, strains, truth, names = [], [], {}, None
    with open(record, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, msg in reader.iter_decoded_messages(topics=["/fmu", "/fmu/inputs", "/scenario",
                                                                            "/scenario/truth"]):
            if channel.topic in ("/fmu", "/fmu/inputs"):
                if names is None:
                    names = [i for i, n in enumerate(msg.name) if n == "strain" or n.endswith(".strain")]
                    if not names:
                        raise ValueError(f"{record}: the /fmu channel has no strain input")
                times.append(message.log_time * 1e-9)
                strains.append([msg.position[i] for i in names])
            elif "force_true" in msg.name:
                truth[message.log_time] = msg.position[list(msg.name).index("force_true")]
    if not times:
        raise ValueError(f"{record}: no /fmu messages (not a dynfts run log?)")
    columns = ["strain"] if len(names) == 1 else [f"strain_{k + 1}" for k in range(len(names))]
    with open(path, "w") as f:
        force = [truth.get(round(t * 1e9)) for t in times]
        has_truth = truth and all(v is not None for v in force)
        f.write(",".join(["time", *columns] + (["force"] if has_truth else [])) + "\n")
        for j, (t, row) in enumerate(zip(times, strains)):
            cells = [repr(t), *map(repr, row)] + ([repr(force[j])] if has_truth else [])
            f.write(",".join(cells) + "\n")


def _invert_one(record, output, argv, identify_argv=None):
    """One record: (identify, then) invert with the command line, then its scores against a
    truth column."""
    start = time.perf_counter()
    row = {"record": record, "output": None, "status": "ok", "error": None,
           "estimator": _estimator(argv), "rel_rms": None, "peak_error": None, "identified": None}
    try:
        if record.endswith(".mcap"):
            csv_record = output[:-len(".csv")] + ".record.csv"
            _mcap_to_csv(record, csv_record)
            record = csv_record
        if identify_argv is not None:
            params = output[:-len(".csv")] + ".params.json"
            run_cli(identify_argv + ["--input", record, "--write-params", params])
            with open(params) as f:
                row["identified"] = json.load(f)
            argv = argv + ["--params", params]
        run_cli(argv + ["--input", record, "--output", output])
        row["output"] = output
        truth = _truth(record)
        if truth is not None:
            est = _read_record(output)["force"]
            e = est - truth
            row["rel_rms"] = float(np.linalg.norm(e) / np.linalg.norm(truth))
            row["peak_error"] = float(np.max(np.abs(e)) / np.max(np.abs(truth)))
    except ValueError as err:
        row["status"], row["error"] = "error", str(err)
    row["seconds"] = time.perf_counter() - start
    return row


def _estimator(argv):
    if "--estimator" in argv:
        return argv[argv.index("--estimator") + 1]
    return "seed" if "--alpha" in argv else "kalman"


def _truth(record):
    with open(record) as f:
        header = [h.strip() for h in f.readline().split(",")]
    if "force" not in header:
        return None
    return _read_record(record)["force"]


@contextlib.contextmanager
def _cluster(client, scheduler, local_workers):
    """The client to use: the given one, one connected to `scheduler`, or one on a new
    LocalCluster of `local_workers` processes; what it made is closed on the way out."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError(
            "dynfts.distributed runs on dask.distributed, which is not installed: "
            "pip install 'dynfts[dask]' (or pip install 'dask[distributed]')") from e
    if client is not None:
        yield client
        return
    if scheduler is not None:
        owned = Client(scheduler)
    else:
        owned = Client(LocalCluster(n_workers=local_workers or 2, threads_per_worker=1, processes=True,
                                    dashboard_address=None))
    try:
        yield owned
    finally:
        cluster = owned.cluster
        owned.close()
        if cluster is not None:
            cluster.close()


def _gather(c, futures, progress):
    """The futures' results, with dask's progress bar if asked (default: stderr is a terminal)."""
    if progress if progress is not None else os.isatty(2):
        from dask.distributed import progress as bar
        bar(futures)
    return c.gather(futures)


def invert_fleet(records, output_dir=None, client=None, scheduler=None, local_workers=None,
                 progress=None, identify=None, **invert_kwargs):
    """Runs `dynfts invert` over `records` on dask.distributed; returns one dict per record.

    records: a list of CSV or MCAP paths, or a glob pattern (sorted). An MCAP record is a
        `dynfts run` log: its strain inputs (and the rig's force_true) are written to
        NAME.force.record.csv beside the result and inverted from there (needs the `mcap`
        and `mcap-ros2-support` packages).
    output_dir: folder for the results (default: beside each record); created if needed.
    client / scheduler / local_workers: the cluster: a dask.distributed Client, a scheduler
        address ("tcp://host:8786"), or a LocalCluster of that many worker processes (2).
    progress: show dask's progress bar (default: when stderr is a terminal).
    identify: commission each record first: a dict of `dynfts identify` flags (or {} for its
        defaults); its parameters are written beside the result (NAME.force.params.json),
        inverted with (`--params`), and returned in the row's "identified".
    invert_kwargs: the flags of `dynfts invert`, as for `dynfts.invert` (e.g. estimator="seed",
        alpha=0.5, modes=3, beam="steel", gauge_position=[0.1]); refused flags are reported
        in every row.
    """
    paths = sorted(_glob.glob(records)) if isinstance(records, str) else [os.fspath(r) for r in records]
    if output_dir:
        os.makedirs(output_dir, exist_ok=True)
    argv = _argv("invert", invert_kwargs)
    identify_argv = None if identify is None else _argv("identify", identify)
    # Targets are chosen here, before any task runs, so two tasks never pick one name.
    targets, taken = [], set()
    for p in paths:
        t = _target(p, output_dir)
        base, k = t, 1
        while t in taken:
            t = base.replace(".force.csv", f".force.x{k}.csv")
            k += 1
        taken.add(t)
        targets.append(t)
    with _cluster(client, scheduler, local_workers) as c:
        futures = c.map(_invert_one, paths, targets, [argv] * len(paths), [identify_argv] * len(paths),
                        pure=False)
        return _gather(c, futures, progress)


def _evaluate_tasks(argv, start, stop):
    return json.loads(run_cli(argv + ["--evaluate-tasks", f"{start}:{stop}"]))


def _design_argv(argv, client=None, scheduler=None, local_workers=None, chunks=None, progress=None):
    """The search of `dynfts ARGV...` (ARGV starting with "design") in chunks on the cluster;
    returns what the single-process run prints."""
    tasks = json.loads(run_cli(argv + ["--tasks"]))["tasks"]
    with _cluster(client, scheduler, local_workers) as c:
        workers = max(1, len(c.scheduler_info().get("workers", {})))
        pieces = chunks or 4 * workers
        size = max(1, math.ceil(tasks / pieces))
        bounds = [(a, min(a + size, tasks)) for a in range(0, tasks, size)]
        futures = c.map(_evaluate_tasks, [argv] * len(bounds), [a for a, _ in bounds], [b for _, b in bounds],
                        pure=False)
        evaluated = [p for chunk in _gather(c, futures, progress) for p in chunk]
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "tasks.json")
        with open(path, "w") as f:
            json.dump(evaluated, f)
        return run_cli(argv + ["--from-tasks", path])


def design(client=None, scheduler=None, local_workers=None, chunks=None, progress=None, **design_flags):
    """The placement search of `dynfts design` (two gauges or more) on dask.distributed;
    returns the dict of `dynfts design ... --json`, the same to the last bit.

    client / scheduler / local_workers: the cluster (a Client, a scheduler address, or a
        LocalCluster of that many worker processes, 2 by default).
    chunks: how many pieces the grid's configurations go in (default 4 per worker).
    design_flags: the flags of `dynfts design` as for `dynfts.design` (gauge_position=[h1, h2],
        points, tolerance, min_spacing, modes, loads, beam, ...).
    """
    argv = _argv("design", design_flags) + ["--json"]
    return json.loads(_design_argv(argv, client, scheduler, local_workers, chunks, progress))


def _main(args):
    if not args or args[0] != "design":
        print("usage: python -m dynfts.distributed design [the dynfts design flags] "
              "[--scheduler ADDRESS | --local-workers K] [--chunks C] [--json]", file=sys.stderr)
        return 2
    rest, options = [], {}
    it = iter(args[1:])
    for a in it:
        if a in ("--scheduler", "--local-workers", "--chunks"):
            options[a[2:].replace("-", "_")] = next(it, None)
        else:
            rest.append(a)
    try:
        out = _design_argv(["design", *rest], scheduler=options.get("scheduler"),
                           local_workers=int(options["local_workers"]) if options.get("local_workers") else None,
                           chunks=int(options["chunks"]) if options.get("chunks") else None)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    sys.stdout.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
