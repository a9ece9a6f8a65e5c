"""The project's two error metrics (docs/results.md, airlight_core::metrics), in numpy.

- Per pixel: e = max_c |x_c - r_c| / max_c r_c (the worst channel against the reference pixel's
  brightest), over the pixels whose max_c r_c exceeds 1e-3 of the reference's 99th percentile
  of it (the rest are negligible); reported as sqrt(mean(e²)), the 99th percentile and the max.
- Energy-weighted: ||x - r|| / ||r||, L2 over every channel of every pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NEGLIGIBLE = 1e-3


def _percentile(sorted_values: np.ndarray, q: float) -> float:
    if len(sorted_values) == 0:
        return 0.0
    return float(sorted_values[int(round((len(sorted_values) - 1) * q))])


@dataclass
class Errors:
    relative_rmse: float
    p99: float
    max: float
    energy: float
    pixels: int

    def row(self) -> str:
        return f"{self.energy:.2e} / {self.relative_rmse:.2e} (p99 {self.p99:.2e}, max {self.max:.2e})"


def compare(test: np.ndarray, reference: np.ndarray) -> Errors:
    if test.shape != reference.shape:
        raise ValueError(f"images differ in size: {test.shape} and {reference.shape}")
    bright = reference.max(axis=-1).reshape(-1)
    floor = NEGLIGIBLE * _percentile(np.sort(bright), 0.99)
    keep = (bright > floor) & (bright > 0)
    e = np.abs(test - reference).max(axis=-1).reshape(-1)[keep] / bright[keep]
    e.sort()
    norm = float(np.sqrt(np.sum(reference**2)))
    diff = float(np.sqrt(np.sum((test - reference) ** 2)))
    energy = 0.0 if diff == 0 else (diff / norm if norm > 0 else float("inf"))
    rmse = float(np.sqrt(np.mean(e**2))) if len(e) else 0.0
    return Errors(rmse, _percentile(e, 0.99), float(e[-1]) if len(e) else 0.0, energy, int(len(e)))
