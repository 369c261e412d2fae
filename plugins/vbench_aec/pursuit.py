"""Matching pursuit over a batch of patches, with the Gram trick (numba kernels).

Plain matching pursuit (not orthogonal): for each patch the correlations with every
atom are updated, after picking atom k, by ``corr -= G[k] * corr[k]``, G = Phi^T Phi.
The arg-max of |corr| runs over int64 keys (the magnitude bits of the float32 above
the reversed index), which vectorises where a float arg-max does not, and picks the
first maximum, as ``numpy.argmax`` does.

The dictionary is stored atoms x dims (one contiguous row per basis).
"""

from __future__ import annotations

import numba
import numpy as np

_LOW = np.int64(0xFFFFFFFF)


@numba.njit(cache=True, fastmath=True, inline="always")
def _argmax_abs(bits: np.ndarray) -> int:
    best = np.int64(-1)
    for b in range(bits.shape[0]):
        key = (np.int64(bits[b] & 0x7FFFFFFF) << 32) | (_LOW - b)
        best = key if key > best else best
    return int(_LOW - (best & _LOW))


@numba.njit(cache=True, fastmath=True)
def matching_pursuit(corr: np.ndarray, gram: np.ndarray, steps: int, atoms: np.ndarray,
                     values: np.ndarray) -> None:
    """Run ``steps`` pursuit steps on every row of ``corr`` (patches x atoms), in place.

    On return ``corr`` holds the residual correlations Phi^T r; ``atoms[p, s]`` and
    ``values[p, s]`` are the atom picked at step s for patch p and its coefficient.
    """
    patches, count = corr.shape
    for p in range(patches):
        row = corr[p]
        bits = row.view(np.int32)
        for s in range(steps):
            k = _argmax_abs(bits)
            ck = row[k]
            atoms[p, s] = k
            values[p, s] = ck
            for b in range(count):
                row[b] -= ck * gram[k, b]


@numba.njit(cache=True, fastmath=True)
def summarise(patches: np.ndarray, dictionary: np.ndarray, atoms: np.ndarray,
              values: np.ndarray, merged: np.ndarray, residual: np.ndarray,
              features: np.ndarray) -> float:
    """After the pursuit: merge repeated atoms, residuals, pooled features, the error.

    ``merged[p, s]`` is the total coefficient of atom ``atoms[p, s]`` on its first
    pick (0 on a repeat); ``residual[p] = x_p - Phi a_p``; ``features[i]`` the mean
    over patches of a_i^2 (eq. 3). Returns sum ||r_p||^2 / sum ||x_p||^2 (eq. 2).
    """
    count, steps = atoms.shape
    dims = patches.shape[1]
    features[:] = 0.0
    energy = 0.0
    error = 0.0
    for p in range(count):
        for s in range(steps):
            merged[p, s] = values[p, s]
            for q in range(s):
                if atoms[p, q] == atoms[p, s]:
                    merged[p, q] += values[p, s]
                    merged[p, s] = 0.0
                    break
        for d in range(dims):
            residual[p, d] = patches[p, d]
        for s in range(steps):
            a = merged[p, s]
            if a != 0.0:
                features[atoms[p, s]] += a * a
                atom = dictionary[atoms[p, s]]
                for d in range(dims):
                    residual[p, d] -= a * atom[d]
        for d in range(dims):
            energy += patches[p, d] * patches[p, d]
            error += residual[p, d] * residual[p, d]
    features /= np.float32(count)
    return error / energy if energy > 0.0 else 0.0


