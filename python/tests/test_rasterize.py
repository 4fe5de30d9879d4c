"""The hardware rasterizer on NumPy triangles."""
import numpy as np
import pytest

import logpsm


def quad(z):
    """Two triangles covering the whole map at depth z, in (s, p, z) map units."""
    return np.array([[[0, 0, z], [1, 0, z], [1, 1, z]], [[0, 0, z], [1, 1, z], [0, 1, z]]],
                    dtype=np.float64)


def test_a_full_map_quad_covers_every_texel_at_its_depth():
    m = logpsm.rasterize(quad(0.5), 64, 32)
    # Every texel centre lies inside exactly one of the two triangles (the shared diagonal's
    # texels go to one side by the top-left rule): 64 x 32 covered texels, each stored as
    # DepthMap::quantize(0.5) = floor(0.5 (2^24 - 1) + 0.5) = 2^23 (24 depth bits).
    assert m.depth.shape == (32, 64) and m.depth.dtype == np.uint32
    assert np.all(m.depth == 2**23)
    assert m.counters["traversal"]["texels_covered"] == 64 * 32
    assert m.max_depth == 2**24 - 1


def test_the_nearer_triangle_wins_and_homogeneous_input_is_divided():
    near = np.array([[[0, 0, 0.25, 1], [2, 0, 0.5, 2], [0, 2, 0.5, 2]]])  # (s,p,z) = (0,0,.25),
    # (1,0,.25), (0,1,.25) after the divide by w
    far = np.concatenate([quad(0.75), np.ones((2, 3, 1))], axis=2)
    m = logpsm.rasterize(np.concatenate([far, near]), 32, 32, memory_model=False)
    expected_near = int(np.floor(0.25 * (2**24 - 1) + 0.5))
    assert m.depth[0, 0] == expected_near  # row 0 is p in [0, 1/32): inside the near triangle
    assert m.depth[31, 31] == int(np.floor(0.75 * (2**24 - 1) + 0.5))


def test_log_maps_use_the_warp_and_report_their_rows():
    k = 20.0
    m = logpsm.rasterize(quad(0.5), 64, 64, k=k)
    assert m.report["rasterized_logarithmically"]
    # Row centres are the exp unit's p_j = p(t_j) of Eq. 82: p = expm1(t / c0) / c1 with
    # c1 = -k / (1 + k), c0 = -1 / log1p(k), t_j = (j + 1/2) / 64, to the exp unit's precision.
    c1, c0 = -k / (1 + k), -1 / np.log1p(k)
    t = (np.arange(64) + 0.5) / 64
    assert np.allclose(m.row_p, np.expm1(t / c0) / c1, atol=1e-5)
    assert m.counters["exp_unit"]["row_lookups"] == 64


def test_the_report_holds_compression_traffic_and_cycles():
    m = logpsm.rasterize(quad(0.5), 128, 128, config={"depth.tile": 8})
    r = m.report
    assert [c["tile"] for c in r["compression"]] == [4, 8, 16]
    # One plane covers each 8x8 tile of a flat quad: the plane modes compress every written tile.
    assert r["compression"][1]["modes"]["plane_st"]["fraction_compressed"] == 1.0
    assert r["depth_traffic"]["total_bytes"] > 0
    assert r["timing"]["total_cycles"] > 0
    assert r["storage"]["raw_bytes"] == 128 * 128 * 4


def test_the_design_comes_from_the_configuration():
    coarse = logpsm.rasterize(quad(0.5), 64, 64, k=20, config={"exp.entries": 8, "exp.bits": 8})
    fine = logpsm.rasterize(quad(0.5), 64, 64, k=20)
    assert coarse.report["cost"] != fine.report["cost"]


def test_a_sparse_map_rasterizes_only_its_marked_pages():
    rng = np.random.default_rng(4)
    centres = rng.uniform(0, 1, size=(300, 1, 3))
    tris = np.clip(centres + rng.uniform(-0.1, 0.1, size=(300, 3, 3)), -0.2, 1.2)
    tris[:, :, 2] = rng.uniform(0, 1, size=(300, 3))
    dense = logpsm.rasterize(tris, 256, 128, k=30)
    marks = np.zeros((2, 4), dtype=np.uint8)  # pages of 64 texels: 2 rows of 4
    marks[0, 1] = marks[1, 3] = 1
    sparse = logpsm.rasterize(tris, 256, 128, k=30, page_size=64, pages=marks)
    marked = np.kron(marks, np.ones((64, 64), dtype=np.uint8)).astype(bool)
    # Marked pages hold the dense texels, the rest the clear value (docs/hardware-model.md).
    assert np.array_equal(sparse.depth[marked], dense.depth[marked])
    assert np.all(sparse.depth[~marked] == sparse.max_depth)
    assert np.count_nonzero(dense.depth[marked] != dense.max_depth) > 0
    pages = sparse.report["pages"]
    assert (pages["total"], pages["marked"], pages["table_bytes"]) == (8, 2, 1)
    assert pages["marked_raw_bytes"] == 2 * 64 * 64 * 4
    assert sparse.report["depth_traffic"]["total_bytes"] < dense.report["depth_traffic"]["total_bytes"]
    # Every page marked: the dense map and counters.
    every = logpsm.rasterize(tris, 256, 128, k=30, page_size=64)
    assert np.array_equal(every.depth, dense.depth)
    assert every.counters == dense.counters
    with pytest.raises(logpsm.InputError, match="shape"):
        logpsm.rasterize(tris, 256, 128, page_size=64, pages=np.ones((4, 2)))


@pytest.mark.parametrize("triangles", [np.zeros((2, 3)), np.zeros((1, 3, 5)), np.zeros((1, 2, 4))])
def test_bad_triangle_arrays_raise(triangles):
    with pytest.raises(logpsm.InputError, match="shape"):
        logpsm.rasterize(triangles, 16, 16)


def test_bad_warps_and_sizes_raise():
    with pytest.raises(logpsm.InputError, match="k = "):
        logpsm.rasterize(quad(0.5), 16, 16, k=-1)
    with pytest.raises(logpsm.InputError, match="c1 = "):
        logpsm.rasterize(quad(0.5), 16, 16, c1=0.5)
    with pytest.raises(logpsm.InputError):
        logpsm.rasterize(quad(0.5), 0, 16)
