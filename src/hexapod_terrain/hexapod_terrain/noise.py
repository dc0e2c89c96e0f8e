"""Smooth random fields for terrain elevation (numpy only, deterministic from a Generator)."""

from __future__ import annotations

import numpy as np


def _gaussian_matrix(size: int, padded: int, sigma: float) -> np.ndarray:
    """Return the ``(size, padded)`` matrix that smooths a padded axis and crops it to ``size``."""
    pad = (padded - size) // 2
    out = np.arange(size)[:, None] + pad
    taps = np.arange(padded)[None, :]
    weights = np.exp(-0.5 * ((out - taps) / sigma) ** 2)
    return weights / weights.sum(axis=1, keepdims=True)


def smooth_field(rng: np.random.Generator, shape: tuple[int, int], *,
                 correlation_cells: float) -> np.ndarray:
    """Return a smooth random field of ``shape`` scaled so that its peak magnitude is 1.

    White noise is blurred by a Gaussian of standard deviation ``correlation_cells``; the
    noise is drawn on a grid padded by three sigmas so that the edges are as rough as the
    middle.
    """
    rows, cols = int(shape[0]), int(shape[1])
    if rows <= 0 or cols <= 0:
        raise ValueError(f'smooth_field: shape must be positive, got {shape!r}')
    sigma = max(float(correlation_cells), 1e-6)
    pad = int(np.ceil(3 * sigma))
    white = rng.standard_normal((rows + 2 * pad, cols + 2 * pad))
    # A separable blur as two matrix products: exact, fast at these sizes, and scipy-free.
    field = (_gaussian_matrix(rows, rows + 2 * pad, sigma) @ white
             @ _gaussian_matrix(cols, cols + 2 * pad, sigma).T)
    field -= field.mean()
    peak = float(np.abs(field).max())
    return field / peak if peak > 0 else field
