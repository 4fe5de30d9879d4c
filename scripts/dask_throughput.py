#!/usr/bin/env python3
"""Sweep throughput on Dask: the same sweep run locally (no Dask), and on a LocalCluster of one
worker and of two, on this machine; prints runs per second (the median of --repeat runs) and
each against the one-worker cluster measured in the same invocation.

Usage: scripts/dask_throughput.py [--lights 8] [--repeat 3] [--image 128x128] [--texels 262144]

Each worker is a process; `raster.threads` sets the threads each one's ray caster and
rasterizer use (0: every core), so a line is printed for two workers of one thread each and of
every core each. Needs the logpsm module and dask[distributed] (docs/python.md).
"""
import argparse
import os
import statistics
import tempfile
import time

import logpsm


def timed_sweep(config, texels, client, tasks=None):
    with tempfile.TemporaryDirectory(prefix="logpsm-throughput-") as out:
        start = time.perf_counter()
        rows = logpsm.sweep(config, texels=texels, images=False, out=os.path.join(out, "s"),
                            client=client, tasks=tasks)
        seconds = time.perf_counter() - start
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        raise SystemExit(f"dask_throughput: {len(failed)} runs failed")
    return len(rows), seconds


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--lights", type=int, default=8)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--image", default="128x128")
    parser.add_argument("--texels", type=int, default=262144)
    parser.add_argument("--algorithms", default="p,logp")
    args = parser.parse_args()
    import distributed

    base = {"run.algorithms": args.algorithms, "lights.count": args.lights, "lights.seed": 1,
            "view.image": args.image}
    setups = [("local, no Dask, every core", None, None),
              ("Dask, 1 worker x every core", 1, 0),
              ("Dask, 2 workers x 1 thread", 2, 1),
              ("Dask, 2 workers x every core", 2, 0)]
    results = {}
    for name, workers, threads in setups:
        config = dict(base)
        if threads is not None:
            config["raster.threads"] = threads
        rates = []
        for _ in range(args.repeat):
            if workers is None:
                runs, seconds = timed_sweep(config, [args.texels], None)
            else:
                with distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                              processes=True, host="127.0.0.1",
                                              dashboard_address=None) as cluster, \
                        distributed.Client(cluster) as client:
                    client.wait_for_workers(workers)
                    runs, seconds = timed_sweep(config, [args.texels], client)
            rates.append(runs / seconds)
        results[name] = statistics.median(rates)
        print(f"{name:32s} {runs} runs  {results[name]:.3f} runs/s  (median of {args.repeat}: "
              + ", ".join(f"{r:.3f}" for r in rates) + ")", flush=True)
    one = results["Dask, 1 worker x every core"]
    for name, rate in results.items():
        print(f"{name:32s} {rate / one:.2f}x the 1-worker cluster")


if __name__ == "__main__":
    main()
