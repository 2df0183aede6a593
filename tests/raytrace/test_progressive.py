"""A progressive render traces the stratified spp-sample pattern in pieces (sample indices
[begin, end)), adding each piece to running sums: every piece's image is the mean of the
samples so far, and the last one is the whole render bit for bit."""

import numpy as np
import pytest

import scanray
from scanray.job import prepare
from scanray.raytrace.explain import _trace_sample
from scanray.raytrace.record import REC_N
from scanray.view.session import spp_ladder

W, H = 16, 12


def _pieces(spp: int) -> list[tuple[int, int]]:
    ends = spp_ladder(spp)
    return list(zip([0, *ends[:-1]], ends, strict=True))


def _mean_of_samples(job, end: int) -> np.ndarray:
    """Each pixel's mean of samples [0, end), one sample at a time through the kernel's own
    sample function, added in sample order (the slow reference)."""
    trace = _trace_sample(job)
    empty = np.zeros((0, REC_N))
    out = np.zeros((H, W, 3), np.float32)
    for y in range(H):
        for x in range(W):
            s = [0.0, 0.0, 0.0]
            for si in range(end):
                c, _, _ = trace(job.accel, job.packed.arrays, job.cam, job.settings, x, y, si,
                                empty)
                s = [s[k] + c[k] if si else c[k] for k in range(3)]
            out[y, x] = [v * (1.0 / end) for v in s]
    return out


@pytest.mark.parametrize("spp", [16, 5])
def test_pieces_are_means_so_far_and_the_last_is_the_render(spp):
    job = prepare(None, width=W, height=H, spp=spp)
    acc = np.zeros((H, W, 3))
    for piece in _pieces(spp):
        img, aov = job.new_buffers()
        job.run_tiles(job.tiles, img, aov, samples=piece, acc=acc)
        assert np.array_equal(img, _mean_of_samples(job, piece[1])), piece
    assert piece[1] == spp
    whole = scanray.render(width=W, height=H, spp=spp).image
    assert np.array_equal(img, whole)  # bit for bit, not within a tolerance
    assert not np.array_equal(img, _mean_of_samples(job, 1))  # the pieces did add up


def test_a_piece_with_jitter_off_and_another_seed_still_sums_to_the_render():
    opts = dict(width=W, height=H, spp=9, jitter=False, seed=3)
    job = prepare(None, **opts)
    acc = np.zeros((H, W, 3))
    for piece in [(0, 2), (2, 3), (3, 9)]:
        img, aov = job.new_buffers()
        job.run_tiles(job.tiles, img, aov, samples=piece, acc=acc)
    assert np.array_equal(img, scanray.render(**opts).image)


def test_bad_pieces_are_refused():
    job = prepare(None, width=W, height=H, spp=4)
    img, aov = job.new_buffers()
    with pytest.raises(ValueError, match="need acc"):
        job.run_tiles(job.tiles, img, aov, samples=(1, 4))
    for bad in [(0, 5), (2, 2), (-1, 1)]:
        with pytest.raises(ValueError, match="samples"):
            job.run_tiles(job.tiles, img, aov, samples=bad, acc=np.zeros((H, W, 3)))
    with pytest.raises(ValueError, match="acc"):
        job.run_tiles(job.tiles, img, aov, samples=(0, 1), acc=np.zeros((H, W, 3), np.float32))
