"""`simulate`: run a scenario with Drake's Simulator and return its log as numpy arrays."""

from __future__ import annotations

import dataclasses as dc
import functools
import time as wall_clock
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from polystab_drake.geometry import Polytope
from polystab_drake.paths import SurfacePath
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.systems.tracking import SurfaceReference


class SimulationError(ValueError):
    """A simulation diverged or left the model's valid region; the message says when and why.

    A `ValueError`, as `ScenarioError` and `PolytopeError` are: every error a user's input
    can cause is one of the three. ``log`` is what `simulate` ran up to the failure (a
    `SimulationLog`; None when the error was raised elsewhere), and with ``html_path`` the
    recording up to the failure is written.
    """

    log = None


@dc.dataclass
class SimulationLog:
    """What a run produced, sampled at the control period (or `log_period` if continuous).

    All positions are in the task frame, the frame of the polytope.
    """

    time: np.ndarray  # (K,)
    q: np.ndarray  # (K, N)
    v: np.ndarray  # (K, N)
    end_effector: np.ndarray  # (K, 3) y = h(q)
    end_effector_velocity: np.ndarray  # (K, 3)
    facet: np.ndarray  # (K,) selected facet
    torque: np.ndarray  # (K, N) applied joint torques
    transversal_state: np.ndarray  # (K, 2) (xi1, xi2) of the selected facet
    tangential_state: np.ndarray  # (K, 4) (eta1, eta2) of the selected facet
    polytope: Polytope
    scenario: Scenario  # the scenario as given
    resolved_scenario: Scenario | None = None  # the one that ran (ResolveScenario)
    wall_time: float = 0.0  # seconds of wall clock the simulation took
    saturated_time: float = 0.0  # seconds during which any joint's torque was saturated
    friction_torque: np.ndarray | None = None  # (K, N) LuGre friction torques, if modelled
    switch_count: int | None = None  # the selector's own count (None: a fixed facet)
    path_state: np.ndarray | None = None  # (K, 4) (eps1, eps2, arc, arc rate), path following
    tracking_reference: np.ndarray | None = None  # (K, .) the tracking reference, if tracking
    tracking_error: np.ndarray | None = None  # (K, 4) the tangential tracking error
    tool_axis: np.ndarray | None = None  # (K, 3) the tool axis (task frame), tool_orientation
    orientation_state: np.ndarray | None = None  # (K, 4) the axis angles and their rates
    tool_target: np.ndarray | None = None  # (K, 3) the axis's target (task frame)

    signals: dict = dc.field(default_factory=dict)  # every logged signal by name (SIGNALS)
    path: SurfacePath | None = None  # the surface path of path following
    reference: SurfaceReference | None = None  # the surface reference of cross-facet tracking
    interrupted: bool = False  # the run was stopped (Ctrl-C) before its end
    placement_margin: float | None = None  # task_frame: !Auto's margin (m/rad)

    @property
    def tool_angle_error(self) -> np.ndarray | None:
        """(K,) the angle (rad) between the tool axis and its target, tool_orientation."""
        if self.tool_axis is None or self.tool_target is None:
            return None
        cosine = np.einsum("ij,ij->i", self.tool_axis, self.tool_target)
        sine = np.linalg.norm(np.cross(self.tool_axis, self.tool_target), axis=1)
        return np.arctan2(sine, cosine)

    @property
    def tool_angle_to_facet_normal(self) -> np.ndarray | None:
        """(K,) the angle (rad) between the tool axis and the selected facet's inward normal,
        tool_orientation (during a blend, the target is between two facets' normals)."""
        if self.tool_axis is None:
            return None
        normals = -self.polytope.normals[np.asarray(self.facet, dtype=int)]
        cosine = np.clip(np.einsum("ij,ij->i", normals, self.tool_axis), -1.0, 1.0)
        return np.arccos(cosine)

    @functools.cached_property
    def paint(self):
        """The paint the run left (`polystab_drake.painting.Deposit`, computed on first use
        from the log; None without `spray`): per grid cell, over the region the statistics
        are on (docs/painting.md)."""
        from polystab_drake.painting import LogDeposit

        return LogDeposit(self)

    @property
    def thickness(self) -> np.ndarray | None:
        """(C,) the paint thickness (m) on each cell of `paint.grid`; None without `spray`."""
        return None if self.paint is None else self.paint.thickness

    def coverage(self, min_fraction: float = 0.9) -> float:
        """The area fraction of the painted region's interior with at least `min_fraction`
        of its mean thickness (docs/painting.md)."""
        return self._Paint().Coverage(min_fraction)

    @property
    def thickness_cv(self) -> float:
        """The thickness's coefficient of variation over the painted region's interior."""
        return self._Paint().ThicknessCV()

    @property
    def overspray_fraction(self) -> float:
        """The fraction of the sprayed paint that missed the painted region's facets."""
        return self._Paint().overspray_fraction

    def _Paint(self):
        if self.paint is None:
            raise ValueError(f"{self.scenario.name}: the scenario has no spray")
        return self.paint

    @property
    def realtime_rate(self) -> float:
        """Simulated seconds per wall-clock second."""
        return float(self.time[-1] / self.wall_time) if self.wall_time > 0 else float("inf")

    @property
    def switch_times(self) -> np.ndarray:
        """Times at which the selected facet changed."""
        changed = np.flatnonzero(np.diff(self.facet) != 0) + 1
        return self.time[changed]

    @property
    def switches(self) -> list[tuple[float, int, int]]:
        """Every facet switch in the log, as (time, from facet, to facet)."""
        changed = np.flatnonzero(np.diff(self.facet) != 0) + 1
        return [(float(self.time[k]), int(self.facet[k - 1]), int(self.facet[k])) for k in changed]

    def distance_to_surface(self) -> np.ndarray:
        """(K,) distance from the end-effector to the polytope's surface."""
        return np.asarray(self.polytope.distance_to_surface(self.end_effector))

    def time_to_reach(self, tolerance: float) -> float:
        """The first time after which the distance to the surface stays below `tolerance`
        (inf if it never settles)."""
        outside = np.flatnonzero(self.distance_to_surface() >= tolerance)
        if len(outside) == 0:
            return float(self.time[0])
        if outside[-1] == len(self.time) - 1:
            return float("inf")
        return float(self.time[outside[-1] + 1])


