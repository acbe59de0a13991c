"""Standard normals drawn inside numba kernels, one independent stream per row.

A large vector env needs about 15 normals per env and step (61,440 at 4096 envs). Drawing them
through numpy's ``Generator`` from numba costs about 13 ns each on these cores; drawing them
inline costs a few. Each row keeps its own 64-bit state (SplitMix64, Steele, Lea and Flood,
"Fast splittable pseudorandom number generators", OOPSLA 2014; it passes BigCrush), and the
uniform bits become normals by the 256-layer ziggurat of Marsaglia and Tsang ("The Ziggurat
Method for Generating Random Variables", J. Stat. Softw. 5(8), 2000), in the 52-bit form numpy
uses. A row's numbers depend only on its own state, so a parallel loop over rows gives the same
numbers on any number of threads.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_S8, _S1 = np.uint64(8), np.uint64(1)
_LOW8, _LOW52 = np.uint64(0xFF), np.uint64(0x000FFFFFFFFFFFFF)
_TO_UNIT = 2.0 ** -53

#: right edge of the ziggurat's base layer for 256 layers (Marsaglia and Tsang, 2000)
ZIGGURAT_R = 3.6541528853610088


def _ziggurat_tables(r: float = ZIGGURAT_R, layers: int = 256) -> tuple[np.ndarray, ...]:
    """``(ki, wi, fi)``: acceptance bounds (52-bit integers), layer widths per unit of the
    52-bit draw, and the density at each layer's edge (unnormalised ``exp(-x^2 / 2)``)."""
    m = 2.0 ** 52
    # the area of every layer: the base layer's rectangle plus the tail beyond r
    v = r * math.exp(-0.5 * r * r) + math.sqrt(math.pi / 2) * math.erfc(r / math.sqrt(2))
    ki = np.zeros(layers, dtype=np.uint64)
    wi, fi = np.zeros(layers), np.zeros(layers)
    q = v / math.exp(-0.5 * r * r)
    ki[0] = np.uint64((r / q) * m)
    wi[0], wi[layers - 1] = q / m, r / m
    fi[0], fi[layers - 1] = 1.0, math.exp(-0.5 * r * r)
    dn = tn = r
    for i in range(layers - 2, 0, -1):
        dn = math.sqrt(-2.0 * math.log(v / dn + math.exp(-0.5 * dn * dn)))
        ki[i + 1] = np.uint64((dn / tn) * m)
        tn = dn
        fi[i] = math.exp(-0.5 * dn * dn)
        wi[i] = dn / m
    return ki, wi, fi


_KI, _WI, _FI = _ziggurat_tables()


@njit(cache=True, inline="always")
def _next_u64(state, b):
    """The next 64 random bits of row ``b``'s SplitMix64 stream (``state`` uint64 (B,))."""
    s = state[b] + _GOLDEN
    state[b] = s
    z = (s ^ (s >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@njit(cache=True, inline="always")
def _next_unit(state, b):
    """A uniform draw in [0, 1) from row ``b``'s stream."""
    return float(_next_u64(state, b) >> _S11) * _TO_UNIT


@njit(cache=True, inline="always")  # (a call per draw would cost more than the draw)
def standard_normal_row(state, b, ki, wi, fi):
    """One standard normal from row ``b``'s stream (the ziggurat; 98.5 % of draws take one
    64-bit number and no transcendental function)."""
    while True:
        r = _next_u64(state, b)
        idx = np.int64(r & _LOW8)
        r = r >> _S8
        rabs = (r >> _S1) & _LOW52
        # the sign from the next bit, without a branch (it is a coin flip: unpredictable)
        x = float(rabs) * wi[idx] * (1.0 - 2.0 * float(r & _S1))
        if rabs < ki[idx]:
            break
        if idx == 0:  # the tail beyond r (Marsaglia's exponential method)
            while True:
                xx = -math.log1p(-_next_unit(state, b)) / ZIGGURAT_R
                yy = -math.log1p(-_next_unit(state, b))
                if yy + yy > xx * xx:
                    break
            x = -(ZIGGURAT_R + xx) if ((rabs >> _S8) & _S1) else ZIGGURAT_R + xx
            break
        if (fi[idx - 1] - fi[idx]) * _next_unit(state, b) + fi[idx] < math.exp(-0.5 * x * x):
            break
    return x


@njit(cache=True, parallel=True)
def fill_normals_by_row(state, out, ki, wi, fi):
    """Fill every row ``b`` of ``out`` (B, k) with normals from its own stream ``state[b]``,
    rows in parallel."""
    for b in prange(out.shape[0]):
        for j in range(out.shape[1]):
            out[b, j] = standard_normal_row(state, b, ki, wi, fi)


def row_streams(rng: np.random.Generator, num_rows: int) -> np.ndarray:
    """Initial states of ``num_rows`` streams drawn from ``rng`` (row i's state is the i-th
    64-bit draw, so it does not depend on ``num_rows``)."""
    return rng.bit_generator.random_raw(num_rows).astype(np.uint64)


def fill_normals(state: np.ndarray, out: np.ndarray) -> None:
    """:func:`fill_normals_by_row` with the module's ziggurat tables."""
    fill_normals_by_row(state, out, _KI, _WI, _FI)
