"""`MakePolytopeStabilizationDiagram`: the one factory from a `Scenario` to a Drake diagram,
in two stages: resolve (`resolve.py`: placement, start, redundancy, tool target -> a
resolved scenario of plain numbers), then build (here: one ``Add...`` per concern, each
returning the ports it creates, as `manipulation/station.py` has one function per driver).

    plant state --> feedback_linearization --(xi, eta, zeta)--> controllers
         ^                ^      |                                   |
         |   facet source-+      +-- torque <-- (v_transversal, v_tangential, v_redundant)
         |                              |
         +------- plant <-- zero-order hold (control_period) <--+

The facet source is a constant (a fixed facet) or the switching selector. With `meshcat`
None nothing is drawn, so the same call runs headless in tests, sweeps and notebooks. The
built diagram is the experiment: its default context holds the scenario's initial joint
positions. Every named signal is logged (`SIGNALS`), so runs and plots read them back
instead of recomputing them.
"""

from __future__ import annotations

import dataclasses as dc
import logging

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import SimulatorConfig
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput

from polystab_drake.arm_model import ArmModel
from polystab_drake.geometry import Polytope
from polystab_drake.paths import SurfacePath
from polystab_drake.scenarios import Scenario
from polystab_drake.systems.tracking import SurfaceReference

from .controllers import (
    AddFacetSource,
    AddRedundantLaw,
    AddTangentialLaw,
    AddToolAxisLaw,
    AddTransversalLaw,
    ConnectTransversal,
    TangentialSignals,
)
from .feedback import (
    AddDisturbanceObserver,
    AddFeedbackLinearization,
    AddMeasurement,
    AddStatePredictor,
    AddTrueEndEffector,
)
from .parts import MakeSimulatorConfig, PerturbedFriction, TaskFrameTransform
from .plant import (
    AddArmPlant,
    AddControlHold,
    AddExternalForce,
    AddJointFriction,
    AddTorqueLimits,
)
from .resolve import Resolution, Resolve, ResolveShared

SIGNALS = {
    "arm_state": "(q, v) of the plant",
    "end_effector_state": "(y, ydot) in the task frame",
    "facet": "the selected facet's 11-number signal (index first)",
    "torque": "the joint torques applied by the actuators (after the hold and the limits)",
    "commanded_torque": "the controller's torque before the limits (with torque_limits)",
    "transversal_state": "(xi1, xi2) of the selected facet",
    "tangential_state": "(eta1, eta2) of the selected facet",
    "path_state": "(eps1, eps2, arc length, arc rate) of path following, NaN off the path",
    "tracking_reference": "the tracking reference: (r, rdot) task frame, or the exosystem",
    "tracking_error": "the tangential tracking error of the tracking controller",
    "transversal_error": "(xi1, xi2) minus the reference's normal part (surface tracking)",
    "friction_torque": "the LuGre friction torques (with friction)",
    "switch_count": "the selector's number of facet switches (switching selector)",
    "measured_state": "(q, v) as the controller measures it (uncertainty noise or delay)",
    "true_end_effector_position": "the plant's end-effector y (task frame), when the "
    "controller's state is not the plant's (measured_state, or the state predictor)",
    "orientation_state": "(theta1, theta2, rates): the tool axis's angles to its target",
    "tool_axis": "the tool axis (task frame, unit) with tool_orientation",
    "tool_target": "the tool axis's target direction (task frame, unit) with tool_orientation",
    "disturbance_estimate": "the disturbance observer's generalized disturbance torque "
    "(N m, joint space; with disturbance_observer)",
    "active_constraints": "with constraints, the active limit rows of each kind (joint "
    "position, velocity, torque) in the torque solve",
}
"""Every signal the factory logs, by name: ``<name>_log`` is its `VectorLogSink`."""


