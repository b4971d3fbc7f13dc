"""Dynamic time warping for multi-dimensional series (paper 003: aligning demonstrations).

Local cost: squared Euclidean distance between samples; the DTW distance is the square root of the
accumulated cost along the optimal path (the convention of tslearn, so the two agree). An optional
Sakoe-Chiba band of `radius` samples (widened by the length difference, as in tslearn) limits the
warping.

The accumulated cost is computed row by row with whole-row numpy operations: within a row,
D[i, j] = c[i, j] + min(a_j, D[i, j-1]) with a_j = min(D[i-1, j-1], D[i-1, j]), which unrolls to
D[i, j] = S_j + min_{k <= j} (a_k - S_{k-1}) with S the running sum of the row's costs, i.e. one
cumulative sum and one cumulative minimum per row. Rows of several pairs of equal shapes are
processed together (`dtw_batch`).

Where numba is installed (a runtime dependency of the project), the same recurrence and the
backtracking run as one compiled loop over all pairs instead (`COMPILED`): local costs in the band
only, one padded accumulated-cost buffer reused by every pair, the paths written into one array;
the whole-row numpy path stays as the fallback and both are tested to agree.
"""

from __future__ import annotations

import numpy as np

from skills.learning._checks import as_samples

try:
    from numba import njit
except ImportError:  # pragma: no cover - only where numba has no wheel
    njit = None

COMPILED = njit is not None
"""True when the accumulation and the backtracking run compiled (numba)."""


def _series(x, name):
    x = np.asarray(x, float)
    return as_samples(x[:, None] if x.ndim == 1 else x, name, min_samples=1,
                      too_few="a series to align needs at least one sample")


def band_limits(n: int, m: int, radius: int | None) -> tuple[np.ndarray, np.ndarray]:
    """First and last allowed column of each row (inclusive)."""
    if radius is None:
        return np.zeros(n, dtype=int), np.full(n, m - 1)
    if radius < 0:
        raise ValueError(f"band radius must be >= 0; got {radius}")
    i = np.arange(n)
    if n <= m:
        width = m - n + radius
        return np.maximum(0, i - radius), np.minimum(m - 1, i + width)
    # rows longer than columns: column j allows rows [j - radius, j + width]
    width = n - m + radius
    j = np.arange(m)
    lo_rows, hi_rows = np.maximum(0, j - radius), np.minimum(n - 1, j + width)
    lo = np.searchsorted(hi_rows, i, side="left")  # first column whose row range reaches i
    hi = np.searchsorted(lo_rows, i, side="right") - 1
    return lo, hi


def accumulated_cost(C: np.ndarray, radius: int | None = None) -> np.ndarray:
    """Accumulated DTW cost of local costs C (n, m) or a batch (B, n, m); inf outside the band."""
    C = np.asarray(C, float)
    batched = C.ndim == 3
    if not batched:
        C = C[None]
    B, n, m = C.shape
    lo, hi = band_limits(n, m, radius)
    # Running sums of whole rows: a constant offset per row cancels in S_j - S_{k-1}, so the
    # band's segment of a row can use them directly.
    S = np.cumsum(C, axis=2)
    S_before = S - C
    # Dp[:, i + 1, j + 1] = D[:, i, j]; column 0 is a border of inf, so D[i-1, j-1] needs no special case
    Dp = np.full((B, n + 1, m + 1), np.inf)
    Dp[:, 1, lo[0] + 1:hi[0] + 2] = S[:, 0, lo[0]:hi[0] + 1] - S_before[:, 0, lo[0]][:, None]
    minimum, accumulate, add = np.minimum, np.minimum.accumulate, np.add
    for i in range(1, n):
        a0, a1 = int(lo[i]), int(hi[i]) + 1
        prev = Dp[:, i]
        a = minimum(prev[:, a0:a1], prev[:, a0 + 1:a1 + 1])  # min(D[i-1, j-1], D[i-1, j])
        a -= S_before[:, i, a0:a1]
        with np.errstate(invalid="ignore"):
            add(accumulate(a, axis=1), S[:, i, a0:a1], out=Dp[:, i + 1, a0 + 1:a1 + 1])
    D = Dp[:, 1:, 1:]
    return D if batched else D[0]


