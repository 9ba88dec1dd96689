"""Figures of a run, after the thesis's: xi (fig. 5.16), eta (fig. 5.17), effort (fig. 5.9).

Legends sit beside the panels, never over the curves; facet switches are labelled lines
(the new facet's index above the first panel); targets and set-points are labelled dashed
lines. The distance to the surface is signed (positive outside the part) on a symmetric log
axis, linear within 0.01 mm of zero, so a crossing of the surface is a crossing, not a spike
to the axis's floor.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

SWITCH_COLOR = "0.6"
TARGET_STYLE = dict(color="k", ls=":", lw=1.0)
# Within this distance of zero (mm) the distance axis is linear.
LINEAR_WITHIN_MM = 1e-2
# Up to this many facets the sign of the distance is exact (see `SignedDistance`).
EXACT_SIGN_FACETS = 2000
# Up to this many switches the new facet is written above each switch line.
MAX_LABELLED_SWITCHES = 16
# The figures' resolution (dots per inch), on screen and written.
FIGURE_DPI = 110


def _Legend(ax, **kwargs) -> None:
    """The panel's legend to its right, outside the curves."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False, **kwargs)


def _PlainNumber(value, _position=None) -> str:
    """A tick label as plain text ("0.01", "-10", "1e-06"), not mathtext: drawn without the
    math parser, whose cache is smaller than a report's tick labels."""
    return f"{value:g}"


def _DistanceAxis(ax) -> None:
    """Symmetric log axis (mm), decades labelled down to `LINEAR_WITHIN_MM`."""
    from matplotlib.ticker import FuncFormatter, SymmetricalLogLocator

    ax.set_yscale("symlog", linthresh=LINEAR_WITHIN_MM, linscale=0.5)
    ax.yaxis.set_major_locator(SymmetricalLogLocator(base=10, linthresh=LINEAR_WITHIN_MM))
    ax.yaxis.set_major_formatter(FuncFormatter(_PlainNumber))
    ax.grid(True, which="major", axis="y", lw=0.3)


def _LogAxis(ax) -> None:
    """A log axis with every decade labelled (none left bare below 20 mm)."""
    from matplotlib.ticker import FuncFormatter, LogLocator

    ax.yaxis.set_major_locator(LogLocator(base=10, numticks=15))
    ax.yaxis.set_major_formatter(FuncFormatter(_PlainNumber))
    ax.yaxis.set_minor_locator(LogLocator(base=10, subs=np.arange(2, 10) * 0.1, numticks=15))
    ax.grid(True, which="major", axis="y", lw=0.3)


