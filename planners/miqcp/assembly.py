"""Sparse assembly of the program: columns with bounds and integrality, and rows
``A x (<=|==) r + B θ`` written as blocks of (indices, coefficients) by the constraint groups.

Each block carries the name of the group that wrote it and a place in the program: rows are
ordered by place (a tuple; ties keep the order written), not by the order in which the groups
ran. The solver's path, and so which of several equal optima it returns, depends on the row
order; with places, the program of a config is the same whatever order its groups are listed
in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass(frozen=True)
class _Block:
    """Rows 0..n-1 of one :meth:`Assembly.add` call (row indices relative to the block)."""

    place: tuple
    group: str
    a: tuple[np.ndarray, np.ndarray, np.ndarray]
    b: tuple[np.ndarray, np.ndarray, np.ndarray]
    rhs: np.ndarray


def _triplets(items, n_rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rows, cols, coefs = [], [], []
    for idx, coef in items:
        idx = np.asarray(idx)
        if idx.ndim == 1:
            idx = idx[:, None]
        coef = np.asarray(coef, float)
        coef = np.broadcast_to(coef[:, None] if coef.ndim == 1 else coef, idx.shape)
        rows.append(np.broadcast_to(np.arange(n_rows)[:, None], idx.shape).ravel())
        cols.append(idx.ravel())
        coefs.append(coef.ravel())
    if not rows:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
    return np.concatenate(rows), np.concatenate(cols).astype(int), np.concatenate(coefs)


class Assembly:
    """Columns and rows of one model under construction. ``group`` names the constraint
    group whose rows :meth:`add` writes now."""

    def __init__(self) -> None:
        self.lb: list[np.ndarray] = []
        self.ub: list[np.ndarray] = []
        self.binary: list[np.ndarray] = []
        self.n = 0
        self.group = ""
        self._blocks: dict[bool, list[_Block]] = {False: [], True: []}

    def var(self, shape, lb=-np.inf, ub=np.inf, binary: bool = False) -> np.ndarray:
        """New columns of ``shape`` with bounds ``lb``, ``ub`` (broadcast); their indices."""
        shape = (shape,) if isinstance(shape, int) else tuple(shape)
        size = int(np.prod(shape))
        idx = np.arange(self.n, self.n + size).reshape(shape)
        self.n += size
        self.lb.append(np.broadcast_to(np.asarray(lb, float), shape).ravel().copy())
        self.ub.append(np.broadcast_to(np.asarray(ub, float), shape).ravel().copy())
        self.binary.append(np.full(size, binary))
        return idx

    def add(self, place: tuple, terms, rhs, theta_terms=(), eq: bool = False) -> None:
        """Rows r = 0..R-1 at ``place``: Σ coef[r]·x[col[r]] (<= or ==) rhs[r] +
        Σ coef[r]·θ[idx[r]].

        ``terms`` and ``theta_terms`` are (indices, coefficients) pairs, each of shape (R,) or
        (R, K) (coefficients broadcast against indices).
        """
        rhs = np.atleast_1d(np.asarray(rhs, float))
        n_rows = len(rhs)
        block = _Block(
            place, self.group, _triplets(terms, n_rows), _triplets(theta_terms, n_rows), rhs
        )
        self._blocks[eq].append(block)

    def _ordered(self, eq: bool) -> list[_Block]:
        return sorted(self._blocks[eq], key=lambda b: b.place)  # stable: ties keep order

    def matrices(self, eq: bool, n_theta: int, perm: np.ndarray):
        """(A, B, r) of one sense, in place order, A's columns permuted by ``perm``."""
        blocks = self._ordered(eq)
        offsets = np.cumsum([0] + [len(b.rhs) for b in blocks])
        m = int(offsets[-1])

        def matrix(part: str, n_cols: int, cols_map) -> sp.csr_matrix:
            trip = [getattr(b, part) for b in blocks]
            rows = [t[0] + off for t, off in zip(trip, offsets, strict=False)]
            if not rows:
                return sp.csr_matrix((m, n_cols))
            cols = cols_map(np.concatenate([t[1] for t in trip]))
            values = np.concatenate([t[2] for t in trip])
            return sp.csr_matrix((values, (np.concatenate(rows), cols)), shape=(m, n_cols))

        a = matrix("a", self.n, lambda c: perm[c])
        b = matrix("b", n_theta, lambda c: c)
        rhs = np.concatenate([b.rhs for b in blocks]) if blocks else np.zeros(0)
        return a, b, rhs

    def row_groups(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Group name → (inequality rows, equality rows) it added, in place order."""
        names = [[g for b in self._ordered(eq) for g in [b.group] * len(b.rhs)] for eq in (0, 1)]
        out = {}
        for g in dict.fromkeys(names[0] + names[1]):
            out[g] = tuple(np.flatnonzero(np.array(n, dtype=object) == g) for n in names)
        return out
