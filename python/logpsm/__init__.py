"""logpsm from Python: the configuration, scenes, plans, renders against ray-traced truth, the
hardware rasterizer on NumPy triangles, and sweeps (locally or on a Dask cluster).

    import logpsm
    scene = logpsm.load_scene("town")
    result = logpsm.render(scene, {"run.algorithms": "p,logp", "shadow.texels": 2**20})
    print(result.report["algorithms"]["logp"]["mismatch"]["fraction"])
    m_d = result.frames["logp"].m_d          # a NumPy view of the frame's m_d channel

The configuration is the one of `logpsm config --list`: a dict of dotted keys; values may be
strings as the CLI takes them, numbers, booleans or lists (joined with commas). A bad key or value
raises logpsm.InputError (a ValueError) with the CLI's message. docs/python.md is the reference.
"""

import json
import os

from . import _logpsm
from ._logpsm import InputError

__all__ = [
    "InputError",
    "version",
    "config_keys",
    "configuration",
    "load_scene",
    "Scene",
    "plan",
    "render",
    "Render",
    "rasterize",
    "HwMap",
    "sweep",
    "merge_shards",
    "read_runs",
]


def version():
    """The library's version, "X.Y.Z" (the CLI's `logpsm --version`)."""
    return _logpsm.version()


def config_keys():
    """Every configuration key: a list of dicts with key, type, unit, default, range and
    description (`logpsm config --list`)."""
    return json.loads(_logpsm.config_keys_json())


