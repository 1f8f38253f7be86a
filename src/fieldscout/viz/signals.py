"""`plot_signals` (reading, heading angle and turn rate against time) and `plot_phase` (the
``{r, phi}`` plane of the paper's Figs. 7-8)."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigurationError
from ..trajectory import Trajectory
from ._style import atom_colour, atom_names, new_axes

__all__ = ["plot_signals", "plot_phase", "paper_phi", "break_wraps"]

TWO_PI = 2.0 * np.pi


def _check(traj):
    if not isinstance(traj, Trajectory):
        raise ConfigurationError(f"expected a Trajectory, got {type(traj).__name__}")
    if len(traj) == 0:
        raise ConfigurationError("the trajectory has no samples to draw")


def paper_phi(phi) -> np.ndarray:
    """The paper's ``phi`` in ``[0, 2 pi)`` from fieldscout's ``(-pi, pi]``: ``phi mod 2 pi``.

    fieldscout (docs/design.md) wraps ``phi = theta - alpha`` to ``(-pi, pi]``; the paper measures it in
    ``[0, 2 pi)``. Non-negative angles are unchanged, negative ones gain ``2 pi``: our ascent
    manifold ``-pi/2`` is the paper's ``3 pi/2``, the terminal orbit of Corollary 3 (``phi = pi``)
    is ``pi`` in both. This is `fieldscout.theory.to_paper_angle`.
    """
    from ..theory import to_paper_angle

    return to_paper_angle(phi)


def break_wraps(angle, *others, jump: float = np.pi):
    """Insert NaN where ``angle`` jumps by more than ``jump`` (a wrap), so lines are not drawn across."""
    a = np.asarray(angle, dtype=float)
    cut = np.flatnonzero(np.abs(np.diff(a)) > jump) + 1
    out = [np.insert(a, cut, np.nan)]
    out += [np.insert(np.asarray(o, dtype=float), cut, np.nan) for o in others]
    return out


def _shade_atoms(axes, traj: Trajectory):
    names = atom_names(traj)
    t = traj.t
    seen: set[int] = set()
    segs = traj.segments()
    for seg in segs:
        node = int(traj.atom[seg.start])
        t0 = t[seg.start]
        t1 = t[min(seg.stop, len(t) - 1)]
        label = names[node] if node not in seen else None
        seen.add(node)
        for j, ax in enumerate(axes):
            ax.axvspan(t0, t1, color=atom_colour(node), alpha=0.12, lw=0, label=label if j == 0 else None)
    for seg in segs[1:]:
        for ax in axes:
            ax.axvline(t[seg.start], color="0.3", lw=0.6, ls=":")


def plot_signals(traj: Trajectory, *, level: float | None = None, fig=None, figsize=(8.0, 6.4)):
    """A figure of three panels against time; returns the Figure.

    1. ``Y - fd`` when ``level`` (the isoline's ``fd``) is given, else the reading ``Y``; the true
       value ``f`` (dashed) too when it differs from the reading (noise, bias, quantisation);
    2. ``phi``, the heading relative to the isoline tangent, in fieldscout's ``(-pi, pi]``
       (0: along the isoline, higher values on the right; ``-pi/2``: straight up the gradient);
    3. ``omega``, the turn rate applied.

    The stretch each atom ran is shaded in its colour, with a dotted line at each change.
    """
    _check(traj)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figsize)
    axes = fig.subplots(3, 1, sharex=True)
    t = traj.t
    if level is not None:
        fd = float(level)
        axes[0].plot(t, traj.Y - fd, color="k", lw=1.0, label="Y - fd")
        if not np.allclose(traj.Y, traj.f, equal_nan=True):
            axes[0].plot(t, traj.f - fd, color="tab:blue", lw=0.8, ls="--", label="f - fd")
        axes[0].axhline(0.0, color="0.4", lw=0.6)
        axes[0].set_ylabel(f"Y - fd  (fd = {fd:g})")
    else:
        axes[0].plot(t, traj.Y, color="k", lw=1.0, label="Y")
        if not np.allclose(traj.Y, traj.f, equal_nan=True):
            axes[0].plot(t, traj.f, color="tab:blue", lw=0.8, ls="--", label="f")
        axes[0].set_ylabel("Y")
    ph, tt = break_wraps(traj.phi, t)
    axes[1].plot(tt, ph, color="k", lw=1.0)
    axes[1].set_ylim(-np.pi - 0.2, np.pi + 0.2)
    axes[1].set_yticks([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], ["-π", "-π/2", "0", "π/2", "π"])
    axes[1].set_ylabel("φ [rad]")
    axes[2].plot(t, traj.omega, color="k", lw=1.0)
    axes[2].set_ylabel("ω [rad/s]")
    axes[2].set_xlabel("t [s]")
    _shade_atoms(axes, traj)
    for ax in axes:
        ax.grid(alpha=0.25)
    axes[0].legend(fontsize=7, loc="best")
    axes[0].set_title(f"{traj.reason}: {len(traj)} samples, {traj.duration:g} s", fontsize=9)
    return fig


def plot_phase(traj: Trajectory, center, *, ax=None, target=None, colour="k", label=None):
    """The ``{phi, r}`` phase plane of the paper's Figs. 7-8; returns the axes.

    ``r`` is the distance from the robot to ``center`` (the maximum), ``phi`` the trajectory's
    heading relative to the isoline tangent, converted to the paper's ``[0, 2 pi)`` by
    `paper_phi` (``phi mod 2 pi``; lines are broken where it wraps). ``target=(r, phi)`` marks a
    point (Corollary 3's ``(v/K1, pi)``). Start: circle, end: square.
    """
    _check(traj)
    try:
        cx, cy = (float(c) for c in center)
    except (TypeError, ValueError):
        raise ConfigurationError(f"center must be (x, y), got {center!r}") from None
    ax = new_axes(ax, figsize=(6.0, 4.8))
    r = np.hypot(traj.x - cx, traj.y - cy)
    p = paper_phi(traj.phi)
    pp, rr = break_wraps(p, r)
    ax.plot(pp, rr, color=colour, lw=1.0, label=label)
    ax.plot(p[0], r[0], "o", ms=7, mfc="white", mec=colour, mew=1.5, zorder=5, label="start")
    ax.plot(p[-1], r[-1], "s", ms=6, mfc=colour, mec=colour, zorder=5, label="end")
    if target is not None:
        tr_, tp = (float(v) for v in target)
        ax.plot(tp, tr_, "+", ms=14, mew=2, color="crimson", zorder=6,
                label=f"(r, φ) = ({tr_:.3g}, {tp / np.pi:.3g}π)")
    ax.set_xlim(0, TWO_PI)
    ax.set_xticks([0, np.pi / 2, np.pi, 1.5 * np.pi, TWO_PI], ["0", "π/2", "π", "3π/2", "2π"])
    ax.set_xlabel("φ (paper convention, [0, 2π)) [rad]")
    ax.set_ylabel("r = |p - center|")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.25)
    return ax