LIMIT_TOLERANCE = 1e-3
"""How far (rad or m) past a joint's position limit the monitor allows before it stops."""


def _MakeMonitor(built, diagram):
    """Stops the run, with a reason, on a non-finite state, a joint beyond its position
    limits (Drake's continuous plant does not enforce them), runaway joint speeds, or an
    end-effector far off the polytope.

    The state checks run every integrator step; the end-effector check (it needs kinematics)
    runs once per log period.
    """
    plant = built.plant
    polytope = built.polytope
    center = polytope.vertices.mean(axis=0)
    radius = float(np.max(np.linalg.norm(polytope.vertices - center, axis=1)))
    limit = built.resolved_scenario.divergence_distance
    speed_limit = 10.0 * np.abs(plant.GetVelocityUpperLimits())
    speed_limit[~np.isfinite(speed_limit)] = 1e3
    end_effector_port = diagram.GetOutputPort("end_effector_state")
    period = built.log_period
    num_q = plant.num_positions()
    # One vectorized test per step: low <= x <= high fails for NaN, for positions beyond the
    # joint limits (or infinite: bounded by the largest float) and for runaway speeds; the
    # messages are worked out only when it fails.
    largest = np.finfo(float).max
    lower = np.nan_to_num(plant.GetPositionLowerLimits() - LIMIT_TOLERANCE, neginf=-largest)
    upper = np.nan_to_num(plant.GetPositionUpperLimits() + LIMIT_TOLERANCE, posinf=largest)
    low = np.concatenate([lower, -speed_limit])
    high = np.concatenate([upper, speed_limit])
    names = {}
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_positions() == 1:
            names[joint.position_start()] = joint.name()
    # The time of the next end-effector check: bookkeeping of the monitor, not system state.
    next_check = [0.0]
    succeeded = EventStatus.Succeeded()

    def Monitor(context):
        x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
        t = context.get_time()
        if not ((x >= low).all() and (x <= high).all()):
            if not np.all(np.isfinite(x)):
                return EventStatus.Failed(
                    diagram, f"the arm state became non-finite at t = {t:.4f} s"
                )
            q = x[:num_q]
            beyond = np.flatnonzero((q < lower) | (q > upper))
            if len(beyond):
                k = int(beyond[0])
                return EventStatus.Failed(
                    diagram,
                    f"joint {names.get(k, k)} reached {q[k]:.4f} rad at t = {t:.4f} s, beyond "
                    f"its limits [{lower[k] + LIMIT_TOLERANCE:.4f}, "
                    f"{upper[k] - LIMIT_TOLERANCE:.4f}]",
                )
            v = x[num_q:]
            joint = int(np.argmax(np.abs(v) / speed_limit))
            return EventStatus.Failed(
                diagram,
                f"joint {joint + 1} reached {v[joint]:.1f} rad/s at t = {t:.4f} s, ten times its "
                "velocity limit: the run diverged",
            )
        if t < next_check[0]:
            return succeeded
        # The next check at the next log sample (the logs evaluated the end-effector there
        # already: no extra kinematics), with a rounding allowance for sample times.
        next_check[0] = t + period * (1.0 - 1e-9)
        y = end_effector_port.Eval(context)[:3]
        off = np.linalg.norm(y - center) - radius
        if off > limit:
            return EventStatus.Failed(
                diagram,
                f"the end-effector is {off:.3f} m beyond the polytope's bounding sphere at "
                f"t = {t:.4f} s (divergence_distance {limit} m): the run diverged",
            )
        return succeeded

    return Monitor


