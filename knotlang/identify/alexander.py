"""The Alexander polynomial of a closed one-component diagram, from Fox calculus.

The Wirtinger presentation has one generator per *arc* (a stretch of the knot from
one under-pass to the next) and one relation per crossing. Abelianised, the Fox
derivatives of the relation at a crossing with over-arc ``k``, incoming under-arc
``i`` and outgoing under-arc ``j`` give the row ``(1 - t) x_k + t x_i - x_j`` (positive
crossing) or ``(1 - t) x_k - x_i + t x_j`` (negative); the other convention only
swaps ``t`` and ``1/t``, which the normalisation below undoes. Delete one row and one
column: the determinant of what is left is ``Delta(t)`` up to a unit ``+-t^k``.

The determinant is computed exactly without polynomial arithmetic: the
``(n-1) x (n-1)`` minor has entries of degree at most 1, so its determinant has
degree at most ``n - 1`` and is fixed by its values at ``t = 0, 1, ..., n - 1``. Each
value is found modulo a few primes just below ``2^31`` by Gaussian elimination
(sparse, in plain Python ints, for small diagrams; dense in numpy, all points and
primes at once, for larger ones; see :data:`NUMPY_FROM`), the coefficients are
interpolated modulo each prime and recovered by the Chinese remainder theorem.
Enough primes are used to cover Hadamard's bound ``|c_k| <= max_{|t|=1} |det| <=
8^((n-1)/2)`` (every row has Euclidean norm at most ``sqrt(8)`` on the unit circle),
so the result is exact.

The result is normalised as usual: ``Delta(1/t) = Delta(t)`` (exponents from ``-d``
to ``d``) and ``Delta(1) = 1``. It does not tell a knot from its mirror image, and
``Delta(K # L) = Delta(K) Delta(L)``. Polynomials are ``{exponent of t: coefficient}``
(whole powers of t, unlike the Jones polynomial's ``s = t^(1/2)``).
"""

from __future__ import annotations

import sys
from typing import Sequence

from ..topology.word import Word
from .jones import PD, format_jones, pd_code
from .laurent import Poly

# Primes just below 2^31: residues multiply in int64 without overflow.
PRIMES = (2147483647, 2147483629, 2147483587, 2147483579, 2147483563, 2147483549,
          2147483543, 2147483497, 2147483489, 2147483477, 2147483423, 2147483399)
# From NUMPY_FROM crossings the elimination runs in numpy when numpy is loaded already,
# and from NUMPY_IMPORT_FROM crossings in any case: importing it costs about 0.1 s, more
# than plain ints take below that (about 40 ms at 40 crossings, 3 ms at 20).
NUMPY_FROM = 18
NUMPY_IMPORT_FROM = 40


def _find(parent: dict[int, int], e: int) -> int:
    while parent[e] != e:
        parent[e] = parent[parent[e]]
        e = parent[e]
    return e


def _union(parent: dict[int, int], a: int, b: int) -> None:
    ra, rb = _find(parent, a), _find(parent, b)
    if ra != rb:
        parent[ra] = rb


def _components(crossings: Sequence[tuple[int, int, int, int]]) -> int:
    """Closed strands of a PD code: edges joined through crossings (a-c and b-d)."""
    parent = {e: e for x in crossings for e in x}
    for a, b, c, d in crossings:
        _union(parent, a, c)
        _union(parent, b, d)
    return len({_find(parent, e) for e in parent})


def alexander_matrix(pd: PD) -> list[list[tuple[int, int, int]]]:
    """The rows of the Alexander matrix: per crossing, ``(arc, constant, t-coefficient)``
    entries (arcs numbered 0..n-1). Raises ValueError for a link."""
    crossings = pd.crossings
    if _components(crossings) + pd.free_loops > 1:
        raise ValueError("the Alexander polynomial is computed for knots (one component) only")
    parent = {e: e for x in crossings for e in x}
    for _, b, _, d in crossings:  # an arc continues over a crossing
        _union(parent, b, d)
    arc_of: dict[int, int] = {}
    for e in sorted(parent):
        arc_of.setdefault(_find(parent, e), len(arc_of))
    rows = []
    for (a, b, c, d), sgn in zip(crossings, pd.signs):
        k, i, j = (arc_of[_find(parent, e)] for e in (b, a, c))
        if sgn > 0:
            entries = ((k, 1, -1), (i, 0, 1), (j, -1, 0))
        else:
            entries = ((k, 1, -1), (i, -1, 0), (j, 0, 1))
        rows.append(list(entries))
    return rows


