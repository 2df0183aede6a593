"""The uniform grid: resolution heuristic, cell contents, options, DDA walk and mailbox."""

from __future__ import annotations

import numpy as np
import pytest
from accel_cast import cast

from scanray import stats
from scanray.accel import GRID, grid
from scanray.accel.cells import padded_boxes
from scanray.errors import SceneError
from scanray.scene import model as m
from scanray.scene.pack import pack


def _scene(objs):
    return pack(m.Scene(materials={"default": m.Material()}, objects=objs))


def _random_scene(seed, n=60):
    rng = np.random.default_rng(seed)
    objs = []
    for _ in range(n):
        c = rng.uniform(-1, 1, 3)
        if rng.random() < 0.5:
            objs.append(m.Sphere("sphere", center=tuple(c), radius=float(rng.uniform(0.01, 0.3))))
        else:
            objs.append(m.Box("box", min=tuple(c), max=tuple(c + rng.uniform(0, 0.4, 3))))
    return _scene(objs)


def _cast(A, packed, O, D, tmax=np.inf):
    n = len(O)
    cnt = stats.new(1)[0]
    out = cast(A, packed.arrays, np.ascontiguousarray(O, dtype=float),
               np.ascontiguousarray(D, dtype=float), np.zeros(n), np.full(n, tmax), False,
               False, cnt)
    return out, cnt


def test_heuristic_resolution_is_lambda_n_cubes():
    res = grid.heuristic_resolution(np.array([2.0, 2.0, 2.0]), 1000, 4.0)
    assert list(res) == [16, 16, 16]  # 4096 = 4 * 1000 rounded to a cube
    res = grid.heuristic_resolution(np.array([4.0, 2.0, 1.0]), 1000, 4.0)
    assert 2000 <= np.prod(res) <= 8000
    assert res[0] == 2 * res[1] == 4 * res[2]  # cells stay cubes


def test_heuristic_resolution_of_a_flat_scene_is_two_dimensional():
    res = grid.heuristic_resolution(np.array([1.0, 1e-9, 1.0]), 400, 4.0)
    assert res[1] == 1 and res[0] == res[2] == 40


def test_heuristic_resolution_respects_caps():
    res = grid.heuristic_resolution(np.array([1.0, 1.0, 1.0]), 10**9, 1000.0)
    assert res.max() <= grid.MAX_AXIS and np.prod(res) <= grid.MAX_CELLS


def test_every_cell_holds_exactly_the_primitives_overlapping_it():
    packed = _random_scene(3)
    A = grid.build(packed, grid_lambda=2.0)
    boxes, pids, _, _, _ = padded_boxes(packed)
    lo, cw = A[1][0], A[1][2]
    nx, ny, nz = A[2][0]
    offs, prims = A[5], A[3]
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                c = i + nx * (j + ny * k)
                cmin = lo + cw * np.array([i, j, k])
                cmax = cmin + cw
                overl = np.all((boxes[:, :3] <= cmax) & (boxes[:, 3:] >= cmin), axis=1)
                got = prims[offs[c]:offs[c + 1]]
                assert list(got) == sorted(got)  # the mailbox merge needs sorted lists
                # inclusive comparisons at shared faces may list a primitive in both cells;
                # what must hold: nothing overlapping is missing, nothing far is present
                assert set(pids[overl]) <= set(got) | _on_face(boxes, pids, cmin, cmax)
                inner = np.all((boxes[:, :3] < cmax - 1e-12) & (boxes[:, 3:] > cmin + 1e-12),
                               axis=1)
                assert set(pids[inner]) <= set(got)
                far = ~np.all((boxes[:, :3] <= cmax + 1e-9) & (boxes[:, 3:] >= cmin - 1e-9),
                              axis=1)
                assert not set(pids[far]) & set(got)


def _on_face(boxes, pids, cmin, cmax):
    touch = np.any(np.isclose(boxes[:, :3], cmax, rtol=0, atol=1e-12)
                   | np.isclose(boxes[:, 3:], cmin, rtol=0, atol=1e-12), axis=1)
    return set(pids[touch])


def test_references_are_counted_once_per_overlapped_cell():
    packed = _scene([m.Box("box", min=(0, 0, 0), max=(4, 1, 1)),
                     m.Sphere("sphere", center=(0.5, 0.5, 0.5), radius=0.1)])
    A = grid.build(packed, grid_resolution=(4, 1, 1))
    # the long box spans the four cells; the small sphere only the first
    assert list(np.diff(A[5])) == [2, 1, 1, 1]
    assert grid.describe(A)["references"] == 5