def _value_text(key, value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ",".join(_value_text(key, v) for v in value)
    if isinstance(value, (int, float, str)):
        return str(value)
    raise InputError(f"config: {key}: a {type(value).__name__} is not a value "
                     "(strings, numbers, booleans or lists of them)")


def _config_text(config):
    if config is None:
        config = {}
    if not isinstance(config, dict):
        raise InputError("config: expected a dict of keys of `logpsm config --list`")
    # A dict from configuration() carries its format record; it is not a setting.
    body = {k: _value_text(k, v) for k, v in config.items() if k != "format"}
    if "format" in config:
        body = {"format": config["format"], **body}
    return json.dumps(body)


def configuration(config=None, **overrides):
    """The resolved configuration: every key with its value as text, `config` (a dict of keys)
    applied over the defaults, then `overrides` with '_' in place of '.' for the first dot
    (shadow_texels=... is shadow.texels). Validated as the CLI's --config is."""
    merged = dict(config or {})
    for name, value in overrides.items():
        merged[name.replace("_", ".", 1)] = value
    return json.loads(_logpsm.resolve_config_json(_config_text(merged)))


class Scene:
    """A scene with the view and light it resolved to (load_scene)."""

    def __init__(self, native):
        self._native = native

    @property
    def label(self):
        return self._native.label

    @property
    def triangle_count(self):
        return self._native.triangle_count

    @property
    def positions(self):
        """Vertex positions, float32 (V, 3), a view of the scene's own array."""
        return self._native.positions

    @property
    def triangles(self):
        """Vertex indices, uint32 (N, 3), a view of the scene's own array."""
        return self._native.triangles

    @property
    def view(self):
        return json.loads(self._native.view_json)

    @property
    def light(self):
        return json.loads(self._native.light_json)

    def __repr__(self):
        return f"<logpsm.Scene {self.label}: {self.triangle_count} triangles>"


def load_scene(name="town", *, seed=1, view=None, image=None):
    """A procedural scene (town, plane-poles, street) or a .gltf/.glb file, with its camera or
    default view and light, then a view file (`view`) and an image size (width, height) on top,
    as `logpsm render --scene NAME --view FILE --image WxH` resolves them."""
    width = height = None
    if image is not None:
        width, height = (int(v) for v in image)
    return Scene(_logpsm.load_scene(str(name), int(seed),
                                    None if view is None else os.fspath(view), width, height))


class Render:
    """A render against truth: report (report.json as a dict), frames by algorithm, the
    truth image (1 lit, 0 shadowed, 255 no hit; row 0 at the top) and each pixel's eye distance."""

    def __init__(self, native):
        self._native = native
        self.report = json.loads(native.report_json)
        self.frames = {f.algorithm: _Frame(f) for f in native.frames}

    @property
    def truth(self):
        return self._native.truth

    @property
    def eye_distance(self):
        return self._native.eye_distance


class _Frame:
    """One algorithm's frame: per-pixel channels as NumPy views (lit, m_a, m_d, persp_s,
    persp_t, persp_d, projection, partition, light_cosine, shading_weight, depth_slope,
    edge_distance, pixel_class, mismatch_class), the plan and the summed counters."""

    CHANNELS = ("lit", "m_a", "m_d", "persp_s", "persp_t", "persp_d", "projection", "partition",
                "light_cosine", "shading_weight", "depth_slope", "edge_distance", "pixel_class",
                "mismatch_class")

    def __init__(self, native):
        self._native = native
        self.algorithm = native.algorithm
        self.plan = json.loads(native.plan_json)
        self.counters = json.loads(native.counters_json)

    def __getattr__(self, name):
        if name in _Frame.CHANNELS:
            return getattr(self._native, name)
        raise AttributeError(name)

    def __repr__(self):
        return f"<logpsm frame {self.algorithm}: {len(self.plan['partitions'])} partition(s)>"


def plan(scene, config=None, *, algorithms=None):
    """The shadow plans of the configuration's algorithms (or `algorithms`) for the scene's
    view and light, without rasterizing: {algorithm: plan}, each with its partitions (warp k,
    eta, c0, c1, map size, storage factor S, eye-depth range) and totals. The plans are fitted
    to what the view sees, so the eye pass runs first."""
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    config = dict(config or {})
    if algorithms is not None:
        config["run.algorithms"] = list(algorithms)
    plans = [json.loads(p) for p in _logpsm.plans(scene._native, _config_text(config))]
    return {p["algorithm"]: p for p in plans}


def render(scene, config=None, *, algorithms=None, memory_model=False):
    """Renders `scene` (a Scene or a scene name) with every algorithm of the configuration's
    run.algorithms (or `algorithms`) against Embree's ray-traced truth, as `logpsm render` does,
    without writing files."""
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    config = dict(config or {})
    if algorithms is not None:
        config["run.algorithms"] = list(algorithms)
    return Render(_logpsm.render(scene._native, _config_text(config), bool(memory_model)))


class HwMap:
    """A map from the hardware model: depth (uint32 (height, width), a view), its report
    (counters, compression, depth_traffic, storage, timing, cost: `logpsm hw --json`'s per-map
    object) and the row positions p of a log map's rows."""

    def __init__(self, native):
        self._native = native
        self.report = json.loads(native.report_json)

    @property
    def depth(self):
        return self._native.depth

    @property
    def coverage(self):
        return self._native.coverage

    @property
    def row_p(self):
        return self._native.row_p

    @property
    def max_depth(self):
        """The stored value of the clear depth (1.0)."""
        return self._native.max_depth

    @property
    def counters(self):
        return self.report["counters"]


def rasterize(triangles, width, height, *, k=None, c1=None, config=None, memory_model=True,
              coverage_counts=False, page_size=0, pages=None):
    """Rasterizes triangles with the simulated hardware into a map of width x height texels:
    `triangles` a float64 array (N, 3, 4) of (sh, ph, zh, w) per vertex after the light matrix,
    or (N, 3, 3) of (s, p, z). Linear unless k (the LogPSM warp of Eq. 75 with k = (f - n)/n')
    or c1 (in (-1, 0)) is given. The configuration's hardware keys (raster.*, exp.*, depth.*,
    compression.*, memory.*, timing.*) set the design.

    page_size > 0 makes the map sparse (docs/hardware-model.md, "Sparse maps"): `pages` is a
    (pages_y, pages_x) array of marks, nonzero for the pages to rasterize (default: all); the
    report then has `pages` (total, marked, table and marked raw bytes)."""
    import numpy as np

    if k is not None and c1 is not None:
        raise InputError("rasterize: give at most one of k and c1")
    warp, value = ("k", float(k)) if k is not None else (
        ("c1", float(c1)) if c1 is not None else ("linear", 0.0))
    array = np.ascontiguousarray(triangles, dtype=np.float64)
    marks = None if pages is None else np.ascontiguousarray(pages, dtype=np.uint8)
    return HwMap(_logpsm.rasterize(array, int(width), int(height), warp, value,
                                   _config_text(config), bool(memory_model),
                                   bool(coverage_counts), int(page_size), marks))


def read_runs(folder):
    """The rows of a sweep's runs.csv as dicts of text (the format line skipped)."""
    import csv

    with open(os.path.join(folder, "runs.csv"), newline="", encoding="utf-8") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def merge_shards(shards, out):
    """`logpsm sweep merge`: the folders of shards 1/N..N/N into the files one sweep writes."""
    return json.loads(_logpsm.merge_shards([os.fspath(s) for s in shards], os.fspath(out)))


def sweep(config=None, *, out, scenes=None, views=None, texels=None, vary=None, jobs=1,
          dram=True, images=True, hw_error=True, shard=None, client=None, tasks=None):
    """Runs a sweep as `logpsm sweep` does and returns its runs.csv rows (dicts of text).

    config: the configuration (run.algorithms, lights.*, shadow.*, hardware keys, ...);
    scenes, views, texels: the sweep's own axes (default: scene.name, the scene's view,
    shadow.texels); vary: {key: [values]} crossed with everything else. `out` is the folder
    (a rerun resumes it).

    client: a dask.distributed.Client. The sweep's (scene, view, light) groups are split into
    `tasks` shards (default: twice the workers, at most the groups), each run by one worker as
    `logpsm sweep --shard K/N` would, so a group's eye pass and truth are computed once; the
    shards come back to the client and are merged into `out` (docs/python.md, "Sweeps on a
    cluster")."""
    request = {
        "config": configuration(config),
        "scenes": [os.fspath(s) for s in (scenes or [])],
        "views": [os.fspath(v) for v in (views or [])],
        "texels": [int(t) for t in (texels or [])],
        "vary": {k: [_value_text(k, v) for v in vs] for k, vs in (vary or {}).items()},
        "jobs": int(jobs),
        "dram": bool(dram),
        "images": bool(images),
        "hw_error": bool(hw_error),
        "shard": shard,
        "out": os.fspath(out),
    }
    if client is None:
        _logpsm.run_sweep(json.dumps(request))
        return read_runs(out)
    from . import distributed

    return distributed.sweep_on(client, request, tasks)