def ReadSignals(built, context) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(time, {signal: (K, n) array}) of every signal the factory logged (`SIGNALS`), cut to
    the samples all of them hold."""
    logs = {}
    for name in built.signals:
        found = built.subsystem(f"{name}_log").FindLog(context)
        logs[name] = (found.sample_times(), found.data().T)
    k = min(len(times) for times, _ in logs.values())
    return logs["arm_state"][0][:k], {name: data[:k] for name, (_, data) in logs.items()}


def _ReadLogs(built, context) -> dict:
    time, signals = ReadSignals(built, context)
    n = built.plant.num_positions()
    arm, end_effector, torque = (
        signals["arm_state"],
        signals["end_effector_state"],
        signals["torque"],
    )
    extra = {}
    if "commanded_torque" in signals:
        saturated = np.any(np.abs(signals["commanded_torque"] - torque) > 1e-9, axis=1)
        extra["saturated_time"] = float(np.count_nonzero(saturated) * built.log_period)
    return dict(
        **extra,
        time=time,
        q=arm[:, :n],
        v=arm[:, n:],
        end_effector=end_effector[:, :3],
        end_effector_velocity=end_effector[:, 3:],
        facet=np.round(signals["facet"][:, 0]).astype(int),
        torque=torque,
        transversal_state=signals["transversal_state"],
        tangential_state=signals["tangential_state"],
        friction_torque=signals.get("friction_torque"),
        path_state=signals.get("path_state"),
        tracking_reference=signals.get("tracking_reference"),
        tracking_error=signals.get("tracking_error"),
        tool_axis=signals.get("tool_axis"),
        orientation_state=signals.get("orientation_state"),
        tool_target=signals.get("tool_target"),
        signals=signals,
    )


def CheckDuration(duration, name: str = "duration") -> float:
    """`duration` as a float, or a `ScenarioError` if it is not finite and positive."""
    try:
        value = float(duration)
    except (TypeError, ValueError):
        raise ScenarioError(f"{name} must be a number of seconds, got {duration!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise ScenarioError(f"{name} must be finite and positive, got {duration!r}")
    return value


def simulate(
    scenario: Scenario,
    *,
    duration: float | None = None,
    meshcat=None,
    html_path: str | Path | None = None,
    progress: bool = False,
    share_resolution: bool = False,
) -> SimulationLog:
    """Builds the scenario's diagram, simulates it and returns the log.

    Ctrl-C (KeyboardInterrupt) stops the run cleanly: the log of what was simulated is
    returned with ``interrupted`` set, and the recording (if asked for) is written.

    Args:
        scenario: the experiment (see `LoadScenario`).
        duration: simulated seconds (default: the scenario's).
        meshcat: a Meshcat to draw in live; with `html_path` and no meshcat, a local one is
            made for the recording.
        html_path: write a self-contained HTML recording (opens with no network).
        progress: show a progress bar.
        share_resolution: resolve once in this process for scenarios that differ only in
            fields the resolution never reads (`factory.ResolveShared`; a sweep's runs).

    Raises:
        ScenarioError: the scenario is malformed or infeasible (polytope out of reach,
            singular pose).
        SimulationError: the run diverged; the message says when and why.
    """
    from polystab_drake.factory import BuildPolytopeStabilization, SetInitialState

    duration = CheckDuration(scenario.duration if duration is None else duration)
    if html_path is not None and meshcat is None:
        from polystab_drake.visualization import StartLocalMeshcat

        meshcat = StartLocalMeshcat()
    built = BuildPolytopeStabilization(scenario, meshcat, share_resolution=share_resolution)
    diagram = built.diagram
    simulator = Simulator(diagram)
    ApplySimulatorConfig(built.simulator_config, simulator)
    context = simulator.get_mutable_context()
    SetInitialState(built, context)
    simulator.set_monitor(_MakeMonitor(built, diagram))
    if meshcat is not None and html_path is not None:
        meshcat.StartRecording(set_visualizations_while_recording=True)

    steps = np.linspace(0.0, duration, 101)[1:]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=duration,
            desc=scenario.name or "simulate",
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} sim s "
            "[{elapsed}<{remaining}]",
        )
    start = wall_clock.perf_counter()
    interrupted = False
    try:
        simulator.Initialize()
        for t in steps:
            simulator.AdvanceTo(t)
            if bar is not None:
                bar.update(t - bar.n)
    except KeyboardInterrupt:
        interrupted = True
    except RuntimeError as error:
        failure = SimulationError(
            f"scenario {scenario.name!r} stopped at t = {context.get_time():.4f} s: {error}"
        )
        # What ran up to the failure: the log, and the recording if one was asked for.
        failure.log = _MakeLog(built, context, scenario, wall_clock.perf_counter() - start)
        if len(failure.log.time):
            _Draw(meshcat, failure.log, built, html_path)
        raise failure from error
    finally:
        if bar is not None:
            bar.close()
    log = _MakeLog(built, context, scenario, wall_clock.perf_counter() - start, interrupted)
    _Draw(meshcat, log, built, html_path)
    return log


def _MakeLog(built, context, scenario, wall_time: float, interrupted: bool = False):
    """The `SimulationLog` of a run in `context` (whole, interrupted, or up to a failure)."""
    selector = built.subsystem("facet_selector")
    switch_count = None
    if selector.HasOutputPort("switch_count"):
        switch_count = selector.GetSwitchCount(selector.GetMyContextFromRoot(context))
    return SimulationLog(
        **_ReadLogs(built, context),
        polytope=built.polytope,
        scenario=scenario,
        wall_time=wall_time,
        switch_count=switch_count,
        path=built.path,
        reference=built.reference,
        interrupted=interrupted,
        resolved_scenario=built.resolved_scenario,
        placement_margin=built.placement_margin,
    )


def _Draw(meshcat, log, built, html_path) -> None:
    """The run's trail and paint in `meshcat` (if any), and its recording to `html_path`."""
    if meshcat is None:
        return
    from polystab_drake.painting.drawing import DrawThickness
    from polystab_drake.visualization import DrawTrail, SaveRecording

    DrawTrail(meshcat, log, built.X_WT, recording=html_path is not None)
    DrawThickness(meshcat, log, built.X_WT)  # the paint, with a spray
    if html_path is not None:
        SaveRecording(meshcat, html_path)
