"""Experiments: (r, v, omega) sweeps on Ray and the paper's figures."""
