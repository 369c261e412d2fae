"""Matching pursuit against a direct reference; merging, residuals, features, basis learning."""

from __future__ import annotations

import itertools

import numba
import numpy as np
import pytest

from vbench_aec.coder import SparseCoder
from vbench_aec.pursuit import (
    _transpose,
    learn_atoms,
    matching_pursuit,
    summarise,
    update_gram,
)


def dictionary(atoms: int, dims: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    phi = rng.uniform(-0.5, 0.5, (atoms, dims))
    return (phi / np.linalg.norm(phi, axis=1, keepdims=True)).astype(np.float32)


def direct_pursuit(x: np.ndarray, phi: np.ndarray, steps: int) -> tuple[list[int], np.ndarray,
                                                                         list[float]]:
    """Plain MP written out: correlate the residual with every atom at every step."""
    residual = x.astype(np.float64)
    coefficients = np.zeros(phi.shape[0])
    picked, norms = [], [float(residual @ residual)]
    for _ in range(steps):
        corr = phi.astype(np.float64) @ residual
        k = int(np.argmax(np.abs(corr)))
        picked.append(k)
        coefficients[k] += corr[k]
        residual = residual - corr[k] * phi[k]
        norms.append(float(residual @ residual))
    return picked, coefficients, norms


@pytest.mark.parametrize(("atoms", "dims", "steps"), [(12, 8, 5), (40, 16, 10), (288, 128, 10)])
def test_pursuit_matches_the_direct_reference(atoms: int, dims: int, steps: int) -> None:
    phi = dictionary(atoms, dims, seed=atoms)
    patches = np.random.default_rng(1).standard_normal((6, dims)).astype(np.float32)
    corr = patches @ phi.T
    picked = np.empty((6, steps), np.int64)
    values = np.empty((6, steps), np.float32)
    matching_pursuit(corr, phi @ phi.T, steps, picked, values)
    for p in range(6):
        atoms_ref, coefficients_ref, norms = direct_pursuit(patches[p], phi, steps)
        assert list(picked[p]) == atoms_ref
        dense = np.zeros(atoms)
        np.add.at(dense, picked[p], values[p])
        np.testing.assert_allclose(dense, coefficients_ref, atol=2e-5)
        assert all(b <= a + 1e-9 for a, b in itertools.pairwise(norms))
        # what the pursuit leaves in corr is Phi^T of the residual
        residual = patches[p] - dense @ phi
        np.testing.assert_allclose(corr[p], phi @ residual, atol=2e-5)


def test_an_atom_picked_twice_has_its_coefficients_summed() -> None:
    phi = np.eye(4, dtype=np.float32)
    patches = np.array([[1.0, 2.0, 0.0, 0.0]], np.float32)
    atoms = np.array([[1, 0, 1]], np.int64)
    values = np.array([[1.5, 1.0, 0.5]], np.float32)
    merged = np.empty_like(values)
    residual = np.empty_like(patches)
    features = np.empty(4, np.float32)
    error = summarise(patches, phi, atoms, values, merged, residual, features)
    np.testing.assert_array_equal(merged, [[2.0, 1.0, 0.0]])
    np.testing.assert_allclose(residual, [[0.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(features, [1.0, 4.0, 0.0, 0.0])
    assert error == 0.0


def test_error_and_features_follow_eqs_2_and_3() -> None:
    rng = np.random.default_rng(5)
    coder = SparseCoder(bases=50, dims=16, patches=9, steps=4, rng=rng)
    patches = rng.standard_normal((9, 16)).astype(np.float32)
    error, features = coder.encode(patches)
    a = coder.coefficients()
    residual = patches - a @ coder.dictionary
    assert error == pytest.approx(float(np.sum(residual ** 2) / np.sum(patches ** 2)), rel=1e-5)
    np.testing.assert_allclose(features, np.mean(a ** 2, axis=0), rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(coder.residual(), residual, atol=1e-5)
    assert (np.count_nonzero(a, axis=1) <= 4).all()


def test_basis_learning_is_a_normalised_gradient_step() -> None:
    rng = np.random.default_rng(2)
    coder = SparseCoder(bases=30, dims=16, patches=9, steps=3, rng=rng)
    patches = rng.standard_normal((9, 16)).astype(np.float32)
    coder.encode(patches)
    before = coder.dictionary.astype(np.float64).copy()
    a = coder.coefficients().astype(np.float64)
    residual = coder.residual().astype(np.float64)
    expected = before + 0.5 * (a.T @ residual) / 9  # Phi += eta E A^T / P, atoms as rows
    used = np.abs(a).sum(axis=0) > 0
    expected[used] /= np.linalg.norm(expected[used], axis=1, keepdims=True)
    coder.learn(0.5)
    np.testing.assert_allclose(coder.dictionary, expected, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(coder.dictionary, axis=1), 1.0, atol=1e-6)


def test_first_order_gram_update_tracks_the_exact_gram() -> None:
    rng = np.random.default_rng(3)
    coder = SparseCoder(bases=288, dims=128, patches=81, steps=10, rng=rng, gram_refresh=10**6)
    for _ in range(20):
        coder.encode(rng.standard_normal((81, 128)).astype(np.float32) * 0.1)
        coder.learn(0.1)
    exact = coder.dictionary @ coder.dictionary.T
    assert np.abs(coder.gram - exact).max() < 1e-4
    np.testing.assert_allclose(np.diag(coder.gram), 1.0)
    coder.refresh_gram()
    np.testing.assert_allclose(coder.gram, exact, atol=1e-6)


@numba.njit(fastmath=True)
def strided_gram_update(gram: np.ndarray, corr: np.ndarray, atoms: np.ndarray,
                        merged: np.ndarray, rate: float, inverse_norms: np.ndarray
                        ) -> np.ndarray:
    """The update written plainly: W by 2-D indexing, then one pass reading W^T by a
    strided index (the kernel before the blocked transpose). Returns W."""
    count = gram.shape[0]
    scratch = np.zeros((count, count), np.float32)
    for p in range(atoms.shape[0]):
        for s in range(atoms.shape[1]):
            a = merged[p, s]
            if a != 0.0:
                for i in range(count):
                    scratch[atoms[p, s], i] += a * corr[p, i]
    c = np.float32(rate)
    for i in range(count):
        ni = inverse_norms[i]
        for j in range(count):
            gram[i, j] = (gram[i, j] + c * (scratch[i, j] + scratch[j, i])) \
                * (ni * inverse_norms[j])
        gram[i, i] = 1.0
    return scratch


@pytest.mark.parametrize("size", [1, 7, 8, 20, 37, 288])
def test_the_blocked_transpose_is_a_transpose(size: int) -> None:
    source = np.random.default_rng(size).standard_normal((size, size)).astype(np.float32)
    target = np.full_like(source, np.nan)
    _transpose(source, target)
    np.testing.assert_array_equal(target, source.T)


@pytest.mark.parametrize(("atoms", "dims", "patches", "steps"),
                         [(37, 16, 9, 3), (288, 128, 81, 10)])
def test_the_gram_update_is_its_formula_bit_for_bit(atoms: int, dims: int, patches: int,
                                                    steps: int) -> None:
    """The kernel gives the bits of the plain pass over (G + rate (W + W^T)) n n^T, and
    that formula to float32's precision."""
    rng = np.random.default_rng(atoms)
    coder = SparseCoder(atoms, dims, patches, steps, rng, gram_refresh=10**6)
    for _ in range(5):
        coder.encode(rng.standard_normal((patches, dims)).astype(np.float32))
        coder.learn(0.2)
    coder.encode(rng.standard_normal((patches, dims)).astype(np.float32))
    rate = 0.2 / patches
    inverse = np.empty(atoms, np.float32)
    assert learn_atoms(coder.dictionary, coder.residual(), coder._atoms, coder._merged, rate,
                       inverse) > 0
    before = coder.gram.copy()
    scratch, used = np.zeros_like(before), np.zeros(atoms, np.bool_)
    update_gram(coder.gram, coder._corr, coder._atoms, coder._merged, rate, inverse, scratch,
                np.empty_like(before), used)
    assert not scratch.any() and not used.any()
    plain = before.copy()
    w = strided_gram_update(plain, coder._corr, coder._atoms, coder._merged, rate, inverse)
    np.testing.assert_array_equal(coder.gram, plain)
    formula = (before + np.float32(rate) * (w + w.T)) * np.outer(inverse, inverse)
    np.fill_diagonal(formula, 1.0)
    np.testing.assert_allclose(coder.gram, formula, rtol=0, atol=1e-6)
    assert np.abs(coder.gram - before).max() > 1e-4  # the update moved it


def test_the_gram_is_refreshed_on_schedule() -> None:
    rng = np.random.default_rng(4)
    coder = SparseCoder(bases=40, dims=16, patches=9, steps=3, rng=rng, gram_refresh=3)
    for _ in range(3):
        coder.encode(rng.standard_normal((9, 16)).astype(np.float32))
        coder.learn(0.2)
    np.testing.assert_array_equal(coder.gram, coder.dictionary @ coder.dictionary.T)


def test_kernels_reject_nothing_silently_on_a_zero_patch() -> None:
    coder = SparseCoder(bases=20, dims=8, patches=2, steps=2, rng=np.random.default_rng(0))
    error, features = coder.encode(np.zeros((2, 8), np.float32))
    assert error == 0.0 and not features.any()
    inverse = np.empty(20, np.float32)
    assert learn_atoms(coder.dictionary, coder.residual(), coder._atoms, coder._merged, 0.1,
                       inverse) == 0
    scratch, used = np.zeros((20, 20), np.float32), np.zeros(20, np.bool_)
    update_gram(coder.gram, coder._corr, coder._atoms, coder._merged, 0.1, inverse, scratch,
                np.empty_like(scratch), used)
    assert not scratch.any() and not used.any()


def test_foveal_weights_reweigh_the_error_and_features_only() -> None:
    """Even weights give the plain error and features; central weights those of the
    central patches; the residuals (what the bases learn from) do not change."""
    rng = np.random.default_rng(8)
    patches = rng.standard_normal((9, 128)).astype(np.float32)
    patches /= np.linalg.norm(patches, axis=1, keepdims=True)

    def coded(weights: np.ndarray | None) -> tuple[float, np.ndarray, np.ndarray]:
        coder = SparseCoder(288, 128, 9, 10, np.random.default_rng(3), weights=weights)
        error, features = coder.encode(patches)
        return error, features.copy(), coder.residual().copy()
    plain, even = coded(None), coded(np.ones(9, np.float32))
    assert even[0] == pytest.approx(plain[0], rel=1e-5)
    np.testing.assert_allclose(even[1], plain[1], rtol=1e-5, atol=1e-8)
    centre = np.zeros(9, np.float32)
    centre[4] = 9.0
    error, features, residual = coded(centre)
    np.testing.assert_array_equal(residual, plain[2])
    assert error == pytest.approx(float(np.sum(residual[4] ** 2)), rel=1e-5)  # ||x_4|| = 1
    alone = SparseCoder(288, 128, 1, 10, np.random.default_rng(3))
    _, expected = alone.encode(patches[4:5])
    np.testing.assert_allclose(features, expected, rtol=1e-5, atol=1e-8)
