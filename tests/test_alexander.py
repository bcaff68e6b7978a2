"""The Alexander polynomial (knotlang.identify.alexander): KnotInfo's values for every
table knot, exact arithmetic, both elimination paths, sums and mirrors.

``database_knotinfo`` (GPL) is a test-only dependency: the tests that read it are
skipped without it; the shipped table (its values copied, checked by
tools/make_knot_table.py) is used otherwise.
"""

from __future__ import annotations

import ast
from contextlib import contextmanager

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.identify import alexander as A
from knotlang.identify import close, default_table, pd_code
from knotlang.identify.alexander import alexander, alexander_of_word, format_alexander
from knotlang.identify.jones import PD, signs_from_labels
from knotlang.identify.laurent import mul
from knotlang.topology import State


def pd_word(pd) -> str:
    """An open word for a one-component PD code whose edges are numbered 1..2n along the
    knot (KnotInfo's numbering): the rope runs along the knot from edge 1 and is cut in
    edge 1, so both ends lie in one face and the closure is the knot itself."""
    pd = [tuple(x) for x in pd]
    signs = signs_from_labels(pd)
    top = 2 * len(pd)
    visits = {}
    for i, (a, b, c, d) in enumerate(pd):
        visits[a] = (i, "l")  # the under-strand comes in along a
        visits[b if d == b % top + 1 else d] = (i, "u")  # and the over-strand along b or d
    number: dict[int, int] = {}
    out = []
    for e in range(1, top + 1):
        i, level = visits[e]
        number.setdefault(i, len(number) + 1)
        out.append(f"C{number[i]}{level}{'+' if signs[i] > 0 else '-'}")
    return " - ".join(["E_l", *out, "E_r"])


def table_pd(name: str) -> PD:
    k = default_table().by_name[name]
    return PD(k.pd, signs_from_labels(k.pd))


def t_poly(lo: int, *coeffs: int) -> dict[int, int]:
    return {lo + k: c for k, c in enumerate(coeffs) if c}


@contextmanager
def elimination(path: str):
    """Force the plain-int (``"plain"``) or the numpy (``"numpy"``) elimination."""
    old = A.NUMPY_FROM, A.NUMPY_IMPORT_FROM
    A.NUMPY_FROM = A.NUMPY_IMPORT_FROM = 10**9 if path == "plain" else 1
    try:
        yield
    finally:
        A.NUMPY_FROM, A.NUMPY_IMPORT_FROM = old