@dc.dataclass
class StabilizationDiagram:
    """A built diagram and the handles `simulate` and users need.

    Attributes:
        diagram: the Drake diagram; its default context is the scenario's start, except
            for initial velocities, which Drake cannot hold as defaults (`SetInitialState`).
        plant: the arm's MultibodyPlant.
        polytope: the part, task frame.
        X_WT: the task frame in the world.
        scenario: the scenario as given.
        resolved_scenario: the scenario that ran (`ResolveScenario`): the task frame placed
            (``!Auto``), the initial positions and velocities solved, the redundancy chosen.
        log_period: the loggers' period (s).
        initial_velocities: the joint velocities at t = 0 (``resolved_scenario``'s).
        simulator_config: Drake's `SimulatorConfig` of the scenario.
        signals: the logged signals' names (keys of `SIGNALS`) in this diagram.
        path: the surface path of path following (None otherwise).
        reference: the surface reference of cross-facet tracking (None otherwise).
        arm: the loaded arm (frames, joints, what was actuated or cannot be drawn).
        placement_margin: with ``task_frame: !Auto``, the margin found (m/rad).
        model: the controller's model of the arm: `plant` itself, or with a mass or
            centre-of-mass `uncertainty` the nominal plant (the simulated one is perturbed).
    """

    diagram: Diagram
    plant: MultibodyPlant
    polytope: Polytope
    X_WT: RigidTransform
    scenario: Scenario
    resolved_scenario: Scenario
    log_period: float
    initial_velocities: np.ndarray
    simulator_config: SimulatorConfig
    signals: tuple[str, ...] = ()
    path: SurfacePath | None = None
    reference: SurfaceReference | None = None
    arm: ArmModel | None = None
    placement_margin: float | None = None
    model: MultibodyPlant | None = None

    def subsystem(self, name: str):
        return self.diagram.GetSubsystemByName(name)

    def CreateInitialContext(self) -> Context:
        """A new context at the scenario's start (positions and velocities)."""
        context = self.diagram.CreateDefaultContext()
        SetInitialState(self, context)
        return context


def SetInitialState(built: StabilizationDiagram, context: Context) -> None:
    """Puts the scenario's initial state into a root `context` of ``built.diagram``.

    The default context already holds the initial joint positions (the plant's default
    positions); Drake has no default joint velocities, so this sets them (to zero when the
    scenario starts at rest, where it changes nothing). `simulate` calls it; so must a user
    who runs ``Simulator(diagram)`` on a scenario that starts moving.
    """
    plant_context = built.plant.GetMyMutableContextFromRoot(context)
    start = built.resolved_scenario.initial_positions
    built.plant.SetPositions(plant_context, np.asarray(start, float))
    built.plant.SetVelocities(plant_context, built.initial_velocities)


def LogPeriod(scenario: Scenario) -> float:
    """The loggers' period: the control period, or `log_period` for a continuous controller."""
    return scenario.control_period if scenario.control_period > 0 else scenario.log_period


def BuildPolytopeStabilization(
    scenario: Scenario,
    meshcat=None,
    polytope: Polytope | None = None,
    share_resolution: bool = False,
) -> StabilizationDiagram:
    """Builds the diagram of `scenario`; returns it with its plant, polytope and task frame.

    Resolves `scenario` first (`Resolve`: a resolved scenario resolves to itself, its checks
    run again), then builds from the resolved scenario only.

    Args:
        scenario: the experiment; validated again here (`ValidateScenario`), so a scenario
            built or changed in code is checked as a loaded one is.
        meshcat: a `pydrake.geometry.Meshcat` to draw in, or None for headless.
        polytope: the scenario's polytope if the caller built it already.
        share_resolution: resolve through `ResolveShared` (once in this process for
            scenarios that differ only in fields the resolution never reads: a sweep).

    Raises:
        ScenarioError: a bad value, or an infeasible experiment (out of reach, singular).
    """
    resolution = (ResolveShared if share_resolution else Resolve)(scenario, polytope)
    return _Build(resolution, meshcat)


def _Build(resolution: Resolution, meshcat) -> StabilizationDiagram:
    """The build stage: the systems and wiring of a resolved scenario."""
    scenario, polytope = resolution.resolved_scenario, resolution.polytope
    builder = DiagramBuilder()
    arm_plant = AddArmPlant(builder, scenario, resolution.model)
    X_WT = TaskFrameTransform(scenario)
    log_period = LogPeriod(scenario)
    signals = _AddControlLoop(builder, resolution, arm_plant, X_WT, log_period)
    _AddLoggers(builder, signals, log_period)
    if meshcat is not None:
        _AddVisualization(
            builder, arm_plant, meshcat, polytope, X_WT, signals["facet"], log_period
        )
    for name in ("torque", "end_effector_state", "facet", "arm_state"):
        builder.ExportOutput(signals[name], name)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "polytope_stabilization")
    return BuiltDiagram(
        diagram,
        resolution,
        arm_plant.plant,
        arm_plant.arm,
        arm_plant.model,
        X_WT,
        log_period,
        tuple(name for name in SIGNALS if name in signals),
    )