def warping_path(D: np.ndarray, compiled: bool = COMPILED) -> list[tuple[int, int]]:
    """Backtrack the optimal path from (n-1, m-1) to (0, 0); ties prefer diagonal, then (i-1, j),
    then (i, j-1) (as tslearn)."""
    n, m = D.shape
    if compiled:
        return list(map(tuple, _backtrack_compiled(np.ascontiguousarray(D)).tolist()))
    Dp = np.full((n + 1, m + 1), np.inf)
    Dp[1:, 1:] = D
    choice = np.argmin(np.stack([Dp[:-1, :-1], Dp[:-1, 1:], Dp[1:, :-1]]), axis=0).ravel().tolist()
    i, j = n - 1, m - 1
    path = [(i, j)]
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            c = choice[i * m + j]
            if c == 0:
                i, j = i - 1, j - 1
            elif c == 1:
                i -= 1
            else:
                j -= 1
        path.append((i, j))
    return path[::-1]


def local_cost(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared Euclidean distances between every sample of a (n, d) and b (m, d)."""
    return ((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)


def _band(n: int, m: int, radius: int | None) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = band_limits(n, m, radius)
    return lo.astype(np.int64), hi.astype(np.int64)


def _accumulated_cost_of_series(a: np.ndarray, b: np.ndarray, radius: int | None) -> np.ndarray:
    """Accumulated cost of two checked series (inf outside the band): compiled with band-only costs
    where numba is installed, else whole-row numpy."""
    if not COMPILED:
        return accumulated_cost(local_cost(a, b), radius)
    n, m = a.shape[0], b.shape[0]
    lo, hi = _band(n, m, radius)
    Dp = np.full((n + 1, m + 1), np.inf)
    no_path = np.empty((1, n + m), np.int64)
    _dtw_pairs_compiled(np.ascontiguousarray(a)[None], np.ascontiguousarray(b)[None], lo, hi, Dp,
                        no_path, no_path, False)
    return Dp[1:, 1:]


def _compiled_pairs(A: np.ndarray, Bs: np.ndarray, radius: int | None, return_path: bool):
    """Squared distances (P,) and, if asked, the paths (lists of (i, j)) of checked pairs (P, n, d)
    and (P, m, d), in one compiled call."""
    P, n, m = A.shape[0], A.shape[1], Bs.shape[1]
    lo, hi = _band(n, m, radius)
    Dp = np.empty((n + 1, m + 1))  # the kernel writes every cell it reads
    path_i, path_j = np.empty((P, n + m), np.int64), np.empty((P, n + m), np.int64)
    dist2, first = _dtw_pairs_compiled(np.ascontiguousarray(A), np.ascontiguousarray(Bs), lo, hi, Dp,
                                       path_i, path_j, return_path)
    if not return_path:
        return dist2, None
    paths = [list(zip(pi[f:].tolist(), pj[f:].tolist(), strict=True))
             for pi, pj, f in zip(path_i, path_j, first.tolist(), strict=True)]
    return dist2, paths


def dtw(a, b, radius: int | None = None, return_path: bool = True):
    """DTW of two series (n, d) and (m, d) (1-D series allowed): (path, distance) or distance."""
    a, b = _series(a, "a"), _series(b, "b")
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"series have {a.shape[1]} and {b.shape[1]} dimensions")
    if COMPILED:
        dist2, paths = _compiled_pairs(a[None], b[None], radius, return_path)
        dist = float(np.sqrt(dist2[0]))
        return (paths[0], dist) if return_path else dist
    D = accumulated_cost(local_cost(a, b), radius)
    dist = float(np.sqrt(D[-1, -1]))
    return (warping_path(D), dist) if return_path else dist


def dtw_batch(refs, series, radius: int | None = None, return_path: bool = True):
    """DTW of many pairs of equal shapes at once: refs and series (B, n, d) and (B, m, d)."""
    A, Bs = np.asarray(refs, float), np.asarray(series, float)
    if A.ndim != 3 or Bs.ndim != 3 or A.shape[0] != Bs.shape[0] or A.shape[2] != Bs.shape[2]:
        raise ValueError(f"expected (B, n, d) and (B, m, d) arrays; got {A.shape} and {Bs.shape}")
    if min(A.shape[1], Bs.shape[1]) < 1:
        raise ValueError("a series to align needs at least one sample")
    if not (np.isfinite(A).all() and np.isfinite(Bs).all()):
        raise ValueError("series contain non-finite values")
    if COMPILED:
        dist2, paths = _compiled_pairs(A, Bs, radius, return_path)
        dists = np.sqrt(dist2)
        return (paths, dists) if return_path else dists
    D = accumulated_cost(((A[:, :, None, :] - Bs[:, None, :, :]) ** 2).sum(-1), radius)
    dists = np.sqrt(D[:, -1, -1])
    return ([warping_path(d) for d in D], dists) if return_path else dists


def align_to_reference(reference, demos, radius: int | None = None) -> np.ndarray:
    """Warp each demonstration onto the reference timeline: sample k of the result is the mean of
    the demonstration samples matched to reference sample k. Returns (n_demos, n_ref, d)."""
    ref = _series(reference, "reference")
    out = np.empty((len(demos), ref.shape[0], ref.shape[1]))
    for i, demo in enumerate(demos):
        x = _series(demo, f"demo {i}")
        path, _ = dtw(ref, x, radius)
        idx = np.array(path)
        sums = np.zeros_like(ref)
        np.add.at(sums, idx[:, 0], x[idx[:, 1]])
        counts = np.bincount(idx[:, 0], minlength=ref.shape[0])
        out[i] = sums / counts[:, None]
    return out


def _step_back(i, j, diag, up, left):
    """One step of a warping path back from (i, j), i, j > 0, given the accumulated costs at
    (i-1, j-1), (i-1, j) and (i, j-1): ties prefer the diagonal, then (i-1, j), then (i, j-1)."""
    if diag <= up and diag <= left:
        return i - 1, j - 1
    if up <= left:
        return i - 1, j
    return i, j - 1


if COMPILED:  # before the loops below compile: they call it
    _step_back = njit(cache=True)(_step_back)


def _dtw_pairs_loops(A, Bs, lo, hi, Dp, path_i, path_j, return_path):
    """The DTW recurrence and backtracking of every pair (A[p], Bs[p]) (compiled by numba).

    Dp (n + 1, m + 1) is the padded accumulated cost of one pair at a time, Dp[i + 1, j + 1] =
    D[i, j], reused by every pair: per row, only the band's cells and the inf cells bordering it
    (which the next row and the backtracking read) are written, so the buffer needs no reset.
    Paths are written back to front into path_i, path_j (P, n + m); returns the squared distances
    (P,) and the index of each path's first step."""
    P, n, m, d = A.shape[0], A.shape[1], Bs.shape[1], A.shape[2]
    inf = np.inf
    dist2 = np.empty(P)
    first = np.zeros(P, dtype=np.int64)
    for p in range(P):
        a, b = A[p], Bs[p]
        Dp[0, 0] = 0.0
        for j in range(1, hi[0] + 2):
            Dp[0, j] = inf
        for i in range(n):
            above, row = Dp[i], Dp[i + 1]
            row[lo[i]] = inf  # left of the band
            left = inf  # D[i, j-1]
            for j in range(lo[i], hi[i] + 1):
                c = 0.0
                for k in range(d):
                    diff = a[i, k] - b[j, k]
                    c += diff * diff
                left = c + min(min(above[j], above[j + 1]), left)  # D[i-1, j-1], D[i-1, j], D[i, j-1]
                row[j + 1] = left
            if i + 1 < n:  # right of the band, as far as the next row reaches
                for j in range(hi[i] + 2, hi[i + 1] + 2):
                    Dp[i + 1, j] = inf
        dist2[p] = Dp[n, m]
        if not return_path:
            continue
        i, j, k = n - 1, m - 1, n + m - 1
        path_i[p, k], path_j[p, k] = i, j
        while i > 0 or j > 0:
            if i == 0:
                j -= 1
            elif j == 0:
                i -= 1
            else:  # Dp is padded by one row and column
                i, j = _step_back(i, j, Dp[i, j], Dp[i, j + 1], Dp[i + 1, j])
            k -= 1
            path_i[p, k], path_j[p, k] = i, j
        first[p] = k
    return dist2, first


def _backtrack_loops(D: np.ndarray) -> np.ndarray:
    """`warping_path` as plain loops (compiled by numba); same tie rule. Returns (length, 2)."""
    n, m = D.shape
    path = np.empty((n + m, 2), dtype=np.int64)
    i, j, k = n - 1, m - 1, 0
    path[0, 0], path[0, 1] = i, j
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            i, j = _step_back(i, j, D[i - 1, j - 1], D[i - 1, j], D[i, j - 1])
        k += 1
        path[k, 0], path[k, 1] = i, j
    return path[k::-1].copy()


if COMPILED:
    _dtw_pairs_compiled = njit(cache=True)(_dtw_pairs_loops)
    _backtrack_compiled = njit(cache=True)(_backtrack_loops)