def _minor(pd: PD) -> tuple[list[dict[int, tuple[int, int]]], int]:
    """The matrix with the last row and last column deleted, as sparse rows
    ``{column: (constant, t-coefficient)}``, and its size."""
    rows = alexander_matrix(pd)
    n = len(rows)
    out = []
    for row in rows[:-1]:
        acc: dict[int, list[int]] = {}
        for col, e0, e1 in row:
            if col == n - 1:
                continue
            v = acc.setdefault(col, [0, 0])
            v[0] += e0
            v[1] += e1
        out.append({col: (v[0], v[1]) for col, v in acc.items() if v != [0, 0]})
    return out, n - 1


def _det_mod(rows: list[dict[int, tuple[int, int]]], m: int, t: int, p: int) -> int:
    """Determinant of the minor at ``t``, modulo ``p`` (sparse Gaussian elimination)."""
    mat = []
    for row in rows:
        r = {}
        for col, (e0, e1) in row.items():
            v = (e0 + e1 * t) % p
            if v:
                r[col] = v
        mat.append(r)
    det = 1
    live = list(range(m))
    for c in range(m):
        best = -1
        for idx, r in enumerate(live):
            if c in mat[r] and (best < 0 or len(mat[r]) < len(mat[live[best]])):
                best = idx
        if best < 0:
            return 0
        r = live[best]
        # moving row r to position c in the remaining order: parity of the rows it passes
        if best % 2:
            det = -det
        del live[best]
        prow = mat[r]
        piv = prow.pop(c)
        det = det * piv % p
        inv = pow(piv, p - 2, p)
        for q in live:
            qrow = mat[q]
            f = qrow.pop(c, 0)
            if not f:
                continue
            f = f * inv % p
            for col, v in prow.items():
                nv = (qrow.get(col, 0) - f * v) % p
                if nv:
                    qrow[col] = nv
                else:
                    qrow.pop(col, None)
    return det % p


def _dets_numpy(rows: list[dict[int, tuple[int, int]]], m: int, points: Sequence[int],
                primes: Sequence[int]) -> list[list[int]]:
    """``[[det at t for t in points] for p in primes]``: dense fraction-free
    elimination, every (prime, point) pair at once."""
    import numpy as np

    a0 = np.zeros((m, m), dtype=np.int64)
    a1 = np.zeros((m, m), dtype=np.int64)
    for i, row in enumerate(rows):
        for col, (e0, e1) in row.items():
            a0[i, col], a1[i, col] = e0, e1
    pts = np.tile(np.asarray(points, dtype=np.int64), len(primes))
    mods = np.repeat(np.asarray(primes, dtype=np.int64), len(points))
    mod3 = mods[:, None, None]
    a = (a0[None] + pts[:, None, None] * a1[None]) % mod3
    batch = len(pts)
    ix = np.arange(batch)
    sign = np.ones(batch, dtype=np.int64)
    prefix = np.ones(batch, dtype=np.int64)  # product of the pivots
    den = np.ones(batch, dtype=np.int64)  # product of the row scalings
    for c in range(m):
        col = a[:, c:, c]
        r = c + np.argmax(col != 0, axis=1)
        swap = r != c
        if swap.any():
            top = a[ix, c].copy()
            a[ix, c] = a[ix, r]
            a[ix, r] = top
            sign = np.where(swap, -sign, sign)
        piv = a[:, c, c].copy()
        prefix = prefix * piv % mods
        if c == m - 1:
            break
        # only rows with a nonzero in column c (for some point) change:
        # row_r <- piv * row_r - a_rc * row_c, which multiplies the determinant by piv
        hit = c + 1 + np.flatnonzero((a[:, c + 1:, c] != 0).any(axis=0))
        if not len(hit):
            continue
        den = den * _pow_vec(piv, len(hit), mods) % mods
        lower = a[:, hit, c:]
        f = lower[:, :, 0].copy()
        a[:, hit, c:] = (piv[:, None, None] * lower - f[:, :, None] * a[:, c, None, c:]) % mod3
    # det = sign * prefix / den (mod p); the inverse by Fermat
    det = sign * prefix % mods * _pow_vec(den, mods - 2, mods) % mods
    out = det.reshape(len(primes), len(points))
    return [[int(v) for v in row] for row in out]


