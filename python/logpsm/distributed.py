"""Sweeps on a Dask cluster (logpsm.sweep(..., client=...)).

A sweep is split into N shards of whole (scene, view, light) groups, as `logpsm sweep --shard
K/N` splits it: a group's runs share its eye pass and ray-traced truth, so each group's truth is
computed once, by the worker that runs its shard. Each task runs one shard in a scratch folder
of its worker and returns the folder's files; the client writes them back and merges them with
merge_shards into the files one unsharded sweep writes. Nothing needs a shared file system.
"""

import ctypes
import json
import os
import tempfile

from . import _logpsm

# glibc's mallopt parameters (malloc.h).
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3


def _suit_the_allocator():
    """Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also turns off
    glibc's dynamic mmap threshold: every buffer above 128 KiB (maps, frames, traces) is then
    mapped and unmapped on each use and its pages faulted in again, which made a shard 1.5x
    slower than the same shard in the client's process. The worker gets thresholds that keep
    such buffers in the heap between runs (64 MiB each), as glibc's dynamic threshold would."""
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ:
        return
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(_M_MMAP_THRESHOLD, 64 << 20)
        libc.mallopt(_M_TRIM_THRESHOLD, 64 << 20)
    except (OSError, AttributeError):
        pass  # not glibc: its defaults stand


def _shard_files(folder):
    files = {}
    for root, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                files[os.path.relpath(path, folder)] = f.read()
    return files


def run_shard(request_json, k, n):
    """One task: shard k of n of the sweep `request_json` (logpsm.sweep's request), in a
    scratch folder; returns {relative path: bytes} of what it wrote."""
    _suit_the_allocator()
    request = json.loads(request_json)
    with tempfile.TemporaryDirectory(prefix="logpsm-shard-") as folder:
        request["out"] = folder
        request["shard"] = f"{k}/{n}"
        _logpsm.run_sweep(json.dumps(request))
        return _shard_files(folder)


def group_count(request):
    """(scene, view, light) groups of a sweep request: the unit a shard holds whole."""
    config = request["config"]
    scenes = max(1, len(request["scenes"]))
    views = max(1, len(request["views"]))
    lights = int(config.get("lights.count") or 0)
    if lights == 0:
        gammas = config.get("lights.gammas") or ""
        lights = len([g for g in gammas.split(",") if g.strip()])
    return scenes * views * max(1, lights)


def sweep_on(client, request, tasks=None):
    """Runs `request` on the client's workers and merges the shards into request["out"] (new or
    empty: a sweep on a cluster does not resume; rerun the missing shards with the CLI)."""
    from . import merge_shards, read_runs

    if request.get("shard"):
        raise _logpsm.InputError("sweep: shard and client exclude each other (the client "
                                 "splits the sweep into shards itself)")
    groups = group_count(request)
    if tasks is None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        tasks = min(groups, 2 * workers)
    tasks = int(tasks)
    if not 1 <= tasks <= groups:
        raise _logpsm.InputError(f"sweep: tasks = {tasks} must be in 1..{groups} (the sweep's "
                                 "scene x view x light groups)")
    text = json.dumps({**request, "shard": None})
    futures = client.map(run_shard, [text] * tasks, range(1, tasks + 1), [tasks] * tasks,
                         pure=False)
    results = client.gather(futures)
    with tempfile.TemporaryDirectory(prefix="logpsm-merge-") as scratch:
        folders = []
        for k, files in enumerate(results, 1):
            folder = os.path.join(scratch, f"shard-{k}")
            for relative, data in files.items():
                path = os.path.join(folder, relative)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "wb") as f:
                    f.write(data)
            folders.append(folder)
        merge_shards(folders, request["out"])
    return read_runs(request["out"])
