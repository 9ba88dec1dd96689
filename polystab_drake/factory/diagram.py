"""`MakePolytopeStabilizationDiagram`: the one factory from a `Scenario` to a Drake diagram.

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
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, ZeroOrderHold

from polystab_drake import scenarios as schema
from polystab_drake.arm_model import ArmModel
from polystab_drake.geometry import Polytope
from polystab_drake.paths import SurfacePath
from polystab_drake.scenarios import Scenario, SelectorPeriod, ValidateScenario
from polystab_drake.systems.controllers import RedundantJointPD
from polystab_drake.systems.end_effector_position import EndEffectorPosition
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.feedback_linearization import TransverseFeedbackLinearization
from polystab_drake.systems.measurement import MeasuredState
from polystab_drake.systems.sampled_data import OnePeriodStatePredictor
from polystab_drake.systems.tool_orientation import FacetNormalBlend
from polystab_drake.systems.tracking import SurfaceReference

from .controllers import (
    AddFacetSelector,
    MakeRedundantController,
    MakeSurfaceReference,
    MakeTangentialController,
    MakeTransversalController,
)
from .parts import (
    FixedFacetIndex,
    MakePolytope,
    MakeSimulatorConfig,
    MakeSurfacePath,
    MakeToolTarget,
    PerturbedFriction,
    TaskFrameTransform,
)
from .plant import (
    AddArmPlant,
    AddExternalForce,
    AddJointFriction,
    AddTorqueLimits,
    CheckScenarioFeasible,
    InitialVelocities,
    ResolveStart,
)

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
        scenario: the resolved scenario: as given, with the task frame placed (``!Auto``),
            the initial positions solved, the redundancy chosen.
        log_period: the loggers' period (s).
        initial_velocities: the joint velocities at t = 0 (resolved from
            `initial_end_effector_velocity` if set).
        simulator_config: Drake's `SimulatorConfig` of the scenario.
        signals: the logged signals' names (keys of `SIGNALS`) in this diagram.
        path: the surface path of path following (None otherwise).
        reference: the surface reference of cross-facet tracking (None otherwise).
        given_scenario: the scenario as given.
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
    log_period: float
    initial_velocities: np.ndarray
    simulator_config: SimulatorConfig
    signals: tuple[str, ...] = ()
    path: SurfacePath | None = None
    reference: SurfaceReference | None = None
    given_scenario: Scenario | None = None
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
    built.plant.SetPositions(plant_context, np.asarray(built.scenario.initial_positions, float))
    built.plant.SetVelocities(plant_context, built.initial_velocities)


def BuildPolytopeStabilization(
    scenario: Scenario, meshcat=None, polytope: Polytope | None = None
) -> StabilizationDiagram:
    """Builds the diagram of `scenario`; returns it with its plant, polytope and task frame.

    Args:
        scenario: the experiment; validated again here (`ValidateScenario`), so a scenario
            built or changed in code is checked as a loaded one is.
        meshcat: a `pydrake.geometry.Meshcat` to draw in, or None for headless.
        polytope: the scenario's polytope if the caller built it already.

    Raises:
        ScenarioError: a bad value, or an infeasible experiment (out of reach, singular).
    """
    ValidateScenario(scenario, where=f"scenario {scenario.name!r}")
    given = scenario
    builder = DiagramBuilder()
    # The controller's model: the simulated plant itself for a perfect model, else a
    # nominal plant outside the diagram (the simulated one is perturbed).
    plant, scene_graph, arm, model, model_arm = AddArmPlant(builder, scenario)
    polytope = polytope if polytope is not None else MakePolytope(scenario)
    config = scenario.tangential
    path = reference = None
    if isinstance(config, schema.PathFollowing):
        path = MakeSurfacePath(config.path, polytope)
    if isinstance(config, schema.Tracking) and config.way_points is not None:
        reference = MakeSurfaceReference(config, polytope)
    scenario, placement_margin = ResolveStart(scenario, model, model_arm, polytope, path)
    X_WT = TaskFrameTransform(scenario)
    if model is not plant:
        plant.SetDefaultPositions(np.asarray(scenario.initial_positions, dtype=float))
    CheckScenarioFeasible(scenario, model, model_arm, polytope, X_WT)
    initial_velocities = InitialVelocities(scenario, model, model_arm, X_WT, polytope)
    null_space = isinstance(scenario.redundant, schema.NullSpace)
    control_period = scenario.control_period
    log_period = control_period if control_period > 0 else scenario.log_period
    signals: dict[str, OutputPort] = {}

    linearization = builder.AddNamedSystem(
        "feedback_linearization",
        TransverseFeedbackLinearization(
            model,
            model_arm.end_effector_frame,
            X_WT,
            redundant_joints=[] if null_space else scenario.redundant.joints,
            p_FE=arm.end_effector_offset,
            min_singular_value=scenario.min_singular_value,
            null_space=null_space,
            # sampled-data control: the held torque from mid-period model terms
            sampling_period=control_period if scenario.sampled_data_linearization else 0.0,
            **ToolAxisArguments(scenario.tool_orientation, polytope),
            **(
                {"tool_time_offset": control_period}
                if scenario.tool_orientation is not None
                and scenario.computation_delay
                and scenario.delay_compensation
                else {}
            ),
        ),
    )
    # The state the controller computes for: the plant's, or as measured (noise, delay:
    # `uncertainty`), and with a one-sample computation delay and its compensation the state
    # predicted one period ahead (docs/sampled_data.md).
    measured_state = _AddMeasurement(builder, scenario, plant, initial_velocities, log_period)
    if measured_state is None:
        measured_state = plant.get_state_output_port()
    else:
        signals["measured_state"] = measured_state
    predictor = None
    if scenario.computation_delay and scenario.delay_compensation:
        predictor = builder.AddNamedSystem(
            "state_predictor", OnePeriodStatePredictor(model, control_period)
        )
        builder.Connect(measured_state, predictor.get_arm_state_input_port())
        builder.Connect(
            predictor.get_predicted_arm_state_output_port(),
            linearization.get_arm_state_input_port(),
        )
    else:
        builder.Connect(measured_state, linearization.get_arm_state_input_port())
    if "measured_state" in signals or predictor is not None:
        # end_effector_state is then the controller's; log where the plant's really is.
        signals["true_end_effector_position"] = _AddTrueEndEffector(builder, plant, arm, X_WT)
    end_effector_state = linearization.get_end_effector_state_output_port()

    fixed_facet = FixedFacetIndex(scenario, polytope)
    if fixed_facet is not None:
        facet_source = builder.AddNamedSystem(
            "facet_selector", ConstantVectorSource(PackPolytopeFacet(polytope, fixed_facet))
        )
        facet_output = facet_source.get_output_port()
    else:
        selector = AddFacetSelector(builder, scenario, polytope, end_effector_state)
        facet_output = selector.get_facet_output_port()
        signals["switch_count"] = selector.get_switch_count_output_port()
    builder.Connect(facet_output, linearization.get_facet_input_port())

    transversal = builder.AddNamedSystem(
        "transversal_controller", MakeTransversalController(scenario.transversal, control_period)
    )
    if transversal.HasInputPort("facet"):
        builder.Connect(facet_output, transversal.GetInputPort("facet"))

    tangential = builder.AddNamedSystem(
        "tangential_controller",
        MakeTangentialController(
            config, polytope, fixed_facet, control_period, path=path, reference=reference
        ),
    )
    builder.Connect(
        linearization.get_tangential_state_output_port(),
        tangential.GetInputPort("tangential_state"),
    )
    if tangential.HasInputPort("facet"):
        builder.Connect(facet_output, tangential.GetInputPort("facet"))
    builder.Connect(
        tangential.GetOutputPort("tangential_command"),
        linearization.get_tangential_command_input_port(),
    )
    transversal_error = _ConnectTransversal(
        builder, scenario, linearization, transversal, tangential
    )
    if transversal_error is not None:
        signals["transversal_error"] = transversal_error
    for signal, port in (
        ("path_state", "path_state"),
        ("tracking_reference", "reference"),
        ("tracking_error", "tracking_error"),
    ):
        if tangential.HasOutputPort(port):
            signals[signal] = tangential.GetOutputPort(port)

    if linearization.has_tool_axis():
        config = scenario.tool_orientation
        orientation = builder.AddNamedSystem(
            "orientation_controller", RedundantJointPD([0.0, 0.0], config.kp, config.kd)
        )
        builder.Connect(
            linearization.GetOutputPort("orientation_state"),
            orientation.get_redundant_state_input_port(),
        )
        builder.Connect(
            orientation.get_redundant_command_output_port(),
            linearization.GetInputPort("orientation_command"),
        )
        if linearization.get_tool_target_signal_input_port() is not None:
            blend = builder.AddNamedSystem(
                "tool_target_blend", FacetNormalBlend(SelectorPeriod(scenario), config.blend_time)
            )
            builder.Connect(facet_output, blend.get_facet_input_port())
            builder.Connect(
                blend.get_blend_output_port(), linearization.get_tool_target_signal_input_port()
            )
        signals["orientation_state"] = linearization.GetOutputPort("orientation_state")
        signals["tool_axis"] = linearization.GetOutputPort("tool_axis")
        signals["tool_target"] = linearization.GetOutputPort("tool_target")

    redundant = builder.AddNamedSystem("redundant_controller", MakeRedundantController(scenario))
    builder.Connect(
        linearization.get_redundant_state_output_port(),
        redundant.get_redundant_state_input_port(),
    )
    builder.Connect(
        redundant.get_redundant_command_output_port(),
        linearization.get_redundant_command_input_port(),
    )

    if scenario.external_force is not None:
        AddExternalForce(builder, plant, arm, scenario.external_force, X_WT)

    torque_output = linearization.get_torque_output_port()
    if control_period > 0:
        hold = builder.AddNamedSystem(
            "zero_order_hold", ZeroOrderHold(control_period, plant.num_actuators())
        )
        builder.Connect(torque_output, hold.get_input_port())
        torque_output = hold.get_output_port()
        if scenario.computation_delay:
            # A second hold samples the first's output before it updates: one period later.
            delay = builder.AddNamedSystem(
                "computation_delay_hold", ZeroOrderHold(control_period, plant.num_actuators())
            )
            builder.Connect(torque_output, delay.get_input_port())
            if predictor is not None:
                # The torque acting over the coming period: the first hold's, not yet taken
                # over by the delay's hold.
                builder.Connect(torque_output, predictor.get_held_torque_input_port())
            torque_output = delay.get_output_port()
    if scenario.torque_limits:
        signals["commanded_torque"] = torque_output
        torque_output = AddTorqueLimits(builder, plant, torque_output)
    actuation = torque_output
    if scenario.friction is not None:
        friction = PerturbedFriction(
            scenario.friction, scenario.uncertainty, plant.num_velocities()
        )
        actuation, signals["friction_torque"] = AddJointFriction(
            builder, plant, friction, torque_output
        )
    builder.Connect(actuation, plant.get_actuation_input_port())

    signals.update(
        arm_state=plant.get_state_output_port(),
        end_effector_state=end_effector_state,
        facet=facet_output,
        torque=torque_output,
        transversal_state=linearization.get_transversal_state_output_port(),
        tangential_state=linearization.get_tangential_state_output_port(),
    )
    for name, port in signals.items():
        LogVectorOutput(port, builder, publish_period=log_period).set_name(f"{name}_log")

    if meshcat is not None:
        from polystab_drake.visualization import AddVisualization

        if arm.undrawable_visuals:
            logging.getLogger("polystab_drake").warning(
                "Meshcat cannot draw these links' .stl visual meshes (it draws .obj, .gltf, "
                "and .dae): %s",
                ", ".join(arm.undrawable_visuals),
            )
        AddVisualization(builder, scene_graph, meshcat, polytope, X_WT, facet_output, log_period)

    for name in ("torque", "end_effector_state", "facet", "arm_state"):
        builder.ExportOutput(signals[name], name)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "polytope_stabilization")
    return StabilizationDiagram(
        diagram=diagram,
        plant=plant,
        polytope=polytope,
        X_WT=X_WT,
        scenario=scenario,
        log_period=log_period,
        initial_velocities=initial_velocities,
        simulator_config=MakeSimulatorConfig(scenario.simulator),
        signals=tuple(name for name in SIGNALS if name in signals),
        path=path,
        reference=reference,
        given_scenario=given,
        arm=arm,
        placement_margin=placement_margin,
        model=model,
    )


def _AddMeasurement(builder, scenario, plant, initial_velocities, period) -> OutputPort | None:
    """With measurement noise or delay (`uncertainty`), a `MeasuredState` (``measurement``)
    sampling the plant's state every `period`, and its output port; else None (the
    controller reads the plant's state)."""
    uncertainty = scenario.uncertainty
    state = plant.get_state_output_port()
    if uncertainty is None or not (
        uncertainty.position_noise > 0 or uncertainty.velocity_noise > 0 or uncertainty.delay > 0
    ):
        return None
    delay_steps = 0
    if uncertainty.delay > 0:
        delay_steps = max(1, int(round(uncertainty.delay / period)))
    initial_state = np.concatenate([scenario.initial_positions, initial_velocities])
    measurement = builder.AddNamedSystem(
        "measurement",
        MeasuredState(
            initial_state,
            period,
            delay_steps=delay_steps,
            position_noise=uncertainty.position_noise,
            velocity_noise=uncertainty.velocity_noise,
            seed=uncertainty.noise_seed,
        ),
    )
    builder.Connect(state, measurement.get_arm_state_input_port())
    return measurement.get_measured_state_output_port()


