"""Basis tuning: ocular balance, interocular match and disparity, orientation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vbench_aec.tuning import basis_tuning, plot_tuning, write_tuning

PATCH = 8


def gabor(shift: float = 0.0, stripes_deg: float = 90.0, period: float = 4.0,
          down: float = 0.0) -> np.ndarray:
    """An 8x8 Gabor whose stripes run at ``stripes_deg`` (90: vertical), moved right by
    ``shift`` and down by ``down``."""
    y, x = np.mgrid[0:PATCH, 0:PATCH].astype(float)
    x = x - 3.5 - shift
    y = y - 3.5 - down
    normal = np.radians(stripes_deg - 90.0)  # the direction across the stripes
    across = x * np.cos(normal) + y * np.sin(normal)
    return np.exp(-(x ** 2 + y ** 2) / 8.0) * np.cos(2.0 * np.pi * across / period)


def stereo(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    basis = np.concatenate([left.ravel(), right.ravel()])
    return basis / np.linalg.norm(basis)


@pytest.mark.parametrize(("shift", "period"), [(-2.0, 4.0), (-1.0, 4.0), (0.0, 4.0), (1.0, 4.0),
                                             (2.0, 8.0), (3.0, 8.0), (-3.0, 8.0)])
def test_a_shifted_pair_shows_its_disparity(shift: float, period: float) -> None:
    """Within half the grating's period (beyond it the shift is ambiguous)."""
    tuning = basis_tuning(stereo(gabor(period=period), gabor(shift, period=period))[None],
                          PATCH)
    assert tuning.disparity_px[0] == pytest.approx(shift, abs=0.2)
    assert tuning.match[0] > 0.99 and abs(tuning.balance[0]) < 0.2  # the shift crops it
    assert bool(tuning.matched[0]) and bool(tuning.shifted[0]) == (abs(shift) >= 1)


def test_sub_pixel_shifts_are_refined() -> None:
    tuning = basis_tuning(stereo(gabor(period=6.0), gabor(0.5, period=6.0))[None], PATCH)
    assert 0.2 < tuning.disparity_px[0] < 0.8


@pytest.mark.parametrize("stripes", [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0,
                                     135.0, 150.0, 165.0])
@pytest.mark.parametrize("period", [4.0, 8.0])
def test_orientation_is_that_of_the_stripes(stripes: float, period: float) -> None:
    """At any angle, not only where the pixel grid is symmetric."""
    basis = stereo(gabor(stripes_deg=stripes, period=period),
                   gabor(stripes_deg=stripes, period=period))
    tuning = basis_tuning(basis[None], PATCH)
    difference = (tuning.orientation_deg[0] - stripes + 90.0) % 180.0 - 90.0
    assert abs(difference) < 1.0
    assert tuning.coherence[0] > 0.6


@pytest.mark.parametrize("period", [3.0, 4.0])
def test_a_fine_grating_seen_alike_is_not_read_one_period_off(period: float) -> None:
    """A grating repeats within the search range; the uncovered columns decide for d = 0."""
    x = np.arange(PATCH, dtype=float)
    grating = np.tile(np.cos(2.0 * np.pi * x / period), (PATCH, 1))
    noise = np.random.default_rng(1).normal(0.0, 0.1, (20, 2, PATCH, PATCH))
    bases = np.stack([stereo(grating + n[0], grating + n[1]) for n in noise])
    tuning = basis_tuning(bases, PATCH)
    assert np.all(np.abs(tuning.disparity_px) < 0.5) and not tuning.shifted.any()


def test_horizontal_stripes_have_no_horizontal_disparity() -> None:
    stripes = gabor(stripes_deg=0.0)
    tuning = basis_tuning(stereo(stripes, stripes)[None], PATCH)
    assert tuning.disparity_px[0] == 0.0 and tuning.match[0] > 0.99


