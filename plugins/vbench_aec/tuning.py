"""What each learned basis encodes: ocular balance, interocular match and disparity, orientation.

A basis is a 2 p^2 vector [left; right] of two p x p halves. For each basis:

- ``balance`` = (|R|^2 - |L|^2) / (|L|^2 + |R|^2): -1 left eye only, 0 both alike, +1
  right eye only;
- ``match`` and ``disparity_px``: the best zero-mean normalised correlation of the right
  half with the left half shifted horizontally by d (over the columns both cover; |d| <=
  ``max_shift`` and within half the basis's dominant horizontal period, 0 for horizontal
  stripes), and that d refined by a parabola: right(x) ~ left(x - d), the right half
  shows the left half's pattern d px further right (pixels of the scale);
- ``orientation_deg`` and ``coherence``: the orientation of the stripes from the
  structure tensor of both halves' gradients, in image coordinates (x right, y down: 0
  horizontal, 45 running from top left to bottom right, 90 vertical, 135 from bottom
  left to top right), and how oriented the basis is (0 isotropic, 1 a pure grating).

A basis with no energy has no balance (NaN) and counts as none of these. The summary
counts a basis as binocular when |balance| < 0.5 (neither eye has more than
three times the other's energy), matched when binocular with match >= 0.7, oriented when
coherence >= 0.5, and shifted when matched with |disparity| >= 1 px.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BINOCULAR_BALANCE = 0.5
MATCHED = 0.7
ORIENTED = 0.5
SHIFTED_PX = 1.0


@dataclass(frozen=True)
class BasisTuning:
    """Per-basis measures of one dictionary (arrays of length ``bases``)."""

    balance: np.ndarray
    match: np.ndarray
    disparity_px: np.ndarray
    orientation_deg: np.ndarray
    coherence: np.ndarray

    @property
    def binocular(self) -> np.ndarray:
        mask: np.ndarray = np.abs(self.balance) < BINOCULAR_BALANCE
        return mask

    @property
    def matched(self) -> np.ndarray:
        mask: np.ndarray = self.binocular & (self.match >= MATCHED)
        return mask

    @property
    def oriented(self) -> np.ndarray:
        mask: np.ndarray = self.coherence >= ORIENTED
        return mask

    @property
    def shifted(self) -> np.ndarray:
        mask: np.ndarray = self.matched & (np.abs(self.disparity_px) >= SHIFTED_PX)
        return mask

    def summary(self) -> dict[str, float]:
        """Fractions of the bases that are binocular, matched, oriented, shifted; spreads."""
        matched = self.disparity_px[self.matched]
        out = {"bases": float(self.balance.size),
               "binocular": float(self.binocular.mean()),
               "matched": float(self.matched.mean()),
               "oriented": float(self.oriented.mean()),
               "shifted": float(self.shifted.mean()),
               "vertical_of_oriented": _fraction(
                   np.abs(self.orientation_deg[self.oriented] - 90.0) < 22.5)}
        if matched.size:
            out["disparity_abs_median_px"] = float(np.median(np.abs(matched)))
            out["disparity_abs_max_px"] = float(np.abs(matched).max())
        return out


def _fraction(mask: np.ndarray) -> float:
    return float(mask.mean()) if mask.size else 0.0


def basis_tuning(dictionary: np.ndarray, patch: int, max_shift: int = 4) -> BasisTuning:
    """Measure every basis (row) of a bases x 2 patch^2 dictionary."""
    bases = np.asarray(dictionary, dtype=np.float64)
    if bases.ndim != 2 or bases.shape[1] != 2 * patch * patch:
        raise ValueError(f"a dictionary of {patch}x{patch} stereo patches has rows of "
                         f"{2 * patch * patch} values, got shape {bases.shape}")
    if not 0 <= max_shift < patch - 1:
        raise ValueError(f"max_shift must be in [0, {patch - 2}], got {max_shift}")
    left = bases[:, :patch * patch].reshape(-1, patch, patch)
    right = bases[:, patch * patch:].reshape(-1, patch, patch)
    energy_left = (left ** 2).sum(axis=(1, 2))
    energy_right = (right ** 2).sum(axis=(1, 2))
    total = energy_left + energy_right
    balance = np.divide(energy_right - energy_left, total,
                        out=np.full_like(total, np.nan), where=total > 0)  # 0/0: neither
    match, disparity = _interocular_match(left, right, max_shift)
    orientation, coherence = _orientation(left, right)
    return BasisTuning(balance, match, disparity, orientation, coherence)


def _interocular_match(left: np.ndarray, right: np.ndarray,
                       max_shift: int) -> tuple[np.ndarray, np.ndarray]:
    """Best correlation of right(x) with left(x - d) over d, and the refined best d.

    Each shift is scored over the columns both halves cover. A pattern that repeats is
    matched only within half its dominant horizontal period (the shift of a grating is
    known modulo its period): |d| <= min(max_shift, period / 2), and d = 0 for a basis
    with no horizontal variation (horizontal stripes carry no horizontal disparity).
    """
    patch = left.shape[2]
    shifts = np.arange(-max_shift, max_shift + 1)
    scores = np.empty((left.shape[0], shifts.size))
    for column, d in enumerate(shifts):
        if d >= 0:
            a, b = left[:, :, :patch - d], right[:, :, d:]
        else:
            a, b = left[:, :, -d:], right[:, :, :patch + d]
        scores[:, column] = _correlation(a, b)
    reach = _half_period(left, right)
    scores[np.abs(shifts)[None, :] > np.minimum(reach, max_shift)[:, None]] = -np.inf
    best = np.argmax(scores, axis=1)
    match = scores[np.arange(best.size), best]
    disparity = shifts[best].astype(np.float64)
    inner = np.flatnonzero((best > 0) & (best < shifts.size - 1))
    before, at, after = (scores[inner, best[inner] + k] for k in (-1, 0, 1))
    fit = np.isfinite(before) & np.isfinite(after)  # neighbours inside the allowed range
    rows, before, at, after = inner[fit], before[fit], at[fit], after[fit]
    curvature = before - 2.0 * at + after
    peaked = curvature < 0.0
    offset = 0.5 * (before[peaked] - after[peaked]) / curvature[peaked]
    disparity[rows[peaked]] += np.clip(offset, -0.5, 0.5)
    return match, disparity


def _half_period(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Half the horizontal period (px, rounded down) of each basis's strongest frequency."""
    patch = left.shape[2]
    power = (np.abs(np.fft.fft2(left - left.mean(axis=(1, 2), keepdims=True))) ** 2
             + np.abs(np.fft.fft2(right - right.mean(axis=(1, 2), keepdims=True))) ** 2)
    power[:, 0, 0] = 0.0
    peak = np.argmax(power.reshape(power.shape[0], -1), axis=1)
    column = peak % patch
    cycles = np.minimum(column, patch - column)  # cycles across the patch, 0 .. patch / 2
    reach = np.zeros(cycles.shape, dtype=np.int64)
    varying = cycles > 0
    reach[varying] = np.floor(patch / (2.0 * cycles[varying])).astype(np.int64)
    return reach


