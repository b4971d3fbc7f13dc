"""Log-sum-exp over the rows of a 2-D array, the normaliser of every E-step.

`logsumexp_rows(a)` is scipy.special.logsumexp(a, axis=1, keepdims=True) computed by the same
operations in the same order (the maxima taken out of the sum, log1p of the rest), so the results
are bit for bit scipy's, without its array-API dispatch and the second exponentiation of the whole
array it makes for rows whose result is not finite; here only such rows get it.
"""

from __future__ import annotations

import numpy as np


def logsumexp_rows(a: np.ndarray) -> np.ndarray:
    """log(sum_k exp(a[n, k])) for each row n, shape (N, 1)."""
    a = np.asarray(a, float)
    # The row maxima and their counts are exact in any order: taken column by column, which numpy
    # does much faster than reductions along short rows. (The sum below is not, and stays numpy's.)
    a_max = a[:, :1].copy()
    for k in range(1, a.shape[1]):
        np.maximum(a_max, a[:, k:k + 1], out=a_max)
    is_max = a == a_max
    count = is_max[:, :1].astype(a.dtype)
    for k in range(1, a.shape[1]):
        count += is_max[:, k:k + 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        rest = np.exp(np.where(is_max, -np.inf, a) - a_max).sum(axis=1, keepdims=True)
        rest = np.where(rest == 0, rest, rest / count)
        out = np.log1p(rest) + np.log(count) + a_max
        bad = ~np.isfinite(out[:, 0])
        if bad.any():  # rows of -inf, inf or nan: the direct formula, as scipy gives them
            out[bad] = np.log(np.exp(a[bad]).sum(axis=1, keepdims=True))
    return out
