"""`Event`: something that happened in a mission, as the runtime recorded it.

The runtime (`fieldscout.mdl.Executive`, and the batch engine, which runs the same compiled code)
records an event when an atom or block starts or ends, a mark is set, the mission is done, fails
or is stopped. The start of an atom also says what the atom was at that moment: its primitive
(``follow``, ``ascend``, ``descend``), the form of its law (``rate`` or ``heading``) and the
values its ``level``, ``K1`` and ``K2`` evaluated to when it started (they may be expressions of
the reading, the pose, marks and ``let`` constants), and for a ``follow`` the side of the robot
it keeps the higher values on (``right`` or ``left``). Other events leave those fields empty
(``""`` and None).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Event", "EVENT_KINDS", "ATOM_PRIMITIVES", "LAW_FORMS", "FOLLOW_SIDES", "EVENT_COLUMNS", "ATOM_COLUMNS",
           "event_from_record"]

EVENT_KINDS = ("start", "end", "mark", "done", "error", "stop")
#: the primitives an atom can run (the language's two letters, the gradient one both ways)
ATOM_PRIMITIVES = ("follow", "ascend", "descend")
#: the forms of a law, by their code in the compiled tables (``primitives.RATE``, ``HEADING``)
LAW_FORMS = ("rate", "heading")
#: the sides a follow keeps the higher values on (``primitives.SIDES``)
FOLLOW_SIDES = ("right", "left")
#: what an atom's start records, as columns of an events table (NaN / "" on other events)
ATOM_COLUMNS = ("primitive", "form", "level", "K1", "K2", "side")
EVENT_COLUMNS = ("t", "sample", "kind", "node", "label", "reason", *ATOM_COLUMNS)


@dataclass(frozen=True)
class Event:
    """Something that happened in a mission: an atom/block started or ended (and why), a mark.

    Examples
    --------
    >>> import fieldscout as fs
    >>> F = fs.fields.catalogue.load("radial-gaussian")
    >>> tr = fs.simulate(F, "follow(level=Y - 0.05, K1=4, K2=2) within 1", start=(0.5, 0, 0), duration=1)
    >>> e = next(e for e in tr.events if e.primitive)  # the atom's start (events[0]: the plan's)
    >>> e.kind, e.primitive, e.form, round(e.level - float(tr.Y[0]), 12), e.K1, e.K2, e.side
    ('start', 'follow', 'rate', -0.05, 4.0, 2.0, 'right')
    """

    t: float
    sample: int
    kind: str  # start | end | mark | done | error | stop
    node: int
    label: str
    reason: str = ""  # for end: until | within | complete | cut | stopped; for stop: STOP_REASONS
    primitive: str = ""
    """for the start of an atom: ``follow``, ``ascend`` or ``descend`` (else ``""``)"""
    form: str = ""
    """for the start of an atom: ``rate`` or ``heading``"""
    level: float | None = None
    """for the start of a ``follow``: the level it evaluated to (the reading, for ``follow()``)"""
    K1: float | None = None
    """for the start of an atom: the gain ``K1`` it evaluated to"""
    K2: float | None = None
    """for the start of an atom: the gain ``K2`` it evaluated to"""
    side: str = ""
    """for the start of a ``follow``: the side of the robot it keeps the higher values on,
    ``right`` (clockwise round a maximum) or ``left`` (``""`` for other atoms and events)"""


def event_from_record(r) -> Event:
    """An `Event` from a row of an events table (a mapping or a namedtuple with the
    `EVENT_COLUMNS`; tables written before atoms recorded their arguments lack the last ones,
    and a follow's side there reads ``""``: not recorded)."""
    get = r.get if hasattr(r, "get") else (lambda k, d=None: getattr(r, k, d))

    def num(k):
        v = get(k)
        return None if v is None else float(v)

    prim = get("primitive") or ""
    prim = prim if isinstance(prim, str) else ""
    side = get("side") if prim == "follow" else ""
    side = side if side in FOLLOW_SIDES else ""
    return Event(float(get("t")), int(get("sample")), str(get("kind")), int(get("node")), str(get("label")),
                 str(get("reason") or ""), primitive=prim, form=str(get("form") or "") if prim else "",
                 level=num("level") if prim == "follow" else None, K1=num("K1") if prim else None,
                 K2=num("K2") if prim else None, side=side)  # fmt: skip
