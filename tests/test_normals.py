"""The in-kernel normals of large vector envs (coni_gym._normals): the right distribution, the
exact SplitMix64 and ziggurat arithmetic, and rows that depend only on their own stream."""

import math

import numpy as np
from scipy import stats

from coni_gym import _normals as N

_MASK = (1 << 64) - 1


def _splitmix_py(s: int) -> tuple[int, int]:
    """SplitMix64 in Python integers: (new state, output)."""
    s = (s + 0x9E3779B97F4A7C15) & _MASK
    z = ((s ^ (s >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK
    return s, z ^ (z >> 31)


def _ziggurat_py(s: int) -> tuple[int, float]:
    """One draw of the same ziggurat in Python (the reference for the numba arithmetic)."""
    ki, wi, fi = N._KI, N._WI, N._FI
    while True:
        s, r = _splitmix_py(s)
        idx = r & 0xFF
        r >>= 8
        rabs = (r >> 1) & 0x000FFFFFFFFFFFFF
        x = float(rabs) * wi[idx] * (1.0 - 2.0 * (r & 1))
        if rabs < int(ki[idx]):
            return s, x
        if idx == 0:
            while True:
                s, u1 = _splitmix_py(s)
                s, u2 = _splitmix_py(s)
                xx = -math.log1p(-(u1 >> 11) * 2.0 ** -53) / N.ZIGGURAT_R
                yy = -math.log1p(-(u2 >> 11) * 2.0 ** -53)
                if yy + yy > xx * xx:
                    return s, (-(N.ZIGGURAT_R + xx) if (rabs >> 8) & 1 else N.ZIGGURAT_R + xx)
        s, u = _splitmix_py(s)
        if (fi[idx - 1] - fi[idx]) * ((u >> 11) * 2.0 ** -53) + fi[idx] < math.exp(-0.5 * x * x):
            return s, x


def test_kernel_draws_equal_the_python_reference():
    state = N.row_streams(np.random.default_rng(7), 3)
    start = [int(v) for v in state]
    out = np.zeros((3, 400))
    N.fill_normals(state, out)
    for b in range(3):
        s, ref = start[b], []
        for _ in range(400):
            s, x = _ziggurat_py(s)
            ref.append(x)
        np.testing.assert_array_equal(out[b], ref)
        assert int(state[b]) == s  # the stream advanced by exactly the draws made


def test_draws_are_standard_normal():
    state = N.row_streams(np.random.default_rng(0), 4096)
    out = np.zeros((4096, 250))
    N.fill_normals(state, out)
    x = out.ravel()
    assert abs(x.mean()) < 0.005 and abs(x.std() - 1.0) < 0.005
    assert abs(stats.kurtosis(x)) < 0.03
    assert stats.kstest(x, "norm").pvalue > 1e-3
    # the tail beyond the base layer (drawn by its own method) has its share: 2.6e-4
    tail = (np.abs(x) > N.ZIGGURAT_R).mean() / (2 * stats.norm.sf(N.ZIGGURAT_R))
    assert 0.75 < tail < 1.25
    # and the rows are independent streams, not copies
    assert abs(np.corrcoef(out[0], out[1])[0, 1]) < 0.3


def test_a_row_depends_only_on_its_own_stream():
    state = N.row_streams(np.random.default_rng(3), 64)
    few = state[:5].copy()
    out_all, out_few = np.zeros((64, 15), dtype=np.float32), np.zeros((5, 15), dtype=np.float32)
    N.fill_normals(state, out_all)
    N.fill_normals(few, out_few)
    np.testing.assert_array_equal(out_all[:5], out_few)
    # row i's starting state is the generator's i-th draw, whatever the number of rows
    np.testing.assert_array_equal(N.row_streams(np.random.default_rng(3), 5),
                                  N.row_streams(np.random.default_rng(3), 64)[:5])
