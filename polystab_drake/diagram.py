"""One factory builds every experiment's diagram from a `Scenario`.

    plant state --> feedback_linearization --(xi, eta, zeta)--> controllers
         ^                ^      |                                   |
         |   facet source-+      +-- torque <-- (v_transversal, v_tangential, v_redundant)
         |                              |
         +------- plant <-- zero-order hold (control_period) <--+

The facet source is a constant (a fixed facet) or the switching selector. With `meshcat`
None nothing is drawn, so the same call runs headless in tests, sweeps and notebooks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ExternallyAppliedSpatialForce,
    MultibodyPlant,
)
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    LogVectorOutput,
    ZeroOrderHold,
)

from polystab_drake.arm import END_EFFECTOR_FRAME, AddArm
from polystab_drake.geometry import Polytope
from polystab_drake.robustness import (
    AddJointFriction,
    AddTorqueLimits,
    MakeRobustTransversalController,
)
from polystab_drake.scenarios import (
    LQR,
    PD,
    DampedMotion,
    ExternalForce,
    MakePolytope,
    PathFollowing,
    PointTarget,
    Scenario,
    ScenarioError,
    Tracking,
)
from polystab_drake.systems.controllers import (
    RedundantJointPD,
    TangentialDamping,
    TangentialPointController,
    TransversalStateFeedback,
)
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.feedback_linearization import TransverseFeedbackLinearization


@dataclass
class StabilizationDiagram:
    """A built diagram and the handles `simulate` and users need."""

    diagram: Diagram
    plant: MultibodyPlant
    polytope: Polytope
    X_WT: RigidTransform
    scenario: Scenario
    log_period: float

    def subsystem(self, name: str):
        return self.diagram.GetSubsystemByName(name)


class EndEffectorForce(LeafSystem):
    """A constant force on the end-effector point during [start, end) (fig. 5.28's push).

    .. pydrake_system::

        name: EndEffectorForce
        output_ports:
        - spatial_forces

    ``spatial_forces`` is a ``list[ExternallyAppliedSpatialForce]`` for the plant's
    ``applied_spatial_force`` input: the force (given in the task frame, expressed in world
    here) at the end-effector frame's origin, on the body that frame is attached to; an
    empty list outside the interval. It depends on time only.
    """

    def __init__(self, end_effector_frame, force: ExternalForce, X_WT: RigidTransform):
        super().__init__()
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = end_effector_frame.body().index()
        applied.p_BoBq_B = end_effector_frame.GetFixedPoseInBodyFrame().translation()
        force_W = X_WT.rotation().multiply(np.asarray(force.force, dtype=float))
        applied.F_Bq_W = SpatialForce(np.zeros(3), force_W)
        self._applied = applied
        self.start, self.end = float(force.start), float(force.end)
        self._forces_port = self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._CalcForces,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _CalcForces(self, context, output):
        active = self.start <= context.get_time() < self.end
        output.set_value([self._applied] if active else [])

    def get_spatial_forces_output_port(self):
        return self._forces_port


def _FixedFacetIndex(scenario: Scenario, polytope: Polytope) -> int | None:
    selection = scenario.selection
    if selection.fixed_facet is not None:
        if not 0 <= selection.fixed_facet < polytope.num_facets:
            raise ScenarioError(
                f"selection.fixed_facet {selection.fixed_facet} does not exist: the polytope "
                f"has {polytope.num_facets} facets"
            )
        return selection.fixed_facet
    if selection.fixed_facet_normal is not None:
        direction = np.asarray(selection.fixed_facet_normal, dtype=float)
        return int(np.argmax(polytope.normals @ (direction / np.linalg.norm(direction))))
    return None


def _MakeTransversalController(scenario: Scenario) -> TransversalStateFeedback:
    config = scenario.transversal
    if isinstance(config, PD):
        return TransversalStateFeedback(config.kp, config.kd)
    if isinstance(config, LQR):
        return TransversalStateFeedback.Lqr(config.state_cost, config.input_cost)
    # Sampled control: the integrals are discrete at the control period (continuous ones put
    # the Python controller into every derivative evaluation of the stiff friction model).
    robust = MakeRobustTransversalController(config, scenario.control_period)
    if robust is not None:
        return robust
    raise ScenarioError(f"unknown transversal controller {type(config).__name__}")


def _ConnectTransversalController(builder, scenario, linearization, transversal, tangential):
    """transversal_state -> transversal controller -> transversal_command; for surface tracking
    with `transversal_reference`, through the reference's normal part (the controller sees
    the error to the reference, and a rddot is added to its command)."""
    state = linearization.get_transversal_state_output_port()
    command = transversal.get_transversal_command_output_port()
    config = scenario.tangential
    if (
        isinstance(config, Tracking)
        and config.transversal_reference
        and hasattr(tangential, "get_transversal_error_output_port")
    ):
        builder.Connect(state, tangential.get_transversal_state_input_port())
        state = tangential.get_transversal_error_output_port()
        feedforward = builder.AddNamedSystem("transversal_feedforward", Adder(2, 1))
        builder.Connect(command, feedforward.get_input_port(0))
        builder.Connect(
            tangential.get_transversal_feedforward_output_port(), feedforward.get_input_port(1)
        )
        command = feedforward.get_output_port()
    builder.Connect(state, transversal.get_transversal_state_input_port())
    builder.Connect(command, linearization.get_transversal_command_input_port())


def BuildPolytopeStabilization(
    scenario: Scenario, meshcat=None, polytope: Polytope | None = None
) -> StabilizationDiagram:
    """Builds the diagram of `scenario`; returns it with its plant, polytope and task frame.

    Args:
        scenario: the experiment.
        meshcat: a `pydrake.geometry.Meshcat` to draw in, or None for headless.
        polytope: the scenario's polytope if the caller built it already.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    AddArm(plant)
    plant.Finalize()
    if len(scenario.initial_positions) != plant.num_positions():
        raise ScenarioError(
            f"initial_positions has {len(scenario.initial_positions)} entries; the arm has "
            f"{plant.num_positions()} joints"
        )
    polytope = polytope if polytope is not None else MakePolytope(scenario)
    X_WT = scenario.task_frame.ToRigidTransform()
    control_period = scenario.control_period
    log_period = control_period if control_period > 0 else scenario.log_period

    linearization = builder.AddNamedSystem(
        "feedback_linearization",
        TransverseFeedbackLinearization(
            plant,
            plant.GetFrameByName(END_EFFECTOR_FRAME),
            X_WT,
            redundant_joints=scenario.redundant.joints,
            min_singular_value=scenario.min_singular_value,
            # sampled-data control (issue 14): mid-period model terms
            sampling_period=control_period if scenario.sampled_data_linearization else 0.0,
        ),
    )
    # --- sampled-data control (issue 14): the state the controller computes for ---
    predictor = None
    if scenario.computation_delay and scenario.delay_compensation:
        from polystab_drake.systems.sampled_data import OnePeriodStatePredictor

        predictor = builder.AddNamedSystem(
            "state_predictor", OnePeriodStatePredictor(plant, control_period)
        )
        builder.Connect(plant.get_state_output_port(), predictor.get_arm_state_input_port())
        builder.Connect(
            predictor.get_predicted_arm_state_output_port(),
            linearization.get_arm_state_input_port(),
        )
    else:
        builder.Connect(plant.get_state_output_port(), linearization.get_arm_state_input_port())
    # --- end sampled-data control ---

    fixed_facet = _FixedFacetIndex(scenario, polytope)
    if fixed_facet is not None:
        facet_source = builder.AddNamedSystem(
            "facet_selector", ConstantVectorSource(PackPolytopeFacet(polytope, fixed_facet))
        )
        facet_output = facet_source.get_output_port()
    else:
        from polystab_drake.systems.selector import AddFacetSelector

        facet_output = AddFacetSelector(builder, scenario, polytope, linearization)
    builder.Connect(facet_output, linearization.get_facet_input_port())

    transversal = builder.AddNamedSystem(
        "transversal_controller", _MakeTransversalController(scenario)
    )
    if getattr(transversal, "has_facet_input_port", lambda: False)():
        builder.Connect(facet_output, transversal.get_facet_input_port())

    tangential_config = scenario.tangential
    if isinstance(tangential_config, PointTarget):
        tangential = TangentialPointController(
            tangential_config.target, tangential_config.kp, tangential_config.kd
        )
    elif isinstance(tangential_config, DampedMotion):
        tangential = TangentialDamping(tangential_config.damping)
    elif isinstance(tangential_config, (PathFollowing, Tracking)):
        from polystab_drake.systems.path_following import MakeSurfaceMotionController

        tangential = MakeSurfaceMotionController(
            tangential_config, polytope, fixed_facet, scenario.control_period
        )
    else:
        raise ScenarioError(f"unknown tangential controller {type(tangential_config).__name__}")
    builder.AddNamedSystem("tangential_controller", tangential)
    builder.Connect(
        linearization.get_tangential_state_output_port(),
        tangential.get_tangential_state_input_port(),
    )
    if hasattr(tangential, "get_facet_input_port"):
        builder.Connect(facet_output, tangential.get_facet_input_port())
    builder.Connect(
        tangential.get_tangential_command_output_port(),
        linearization.get_tangential_command_input_port(),
    )
    _ConnectTransversalController(builder, scenario, linearization, transversal, tangential)

    setpoints = scenario.redundant.setpoints
    if setpoints is None:
        setpoints = [scenario.initial_positions[j] for j in scenario.redundant.joints]
    redundant = builder.AddNamedSystem(
        "redundant_controller",
        RedundantJointPD(setpoints, scenario.redundant.kp, scenario.redundant.kd),
    )
    builder.Connect(
        linearization.get_redundant_state_output_port(),
        redundant.get_redundant_state_input_port(),
    )
    builder.Connect(
        redundant.get_redundant_command_output_port(),
        linearization.get_redundant_command_input_port(),
    )

    if scenario.external_force is not None:
        push = builder.AddNamedSystem(
            "external_force",
            EndEffectorForce(
                plant.GetFrameByName(END_EFFECTOR_FRAME), scenario.external_force, X_WT
            ),
        )
        builder.Connect(
            push.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port()
        )

    torque_output = linearization.get_torque_output_port()
    if control_period > 0:
        hold = builder.AddNamedSystem(
            "zero_order_hold", ZeroOrderHold(control_period, plant.num_actuators())
        )
        builder.Connect(torque_output, hold.get_input_port())
        torque_output = hold.get_output_port()
        # --- sampled-data control (issue 14): a one-sample computation delay ---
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
        # --- end sampled-data control ---
    torque_output = AddTorqueLimits(builder, plant, scenario, torque_output, log_period)
    actuation = AddJointFriction(builder, plant, scenario, torque_output, log_period)
    builder.Connect(actuation, plant.get_actuation_input_port())

    for name, port in [
        ("arm_state_log", plant.get_state_output_port()),
        ("end_effector_log", linearization.get_end_effector_state_output_port()),
        ("facet_log", facet_output),
        ("torque_log", torque_output),
        ("transversal_log", linearization.get_transversal_state_output_port()),
        ("tangential_log", linearization.get_tangential_state_output_port()),
    ]:
        LogVectorOutput(port, builder, publish_period=log_period).set_name(name)

    if meshcat is not None:
        from polystab_drake.visualization import AddVisualization

        AddVisualization(builder, scene_graph, meshcat, polytope, X_WT, facet_output, log_period)

    for name, port in [
        ("torque", torque_output),
        ("end_effector_state", linearization.get_end_effector_state_output_port()),
        ("facet", facet_output),
        ("arm_state", plant.get_state_output_port()),
    ]:
        builder.ExportOutput(port, name)
    diagram = builder.Build()
    diagram.set_name(scenario.name or "polytope_stabilization")
    return StabilizationDiagram(diagram, plant, polytope, X_WT, scenario, log_period)


def MakePolytopeStabilizationDiagram(scenario: Scenario, meshcat=None) -> Diagram:
    """The diagram of `scenario` (see `BuildPolytopeStabilization` for the handles).

    Subsystems are named: ``plant``, ``scene_graph``, ``feedback_linearization``,
    ``facet_selector``, ``transversal_controller``, ``tangential_controller``,
    ``redundant_controller``, ``zero_order_hold`` (when ``control_period`` > 0),
    ``computation_delay_hold`` and ``state_predictor`` (with ``computation_delay`` 1 and its
    compensation) and the loggers; exported outputs: ``torque``, ``end_effector_state``,
    ``facet``, ``arm_state``.
    """
    return BuildPolytopeStabilization(scenario, meshcat).diagram
