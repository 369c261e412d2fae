"""What each learned basis encodes: ocular balance, interocular match and disparity, orientation.

A basis is a 2 p^2 vector [left; right] of two p x p halves. For each basis:

- ``balance`` = (|R|^2 - |L|^2) / (|L|^2 + |R|^2): -1 left eye only, 0 both alike, +1
  right eye only;
- ``match`` and ``disparity_px``: the best zero-mean normalised correlation of the right
  half with the left half shifted horizontally by d (over the columns both cover; |d| <=
  ``max_shift`` and within half the basis's dominant horizontal period, 0 for horizontal
  stripes), and that d refined by a parabola: right(x) ~ left(x - d), the right half
  shows the left half's pattern d px further right (pixels of the scale);
- ``vertical_match`` and ``vertical_disparity_px``: the same along the rows, right(y) ~
  left(y - d): positive when the right half shows the pattern lower (0 for vertical
  stripes);
- ``orientation_deg`` and ``coherence``: the orientation of the stripes from the
  structure tensor of both halves' gradients, in image coordinates (x right, y down: 0
  horizontal, 45 running from top left to bottom right, 90 vertical, 135 from bottom
  left to top right), and how oriented the basis is (0 isotropic, 1 a pure grating);
- ``rotation_deg``: the right half's stripe orientation minus the left half's, in
  [-90, 90) (positive: turned clockwise on the screen), where both halves are oriented
  (NaN elsewhere).

A basis with no energy has no balance (NaN) and counts as none of these. The summary
counts a basis as binocular when |balance| < 0.5 (neither eye has more than
three times the other's energy), matched when binocular with match >= 0.7, oriented when
coherence >= 0.5, shifted when matched with |disparity| >= 1 px, and vertically shifted
when binocular with a vertical match >= 0.7 at |vertical disparity| >= 1 px; it gives
the median rotation of the binocular bases whose halves are both oriented.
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
    vertical_match: np.ndarray
    vertical_disparity_px: np.ndarray
    rotation_deg: np.ndarray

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

    @property
    def vertically_matched(self) -> np.ndarray:
        mask: np.ndarray = self.binocular & (self.vertical_match >= MATCHED)
        return mask

    @property
    def vertically_shifted(self) -> np.ndarray:
        mask: np.ndarray = (self.vertically_matched
                            & (np.abs(self.vertical_disparity_px) >= SHIFTED_PX))
        return mask

    @property
    def rotated(self) -> np.ndarray:
        """Binocular bases whose halves are both oriented (their rotation is measured)."""
        mask: np.ndarray = self.binocular & np.isfinite(self.rotation_deg)
        return mask

    def summary(self) -> dict[str, float]:
        """Fractions of the bases that are binocular, matched, oriented, shifted; spreads."""
        matched = self.disparity_px[self.matched]
        out = {"bases": float(self.balance.size),
               "binocular": float(self.binocular.mean()),
               "matched": float(self.matched.mean()),
               "oriented": float(self.oriented.mean()),
               "shifted": float(self.shifted.mean()),
               "vshifted": float(self.vertically_shifted.mean()),
               "vertical_of_oriented": _fraction(
                   np.abs(self.orientation_deg[self.oriented] - 90.0) < 22.5)}
        rotation = self.rotation_deg[self.rotated]
        if rotation.size:
            out["rotation_deg"] = float(np.median(rotation))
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
    vertical_match, vertical_disparity = _interocular_match(
        left.transpose(0, 2, 1), right.transpose(0, 2, 1), max_shift)
    left_tensor, right_tensor = _structure_tensor(left), _structure_tensor(right)
    orientation, coherence = _orientation(*(a + b for a, b in zip(left_tensor, right_tensor,
                                                                  strict=True)))
    left_orientation, left_coherence = _orientation(*left_tensor)
    right_orientation, right_coherence = _orientation(*right_tensor)
    rotation = np.mod(right_orientation - left_orientation + 90.0, 180.0) - 90.0
    rotation[(left_coherence < ORIENTED) | (right_coherence < ORIENTED)] = np.nan
    return BasisTuning(balance, match, disparity, orientation, coherence, vertical_match,
                       vertical_disparity, rotation)


def _interocular_match(left: np.ndarray, right: np.ndarray,
                       max_shift: int) -> tuple[np.ndarray, np.ndarray]:
    """Best correlation of right(x) with left(x - d) over d, and the refined best d.

    Each shift is scored over the columns both halves cover. A pattern that repeats is
    matched only within half its dominant horizontal period (the shift of a grating is
    known modulo its period): |d| <= min(max_shift, period / 2), and d = 0 for a basis
    with no horizontal variation (horizontal stripes carry no horizontal disparity).
    Given transposed halves, it measures along the rows.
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


#: Scharr's smoothing across the derivative: a nearly isotropic gradient on a small patch.
SCHARR = np.array([3.0, 10.0, 3.0]) / 16.0