def _correlation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a - a.mean(axis=(1, 2), keepdims=True)
    b = b - b.mean(axis=(1, 2), keepdims=True)
    norm = np.sqrt((a ** 2).sum(axis=(1, 2)) * (b ** 2).sum(axis=(1, 2)))
    dot = (a * b).sum(axis=(1, 2))
    correlation: np.ndarray = np.divide(dot, norm, out=np.zeros_like(dot), where=norm > 1e-12)
    return correlation


def _orientation(left: np.ndarray, right: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stripe orientation (deg, [0, 180), 90 = vertical) and coherence in [0, 1]."""
    jxx = np.zeros(left.shape[0])
    jyy = np.zeros(left.shape[0])
    jxy = np.zeros(left.shape[0])
    for half in (left, right):
        gy, gx = np.gradient(half, axis=(1, 2))
        jxx += (gx * gx).sum(axis=(1, 2))
        jyy += (gy * gy).sum(axis=(1, 2))
        jxy += (gx * gy).sum(axis=(1, 2))
    trace = jxx + jyy
    spread = np.sqrt((jxx - jyy) ** 2 + 4.0 * jxy ** 2)
    coherence = np.divide(spread, trace, out=np.zeros_like(trace), where=trace > 0)
    gradient_deg = 0.5 * np.degrees(np.arctan2(2.0 * jxy, jxx - jyy))
    return np.mod(gradient_deg + 90.0, 180.0), coherence


def write_tuning(directory: Path, dictionaries: Sequence[tuple[str, np.ndarray]],
                 patch: int) -> list[Path]:
    """``bases_tuning.json`` (each scale's summary) and ``bases_tuning.png`` (histograms)."""
    tunings = [(name, basis_tuning(d, patch)) for name, d in dictionaries]
    summary = {name: {key: round(value, 4) for key, value in tuning.summary().items()}
               for name, tuning in tunings}
    data_path = directory / "bases_tuning.json"
    data_path.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    figure_path = directory / "bases_tuning.png"
    _plot(figure_path, tunings)
    return [figure_path, data_path]


def _plot(path: Path, tunings: Sequence[tuple[str, BasisTuning]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(len(tunings), 3, figsize=(11, 3.0 * len(tunings)),
                                squeeze=False)
    for row, (name, tuning) in zip(axes, tunings, strict=True):
        balance = tuning.balance[np.isfinite(tuning.balance)]
        row[0].hist(balance, bins=np.linspace(-1, 1, 21), color="0.4")
        row[0].set_title(f"{name}: ocular balance", fontsize=10)
        row[0].set_xlabel("-1 left eye only, +1 right eye only")
        row[0].set_ylabel("bases")
        disparity = tuning.disparity_px[tuning.matched]
        row[1].hist(disparity, bins=np.arange(-4.25, 4.5, 0.5), color="tab:blue")
        row[1].set_title(f"{name}: disparity of the {disparity.size} matched", fontsize=10)
        row[1].set_xlabel("right half against left (px of the scale)")
        row[2].hist(tuning.orientation_deg[tuning.oriented], bins=np.arange(0, 181, 15),
                    color="tab:green")
        row[2].set_title(f"{name}: orientation of the {int(tuning.oriented.sum())} oriented",
                         fontsize=10)
        row[2].set_xlabel("stripes (deg, 0 horizontal, 90 vertical)")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
