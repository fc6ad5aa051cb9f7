"""The placement search on dask beside the single process, in one invocation: wall times
and their ratio for the two-gauge pair grid (200 x 200 at N = 6) and the three-gauge
coordinate ascent, on a LocalCluster of 2 workers (this machine has 2 cores).

Run: target/wheel-venv/bin/python benches/distributed_design.py  (DYNFTS_BIN = the CLI)
"""
import json
import os
import subprocess
import time

from dask.distributed import Client, LocalCluster

from dynfts.distributed import design

BIN = os.environ.get("DYNFTS_BIN", "target/release/dynfts")
CASES = [
    ("pair grid 200 x 200, N = 6", dict(modes=6, gauge_position=[0.03, 0.12], points=200)),
    ("3 gauges, coordinate ascent, 60 points, N = 4", dict(modes=4, gauge_position=[0.05, 0.1, 0.15], points=60)),
]


def cli_argv(kwargs):
    argv = []
    for k, v in kwargs.items():
        argv += [f"--{k.replace('_', '-')}", ",".join(map(str, v)) if isinstance(v, list) else str(v)]
    return argv


def main():
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as c:
        for label, kwargs in CASES:
            t = time.perf_counter()
            single = json.loads(subprocess.run([BIN, "design", *cli_argv(kwargs), "--json"], check=True,
                                               capture_output=True, text=True).stdout)
            t_single = time.perf_counter() - t
            t = time.perf_counter()
            spread = design(client=c, progress=False, **kwargs)
            t_dask = time.perf_counter() - t
            assert spread == single, label
            print(f"{label:<48} single process {t_single:7.2f} s   dask (2 workers) {t_dask:7.2f} s   "
                  f"ratio {t_dask / t_single:5.2f}")


if __name__ == "__main__":
    main()
