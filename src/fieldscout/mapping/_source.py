"""What a run did, atom activation by atom activation, recovered from a `Trajectory` or a batch.

A map is built from *activations*: maximal runs of samples during which one atom ran
(`Trajectory.segments`). For each we need the primitive (follow / ascend / descend) and its
parameters (the level of a `follow`, the gains). They come, in order of preference, from

1. ``traj.meta["atoms"]`` — ``{node: {"kind", "level", "K1", "K2"}}``, written by the
   strategies (and by anyone who drives a robot with their own loop);
2. the mission text in ``traj.meta["mission"]``: the atom's compiled expressions are evaluated
   with the robot's state at the sample where the activation started (``Y``, pose, time, marks
   from the events, ``let`` values), exactly as the runtime evaluates them when an atom starts;
3. inverting the law from the recorded turn rates: ``v omega = K1 (Y - fd) + K2 Y'`` is linear
   in ``(K1, K2, K1 fd)``, so a least-squares fit over the activation's unclipped samples gives
   the level (and gains) of a rate-form follow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import BatchResult, Trajectory

__all__ = ["Activation", "activations", "runs_of"]

KINDS = ("follow", "ascend", "descend")


@dataclass(frozen=True)
class Activation:
    """One run of one atom: samples ``start:stop`` of ``run`` (a `Trajectory`)."""

    run: int
    start: int
    stop: int
    node: int
    kind: str  # follow | ascend | descend | other
    label: str
    level: float | None = None
    K1: float | None = None
    K2: float | None = None
    end_reason: str = ""

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)


def runs_of(source) -> list[tuple[Trajectory, dict[str, float]]]:
    """``[(trajectory, let values)]`` of a `Trajectory`, a `BatchResult` or a list of either."""
    if isinstance(source, Trajectory):
        return [(source, {})]
    if isinstance(source, BatchResult):
        if source.samples is None:
            raise ConfigurationError(
                "build_map needs recorded samples: run simulate_batch with record='all' (or record=k)"
            )
        out = []
        for i in range(source.n):
            if source.stop_sample[i] < 0:
                continue
            params = {name: float(source.params[i, j]) for j, name in enumerate(source.param_names)}
            out.append((source.trajectory(i), params))
        return out
    if isinstance(source, list | tuple):
        out = []
        for s in source:
            out.extend(runs_of(s))
        return out
    raise ConfigurationError(f"cannot build a map from {type(source).__name__}: give a Trajectory or a BatchResult")


def speed_of(traj: Trajectory) -> float:
    """The vehicle's speed: ``meta["speed"]``, or (a trajectory that does not record it) the
    median step length over time of its samples (the unicycle's speed is constant)."""
    meta = traj.meta if isinstance(traj.meta, dict) else {}
    if meta.get("speed") is not None:
        return float(meta["speed"])
    dt = np.diff(np.asarray(traj.t, dtype=float))
    step = np.hypot(np.diff(np.asarray(traj.x, dtype=float)), np.diff(np.asarray(traj.y, dtype=float)))
    ok = (dt > 0) & np.isfinite(step)
    return float(np.median(step[ok] / dt[ok])) if ok.any() else 1.0


def _program(traj: Trajectory):
    text = traj.meta.get("mission") if isinstance(traj.meta, dict) else None
    if not text:
        return None
    try:
        from ..mdl import compile_plan, parse

        prog = compile_plan(parse(text))
    except Exception:  # noqa: BLE001 - the map then falls back to inverting the law
        return None
    return prog if list(prog.labels) == list(traj.labels) else None


def _end_reasons(traj: Trajectory) -> dict[tuple[int, int], str]:
    """``{(node, index): reason}`` of the atoms' end events, ``index`` the trajectory's row at the
    event's time (a batch that kept every k-th sample numbers its events by the full run's
    samples, its rows by those kept)."""
    t = np.asarray(traj.t, dtype=float)
    ends = [e for e in traj.events if e.kind == "end"]
    if not ends or not len(t):
        return {}
    tol = 1e-9 * max(1.0, abs(float(t[-1])))
    rows = np.searchsorted(t, np.array([e.t for e in ends]) - tol)
    return {(e.node, int(i)): e.reason for e, i in zip(ends, rows, strict=True)}


def activations(traj: Trajectory, params: dict[str, float] | None = None, run: int = 0) -> list[Activation]:
    """Every atom activation of ``traj`` with its primitive and parameters (see the module doc)."""
    info = traj.meta.get("atoms") if isinstance(traj.meta, dict) else None
    prog = None if info else _program(traj)
    ends = _end_reasons(traj)
    speed = speed_of(traj)
    out = []
    for sl in traj.segments():
        node = int(traj.atom[sl.start])
        label = traj.atom_label(node)
        stop = sl.stop
        reason = ends.get((node, stop - 1), ends.get((node, stop), ""))
        kind, level, K1, K2 = "other", None, None, None
        if info:
            d = info.get(node, info.get(str(node), {}))
            kind = d.get("kind", _kind_from_label(label))
            level, K1, K2 = d.get("level"), d.get("K1"), d.get("K2")
        elif prog is not None:
            kind, level, K1, K2 = _from_program(prog, traj, node, sl.start, params or {})
        else:
            kind = _kind_from_label(label)
        if kind == "follow" and (level is None or not math.isfinite(level)):
            level, K1, K2 = _invert_follow(traj, sl, speed)
        out.append(Activation(run, sl.start, stop, node, kind, label,
                              None if level is None else float(level),
                              None if K1 is None else float(K1), None if K2 is None else float(K2),
                              reason))  # fmt: skip
    return out


def _kind_from_label(label: str) -> str:
    head = label.split(" ", 1)[0] if label else ""
    return head if head in KINDS else "other"


# --- evaluating an atom's arguments as the runtime does when it starts ---------------------


def _state_at(traj: Trajectory, k: int) -> dict[str, float]:
    Y = traj.Y[: k + 1]
    valid = np.flatnonzero(np.isfinite(Y))
    y_last = float(Y[valid[-1]]) if len(valid) else math.nan
    return {"Y": y_last, "x": float(traj.x[k]), "y": float(traj.y[k]), "t": float(traj.t[k] - traj.t[0]),
            "theta": float(traj.theta[k])}  # fmt: skip


def _from_program(prog, traj, node, k, params):
    from ..mdl import _tables as P
    from ..primitives import PRIMITIVE_NAMES

    row = prog.nodes[node]
    if row[P.N_KIND] != P.K_ATOM:
        return "other", None, None, None
    names = {v: k_ for k_, v in PRIMITIVE_NAMES.items()}
    kind = names.get(int(row[P.N_PRIM]), "other")
    lets = prog.resolve_params({k_: v for k_, v in params.items() if k_ in prog.param_names})[0]
    state = _state_at(traj, k)
    marks = {}
    for e in traj.events:
        if e.kind == "mark" and e.sample <= k and 0 <= e.node < len(prog.nodes):
            marks[int(prog.nodes[e.node, P.N_MARK])] = _state_at(traj, min(e.sample, len(traj) - 1))

    def ev(col):
        e = int(row[col])
        return None if e < 0 else _eval(prog, e, state, lets, marks)

    level = state["Y"] if kind == "follow" and row[P.N_LEVEL] < 0 else (ev(P.N_LEVEL) if kind == "follow" else None)
    return kind, level, ev(P.N_K1), ev(P.N_K2)


def _eval(prog, e, state, lets, marks) -> float:
    """The runtime's stack machine (``runtime._eval``) for the state at an atom's start."""
    from ..mdl import _tables as P

    var = (state["Y"], state["t"], state["x"], state["y"], state["theta"], 0.0, 0.0)
    start = (state["Y"], state["x"], state["y"], state["t"], state["theta"])
    attrs = ("Y", "x", "y", "t", "theta")
    s0, n = prog.exprs[e]
    stack: list[float] = []
    binary = {
        P.OP_ADD: lambda a, b: a + b, P.OP_SUB: lambda a, b: a - b, P.OP_MUL: lambda a, b: a * b,
        P.OP_DIV: lambda a, b: a / b if b != 0 else math.nan, P.OP_MIN: min, P.OP_MAX: max,
    }  # fmt: skip
    for op, a, b in prog.code[s0 : s0 + n]:
        if op == P.OP_CONST:
            stack.append(float(prog.consts[a]))
        elif op == P.OP_PARAM:
            stack.append(float(lets[a]))
        elif op == P.OP_VAR:
            stack.append(var[a])
        elif op == P.OP_START:
            stack.append(start[a])
        elif op == P.OP_MARK:
            m = marks.get(int(a))
            stack.append(m[attrs[b]] if m else math.nan)
        elif op == P.OP_NEG:
            stack[-1] = -stack[-1]
        elif op == P.OP_ABS:
            stack[-1] = abs(stack[-1])
        elif op == P.OP_SQRT:
            stack[-1] = math.sqrt(stack[-1]) if stack[-1] >= 0 else math.nan
        elif op in binary:
            r = stack.pop()
            stack[-1] = binary[op](stack[-1], r)
        else:  # conditions never appear in arguments
            return math.nan
    return float(stack[0]) if stack else math.nan


def _invert_follow(traj: Trajectory, sl: slice, speed: float):
    """``(level, K1, K2)`` of a rate-form follow from ``v omega = K1 Y + K2 Y' - K1 fd``."""
    w = traj.omega[sl]
    Y, yd = traj.Y[sl], traj.ydot[sl]
    wmax = traj.meta.get("max_turn_rate") if isinstance(traj.meta, dict) else None
    ok = np.isfinite(w) & np.isfinite(Y) & np.isfinite(yd)
    if wmax:
        ok &= np.abs(w) < 0.999 * float(wmax)
    if ok.sum() < 5:
        return None, None, None
    A = np.column_stack([Y[ok], yd[ok], np.ones(ok.sum())])
    coef, *_ = np.linalg.lstsq(A, speed * w[ok], rcond=None)
    K1, K2, c = (float(v) for v in coef)
    if not (K1 > 0 and math.isfinite(c)):
        return None, None, None
    return -c / K1, K1, K2
