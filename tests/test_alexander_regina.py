"""Peer check: Regina's Alexander polynomial against ours on random closed knot diagrams.

Regina (PyPI ``regina``, GPL) is a test-only dependency; without it these tests are
skipped. The knot goes to Regina as a signed Gauss code read off the closed word, so
Regina rebuilds the diagram itself. Both elimination paths (plain ints, numpy) are
checked, on hypothesis' curves and on seeded walks of up to 46 crossings.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import knotted_curves, random_walks, smooth_curves
from test_alexander import elimination

from knotlang.identify import close
from knotlang.identify.alexander import alexander_of_word
from knotlang.topology.projection import project
from knotlang.topology.word import canonical_word

regina = pytest.importorskip("regina")

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def signed_gauss(comp: tuple[int, ...]) -> str:
    return "".join(f"{'O' if code & 2 else 'U'}{code >> 2}{'+' if code & 1 else '-'}" for code in comp)


def regina_alexander(link) -> dict[int, int]:
    """Regina's polynomial (lowest power 0), normalised as ours: symmetric, Delta(1) = 1."""
    a = link.alexander()
    coeffs = [a[i] for i in range(a.degree() + 1)]
    lo = next(i for i, c in enumerate(coeffs) if c)
    out = {i - (lo + a.degree()) // 2: c for i, c in enumerate(coeffs) if c}
    return out if sum(out.values()) > 0 else {e: -c for e, c in out.items()}


@settings(max_examples=60, **SETTINGS)
@given(st.one_of(random_walks(min_points=4, max_points=22), smooth_curves(max_points=40),
                 knotted_curves(max_points=70)), st.booleans(), st.sampled_from(["plain", "numpy"]))
def test_alexander_matches_regina_on_random_knots(points, over, path):
    try:
        state = project([points])
    except ValueError:
        return
    word = canonical_word(close(state.word, over).word)
    if not word[0]:
        return  # no crossing: Regina's Gauss codes need at least one
    with elimination(path):
        ours = alexander_of_word(word)
    assert ours == regina_alexander(regina.Link.fromSignedGauss(signed_gauss(word[0]))), state.text


def test_alexander_matches_regina_on_large_seeded_walks():
    """Hypothesis keeps its curves small; these seeded random walks give 10 to 46 crossings."""
    import numpy as np

    rng = np.random.default_rng(11)
    sizes = []
    while len(sizes) < 24:
        try:
            state = project([np.cumsum(rng.normal(size=(int(rng.integers(30, 70)), 3)), axis=0)])
        except ValueError:
            continue
        word = canonical_word(close(state.word).word)
        if len(word[0]) < 20:
            continue
        theirs = regina_alexander(regina.Link.fromSignedGauss(signed_gauss(word[0])))
        for path in ("plain", "numpy"):
            with elimination(path):
                assert alexander_of_word(word) == theirs, state.text
        sizes.append(len(word[0]) // 2)
    assert max(sizes) >= 40
