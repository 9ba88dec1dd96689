"""`simulate`: run a scenario with Drake's Simulator and return its log as numpy arrays."""

from __future__ import annotations

import dataclasses as dc
import time as wall_clock
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import PointTarget, Scenario, ScenarioError
from polystab_drake.systems.feedback_linearization import DecouplingMatrix


class SimulationError(RuntimeError):
    """A simulation diverged or left the model's valid region; the message says when and why."""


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
    scenario: Scenario
    wall_time: float = 0.0  # seconds of wall clock the simulation took
    saturated_time: float = 0.0  # seconds during which any joint's torque was saturated
    friction_torque: np.ndarray | None = None  # (K, N) LuGre friction torques, if modelled
    switch_count: int | None = None  # the selector's own count (None: a fixed facet)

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


def _ArmReach(plant, plant_context, end_effector_frame):
    """(shoulder position in world, reach): the chain length from joint 2 to the end-effector."""
    world = plant.world_frame()
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    joints = [joint for joint in joints if joint.num_velocities() == 1]
    points = [
        joint.frame_on_child().CalcPoseInWorld(plant_context).translation() for joint in joints[1:]
    ]
    points.append(
        plant.CalcPointsPositions(plant_context, end_effector_frame, np.zeros(3), world)[:, 0]
    )
    reach = sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:], strict=True))
    return points[0], reach


def CheckScenarioFeasible(built) -> None:
    """Named errors before simulating: polytope out of reach, singular initial pose or target."""
    from polystab_drake.arm import END_EFFECTOR_FRAME

    scenario, plant = built.scenario, built.plant
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    shoulder_W, reach = _ArmReach(plant, context, frame)
    shoulder_T = built.X_WT.inverse().multiply(shoulder_W)
    polytope = built.polytope
    gap = 0.0 if polytope.contains(shoulder_T) else float(polytope.distance_to_surface(shoulder_T))
    if gap > reach:
        raise ScenarioError(
            f"scenario {scenario.name!r}: the polytope lies outside the arm's reach: its "
            f"nearest point is {gap:.3f} m from the shoulder, the arm reaches {reach:.3f} m"
        )
    plant.SetPositions(context, scenario.initial_positions)
    CheckDecouplingRank(built, context, "the initial pose")
    if isinstance(scenario.tangential, PointTarget):
        from polystab_drake.arm import SolveArmPositions

        target_W = built.X_WT.multiply(np.asarray(scenario.tangential.target, dtype=float))
        if np.linalg.norm(target_W - shoulder_W) > reach:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target {scenario.tangential.target} "
                f"is {np.linalg.norm(target_W - shoulder_W):.3f} m from the shoulder; the arm "
                f"reaches {reach:.3f} m"
            )
        wrist = [scenario.initial_positions[j] for j in scenario.redundant.joints]
        if scenario.redundant.setpoints is not None:
            wrist = scenario.redundant.setpoints
        try:
            q_target = SolveArmPositions(
                plant, context, target_W, wrist[0], np.asarray(scenario.initial_positions)
            )
        except ValueError as error:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target: {error}"
            ) from error
        plant.SetPositions(context, q_target)
        CheckDecouplingRank(built, context, f"the target {scenario.tangential.target}")


def CheckDecouplingRank(built, plant_context, what: str) -> float:
    """Raises ScenarioError if the decoupling matrix is singular at `plant_context`."""
    from polystab_drake.arm import END_EFFECTOR_FRAME
    from polystab_drake.systems.feedback_linearization import CalcTaskKinematics

    plant, scenario = built.plant, built.scenario
    kinematics = CalcTaskKinematics(
        plant,
        plant_context,
        plant.GetFrameByName(END_EFFECTOR_FRAME),
        np.zeros((3, 1)),
        built.X_WT.inverse(),
    )
    decoupling = DecouplingMatrix(kinematics.jacobian, scenario.redundant.joints)
    smallest = float(np.linalg.svd(decoupling, compute_uv=False)[-1])
    if smallest < scenario.min_singular_value:
        raise ScenarioError(
            f"scenario {scenario.name!r}: at {what} the Jacobian loses rank: the decoupling "
            f"matrix [J; S] has smallest singular value {smallest:.2e} (< "
            f"min_singular_value {scenario.min_singular_value:.1e})"
        )
    return smallest


def _SetInitialState(built, context) -> None:
    scenario, plant = built.scenario, built.plant
    plant_context = plant.GetMyMutableContextFromRoot(context)
    q0 = np.asarray(scenario.initial_positions, dtype=float)
    plant.SetPositions(plant_context, q0)
    v0 = np.asarray(scenario.initial_velocities, dtype=float)
    if scenario.initial_end_effector_velocity is not None:
        linearization = built.subsystem("feedback_linearization")
        kinematics = linearization.EvalTaskKinematics(linearization.GetMyContextFromRoot(context))
        decoupling = DecouplingMatrix(kinematics.jacobian, scenario.redundant.joints)
        rhs = np.concatenate(
            [scenario.initial_end_effector_velocity, np.zeros(len(scenario.redundant.joints))]
        )
        v0 = np.linalg.solve(decoupling, rhs)
    plant.SetVelocities(plant_context, v0)


