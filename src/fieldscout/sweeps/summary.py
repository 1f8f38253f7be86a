"""A sweep at a glance: a table per axis, and a picture of one metric for 1-D and 2-D sweeps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigurationError, did_you_mean

__all__ = ["axis_summary", "plot_sweep", "metric_column"]


def metric_column(data, metric: str):
    """The robots' column ``metric`` (numbers), or a `ConfigurationError` naming the choices."""
    import pandas as pd

    df = data.robots
    numeric = [c for c in df.columns if pd.api.types.is_numeric_dtype(df[c]) and c not in ("point", "robot")]
    if metric not in numeric:
        raise ConfigurationError(f"no numeric column {metric!r} in the sweep's robots{did_you_mean(metric, numeric)}; "
                                 f"it has: {', '.join(numeric)}")  # fmt: skip
    return df[metric]


def axis_summary(data, metric: str = "path_length") -> dict:
    """Per axis, per value: robots, the share that ended ``done``, and the median and quartiles of
    ``metric`` over those robots.

    Parameters
    ----------
    data
        A `SweepData` (`load_sweep`).
    metric
        A numeric column of ``data.robots`` (``path_length``, ``t_end``, ``Y_end``, ...).

    Returns
    -------
    dict
        ``{axis: DataFrame indexed by the axis' values with columns robots, done, median, q25, q75}``.

    Examples
    --------
    >>> fieldscout.sweeps.axis_summary(fieldscout.load_sweep("study/"), "t_end")["K1"]   # doctest: +SKIP
    """
    import pandas as pd

    df = data.robots.copy()
    df["_m"] = metric_column(data, metric)
    df["_done"] = df["reason"] == "done"
    out = {}
    for axis in data.axes:
        if axis not in df:
            continue
        g = df.groupby(axis, sort=True)
        out[axis] = pd.DataFrame({
            "robots": g.size(), "done": g["_done"].mean(), "median": g["_m"].median(),
            "q25": g["_m"].quantile(0.25), "q75": g["_m"].quantile(0.75),
        })  # fmt: skip
    return out


def _varied(data) -> list[str]:
    """The axes with more than one value, replicates (``seed``) aside."""
    return [a for a in data.axes if a != "seed" and a in data.robots and data.robots[a].nunique() > 1]


def plot_sweep(data, metric: str = "path_length", path=None):
    """A line plot (one varied axis: median and quartiles of ``metric``) or a heat map (two
    axes: median of ``metric``); None for other sweeps. Saved to ``path`` if given.

    Parameters
    ----------
    data
        A `SweepData`.
    metric
        A numeric column of ``data.robots``.
    path
        Where to save the picture (PNG, ...); the figure is returned either way.

    Returns
    -------
    matplotlib.figure.Figure or None

    Examples
    --------
    >>> fieldscout.sweeps.plot_sweep(fieldscout.load_sweep("study/"), "t_end", "t_end.png")   # doctest: +SKIP
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    axes = _varied(data)
    values = metric_column(data, metric)
    if len(axes) not in (1, 2) or not len(values):
        return None
    df = data.robots.assign(_m=values)
    fig, ax = plt.subplots(figsize=(6, 4.2), dpi=110)
    if len(axes) == 1:
        a = axes[0]
        g = df.groupby(a)["_m"]
        x = np.asarray(g.median().index)
        numeric = np.issubdtype(x.dtype, np.number)
        pos = x if numeric else np.arange(len(x))
        ax.fill_between(pos, g.quantile(0.25), g.quantile(0.75), alpha=0.25, label="quartiles")
        ax.plot(pos, g.median(), "o-", label="median")
        if not numeric:
            ax.set_xticks(pos, [str(v) for v in x])
        ax.set_xlabel(a)
        ax.set_ylabel(metric)
        ax.legend()
    else:
        a, b = axes
        table = df.pivot_table(index=b, columns=a, values="_m", aggfunc="median")
        im = ax.imshow(table.to_numpy(), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(table.shape[1]), [f"{v:.3g}" if isinstance(v, float) else str(v) for v in table.columns])
        ax.set_yticks(range(table.shape[0]), [f"{v:.3g}" if isinstance(v, float) else str(v) for v in table.index])
        ax.set_xlabel(a)
        ax.set_ylabel(b)
        fig.colorbar(im, ax=ax, label=f"median {metric}")
    ax.set_title(f"{data.info.get('title', 'sweep')}: {metric}")
    fig.tight_layout()
    if path is not None:
        fig.savefig(Path(path))
    return fig