@numba.njit(cache=True, fastmath=True)
def learn_atoms(dictionary: np.ndarray, residual: np.ndarray, atoms: np.ndarray,
                merged: np.ndarray, rate: float, inverse_norms: np.ndarray) -> int:
    """Phi += rate E A^T on the atoms used (each atom k moves by rate sum_p a_pk e_p),
    then renormalise them.

    ``inverse_norms[k]`` receives 1 / ||phi_k + rate b_k|| for the touched atoms and 1
    elsewhere. Returns how many atoms were touched.
    """
    patches, steps = atoms.shape
    dims = dictionary.shape[1]
    inverse_norms[:] = 0.0
    step = np.float32(rate)
    for p in range(patches):
        for s in range(steps):
            a = merged[p, s]
            if a != 0.0:
                k = atoms[p, s]
                inverse_norms[k] = 1.0
                scale = step * a
                for d in range(dims):
                    dictionary[k, d] += scale * residual[p, d]
    touched = 0
    for k in range(dictionary.shape[0]):
        if inverse_norms[k] == 0.0:
            inverse_norms[k] = 1.0
            continue
        touched += 1
        norm = np.float32(0.0)
        for d in range(dims):
            norm += dictionary[k, d] * dictionary[k, d]
        inverse = np.float32(1.0) / np.sqrt(norm) if norm > 0.0 else np.float32(1.0)
        inverse_norms[k] = inverse
        for d in range(dims):
            dictionary[k, d] *= inverse
    return touched


@numba.njit(cache=True, fastmath=True)
def _transpose(source: np.ndarray, target: np.ndarray) -> None:
    """target = source^T (square), by 8 x 8 blocks at unsigned flat offsets: each block
    reads eight contiguous runs and writes eight (a strided read per element, as a plain
    transposed pass makes, is what the Gram update paid for most)."""
    count = source.shape[0]
    n = np.uint64(count)
    src = source.ravel()
    dst = target.ravel()
    full = count - count % 8
    for first_row in range(0, full, 8):
        for first_col in range(0, full, 8):
            for a in range(8):
                read = np.uint64((first_row + a) * count + first_col)
                write = np.uint64(first_col * count + first_row + a)
                for b in range(8):
                    dst[write + np.uint64(b) * n] = src[read + np.uint64(b)]
    for i in range(count):
        for j in range(full, count):
            target[j, i] = source[i, j]
            target[i, j] = source[j, i]


@numba.njit(cache=True, fastmath=True)
def update_gram(gram: np.ndarray, corr: np.ndarray, atoms: np.ndarray, merged: np.ndarray,
                rate: float, inverse_norms: np.ndarray, scratch: np.ndarray,
                transposed: np.ndarray, used: np.ndarray) -> None:
    """The Gram matrix after :func:`learn_atoms`, to first order in the rate.

    With b_j = sum_p a_pj e_p and W[j, i] = phi_i . b_j = sum_p a_pj (Phi^T e_p)_i (the
    residual correlations the pursuit left in ``corr``), the new Gram matrix is
    (G_ij + rate (W_ij + W_ji) + rate^2 b_i . b_j) n_i n_j, n = ``inverse_norms``. This
    drops the rate^2 term (about 1e-5 a step at most), keeps the diagonal at 1, and is
    refreshed exactly now and then. ``scratch`` (atoms x atoms) must be all zero and
    ``used`` (atoms, bool) all false; both are left so. ``transposed`` (atoms x atoms)
    receives W^T, so that the pass over G reads every matrix row by row.
    """
    patches, steps = atoms.shape
    count = gram.shape[0]
    n = np.uint64(count)
    rows = scratch.ravel()
    correlations = corr.ravel()
    for p in range(patches):
        source = np.uint64(p) * n
        for s in range(steps):
            a = merged[p, s]
            if a != 0.0:
                k = atoms[p, s]
                used[k] = True
                target = np.uint64(k) * n
                for i in range(count):
                    at = np.uint64(i)
                    rows[target + at] += a * correlations[source + at]
    _transpose(scratch, transposed)
    c = np.float32(rate)
    for i in range(count):
        ni = inverse_norms[i]
        for j in range(count):
            gram[i, j] = (gram[i, j] + c * (scratch[i, j] + transposed[i, j])) \
                * (ni * inverse_norms[j])
        gram[i, i] = 1.0
    for k in range(count):
        if used[k]:
            scratch[k, :] = 0.0
            used[k] = False
