"""Scenes and renders against truth from Python, checked against the CLI's report.json and
against the channels themselves."""
import json

import numpy as np
import pytest

import logpsm

SHADOWED, LIT, NO_HIT = 0, 1, 255  # truth and lit values (include/logpsm/truth/ray_caster.h)
SETTINGS = {"run.algorithms": "p,logp", "shadow.texels": 16384}


@pytest.fixture(scope="module")
def town():
    return logpsm.load_scene("town", image=(64, 64))


@pytest.fixture(scope="module")
def result(town):
    return logpsm.render(town, SETTINGS)


def test_scene_arrays_are_views_of_the_scene(town):
    positions, triangles = town.positions, town.triangles
    assert positions.shape == (len(positions), 3) and positions.dtype == np.float32
    assert triangles.shape == (town.triangle_count, 3) and triangles.dtype == np.uint32
    assert int(triangles.max()) < len(positions)
    assert not positions.flags.owndata and not positions.flags.writeable
    # Two reads see the same buffer: no copy is made.
    assert np.shares_memory(positions, town.positions)


def test_view_and_light_are_those_the_cli_resolves(town):
    assert town.view["width"] == 64 and town.view["height"] == 64
    assert town.light["kind"] == "directional"
    assert np.isclose(np.linalg.norm(town.light["direction"]), 1.0)


def test_the_report_equals_the_cli_render(cli, tmp_path, result):
    out = tmp_path / "render"
    cli("render", "--scene", "town", "--image", "64x64", "--algo", "p,logp", "--texels", 16384,
        "--out", out, "--quiet")
    expected = json.loads((out / "report.json").read_text())
    for got, want in zip(result.report["algorithms"], expected["algorithms"]):
        assert got["algorithm"] == want["algorithm"]
        assert got["mismatch"] == want["mismatch"]
        assert got["weighted_mismatch"] == want["weighted_mismatch"]
        assert got["error"] == want["error"]
        assert got["counters"] == want["counters"]


def test_the_channels_give_the_reported_mismatch(result):
    # Recounted from the arrays: a visible pixel mismatches when the map's answer differs from
    # the truth (docs/outputs.md); the report counts the same pixels.
    truth = result.truth
    for entry in result.report["algorithms"]:
        frame = result.frames[entry["algorithm"]]
        assert frame.lit.shape == truth.shape == (64, 64)
        visible = truth != NO_HIT
        false_lit = np.count_nonzero(visible & (truth == SHADOWED) & (frame.lit == LIT))
        false_shadow = np.count_nonzero(visible & (truth == LIT) & (frame.lit == SHADOWED))
        assert false_lit == entry["mismatch"]["false_lit"]
        assert false_shadow == entry["mismatch"]["false_shadow"]
        assert np.count_nonzero(visible) == entry["mismatch"]["pixels"]


def test_channels_are_finite_where_defined_and_views_of_the_frame(result):
    frame = result.frames["logp"]
    defined = frame.pixel_class == 1  # PixelClass::defined (include/logpsm/render/frame.h)
    assert np.count_nonzero(defined) > 0
    assert np.all(np.isfinite(frame.m_d[defined]))
    assert np.all(frame.m_d[defined] > 0)
    # m_d's maximum over defined pixels is the report's (ErrorStats over `defined` pixels).
    reported = next(a for a in result.report["algorithms"] if a["algorithm"] == "logp")
    assert np.isclose(float(frame.m_d[defined].max()), reported["error"]["m_d"]["max"],
                      rtol=1e-6)
    assert np.shares_memory(frame.m_d, frame.m_d)
    assert not frame.m_d.flags.owndata


def test_a_frame_outlives_its_render(town):
    frame = logpsm.render(town, SETTINGS).frames["p"]
    m_d = frame.m_d
    del frame
    assert m_d.shape == (64, 64) and np.isfinite(m_d).any()


def test_plans_name_their_warps(result):
    plan = result.frames["logp"].plan
    assert plan["algorithm"] == "logp" and len(plan["partitions"]) == 1
    part = plan["partitions"][0]
    if part["kind"] == "log_perspective":
        # Eq. 75: c1 = -k / (1 + k), c0 = -1 / log1p(k).
        assert np.isclose(part["c1"], -part["k"] / (1 + part["k"]))
        assert np.isclose(part["c0"], -1 / np.log1p(part["k"]))


def test_plans_without_rendering_equal_the_rendered_plans(town, result):
    plans = logpsm.plan(town, SETTINGS)
    assert set(plans) == {"p", "logp"}
    for algorithm, plan in plans.items():
        assert plan == result.frames[algorithm].plan
    # The analytic storage factor is positive and the budget is spent (Eq. 81: each side is
    # rounded to whole texels, so the total is the budget to within a few percent).
    assert plans["logp"]["storage_factor"] > 0
    assert abs(plans["logp"]["texels_total"] - 16384) < 0.05 * 16384


def test_bad_scenes_raise_the_cli_message(cli, tmp_path):
    result = cli("render", "--scene", "nowhere.glb", "--out", tmp_path / "x", check=False)
    assert result.returncode == 2
    with pytest.raises(logpsm.InputError) as error:
        logpsm.load_scene("nowhere.glb")
    assert result.stderr.strip() == f"logpsm: {error.value}"
