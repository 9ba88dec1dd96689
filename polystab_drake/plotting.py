"""Figures of a run, after the thesis's: xi (fig. 5.16), eta (fig. 5.17), effort (fig. 5.9)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def PlotRun(log, path: str | Path | None = None):
    """Distance to the surface, transversal states, tangential states and torques vs time.

    Returns the matplotlib figure; with `path`, also writes it (PNG, PDF, ...).
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = log.time
    following = log.path_state is not None
    tracking = log.tracking_error is not None
    extra = following or tracking
    fig, axes = plt.subplots(5 if extra else 4, 1, figsize=(8, 12 if extra else 10))
    for ax in axes[1:]:
        ax.sharex(axes[0])
    if following:
        # Across facets (fig. 5.7): the distance to the selected facet's plane, |xi1|.
        distance = np.abs(log.transversal_state[:, 0])
        axes[0].set_ylabel("distance to selected facet [mm]")
    else:
        distance = log.distance_to_surface()
        axes[0].set_ylabel("distance to surface [mm]")
    axes[0].semilogy(t, np.maximum(distance, 1e-9) * 1e3)
    switches = log.switch_times
    for ax in axes:
        for s in switches:
            ax.axvline(s, color="0.8", lw=0.6, zorder=0)
    axes[1].plot(t, log.transversal_state[:, 0] * 1e3, label=r"$\xi_1$ [mm]")
    axes[1].plot(t, log.transversal_state[:, 1] * 1e3, label=r"$\xi_2$ [mm/s]")
    axes[1].set_ylabel("transversal")
    axes[1].legend(loc="upper right")
    for k, name in enumerate([r"$\eta_{1,1}$", r"$\eta_{1,2}$"]):
        axes[2].plot(t, log.tangential_state[:, k], label=f"{name} [m]")
    for k, name in enumerate([r"$\eta_{2,1}$", r"$\eta_{2,2}$"]):
        axes[2].plot(t, log.tangential_state[:, 2 + k], "--", label=f"{name} [m/s]")
    axes[2].set_ylabel("tangential")
    axes[2].legend(loc="upper right", ncol=2)
    if following:  # fig. 5.4 / 5.8: eps and the arc-length rate (NaN where routing)
        states = log.path_state
        axes[3].plot(t, states[:, 0] * 1e3, label=r"$\epsilon_1$ [mm]")
        axes[3].plot(t, states[:, 3] * 1e3, label=r"$\dot\varpi$ [mm/s]")
        axes[3].axhline(log.scenario.tangential.speed * 1e3, color="0.5", ls="--", lw=0.8)
        axes[3].set_ylabel("path")
        axes[3].legend(loc="upper right")
    if tracking:  # fig. 4.5: the tracking error
        axes[3].semilogy(t, np.maximum(CalcTrackingError(log), 1e-9) * 1e3)
        axes[3].set_ylabel(r"$|y - r|$ [mm]")
    effort = axes[-1]
    for j in range(log.torque.shape[1]):
        effort.plot(t, log.torque[:, j], label=f"joint {j + 1}")
    effort.set_ylabel("torque [N m]")
    effort.set_xlabel("time [s]")
    effort.legend(loc="upper right", ncol=4)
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
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(t, states[:, 0] * 1e3, label=r"$\epsilon_1$ [mm]")
    axes[0].plot(t, states[:, 1] * 1e3, label=r"$\epsilon_2$ [mm/s]")
    axes[0].set_ylabel("path-transversal")
    axes[0].legend(loc="upper right")
    axes[1].plot(t, states[:, 3] * 1e3, label=r"$\dot\varpi$ [mm/s]")
    axes[1].axhline(log.scenario.tangential.speed * 1e3, color="0.5", ls="--", label="set-point")
    axes[1].set_ylabel("speed along the path")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="lower right")
    fig.suptitle(f"{log.scenario.name}: nested coordinates")
    return _Finish(fig, path)


def _Finish(fig, path):
    """Lays the figure out; with `path`, writes it and closes it."""
    fig.tight_layout()
    if path is not None:
        import matplotlib.pyplot as plt

        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
        plt.close(fig)
    return fig