def _gradients(half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(d/dx, d/dy) of each patch by Scharr's kernels (edges replicated)."""
    padded = np.pad(half, ((0, 0), (1, 1), (1, 1)), mode="edge")
    dx = (padded[:, :, 2:] - padded[:, :, :-2]) / 2.0
    dy = (padded[:, 2:, :] - padded[:, :-2, :]) / 2.0
    gx = sum(w * dx[:, k:k + half.shape[1], :] for k, w in enumerate(SCHARR))
    gy = sum(w * dy[:, :, k:k + half.shape[2]] for k, w in enumerate(SCHARR))
    return gx, gy


def _structure_tensor(half: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Jxx, Jyy, Jxy) of each patch: Scharr gradients weighted by a centred Gaussian
    (sigma 5/16 of the patch side). On 8 px Gabors of periods 4-8 px the orientation
    comes out within 0.4 deg at any angle (plain central differences over the square
    patch: within 7 deg, pulled to the diagonals)."""
    patch = half.shape[1]
    y, x = np.mgrid[0:patch, 0:patch] - (patch - 1) / 2.0
    window = np.exp(-(x ** 2 + y ** 2) / (2.0 * (5.0 * patch / 16.0) ** 2))
    gx, gy = _gradients(half)
    return ((window * gx * gx).sum(axis=(1, 2)), (window * gy * gy).sum(axis=(1, 2)),
            (window * gx * gy).sum(axis=(1, 2)))


def _orientation(jxx: np.ndarray, jyy: np.ndarray,
                 jxy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stripe orientation (deg, [0, 180), 90 = vertical) and coherence in [0, 1] of a
    structure tensor."""
    trace = jxx + jyy
    spread = np.sqrt((jxx - jyy) ** 2 + 4.0 * jxy ** 2)
    coherence = np.divide(spread, trace, out=np.zeros_like(trace), where=trace > 0)
    gradient_deg = 0.5 * np.degrees(np.arctan2(2.0 * jxy, jxx - jyy))
    return np.mod(gradient_deg + 90.0, 180.0), coherence


def write_tuning(directory: Path, dictionaries: Sequence[tuple[str, np.ndarray]],
                 patch: int) -> Path:
    """``bases_tuning.json``: each scale's summary (its figure: :func:`plot_tuning`)."""
    summary = {name: {key: round(value, 4) for key, value in
                      basis_tuning(d, patch).summary().items()}
               for name, d in dictionaries}
    data_path = directory / "bases_tuning.json"
    data_path.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return data_path


def plot_tuning(path: Path, dictionaries: Sequence[tuple[str, np.ndarray]],
                patch: int) -> Path:
    """``path`` (a PNG): each scale's histograms of ocular balance, interocular shift,
    orientation and rotation."""
    _plot(path, [(name, basis_tuning(d, patch)) for name, d in dictionaries])
    return path


def _plot(path: Path, tunings: Sequence[tuple[str, BasisTuning]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(len(tunings), 4, figsize=(14, 3.0 * len(tunings)),
                                squeeze=False)
    for row, (name, tuning) in zip(axes, tunings, strict=True):
        balance = tuning.balance[np.isfinite(tuning.balance)]
        row[0].hist(balance, bins=np.linspace(-1, 1, 21), color="0.4")
        row[0].set_title(f"{name}: ocular balance", fontsize=10)
        row[0].set_xlabel("-1 left eye only, +1 right eye only")
        row[0].set_ylabel("bases")
        shifts = np.arange(-4.25, 4.5, 0.5)
        horizontal = tuning.disparity_px[tuning.matched]
        vertical = tuning.vertical_disparity_px[tuning.vertically_matched]
        row[1].hist(horizontal, bins=shifts, color="tab:blue", alpha=0.7,
                    label=f"horizontal ({horizontal.size} matched)")
        row[1].hist(vertical, bins=shifts, color="tab:orange", histtype="step", linewidth=1.5,
                    label=f"vertical ({vertical.size} matched)")
        row[1].set_title(f"{name}: interocular shift", fontsize=10)
        row[1].set_xlabel("right half against left (px of the scale)")
        row[1].legend(fontsize=8)
        row[2].hist(tuning.orientation_deg[tuning.oriented], bins=np.arange(0, 181, 15),
                    color="tab:green")
        row[2].set_title(f"{name}: orientation of the {int(tuning.oriented.sum())} oriented",
                         fontsize=10)
        row[2].set_xlabel("stripes (deg, 0 horizontal, 90 vertical)")
        rotation = tuning.rotation_deg[tuning.rotated]
        row[3].hist(rotation, bins=np.arange(-45, 46, 5), color="tab:purple")
        row[3].set_title(f"{name}: rotation of the right half ({rotation.size})", fontsize=10)
        row[3].set_xlabel("right minus left stripes (deg, + clockwise)")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)
