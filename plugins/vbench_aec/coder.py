"""A sparse coding model of one scale: encode by matching pursuit, learn the bases online."""

from __future__ import annotations

import numpy as np

from vbench_aec.pursuit import learn_atoms, matching_pursuit, summarise, update_gram


class SparseCoder:
    """A dictionary of unit-norm binocular bases (atoms x dims, float32) and its Gram matrix.

    :meth:`encode` codes a batch of patches and keeps what :meth:`learn` needs, so the
    reconstruction error is always that of the bases before this step's update. The
    Gram matrix follows the bases to first order and is recomputed exactly every
    ``gram_refresh`` updates (1: every update). With per-patch ``weights`` the error and
    the features weigh each patch (the learning does not).
    """

    def __init__(self, bases: int, dims: int, patches: int, steps: int,
                 rng: np.random.Generator, gram_refresh: int = 1,
                 weights: np.ndarray | None = None) -> None:
        dictionary = rng.uniform(-0.5, 0.5, (bases, dims))
        dictionary /= np.linalg.norm(dictionary, axis=1, keepdims=True)
        self.dictionary = np.ascontiguousarray(dictionary, dtype=np.float32)
        self.gram = np.empty((bases, bases), np.float32)
        self.refresh_gram()
        self.steps = steps
        self.gram_refresh = gram_refresh
        self.updates = 0
        self._corr = np.empty((patches, bases), np.float32)
        self._atoms = np.empty((patches, steps), np.int64)
        self._values = np.empty((patches, steps), np.float32)
        self._merged = np.empty((patches, steps), np.float32)
        self._residual = np.empty((patches, dims), np.float32)
        self._features = np.empty(bases, np.float32)
        self._inverse_norms = np.empty(bases, np.float32)
        self._scratch = np.zeros((bases, bases), np.float32)
        self._transposed = np.empty((bases, bases), np.float32)
        self._used = np.zeros(bases, np.bool_)
        #: per-patch weights of the error and the features (None: every patch alike)
        self.weights = None if weights is None else np.asarray(weights, np.float32)

    def refresh_gram(self) -> None:
        """G = Phi Phi^T, exactly."""
        self.gram[...] = self.dictionary @ self.dictionary.T

    def encode(self, patches: np.ndarray) -> tuple[float, np.ndarray]:
        """(reconstruction error of eq. 2, pooled squared coefficients of eq. 3).

        The features are a view into a buffer that the next call overwrites.
        """
        np.dot(patches, self.dictionary.T, out=self._corr)
        matching_pursuit(self._corr, self.gram, self.steps, self._atoms, self._values)
        error = summarise(patches, self.dictionary, self._atoms, self._values, self._merged,
                          self._residual, self._features)
        if self.weights is not None:
            error = self._weigh(patches)
        return float(error), self._features

    def _weigh(self, patches: np.ndarray) -> float:
        """The weighted error sum w_p ||r_p||^2 / sum w_p ||x_p||^2, and the features as
        the weighted mean over patches of a_i^2 (into the features' buffer)."""
        weights = self.weights
        assert weights is not None
        energy = float(weights @ np.einsum("pd,pd->p", patches, patches))
        error = float(weights @ np.einsum("pd,pd->p", self._residual, self._residual))
        self._features[:] = 0.0
        np.add.at(self._features, self._atoms.ravel(),
                  (self._merged ** 2 * weights[:, None]).ravel())
        self._features /= np.float32(weights.sum())
        return error / energy if energy > 0.0 else 0.0

    def coefficients(self) -> np.ndarray:
        """The dense coefficients (patches x bases) of the last encoding."""
        dense = np.zeros(self._corr.shape, np.float32)
        rows = np.repeat(np.arange(self._atoms.shape[0]), self.steps)
        np.add.at(dense, (rows, self._atoms.ravel()), self._merged.ravel())
        return dense

    def residual(self) -> np.ndarray:
        """The residuals x_p - Phi a_p of the last encoding."""
        return self._residual

    def learn(self, rate: float) -> None:
        """Phi += rate E A^T / patches on the atoms just used; renormalise; follow with G.

        (Phi is dims x atoms in the paper's notation; it is stored atoms x dims here.)
        """
        step = rate / self._atoms.shape[0]
        if learn_atoms(self.dictionary, self._residual, self._atoms, self._merged, step,
                       self._inverse_norms) == 0:
            return
        self.updates += 1
        if self.updates % self.gram_refresh == 0:
            self.refresh_gram()
        else:
            update_gram(self.gram, self._corr, self._atoms, self._merged, step,
                        self._inverse_norms, self._scratch, self._transposed, self._used)

    def load(self, dictionary: np.ndarray, gram: np.ndarray, updates: int) -> None:
        """Take a saved dictionary, its Gram matrix and update count (to continue exactly)."""
        if dictionary.shape != self.dictionary.shape or gram.shape != self.gram.shape:
            raise ValueError(f"a dictionary of shape {dictionary.shape} does not fit a model "
                             f"of {self.dictionary.shape}")
        self.dictionary[...] = dictionary
        self.gram[...] = gram
        self.updates = int(updates)