def _pow_vec(base, e, mods):
    """``base ** e % mods`` elementwise (``e`` an int or an array), by squaring."""
    import numpy as np

    out = np.ones_like(base)
    base = base % mods
    e = np.broadcast_to(np.asarray(e, dtype=np.int64), base.shape).copy()
    while e.any():
        odd = (e & 1).astype(bool)
        out = np.where(odd, out * base % mods, out)
        base = base * base % mods
        e >>= 1
    return out


def _interpolate_mod(values: Sequence[int], p: int) -> list[int]:
    """Coefficients (lowest first) of the polynomial of degree < len(values) taking
    ``values[x]`` at ``x = 0, 1, ...``, modulo ``p`` (Newton's divided differences)."""
    n = len(values)
    dd = [v % p for v in values]
    for k in range(1, n):
        inv = pow(k, p - 2, p)
        for i in range(n - 1, k - 1, -1):
            dd[i] = (dd[i] - dd[i - 1]) * inv % p
    coeffs = [0] * n
    for k in range(n - 1, -1, -1):  # Horner on the Newton basis: c(x) = dd[k] + (x - k) c(x)
        nxt = [0] * n
        for i in range(n - 1):
            if coeffs[i]:
                nxt[i + 1] = (nxt[i + 1] + coeffs[i]) % p
                nxt[i] = (nxt[i] - k * coeffs[i]) % p
        nxt[0] = (nxt[0] + dd[k]) % p
        coeffs = nxt
    return coeffs


def _primes_for(m: int) -> tuple[int, ...]:
    """Enough primes for the product to exceed twice Hadamard's bound 8^(m/2)."""
    need = 1.5 * m + 2
    out = []
    bits = 0.0
    for p in PRIMES:
        out.append(p)
        bits += 30.99
        if bits > need:
            return tuple(out)
    raise ValueError(f"diagram too large for the Alexander polynomial ({m + 1} crossings)")


def alexander(pd: PD) -> Poly:
    """Alexander polynomial of a one-component PD code, normalised (symmetric,
    ``Delta(1) = 1``), as ``{exponent of t: coefficient}``. ValueError for a link."""
    rows, m = _minor(pd)
    if m <= 0:
        return {0: 1}
    points = list(range(m + 1))
    primes = _primes_for(m)
    n = m + 1
    if n >= NUMPY_IMPORT_FROM or (n >= NUMPY_FROM and "numpy" in sys.modules):
        dets = _dets_numpy(rows, m, points, primes)
    else:
        dets = [[_det_mod(rows, m, t, p) for t in points] for p in primes]
    per_prime = [_interpolate_mod(d, p) for d, p in zip(dets, primes)]
    coeffs = [_crt([cs[i] for cs in per_prime], primes) for i in range(m + 1)]
    nz = [i for i, c in enumerate(coeffs) if c]
    if not nz:
        raise ValueError("Alexander determinant is zero: not a knot diagram")
    lo, hi = nz[0], nz[-1]
    if (hi - lo) % 2:
        raise ValueError("Alexander polynomial of odd span: not a knot diagram")
    mid = (lo + hi) // 2
    if sum(coeffs) < 0:
        coeffs = [-c for c in coeffs]
    return {i - mid: coeffs[i] for i in nz}


def _crt(residues: Sequence[int], primes: Sequence[int]) -> int:
    """The integer in ``(-M/2, M/2]`` with these residues, ``M`` the product of the primes."""
    x, mod = 0, 1
    for r, p in zip(residues, primes):
        # x + mod * k = r (mod p)
        k = (r - x) * pow(mod, -1, p) % p
        x += mod * k
        mod *= p
    return x - mod if x > mod // 2 else x


def alexander_of_word(word: Word) -> Poly:
    """Alexander polynomial of a closed one-component word (see :mod:`.closure`)."""
    return alexander(pd_code(word))


def format_alexander(p: Poly) -> str:
    """Readable form in t, lowest power first: ``t^-1 - 1 + t`` (the trefoil)."""
    return format_jones({2 * e: c for e, c in p.items()})