def _AddTrueEndEffector(builder, plant, arm, X_WT) -> OutputPort:
    """An `EndEffectorPosition` (``true_end_effector``) on the plant's state; its output
    port: the plant's end-effector point in the task frame."""
    system = builder.AddNamedSystem(
        "true_end_effector",
        EndEffectorPosition(plant, arm.end_effector_frame, arm.end_effector_offset, X_WT),
    )
    builder.Connect(plant.get_state_output_port(), system.get_arm_state_input_port())
    return system.get_end_effector_position_output_port()


def ToolAxisArguments(config, polytope) -> dict:
    """The feedback linearization's tool-axis arguments of a (resolved) `tool_orientation`
    config."""
    if config is None:
        return {}
    return {"tool_axis": config.axis, "tool_target": MakeToolTarget(config, polytope)}


def _ConnectTransversal(builder, scenario, linearization, transversal, tangential):
    """transversal_state -> transversal controller -> transversal_command; for surface tracking
    with `transversal_reference`, through the reference's normal part (the controller sees
    the error to the reference, and a rddot is added to its command). Returns that error's
    port, or None."""
    from pydrake.systems.primitives import Adder

    state = linearization.get_transversal_state_output_port()
    command = transversal.GetOutputPort("transversal_command")
    config = scenario.tangential
    if (
        isinstance(config, schema.Tracking)
        and config.transversal_reference
        and tangential.HasOutputPort("transversal_error")
    ):
        builder.Connect(state, tangential.GetInputPort("transversal_state"))
        state = tangential.GetOutputPort("transversal_error")
        feedforward = builder.AddNamedSystem("transversal_feedforward", Adder(2, 1))
        builder.Connect(command, feedforward.get_input_port(0))
        builder.Connect(
            tangential.GetOutputPort("transversal_feedforward"), feedforward.get_input_port(1)
        )
        command = feedforward.get_output_port()
        error = state
    else:
        error = None
    builder.Connect(state, transversal.GetInputPort("transversal_state"))
    builder.Connect(command, linearization.get_transversal_command_input_port())
    return error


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