def test_walk_visits_cells_in_order_and_stops_after_the_hit():
    # ten small boxes in a row along x, one per cell; a speck widens the grid to y = -0.01
    packed = _scene([m.Box("box", min=(i + 0.25, 0.25, 0.25), max=(i + 0.75, 0.75, 0.75))
                     for i in range(10)] + [m.Sphere("sphere", center=(5, 0, 0.5), radius=0.01)])
    A = grid.build(packed, grid_resolution=(10, 1, 1))
    (t, pid, _), cnt = _cast(A, packed, [[-1.0, 0.5, 0.5]], [[1.0, 0.0, 0.0]])
    assert pid[0] == 0 and t[0] == pytest.approx(1.25)
    # closest: one cell; any-hit: one cell
    assert cnt[stats.NODES] == 2
    (t, pid, blk), cnt = _cast(A, packed, [[-1.0, 0.1, 0.5]], [[1.0, 0.0, 0.0]])
    assert pid[0] == -1 and blk[0] == -1
    assert cnt[stats.NODES] == 20  # a miss walks all ten cells, twice
    # backwards, from inside the last box
    (t, pid, _), _ = _cast(A, packed, [[9.5, 0.5, 0.5]], [[-1.0, 0.0, 0.0]])
    assert pid[0] == 9 and t[0] == pytest.approx(0.25)


def test_mailbox_tests_a_spanning_primitive_once():
    packed = _scene([m.Box("box", min=(0, 0, 0), max=(8, 1, 1))])
    A = grid.build(packed, grid_resolution=(8, 1, 1))
    # a ray inside the box along its length, tmax before the exit: a miss crossing 8 cells
    n = 1
    cnt = stats.new(1)[0]
    cast(A, packed.arrays, np.array([[0.1, 0.5, 0.5]]), np.array([[1.0, 0.0, 0.0]]),
         np.zeros(n), np.full(n, 7.0), False, False, cnt)
    assert cnt[stats.NODES] == 16
    assert cnt[stats.TESTS] == 2  # once per query, not once per cell


def test_unbounded_primitives_only():
    packed = _scene([m.Plane("plane", point=(0, 0, 0), normal=(0, 1, 0))])
    A = grid.build(packed)
    (t, pid, blk), _ = _cast(A, packed, [[0.0, 1.0, 0.0]], [[0.0, -1.0, 0.0]])
    assert pid[0] == 0 and t[0] == 1.0 and blk[0] == 0


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "4", True])
def test_bad_lambda_is_a_scene_error(bad):
    with pytest.raises(SceneError, match="grid_lambda: must be a number > 0"):
        grid.build(_random_scene(0, 5), grid_lambda=bad)


@pytest.mark.parametrize("bad", [0, (2, 2), (1, 2, 0), "a,b,c", 1.5, grid.MAX_AXIS + 1,
                                 (4096, 4096, 4096)])
def test_bad_resolution_is_a_scene_error(bad):
    with pytest.raises(SceneError, match="grid_resolution"):
        grid.build(_random_scene(0, 5), grid_resolution=bad)


@pytest.mark.parametrize("value, expect", [(5, [5, 5, 5]), ((2, 3, 4), [2, 3, 4]),
                                           ("2x3x4", [2, 3, 4]), ("2,3,4", [2, 3, 4]),
                                           ("7", [7, 7, 7]), (np.array([1, 2, 3]), [1, 2, 3])])
def test_explicit_resolution(value, expect):
    A = grid.build(_random_scene(0, 5), grid_resolution=value)
    assert grid.describe(A)["resolution"] == expect
    assert grid.describe(A)["lambda"] is None


def test_options_of_other_accelerators_are_ignored():
    packed = _random_scene(1, 20)
    A = grid.build(packed, leaf_size=4, bins=12, max_prims=2, octree_depth=3)
    B = grid.build(packed)
    assert A[0] == GRID
    assert all(np.array_equal(a, b) for a, b in zip(A[1:], B[1:], strict=True))


def test_describe():
    d = grid.describe(grid.build(_random_scene(2, 50)))
    assert d["kind"] == "grid" and d["cells"] == np.prod(d["resolution"])
    assert d["lambda"] == grid.GRID_LAMBDA
    assert 0.5 * grid.GRID_LAMBDA * 50 <= d["cells"] <= 2 * grid.GRID_LAMBDA * 50
    assert d["references"] >= 50 and d["memory_bytes"] > 0