def knotinfo_alexander(vec: str) -> dict[int, int]:
    """KnotInfo's ``alexander_polynomial_vector`` (lowest power 0), normalised as ours."""
    if vec.strip() in ("", "1"):
        return {0: 1}
    nums = [int(v) for v in vec.strip("[] ").split(",")]
    lo, hi, coeffs = nums[0], nums[1], nums[2:]
    out = {lo + k - (lo + hi) // 2: c for k, c in enumerate(coeffs) if c}
    return out if sum(out.values()) > 0 else {e: -c for e, c in out.items()}


@pytest.fixture(scope="module")
def knotinfo():
    return pytest.importorskip("database_knotinfo").link_list()


# -- known values ------------------------------------------------------------------

def test_small_knots():
    assert alexander(table_pd("3_1")) == t_poly(-1, 1, -1, 1)
    assert alexander(table_pd("4_1")) == t_poly(-1, -1, 3, -1)
    assert alexander(table_pd("5_1")) == t_poly(-2, 1, -1, 1, -1, 1)
    assert alexander(PD((), (), 1)) == {0: 1}
    assert format_alexander(t_poly(-1, 1, -1, 1)) == "t^-1 - 1 + t"
    assert format_alexander(t_poly(-1, -1, 3, -1)) == "-t^-1 + 3 - t"


def test_every_table_pd_code_gives_the_shipped_alexander():
    table = default_table()
    assert all(k.alexander is not None for k in table.knots)
    for k in table.knots[1:]:
        assert alexander(PD(k.pd, signs_from_labels(k.pd))) == k.alexander, k.name


def test_shipped_alexander_column_is_knotinfos(knotinfo):
    rows = {r["name"]: r for r in knotinfo[1:]}
    for k in default_table().knots:
        assert k.alexander == knotinfo_alexander(rows[k.name]["alexander_polynomial_vector"]), k.name


def test_alexander_from_knotinfo_pd_codes_up_to_11_crossings(knotinfo):
    """Every KnotInfo knot up to 11 crossings, from its own PD code (table knots included)."""
    n = 0
    for rec in knotinfo[1:]:
        if not rec["crossing_number"].isdigit() or not 3 <= int(rec["crossing_number"]) <= 11:
            continue
        pd = [tuple(x) for x in ast.literal_eval(rec["pd_notation"])]
        got = alexander(PD(tuple(pd), signs_from_labels(pd)))
        assert got == knotinfo_alexander(rec["alexander_polynomial_vector"]), rec["name"]
        n += 1
    assert n == 249 + 552  # up to 10 crossings, and the 367 + 185 with 11


def test_table_diagrams_as_words_give_the_same_polynomial():
    """pd_code(word) (the path identify takes) agrees with the PD code it came from."""
    for k in default_table().knots[1:]:
        word = close(State.parse(pd_word(k.pd)).word).word
        assert alexander_of_word(word) == k.alexander, k.name


# -- exactness and the two elimination paths ------------------------------------------

def torus_word(n: int) -> str:
    first = [f"C{i}{'u' if i % 2 else 'l'}+" for i in range(1, n + 1)]
    second = [f"C{i}{'l' if i % 2 else 'u'}+" for i in range(1, n + 1)]
    return " - ".join(["E_l", *first, *second, "E_r"])


@pytest.mark.parametrize("path", ["plain", "numpy"])
@pytest.mark.parametrize("n", [3, 9, 21, 41, 61])
def test_torus_knots_match_the_closed_form(n, path):
    """Delta(T(2, n)) = (t^n + 1) / (t + 1), symmetrised: 61 crossings need 3 primes."""
    word = close(State.parse(torus_word(n)).word).word
    with elimination(path):
        got = alexander_of_word(word)
    assert got == {k - (n - 1) // 2: (-1) ** k for k in range(n)}


def test_large_coefficients_are_exact():
    """A sum of 16 figure-eights (64 crossings): coefficients beyond one prime."""
    w = ["u-", "l+", "u+", "l-", "u-", "l+", "u+", "l-"], [0, 1, 2, 0, 3, 2, 1, 3]
    visits = [f"C{4 * i + x + 1}{lv}" for i in range(16) for lv, x in zip(*w)]
    word = State.parse(" - ".join(["E_l", *visits, "E_r"])).word
    want = {0: 1}
    for _ in range(16):
        want = mul(want, t_poly(-1, -1, 3, -1))
    assert max(abs(c) for c in want.values()) > 2**31
    for path in ("plain", "numpy"):
        with elimination(path):
            assert alexander_of_word(close(word).word) == want


def test_both_paths_agree_on_the_table():
    for k in default_table().knots[1::7]:
        pd = PD(k.pd, signs_from_labels(k.pd))
        with elimination("numpy"):
            assert alexander(pd) == k.alexander, k.name


def test_primes_are_prime_and_cover_hadamards_bound():
    for p in A.PRIMES:
        assert p < 2**31 and all(p % d for d in range(2, int(p**0.5) + 1))
    assert len(set(A.PRIMES)) == len(A.PRIMES)
    for m in (1, 10, 39, 60, 120):
        prod = 1
        for p in A._primes_for(m):
            prod *= p
        assert prod > 2 * 8 ** (m / 2)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-10**20, 10**20), min_size=1, max_size=30))
def test_interpolation_and_crt_recover_integer_coefficients(coeffs):
    primes = A._primes_for(int(70 / 1.5))  # 4 primes: > 2 * 10^20 by far
    per_prime = []
    for p in primes:
        values = [sum(c * x**i for i, c in enumerate(coeffs)) % p for x in range(len(coeffs))]
        per_prime.append(A._interpolate_mod(values, p))
    assert [A._crt([pp[i] for pp in per_prime], primes) for i in range(len(coeffs))] == coeffs


# -- properties -----------------------------------------------------------------------

KNOTS = [k.name for k in default_table().knots[1:]]


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(KNOTS), st.sampled_from(KNOTS), st.booleans())
def test_connected_sum_multiplies_and_mirror_changes_nothing(a, b, mirror_b):
    """Two table knots tied one after the other along the rope: Delta(a # b) = Delta(a) Delta(b),
    whichever chirality b has."""
    table = default_table()
    wa = State.parse(pd_word(table.by_name[a].pd)).word[0]
    wb = State.parse(pd_word(table.by_name[b].pd)).word[0]
    shift = max(code >> 2 for code in wa) + 1
    wb = tuple((code + (shift << 2)) ^ (3 if mirror_b else 0) for code in wb)  # flip level and sign
    word = close(((*wa, *wb),)).word
    assert alexander_of_word(word) == mul(table.by_name[a].alexander, table.by_name[b].alexander)


def test_links_are_refused():
    word = State.parse("r: E_l - C1u+ - C2l- - E_r; object rod: E_l - C1l+ - C2u- - E_r").word
    closed = close(word).word
    with pytest.raises(ValueError, match="knots"):
        alexander(pd_code(closed))
    with pytest.raises(ValueError, match="knots"):
        alexander(PD((), (), 2))