def SignedDistance(log) -> np.ndarray:
    """(K,) distance (m) to the surface, positive outside the part. Outside means some
    facet's plane has the point on its outer side (max_i a_i y + b_i > 0); for parts of more
    than `EXACT_SIGN_FACETS` facets the selected facet's plane decides (xi1), which on a fine
    tessellation is the same away from its ridges."""
    distance = log.distance_to_surface()
    polytope = log.polytope
    if polytope.num_facets <= EXACT_SIGN_FACETS:
        outside = np.zeros(len(distance), dtype=bool)
        for rows in np.array_split(np.arange(len(distance)), max(1, len(distance) // 2000)):
            planes = log.end_effector[rows] @ polytope.normals.T + polytope.offsets
            outside[rows] = np.max(planes, axis=1) > 0
    else:
        outside = log.transversal_state[:, 0] >= 0
    return np.where(outside, distance, -distance)


def _Switches(axes, log) -> None:
    """Labelled switch lines on every panel, the new facet above the first."""
    switches = log.switches
    times = [t for t, _, _ in switches]
    for ax in axes:  # one collection a panel (a spiral's hundreds of switches: one artist)
        if times:
            ax.vlines(
                times,
                0.0,
                1.0,
                transform=ax.get_xaxis_transform(),
                colors=SWITCH_COLOR,
                lw=0.7,
                linestyles="--",
                zorder=0,
                label="facet switch (new facet above)" if ax is axes[0] else None,
            )
    if 0 < len(switches) <= MAX_LABELLED_SWITCHES:
        top = axes[0]
        for t, _, new in switches:
            top.annotate(
                f"{new}",
                xy=(t, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(0, 2),
                textcoords="offset points",
                ha="center",
                va="bottom",
                fontsize=7,
                color="0.3",
            )


def _TangentialTarget(log):
    """The target point's tangential coordinates on the final facet, or None."""
    from polystab_drake import scenarios as schema

    config = log.scenario.tangential
    if not isinstance(config, schema.PointTarget):
        return None
    Q = log.polytope.tangent_bases[int(log.facet[-1])]
    return Q @ np.asarray(config.target, dtype=float)


def PlotRun(log, path: str | Path | None = None):
    """Distance to the surface, transversal states, tangential states, the path or tracking
    error, the friction torque (friction runs), the tool axis's angle (tool_orientation), the
    disturbance observer's estimate (disturbance_observer), the active limits (constraints)
    and the torques vs time.

    Returns the matplotlib figure; with `path`, also writes it (PNG, PDF, ...).
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = log.time
    following = log.path_state is not None
    tracking = log.tracking_error is not None
    friction = log.friction_torque is not None
    tool = log.tool_angle_error is not None
    estimate = log.signals.get("disturbance_estimate")
    active = log.signals.get("active_constraints")
    extra = following or tracking
    rows = (
        4
        + int(extra)
        + int(friction)
        + int(tool)
        + int(estimate is not None)
        + int(active is not None)
    )
    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.3 * rows + 0.6), sharex=True)
    if following:
        # Across facets (fig. 5.7): the distance to the selected facet's plane, xi1.
        distance = log.transversal_state[:, 0]
        axes[0].set_ylabel("distance to the\nselected facet [mm]")
        label = r"$\xi_1$ (+ outside)"
    else:
        distance = SignedDistance(log)
        axes[0].set_ylabel("distance to\nthe surface [mm]")
        label = "signed distance (+ outside)"
    axes[0].plot(t, distance * 1e3, label=label)
    _DistanceAxis(axes[0])
    for sign in (1, -1):
        axes[0].axhline(sign, **TARGET_STYLE, label="1 mm" if sign == 1 else None)

    axes[1].plot(t, log.transversal_state[:, 0] * 1e3, label=r"$\xi_1$ [mm]")
    axes[1].plot(t, log.transversal_state[:, 1] * 1e3, label=r"$\xi_2$ [mm/s]")
    axes[1].axhline(0.0, **TARGET_STYLE, label="set-point 0")
    axes[1].set_ylabel("transversal")

    for k, name in enumerate([r"$\eta_{1,1}$", r"$\eta_{1,2}$"]):
        axes[2].plot(t, log.tangential_state[:, k], label=f"{name} [m]")
    for k, name in enumerate([r"$\eta_{2,1}$", r"$\eta_{2,2}$"]):
        axes[2].plot(t, log.tangential_state[:, 2 + k], "--", label=f"{name} [m/s]")
    target = _TangentialTarget(log)
    if target is not None:
        for k, value in enumerate(target):
            label = "target (final facet)" if k == 0 else None
            axes[2].axhline(value, **TARGET_STYLE, label=label)
    axes[2].set_ylabel("tangential")
    row = 3
    if following:  # fig. 5.4 / 5.8: eps and the arc-length rate (NaN where routing)
        states = log.path_state
        axes[row].plot(t, states[:, 0] * 1e3, label=r"$\epsilon_1$ [mm]")
        axes[row].plot(t, states[:, 3] * 1e3, label=r"$\dot\varpi$ [mm/s]")
        speed = log.scenario.tangential.speed * 1e3
        axes[row].axhline(speed, **TARGET_STYLE, label=f"speed set-point {speed:g} mm/s")
        axes[row].axhline(0.0, color="k", lw=0.5)
        axes[row].set_ylabel("path")
        row += 1
    if tracking:  # fig. 4.5: the tracking error
        axes[row].semilogy(t, np.maximum(CalcTrackingError(log), 1e-9) * 1e3, label="|y - r|")
        axes[row].set_ylim(bottom=max(1e-6, axes[row].get_ylim()[0]))
        _LogAxis(axes[row])
        axes[row].set_ylabel(r"$|y - r|$ [mm]")
        row += 1
    if friction:  # the LuGre torques the controller does not know (sec. 3.4.1)
        for j in range(log.friction_torque.shape[1]):
            axes[row].plot(t, log.friction_torque[:, j], label=f"joint {j + 1}")
        axes[row].set_ylabel("friction\ntorque [N m]")
        row += 1
    if tool:  # tool_orientation: the axis's angle to its target, and to the facet's normal
        to_target = np.degrees(log.tool_angle_error)
        axes[row].semilogy(t, np.maximum(to_target, 1e-6), label="axis to its target")
        axes[row].semilogy(
            t,
            np.maximum(np.degrees(log.tool_angle_to_facet_normal), 1e-6),
            "--",
            label="axis to the selected facet's normal",
        )
        axes[row].axhline(0.5, **TARGET_STYLE, label="0.5 deg")
        axes[row].set_ylim(bottom=max(1e-4, axes[row].get_ylim()[0]))
        _LogAxis(axes[row])
        axes[row].set_ylabel("tool axis\nangle [deg]")
        row += 1
    if estimate is not None:  # the joint-space disturbance torque (docs/observer.md)
        for j in range(estimate.shape[1]):
            axes[row].plot(t, estimate[:, j], label=f"joint {j + 1}")
        axes[row].set_ylabel("disturbance\nestimate [N m]")
        row += 1
    if active is not None:  # constraints: the active limit rows of each kind
        from polystab_drake.systems.constrained_torque import CONSTRAINT_KINDS

        for k, name in enumerate(CONSTRAINT_KINDS):
            axes[row].step(t, active[:, k], where="post", label=name.replace("_", " "))
        axes[row].set_ylabel("active\nlimits")
        row += 1
    effort = axes[-1]
    for j in range(log.torque.shape[1]):
        effort.plot(t, log.torque[:, j], label=f"joint {j + 1}")
    effort.set_ylabel("torque [N m]")
    effort.set_xlabel("time [s]")
    _Switches(axes, log)
    for ax in axes:
        _Legend(ax)
    fig.suptitle(log.scenario.name or "polytope stabilization")
    return _Finish(fig, path)


def CalcTrackingError(log) -> np.ndarray:
    """(K,) tracking error (m) of a `Tracking` run, from the logged signals: |y - r(t)| in the
    task frame for a surface reference (`way_points`, whose logged reference is (r, rdot));
    for the straight line on one facet, the tangential part |Q (y - r(t))| (the logged
    exosystem error; the transversal part is the distance to the facet)."""
    if log.tracking_error is None:
        raise ValueError(f"run {log.scenario.name!r} is not a tracking run: no tracking error")
    if log.tracking_reference.shape[1] == 6:
        return np.linalg.norm(log.end_effector - log.tracking_reference[:, :3], axis=1)
    return np.linalg.norm(log.tracking_error[:, :2], axis=1)


def PlotPathFollowing(log, path: str | Path | None = None):
    """The nested coordinates of a path-following run (fig. 5.4): eps and the speed along
    the path against its set-point. Returns the figure; with `path`, also writes it."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    states = log.path_state
    if states is None:
        raise ValueError(f"run {log.scenario.name!r} is not a path-following run")
    t = log.time
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    axes[0].plot(t, states[:, 0] * 1e3, label=r"$\epsilon_1$ [mm]")
    axes[0].plot(t, states[:, 1] * 1e3, label=r"$\epsilon_2$ [mm/s]")
    axes[0].axhline(0.0, **TARGET_STYLE, label="set-point 0")
    axes[0].set_ylabel("path-transversal")
    axes[1].plot(t, states[:, 3] * 1e3, label=r"$\dot\varpi$ [mm/s]")
    speed = log.scenario.tangential.speed * 1e3
    axes[1].axhline(speed, **TARGET_STYLE, label=f"set-point {speed:g} mm/s")
    axes[1].set_ylabel("speed along the path")
    axes[1].set_xlabel("time [s]")
    _Switches(axes, log)
    for ax in axes:
        _Legend(ax)
    fig.suptitle(f"{log.scenario.name}: nested coordinates")
    return _Finish(fig, path)


def _Finish(fig, path):
    """Lays the figure out; with `path`, writes it and closes it. Laid out at the dpi it is
    written at, so each label's text is measured once for both."""
    fig.set_dpi(FIGURE_DPI)
    fig.tight_layout()
    if path is not None:
        import matplotlib.pyplot as plt

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=FIGURE_DPI)
        plt.close(fig)
    return fig


def PlotComparison(logs: dict, path: str | Path | None = None, title: str = ""):
    """Runs side by side (the thesis's comparisons: gains, laws, friction compensation):
    the distance to the path (path following) or to the surface, on a log axis, and the
    torque's norm. `logs` maps a label to a run. Returns the figure; with `path`, also
    writes it."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from polystab_drake.metrics import PathDistances

    fig, axes = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    along_path = all(log.path is not None for log in logs.values())
    for label, log in logs.items():
        if along_path:
            distance = PathDistances(log.path, log.end_effector)
        else:
            distance = log.distance_to_surface()
        axes[0].semilogy(log.time, np.maximum(distance, 1e-7) * 1e3, label=label, lw=1.0)
        axes[1].plot(log.time, np.linalg.norm(log.torque, axis=1), label=label, lw=1.0)
    axes[0].axhline(1.0, **TARGET_STYLE, label="1 mm")
    axes[0].set_ylim(bottom=1e-4)
    _LogAxis(axes[0])
    axes[0].set_ylabel(
        "distance to the\npath [mm]" if along_path else "distance to\nthe surface [mm]"
    )
    axes[1].set_ylabel("|torque| [N m]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        _Legend(ax)
    fig.suptitle(title)
    return _Finish(fig, path)


def PlotThickness(log, path: str | Path | None = None, deposit=None):
    """The paint a spray run left (docs/painting.md): the thickness map of the region's facets
    (projected on the plane normal to their mean normal, or for a coverage course over
    several facets unrolled flat; the judged interior outlined by its cells' extent), in
    micrometres. `deposit`: a `painting.Deposit` (default: `log.paint`).
    Returns the figure; with `path`, also writes it."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    deposit = log.paint if deposit is None else deposit
    if deposit is None:
        raise ValueError(f"run {log.scenario.name!r} has no spray")
    grid = deposit.grid
    shown = np.isin(grid.facets, deposit.region_facets)
    corners = grid.triangles[shown]
    course = deposit.course
    if (
        course is not None
        and len(course.facets) > 1
        and set(deposit.region_facets.tolist()) <= set(course.facets)
    ):
        # A course over several facets: the region unrolled flat (course coordinates).
        cells = np.repeat(grid.facets[shown], 3)
        flat = course.Unroll(corners.reshape(-1, 3), cells).reshape(-1, 3, 2) * 1e3  # mm
        interior_flat = course.Unroll(grid.centers[deposit.region], grid.facets[deposit.region])
        labels = ("along the passes, unrolled [mm]", "across the passes [mm]")
    else:
        normal = log.polytope.normals[deposit.region_facets].mean(axis=0)
        normal /= np.linalg.norm(normal)
        helper = np.eye(3)[int(np.argmin(np.abs(normal)))]
        u = np.cross(normal, helper)
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)
        flat = np.stack([corners @ u, corners @ v], axis=-1) * 1e3  # mm
        interior = grid.centers[deposit.region]
        interior_flat = np.column_stack([interior @ u, interior @ v])
        labels = ("along the part [mm]", "across the part [mm]")
    values = deposit.thickness[shown] * 1e6  # um
    # A wide region (three sides unrolled) gets a wide figure, not a squashed square one.
    span = np.ptp(flat.reshape(-1, 2), axis=0) if len(flat) else np.ones(2)
    aspect = float(span[0] / span[1]) if span[1] > 0 else 1.0
    wide = aspect > 1.5
    fig, ax = plt.subplots(figsize=(12, max(4.5, 9 / aspect + 3)) if wide else (7, 6))
    cells = PolyCollection(flat, array=values, cmap="viridis", edgecolors="face", linewidths=0.1)
    ax.add_collection(cells)
    ax.autoscale_view()
    ax.set_aspect("equal")
    if len(interior_flat):
        a, b = interior_flat[:, 0] * 1e3, interior_flat[:, 1] * 1e3
        ax.plot(
            [a.min(), a.max(), a.max(), a.min(), a.min()],
            [b.min(), b.min(), b.max(), b.max(), b.min()],
            color="w", ls="--", lw=1.0, label="judged interior",
        )  # fmt: skip
        _Legend(ax)
    if wide:  # the colour bar below, the legend's side kept free
        fig.colorbar(cells, ax=ax, label="thickness [um]", orientation="horizontal", pad=0.2)
    else:
        fig.colorbar(cells, ax=ax, label="thickness [um]", shrink=0.8)
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    mean = deposit.MeanThickness() if deposit.region.any() else float("nan")
    ax.set_title(
        f"{log.scenario.name}: mean {mean * 1e6:.1f} um, coverage (90 %) "
        f"{deposit.Coverage(0.9) * 100:.1f} %, CV {deposit.ThicknessCV() * 100:.1f} %"
        if deposit.region.any() and mean > 0
        else f"{log.scenario.name}: no paint on the interior yet"
    )
    return _Finish(fig, path)