def _MakeMonitor(built, diagram):
    """Stops the run, with a reason, on a non-finite state, runaway joint speeds, or an
    end-effector far off the polytope.

    The state checks run every integrator step; the end-effector check (it needs kinematics)
    runs once per log period.
    """
    plant = built.plant
    polytope = built.polytope
    center = polytope.vertices.mean(axis=0)
    radius = float(np.max(np.linalg.norm(polytope.vertices - center, axis=1)))
    limit = built.scenario.divergence_distance
    speed_limit = 10.0 * np.abs(plant.GetVelocityUpperLimits())
    speed_limit[~np.isfinite(speed_limit)] = 1e3
    end_effector_port = diagram.GetOutputPort("end_effector_state")
    period = built.log_period
    num_q = plant.num_positions()
    # One vectorized test per step: |x| <= bound fails for NaN, for infinite positions
    # (bounded by the largest float) and for runaway speeds; the messages are worked out
    # only when it fails.
    bound = np.concatenate([np.full(num_q, np.finfo(float).max), speed_limit])
    # The time of the next end-effector check: bookkeeping of the monitor, not system state.
    next_check = [0.0]
    succeeded = EventStatus.Succeeded()

    def monitor(context):
        x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
        t = context.get_time()
        if not (np.abs(x) <= bound).all():
            if not np.all(np.isfinite(x)):
                return EventStatus.Failed(
                    diagram, f"the arm state became non-finite at t = {t:.4f} s"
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

    return monitor


def _ReadLogs(built, context) -> dict:
    diagram = built.diagram

    def log(name):
        logger = diagram.GetSubsystemByName(name)
        found = logger.FindLog(context)
        return found.sample_times(), found.data().T

    time, arm = log("arm_state_log")
    n = built.plant.num_positions()
    _, end_effector = log("end_effector_log")
    _, facet = log("facet_log")
    _, torque = log("torque_log")
    _, transversal = log("transversal_log")
    _, tangential = log("tangential_log")
    k = min(len(time), len(end_effector), len(facet), len(torque))
    extra = {}
    names = {system.get_name() for system in diagram.GetSystems()}
    if "commanded_torque_log" in names:
        _, commanded = log("commanded_torque_log")
        saturated = np.any(np.abs(commanded[:k] - torque[:k]) > 1e-9, axis=1)
        extra["saturated_time"] = float(np.count_nonzero(saturated) * built.log_period)
    if "friction_log" in names:
        extra["friction_torque"] = log("friction_log")[1][:k]
    return dict(
        **extra,
        time=time[:k],
        q=arm[:k, :n],
        v=arm[:k, n:],
        end_effector=end_effector[:k, :3],
        end_effector_velocity=end_effector[:k, 3:],
        facet=np.round(facet[:k, 0]).astype(int),
        torque=torque[:k],
        transversal_state=transversal[:k],
        tangential_state=tangential[:k],
    )


def simulate(
    scenario: Scenario,
    *,
    duration: float | None = None,
    meshcat=None,
    html_path: str | Path | None = None,
    progress: bool = False,
) -> SimulationLog:
    """Builds the scenario's diagram, simulates it and returns the log.

    Args:
        scenario: the experiment (see `LoadScenario`).
        duration: simulated seconds (default: the scenario's).
        meshcat: a Meshcat to draw in live; with `html_path` and no meshcat, a local one is
            made for the recording.
        html_path: write a self-contained HTML recording (opens with no network).
        progress: show a progress bar.

    Raises:
        ScenarioError: the scenario is infeasible (polytope out of reach, singular pose).
        SimulationError: the run diverged; the message says when and why.
    """
    from polystab_drake.diagram import BuildPolytopeStabilization

    duration = scenario.duration if duration is None else float(duration)
    if not duration > 0:
        raise ScenarioError(f"duration must be positive, got {duration}")
    if html_path is not None and meshcat is None:
        from polystab_drake.visualization import StartLocalMeshcat

        meshcat = StartLocalMeshcat()
    built = BuildPolytopeStabilization(scenario, meshcat)
    CheckScenarioFeasible(built)
    diagram = built.diagram
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    _SetInitialState(built, context)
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
    try:
        simulator.Initialize()
        for t in steps:
            simulator.AdvanceTo(t)
            if bar is not None:
                bar.update(t - bar.n)
    except RuntimeError as error:
        raise SimulationError(
            f"scenario {scenario.name!r} stopped at t = {context.get_time():.4f} s: {error}"
        ) from error
    finally:
        if bar is not None:
            bar.close()
    wall_time = wall_clock.perf_counter() - start
    selector = built.subsystem("facet_selector")
    switch_count = None
    if hasattr(selector, "GetSwitchCount"):
        switch_count = selector.GetSwitchCount(selector.GetMyContextFromRoot(context))
    log = SimulationLog(
        **_ReadLogs(built, context),
        polytope=built.polytope,
        scenario=scenario,
        wall_time=wall_time,
        switch_count=switch_count,
    )
    if meshcat is not None:
        from polystab_drake.visualization import DrawTrail, SaveRecording

        DrawTrail(meshcat, log, built.X_WT, recording=html_path is not None)
        if html_path is not None:
            SaveRecording(meshcat, html_path)
    return log