@pytest.mark.parametrize("down", [-2.0, -1.0, 0.0, 1.0, 2.0])
def test_a_pair_shifted_vertically_shows_its_vertical_disparity(down: float) -> None:
    """As under a tilt of the right camera; horizontal stripes show no horizontal shift."""
    left, right = gabor(stripes_deg=0.0), gabor(stripes_deg=0.0, down=down)
    tuning = basis_tuning(stereo(left, right)[None], PATCH)
    assert tuning.vertical_disparity_px[0] == pytest.approx(down, abs=0.2)
    assert tuning.vertical_match[0] > 0.99 and tuning.disparity_px[0] == 0.0
    assert bool(tuning.vertically_shifted[0]) == (abs(down) >= 1)


def test_vertical_stripes_have_no_vertical_disparity() -> None:
    tuning = basis_tuning(stereo(gabor(), gabor(2.0, period=8.0))[None], PATCH)
    assert tuning.vertical_disparity_px[0] == 0.0 and not tuning.vertically_shifted[0]


@pytest.mark.parametrize("turn", [-15.0, 0.0, 10.0])
def test_a_right_half_turned_shows_its_rotation(turn: float) -> None:
    """As under a roll of the right camera; positive is clockwise on the screen."""
    for stripes in (30.0, 90.0, 150.0):
        left, right = gabor(stripes_deg=stripes), gabor(stripes_deg=stripes + turn)
        tuning = basis_tuning(stereo(left, right)[None], PATCH)
        assert tuning.rotation_deg[0] == pytest.approx(turn, abs=1.0)


def test_halves_without_stripes_have_no_rotation() -> None:
    blob = np.exp(-((np.mgrid[0:PATCH, 0:PATCH] - 3.5) ** 2).sum(axis=0) / 4.0)
    tuning = basis_tuning(stereo(blob, gabor())[None], PATCH)
    assert np.isnan(tuning.rotation_deg[0])
    assert "rotation_deg" not in basis_tuning(stereo(blob, blob)[None], PATCH).summary()


def test_an_empty_basis_counts_as_nothing() -> None:
    tuning = basis_tuning(np.zeros((1, 2 * PATCH * PATCH)), PATCH)
    assert np.isnan(tuning.balance[0]) and tuning.match[0] == 0.0
    assert not (tuning.binocular | tuning.matched | tuning.oriented | tuning.shifted
                | tuning.vertically_shifted).any()


def test_one_eyed_bases_are_not_binocular() -> None:
    flat = np.zeros((PATCH, PATCH))
    tuning = basis_tuning(np.stack([stereo(gabor(), flat), stereo(flat, gabor())]), PATCH)
    np.testing.assert_allclose(tuning.balance, [-1.0, 1.0])
    assert not tuning.binocular.any() and not tuning.matched.any()


def test_noise_is_neither_matched_nor_oriented() -> None:
    rng = np.random.default_rng(0)
    noise = rng.uniform(-0.5, 0.5, (288, 2 * PATCH * PATCH))
    summary = basis_tuning(noise, PATCH).summary()
    assert summary["binocular"] > 0.9  # balanced energy alone says little
    assert summary["matched"] < 0.02 and summary["oriented"] < 0.05
    assert summary["vshifted"] < 0.02


def test_bad_shapes_are_refused() -> None:
    with pytest.raises(ValueError, match="rows of 128 values"):
        basis_tuning(np.zeros((3, 100)), PATCH)
    with pytest.raises(ValueError, match="max_shift"):
        basis_tuning(np.zeros((3, 128)), PATCH, max_shift=7)


def test_the_summary_and_figure_are_written(tmp_path: Path) -> None:
    bases = np.stack([stereo(gabor(), gabor(s)) for s in (-2.0, 0.0, 1.0, 2.0)])
    data = write_tuning(tmp_path, [("fine", bases)], PATCH)
    figure = plot_tuning(tmp_path / "tuning.png", [("fine", bases)], PATCH)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads(data.read_text())["fine"]
    assert summary["matched"] == 1.0 and summary["shifted"] == 0.75
    assert summary["disparity_abs_max_px"] == pytest.approx(2.0, abs=0.1)
    assert summary["vshifted"] == 0.0 and summary["rotation_deg"] == pytest.approx(0.0, abs=1.0)
