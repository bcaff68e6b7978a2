"""Knot identity (semantics §5): closures, the Jones and Alexander polynomials, the knot table.

>>> from knotlang.topology import State
>>> r = identify(State.parse("E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"))
>>> r.over.name, r.over.factors
('3_1', (('3_1', True),))
"""

from .alexander import alexander_of_word, format_alexander
from .closure import Closure, LoopMap, close
from .jones import PD, format_jones, jones, jones_of_word, pd_code
from .knot_type import Identification, KnotType, identify, knot_type
from .simplify import simplify_closed
from .table import KnotTable, default_table

__all__ = ["Closure", "Identification", "KnotTable", "KnotType", "LoopMap", "PD", "alexander_of_word",
           "close", "default_table", "format_alexander", "format_jones", "identify", "jones",
           "jones_of_word", "knot_type", "pd_code", "simplify_closed"]
