"""The sweep's figure: each metric against each grid field and, under Monte Carlo, each
metric's distribution (`PlotSweep`)."""

from __future__ import annotations

import numpy as np

from .tables import GridColumns

DEFAULT_PLOT_METRICS = (
    "steady_distance",
    "max_distance_after_settling",
    "corner_excursion",
    "plane_overshoot",
    "peak_torque",
)


def PlotSweep(table, x=None, y=None, path=None, compare=None):
    """The sweep's figure: each metric `y` against each grid field `x` (the median over the
    other grid fields and the samples, with the 10-90 % band under Monte Carlo; one line per
    value of `compare`), and, under Monte Carlo, each
    metric's distribution (CDF), one curve per value of `compare` side by side.

    Args:
        table: `RunSweep`'s table.
        x: a grid column or a list of them (default: every grid column that varies).
        y: a metric column or a list of them (default: those of `DEFAULT_PLOT_METRICS` that
            are defined, plus surface_losses and switches when they vary).
        path: write the figure here too (PNG, PDF, ...).
        compare: the column whose values are compared (default: ``variant`` if present).

    Returns:
        The matplotlib figure.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = table[table["error"] == ""] if "error" in table.columns else table
    grid = GridColumns(table)
    if compare is None and "variant" in table.columns:
        compare = "variant"
    xs = [x] if isinstance(x, str) else list(x) if x is not None else None
    if xs is None:
        xs = [c for c in grid if c != compare and table[c].nunique() > 1]
    ys = [y] if isinstance(y, str) else list(y) if y is not None else None
    if ys is None:
        ys = [m for m in DEFAULT_PLOT_METRICS if m in ok and ok[m].notna().any()]
        ys += [m for m in ("surface_losses", "switches") if m in ok and ok[m].nunique() > 1]
    monte_carlo = "sample" in table.columns and table["sample"].nunique() > 1
    columns = len(xs) + (1 if monte_carlo else 0)
    columns = max(columns, 1)
    fig, axes = plt.subplots(
        len(ys), columns, figsize=(4.2 * columns, 3.0 * len(ys)), squeeze=False
    )
    groups = [(None, ok)] if compare is None else list(ok.groupby(compare, sort=False))
    for row, metric in enumerate(ys):
        for col, field in enumerate(xs):
            ax = axes[row][col]
            for label, part in groups:
                stats = part.groupby(field)[metric].quantile([0.1, 0.5, 0.9]).unstack()
                keys = list(stats.index)
                positions = keys if _Numeric(keys) else list(range(len(keys)))
                ax.plot(positions, stats[0.5], "o-", label=str(label) if label else None)
                if monte_carlo:
                    ax.fill_between(positions, stats[0.1], stats[0.9], alpha=0.2)
                if not _Numeric(keys):
                    ax.set_xticks(positions, [str(k) for k in keys])
            ax.set_xlabel(field)
            ax.set_ylabel(metric)
            if compare is not None:
                ax.legend(fontsize="small")
        if monte_carlo:
            ax = axes[row][columns - 1]
            for label, part in groups:
                values = np.sort(part[metric].dropna().to_numpy())
                if len(values):
                    fraction = np.arange(1, len(values) + 1) / len(values)
                    ax.step(values, fraction, where="post", label=str(label) if label else None)
            ax.set_xlabel(metric)
            ax.set_ylabel("fraction of runs <=")
            ax.set_title(f"CDF over {table['sample'].nunique()} draws", fontsize="small")
            if compare is not None:
                ax.legend(fontsize="small")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig


def _Numeric(values) -> bool:
    return all(isinstance(v, (int, float, np.integer, np.floating)) for v in values)
