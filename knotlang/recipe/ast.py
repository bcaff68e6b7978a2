"""Typed syntax tree of a ``.knot`` recipe. Every node keeps its source span."""

from __future__ import annotations

from dataclasses import dataclass, field


#: Yamakawa's four skills, the names :attr:`Step.skill` gives
SKILLS = ("loop production", "rope permutation", "rope pulling", "rope moving")


@dataclass(frozen=True)
class Span:
    line: int
    column: int
    end_line: int
    end_column: int

    @property
    def length(self) -> int:
        return max(1, self.end_column - self.column) if self.end_line == self.line else 1


NOWHERE = Span(1, 1, 1, 2)


@dataclass(frozen=True)
class Quantity:
    """A number with an optional unit, kept as written (``value``, ``unit``) and in SI."""

    value: float
    unit: str | None
    span: Span

    _SI = {"mm": 1e-3, "cm": 1e-2, "m": 1.0, "g": 1e-3, "kg": 1.0, "deg": 0.017453292519943295,
           "rad": 1.0, "N": 1.0, "Nm2": 1.0}

    @property
    def si(self) -> float:
        return self.value * self._SI.get(self.unit or "", 1.0)

    def text(self) -> str:
        return f"{_num(self.value)} {self.unit}" if self.unit else _num(self.value)


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(float(x))


@dataclass(frozen=True)
class Point:
    """``A`` (a crossing label, or a component name), ``A.over``, ``r.E_l``, ``r.S3``."""

    name: str
    attr: str | None
    span: Span

    def text(self) -> str:
        return f"{self.name}.{self.attr}" if self.attr else self.name


@dataclass(frozen=True)
class SegRef:
    """A segment: between two points along the rope (``a -> b``), or a single point form."""

    start: Point
    end: Point | None
    span: Span

    def text(self) -> str:
        return f"{self.start.text()} -> {self.end.text()}" if self.end else self.start.text()


@dataclass(frozen=True)
class StateText:
    text: str
    span: Span


@dataclass
class Component:
    kind: str  # "rope" | "rod" | "ring" | "post"
    name: str
    span: Span
    length: Quantity | None = None
    diameter: Quantity | None = None
    material: str | None = None
    stiffness: Quantity | None = None
    at: tuple[Quantity, Quantity] | None = None
    angle: Quantity | None = None

    @property
    def is_rope(self) -> bool:
        return self.kind == "rope"


@dataclass
class Fix:
    point: Point
    how: str  # "clamp" | "weight" | "hold"
    amount: Quantity | None
    span: Span


@dataclass
class Step:
    """One step as written. ``skill`` is the keyword used (``loop``, ``move``,
    ``permute``, ``arrange``, ``pull`` or a basic-operation name)."""

    keyword: str
    kind: str  # "loop" | "cross" | "arrange" | "pull_out" | "pull_kink" | "pull_apart"
    span: Span
    segment: SegRef | None = None  # loop: where; cross: the moved strand
    level: str | None = None  # cross: "over" | "under"
    target: SegRef | None = None  # cross: the segment crossed
    crossings: tuple[Point, ...] = ()  # arrange / pull: crossing labels; pull_out: the end
    at: float | None = None
    sign: int | None = None
    first: str | None = None
    size: float | None = None
    order: str | None = None  # CO_II: "same" | "reverse" order of the two new crossings along both strands
    grasp: str | None = None
    angle: Quantity | None = None
    length: Quantity | None = None
    labels: tuple[Point, ...] = ()  # `as A, B`
    expect: StateText | None = None

    @property
    def skill(self) -> str:
        """Yamakawa's skill this step is performed with (docs/language.md)."""
        if self.keyword in ("loop", "CO_I"):
            return "loop production"
        if self.keyword == "permute":
            return "rope permutation"
        if self.keyword in ("move", "CO_II", "CO_IV"):
            return "rope moving"
        if self.kind.startswith("pull"):
            return "rope pulling"
        return "rope permutation"  # AO_III: the fingers slide one strand over a crossing


#: the step kind each basic operation is written as (a planned step has only its operation)
KIND_OF_OPERATION = {"CO_I": "loop", "CO_II": "cross", "CO_IV": "cross", "AO_III": "arrange",
                     "UO_IV": "pull_out", "UO_I": "pull_kink", "UO_II": "pull_apart"}


def skill_of(keyword: str | None, op: str) -> str:
    """Yamakawa's skill of a step written with ``keyword`` (``None``: a planned step, written
    as its basic operation ``op``): the one rule the IR and the backends share."""
    return Step(keyword or op, KIND_OF_OPERATION[op], NOWHERE).skill


@dataclass
class Tighten:
    auto: bool
    pull: tuple[SegRef, ...]
    hold: tuple[SegRef, ...]
    span: Span


@dataclass
class Closure:
    over: str
    under: str | None
    span: Span


@dataclass
class Recipe:
    name: str
    span: Span
    title: str | None = None
    aliases: list[str] = field(default_factory=list)
    abok: list[int] = field(default_factory=list)
    tags: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)
    components: list[Component] = field(default_factory=list)
    fixes: list[Fix] = field(default_factory=list)
    hands: int | None = None
    approach: str | None = None
    start: StateText | None = None
    steps: list[Step] | None = None  # None: declarative (the planner fills them in)
    steps_span: Span | None = None
    goal: StateText | None = None
    closure: Closure | None = None
    tighten: Tighten | None = None
    # (item kind, span, payload) in source order: what the formatter walks
    items: list[tuple[str, Span, object]] = field(default_factory=list)


@dataclass
class RecipeFile:
    path: str
    text: str
    recipes: list[Recipe]
    comments: list[tuple[int, int, str]]  # (line, column, text)
