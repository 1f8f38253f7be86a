"""The Executive: runs a mission against a stream of readings, one control period at a time.

It is independent of any simulator: a real robot's control loop reads its sensor and pose,
calls `Executive.step`, and sends the returned command to its motors::

    exe = Executive(mission, speed=0.5, period=0.02, domain=(0, 100, 0, 80))
    exe.reset(t=clock(), pose=read_pose())
    while True:
        cmd = exe.step(clock(), read_sensor(), read_pose())   # reading None = no sample
        if cmd.done:
            break
        send_turn_rate(cmd.turn_rate(read_pose()[2], 0.02, max_turn_rate=1.5))
        sleep_until_next_period()

`fieldscout.simulate` drives exactly this object; the batch engine runs the same compiled
runtime (``runtime.robot_step``) for many robots at once. Both take a mission as anything
`as_plan` accepts: mission text, a ``.mdl`` path, a plan or a primitive.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..errors import ConfigurationError, MissionError
from ..estimators import BackwardDifference, Estimator
from ..fields import Box
from ..primitives import FOLLOW, PRIMITIVE_NAMES, SIDES, Command, Primitive
from ..trajectory.events import EVENT_KINDS, FOLLOW_SIDES, LAW_FORMS, Event
from . import ast
from . import program as st
from . import runtime as rt
from .compiler import compile_plan
from .parser import parse, parse_file
from .program import K_ATOM, N_FORM, N_KIND, N_PRIM, N_SIDE, Program

__all__ = ["Executive", "Event", "as_plan", "primitive_plan", "END_REASONS", "STOP_REASONS", "ERROR_TEXT",
           "describe_error"]

END_REASONS = ("", "until", "within", "complete", "cut", "stopped")
#: how a run ended (codes of ``robot_halt``'s reason)
STOP_REASONS = ("duration", "left_domain", "no_data", "error", "done", "interrupted")
#: the message template of each runtime error code (``{value}``: the value that was wrong)
ERROR_TEXT = {
    st.ERR_LEVEL: "its level evaluated to {value!r} when it started",
    st.ERR_K1: "its gain K1 evaluated to {value!r} (gains must be positive)",
    st.ERR_K2: "its gain K2 evaluated to {value!r} (gains must be positive)",
    st.ERR_WITHIN: "its timer `within` evaluated to {value!r} (must be positive)",
    st.ERR_COUNT: "its repeat count evaluated to {value!r} (must be a whole number from 0 to 2^53)",
    st.ERR_COMMAND: "its law gave a non-finite command ({value!r})",
    st.ERR_LOOP: "the mission looped without ever running an atom",
    st.ERR_READING: "the reading it started on was {value!r} (a reading must be finite)",
}

ERROR_NAMES = {
    st.ERR_LEVEL: "bad_level", st.ERR_K1: "bad_K1", st.ERR_K2: "bad_K2", st.ERR_WITHIN: "bad_within",
    st.ERR_COUNT: "bad_count", st.ERR_COMMAND: "bad_command", st.ERR_LOOP: "loop",
    st.ERR_READING: "bad_reading",
}  # fmt: skip


def describe_error(program: Program, code: int, node: int, value: float) -> str:
    """A sentence for a runtime error of ``node`` (as recorded by the runtime)."""
    what = ERROR_TEXT.get(int(code), f"runtime error {int(code)}").format(value=float(value))
    label = program.labels[int(node)] if 0 <= node < len(program.labels) else "mission"
    return f"{label}: {what}"


_PRIMITIVE = {code: name for name, code in PRIMITIVE_NAMES.items()}
_SIDE = {SIDES[name]: name for name in FOLLOW_SIDES}


def events_from_array(program: Program, ev: np.ndarray) -> list[Event]:
    """Decode runtime event rows (columns ``_state.EV_*``: robot, sample, t, node, kind, reason,
    and for an atom's start the values its level, K1 and K2 evaluated to); a follow's side is
    the node's (``N_SIDE``, fixed when the plan was compiled), like the form."""
    out = []
    nodes = program.nodes
    for row in ev:
        kind = EVENT_KINDS[int(row[st.EV_KIND])]
        node = int(row[st.EV_NODE])
        code = int(row[st.EV_REASON])
        if kind == "end":
            reason = END_REASONS[code]
        elif kind == "stop":
            reason = STOP_REASONS[code]
        elif kind == "error":
            reason = ERROR_NAMES.get(code, str(code))
        else:
            reason = ""
        label = program.labels[node] if 0 <= node < len(program.labels) else ""
        e = Event(float(row[st.EV_T]), int(row[st.EV_SAMPLE]), kind, node, label, reason)
        if kind == "start" and 0 <= node < len(nodes) and nodes[node, N_KIND] == K_ATOM:
            prim = int(nodes[node, N_PRIM])
            # a value that did not evaluate to a number stays NaN (the error event says why)
            level = float(row[st.EV_LEVEL]) if prim == FOLLOW else None
            side = _SIDE[int(nodes[node, N_SIDE])] if prim == FOLLOW else ""
            e = Event(e.t, e.sample, kind, node, label, reason, primitive=_PRIMITIVE[prim],
                      form=LAW_FORMS[int(nodes[node, N_FORM])], level=level,
                      K1=float(row[st.EV_K1]), K2=float(row[st.EV_K2]), side=side)  # fmt: skip
        out.append(e)
    return out


def primitive_plan(p: Primitive) -> ast.Plan:
    """A one-atom plan for a primitive; its parameters become ``let`` constants so that a
    batch can override them per robot (``level``, ``K1``, ``K2``)."""
    body: list[ast.Stmt] = []
    args: list[tuple[str, ast.Expr]] = []
    for name, value in p.params().items():
        if value is None:
            continue
        if isinstance(value, str):
            args.append((name, ast.Str(value)))
        else:
            body.append(ast.Let(name, ast.Num(float(value))))
            args.append((name, ast.Name(name)))
    body.append(ast.Atom(p.kind, tuple(args)))
    return ast.Plan(tuple(body))


def as_plan(mission) -> ast.Plan:
    """Accept a `Plan`, a statement (an `Atom`, a `Block`...), a primitive, mission text, or
    the path of a ``.mdl`` file.

    Examples
    --------
    A primitive becomes a one-atom plan with its parameters as ``let`` constants:

    >>> import fieldscout as fs
    >>> from fieldscout import mdl
    >>> p = mdl.as_plan(fs.Ascend(K1=2))
    >>> print(mdl.format(p), end="")
    let K1 = 2
    let K2 = 1
    ascend(K1=K1, K2=K2, form="rate")
    >>> mdl.as_plan("ascend(K1=2) within 3") == mdl.parse("ascend(K1=2) within 3")
    True
    """
    if isinstance(mission, ast.Plan):
        return mission
    if isinstance(mission, Primitive):
        return primitive_plan(mission)
    if isinstance(mission, ast.Stmt):
        return ast.Plan((mission,))
    if isinstance(mission, Path) or (
        isinstance(mission, str) and mission.endswith(".mdl") and "\n" not in mission
    ):
        if not os.path.exists(mission):
            raise MissionError(f"mission file {str(mission)!r} does not exist")
        return parse_file(mission)
    if isinstance(mission, str):
        return parse(mission)
    raise MissionError(
        f"a mission is mission text, a .mdl path, a Plan or a primitive "
        f"(FollowIsoline, Ascend, Descend); got {type(mission).__name__}"
    )


class Executive:
    """The runtime of one mission for one robot (see the module docstring).

    Parameters
    ----------
    mission
        Mission text, a ``.mdl`` path, a plan, a primitive or a compiled `Program`.
    speed : float
        The vehicle's speed (the isoline law divides by it).
    period : float
        The control period in seconds (heading forms integrate over it).
    estimator : Estimator, optional
        The derivative filter for ``Y'`` (default `BackwardDifference`).
    domain : Box or tuple, optional
        The box ``left_domain`` tests (None: never left).
    params : dict, optional
        Values of the mission's ``let`` constants.

    Raises
    ------
    fieldscout.errors.ConfigurationError
        A speed or period that is not positive, or unknown ``params``.
    fieldscout.errors.MissionError
        Mission text that does not parse or check.

    Examples
    --------
    Each `step` takes this period's reading and pose and returns the command for the coming
    period; the mission ends when its timer runs out:

    >>> from fieldscout import Executive
    >>> exe = Executive("follow(level=0.5, K1=2, K2=2) within 1", speed=1.0, period=0.1)
    >>> round(exe.step(0.0, 0.4, (0.0, 0.0, 0.0)).omega, 6)   # (K1/v)(Y - fd), no Y' yet
    -0.2
    >>> exe.status, exe.atom
    ('running', 'follow (line 1)')
    >>> cmds = [exe.step(0.1 * k, 0.5, (0.1 * k, 0.0, 0.0)) for k in range(1, 12)]
    >>> cmds[-1].done, exe.status
    (True, 'done')
    """

    def __init__(
        self,
        mission,
        *,
        speed: float,
        period: float,
        estimator: Estimator | None = None,
        domain: Box | tuple[float, float, float, float] | None = None,
        params: dict[str, float] | None = None,
    ):
        if not (math.isfinite(speed) and speed > 0):
            raise ConfigurationError(f"Executive speed must be positive, got {speed!r}")
        if not (math.isfinite(period) and period > 0):
            raise ConfigurationError(f"Executive period must be positive, got {period!r}")
        self.program = mission if isinstance(mission, Program) else compile_plan(as_plan(mission))
        self.speed = float(speed)
        self.period = float(period)
        self.estimator = estimator or BackwardDifference()
        self.domain = Box.of(domain)
        self.params = self.program.resolve_params(params)
        self.layout = st.Layout(self.program, self.estimator.window)
        p = self.program
        self._P = (p.nodes, p.code, p.exprs, p.consts, p.preds)
        self._stack = np.zeros(p.max_stack)
        self._ev = np.zeros((4 * len(p.nodes) + 8, st.EV_COLS))
        self._ev_n = np.zeros(1, dtype=np.int64)
        self.reset()

    # --- the contract ------------------------------------------------------------------
    def reset(self, t: float = 0.0, pose=None) -> None:
        """Start the mission afresh (state, marks, filter, events)."""
        self._F2, self._I2 = self.layout.new_state(1)
        self._F, self._I = self._F2[0], self._I2[0]  # views for reading the state
        self._R = (self._F2, self._I2, self.params, self.layout.vector, self._stack, self._ev, self._ev_n)
        self.events: list[Event] = []
        self._last_pose = pose

    def step(self, t: float, reading: float | None, pose) -> Command:
        """Feed this period's sample (``None``: no reading arrived) and pose; get the command."""
        x, y, th = (float(v) for v in pose)
        valid = reading is not None
        value = float(reading) if valid else 0.0
        outside = self.domain is not None and not self.domain.contains_xy(x, y)
        self._ev_n[0] = 0
        kind, cmd = rt.robot_step(self._P, self._R, 0, float(t), value, valid, x, y, th, outside, self.speed,
                                  self.period, 0)  # fmt: skip
        self._collect()
        atom = int(self._I[st.I_ATOM])
        if kind == st.CMD_OMEGA:
            return Command(omega=cmd, atom=atom)
        if kind == st.CMD_HEADING:
            return Command(heading=cmd, atom=atom)
        return Command(done=True, atom=-1)

    def stop(self, t: float, reason: str = "duration") -> None:
        """End the mission from outside (time is up, left the domain, ...)."""
        self._ev_n[0] = 0
        rt.robot_halt(self._R, 0, float(t), STOP_REASONS.index(reason), 0)
        self._collect()

    # --- what it knows -----------------------------------------------------------------
    @property
    def status(self) -> str:
        """``running``, ``done`` or ``error``."""
        return ("running", "done", "error")[int(self._I[st.I_STATUS])]

    @property
    def error(self) -> str | None:
        if self._I[st.I_STATUS] != st.FAILED:
            return None
        return describe_error(self.program, self._I[st.I_ERR], self._I[st.I_ERRNODE], self._F[st.G_ERRVAL])

    @property
    def atom(self) -> str | None:
        """Label of the running atom."""
        a = int(self._I[st.I_ATOM])
        return self.program.labels[a] if a >= 0 and self.status == "running" else None

    @property
    def derivative(self) -> float:
        """The filter's latest estimate of ``Y'``."""
        return float(self._F[st.G_YDOT])

    def marks(self) -> dict[str, dict[str, float]]:
        """The marks set so far: ``{name: {Y, x, y, t, theta}}``."""
        L = self.layout.vector
        out = {}
        for slot, name in enumerate(self.program.mark_names):
            if self._I[L[st.L_MI] + slot]:
                b = L[st.L_M_BASE] + slot * st.MK_SIZE
                out[name] = dict(zip(("Y", "x", "y", "t", "theta"), map(float, self._F[b : b + 5]), strict=True))
        return out

    def _collect(self):
        n = int(self._ev_n[0])
        if n > len(self._ev):  # cannot happen with the size above; never lose events silently
            raise RuntimeError(f"{n} events in one period overflowed the buffer")
        if n:
            self.events.extend(events_from_array(self.program, self._ev[:n]))