def BuiltDiagram(
    diagram, resolution, plant, arm, model, X_WT, log_period, signals
) -> StabilizationDiagram:
    """The `StabilizationDiagram` of a built `diagram` and the `Resolution` it was built
    from (the simulated loop, or an LCM driver's controller or simulated arm)."""
    scenario = resolution.resolved_scenario
    return StabilizationDiagram(
        diagram=diagram,
        plant=plant,
        polytope=resolution.polytope,
        X_WT=X_WT,
        scenario=resolution.scenario,
        resolved_scenario=scenario,
        log_period=log_period,
        initial_velocities=np.asarray(scenario.initial_velocities, dtype=float),
        simulator_config=MakeSimulatorConfig(scenario.simulator),
        signals=tuple(signals),
        path=resolution.path,
        reference=resolution.reference,
        arm=arm,
        placement_margin=resolution.placement_margin,
        model=model,
    )


def _AddControlLoop(
    builder, resolution, arm_plant, X_WT, log_period, driver_state: OutputPort | None = None
) -> dict[str, OutputPort]:
    """Everything between the arm's state and its actuation, in the order Drake adds the
    systems (the order is part of the diagram: it sets the state and event order). Returns
    the logged signals by `SIGNALS` name, in the loggers' order.

    With `driver_state` (an LCM driver's measured state, `BuildController`) there is no plant
    in the diagram: the controller part only (linearization, selector, laws, hold, limits),
    reading `driver_state`; the ``torque`` signal is the command, not connected."""
    scenario, polytope = resolution.resolved_scenario, resolution.polytope
    plant = arm_plant.plant
    signals: dict[str, OutputPort] = {}
    linearization = AddFeedbackLinearization(builder, scenario, arm_plant, X_WT, polytope)
    if driver_state is not None:
        measured_state = driver_state
    else:
        measured_state = AddMeasurement(builder, scenario, plant, log_period)
        if measured_state is not None:
            signals["measured_state"] = measured_state
        else:
            measured_state = plant.get_state_output_port()
    predictor = AddStatePredictor(
        builder, scenario, arm_plant.model, measured_state, linearization
    )
    if driver_state is None and ("measured_state" in signals or predictor is not None):
        # The controller's state is not the plant's: log the plant's true end-effector.
        signals["true_end_effector_position"] = AddTrueEndEffector(
            builder, plant, arm_plant.arm, X_WT
        )
    facet, switch_count = AddFacetSource(builder, scenario, polytope, linearization)
    if switch_count is not None:
        signals["switch_count"] = switch_count
    transversal = AddTransversalLaw(builder, scenario, facet)
    tangential = AddTangentialLaw(
        builder, scenario, polytope, linearization, facet, resolution.path, resolution.reference
    )
    transversal_error = ConnectTransversal(
        builder, scenario, linearization, transversal, tangential
    )
    if transversal_error is not None:
        signals["transversal_error"] = transversal_error
    signals.update(TangentialSignals(tangential))
    signals.update(AddToolAxisLaw(builder, scenario, linearization, facet))
    if linearization.get_active_constraints_output_port() is not None:
        signals["active_constraints"] = linearization.get_active_constraints_output_port()
    AddRedundantLaw(builder, scenario, linearization)
    if scenario.external_force is not None:
        AddExternalForce(builder, plant, arm_plant.arm, scenario.external_force, X_WT)
    torque, actuation_signals = _AddActuation(
        builder,
        scenario,
        arm_plant,
        linearization,
        predictor,
        measured_state,
        connect=driver_state is None,
    )
    signals.update(actuation_signals)
    signals.update(
        arm_state=measured_state if driver_state is not None else plant.get_state_output_port(),
        end_effector_state=linearization.get_end_effector_state_output_port(),
        facet=facet,
        torque=torque,
        transversal_state=linearization.get_transversal_state_output_port(),
        tangential_state=linearization.get_tangential_state_output_port(),
    )
    return signals


def _AddActuation(
    builder, scenario, arm_plant, linearization, predictor, measured_state, connect=True
) -> tuple[OutputPort, dict[str, OutputPort]]:
    """The linearization's torque to the plant's actuation: corrected by the disturbance
    observer (``disturbance_observer``; its estimate also in the state `predictor`'s model,
    if there is one), held (`AddControlHold`), limited (``torque_limits``) and through LuGre
    friction (``friction``). Returns the torque the actuators apply and the
    logged signals (``commanded_torque``, ``friction_torque``, ``disturbance_estimate``).
    Without `connect` (an LCM driver: no plant in the diagram, the controller's model sizes
    the systems) the limited torque is returned unconnected, the command to send."""
    plant = arm_plant.model if arm_plant.plant is None else arm_plant.plant
    signals = {}
    law_torque = linearization.get_torque_output_port()
    observer = AddDisturbanceObserver(
        builder, scenario, arm_plant.model, measured_state, law_torque
    )
    if observer is not None:
        feedforward = linearization.get_disturbance_estimate_input_port()
        if feedforward is None:
            law_torque = observer.get_torque_output_port()
        else:  # constraints: the solve subtracts the estimate itself, within the limits
            builder.Connect(observer.get_sample_estimate_output_port(), feedforward)
        if predictor is not None:  # the delay's prediction under the estimated disturbance
            builder.Connect(
                observer.get_sample_estimate_output_port(),
                predictor.get_disturbance_estimate_input_port(),
            )
    held_torque = None if predictor is None else predictor.get_held_torque_input_port()
    torque = AddControlHold(builder, scenario, plant, law_torque, held_torque)
    if scenario.torque_limits:
        signals["commanded_torque"] = torque
        torque = AddTorqueLimits(builder, plant, torque)
    if observer is not None:
        # From the applied, limited torque: the estimate does not wind up at the limits.
        builder.Connect(torque, observer.get_applied_torque_input_port())
        signals["disturbance_estimate"] = observer.get_disturbance_estimate_output_port()
    if not connect:
        return torque, signals
    actuation = torque
    if scenario.friction is not None:
        friction = PerturbedFriction(
            scenario.friction, scenario.uncertainty, plant.num_velocities()
        )
        actuation, signals["friction_torque"] = AddJointFriction(builder, plant, friction, torque)
    builder.Connect(actuation, plant.get_actuation_input_port())
    return torque, signals


def _AddLoggers(builder: DiagramBuilder, signals: dict[str, OutputPort], period: float) -> None:
    """One `VectorLogSink` per signal, ``<name>_log``, sampling every `period`."""
    for name, port in signals.items():
        LogVectorOutput(port, builder, publish_period=period).set_name(f"{name}_log")


def _AddVisualization(builder, arm_plant, meshcat, polytope, X_WT, facet, period) -> None:
    """Draws the arm, the part and the selected facet in `meshcat` (`AddVisualization`)."""
    from polystab_drake.visualization import AddVisualization

    if arm_plant.arm.undrawable_visuals:
        logging.getLogger("polystab_drake").warning(
            "Meshcat cannot draw these links' .stl visual meshes (it draws .obj, .gltf, "
            "and .dae): %s",
            ", ".join(arm_plant.arm.undrawable_visuals),
        )
    arm = arm_plant.arm
    AddVisualization(
        builder,
        arm_plant.scene_graph,
        meshcat,
        polytope,
        X_WT,
        facet,
        period,
        end_effector=(arm.end_effector_frame, arm.end_effector_offset),
    )


def MakePolytopeStabilizationDiagram(scenario: Scenario, meshcat=None) -> Diagram:
    """The diagram of `scenario` (see `BuildPolytopeStabilization` for the handles).

    ``Simulator(diagram)`` runs the experiment: the default context holds the scenario's
    initial joint positions (and the velocities are zero: a scenario that starts moving
    needs `SetInitialState` on the context, see `StabilizationDiagram.CreateInitialContext`).

    Subsystems are named: ``plant``, ``scene_graph``, ``feedback_linearization``,
    ``facet_selector``, ``transversal_controller``, ``tangential_controller``,
    ``redundant_controller``, ``zero_order_hold`` (when ``control_period`` > 0),
    ``computation_delay_hold`` and ``state_predictor`` (with ``computation_delay`` 1 and its
    compensation), ``orientation_controller`` and ``tool_target_blend`` (with
    ``tool_orientation``; the blend for a per-facet target with ``blend_time`` > 0),
    ``true_end_effector`` (when the controller's state is not the plant's) and the
    loggers ``<signal>_log`` (`SIGNALS`); exported outputs: ``torque``,
    ``end_effector_state``, ``facet``, ``arm_state``.
    """
    return BuildPolytopeStabilization(scenario, meshcat).diagram
