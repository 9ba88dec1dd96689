"""Scenario configs -> controller systems: config type -> system, in one place.

Each ``Make...`` takes a config dataclass of `polystab_drake.scenarios` and returns a
`LeafSystem` of `polystab_drake.systems`; the systems take numbers, arrays and polytopes
only, so a user can build any of them without a scenario. Each ``Add...`` adds one concern
to a builder, wired to the feedback linearization, and returns the ports it creates
(build stage, `diagram.py`):

    facet source (constant or selector) -> facet
    transversal_state -> transversal law -> transversal_command
    tangential_state -> tangential law -> tangential_command  (path, reference, tracking)
    orientation_state -> orientation PD -> orientation_command  (tool_orientation)
    redundant_state -> redundant PD -> redundant_command
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort
from pydrake.systems.primitives import Adder, ConstantVectorSource

from polystab_drake import scenarios as schema
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import Scenario, ScenarioError, SelectorPeriod
from polystab_drake.systems.controllers import (
    RedundantJointPD,
    TangentialDamping,
    TangentialPointController,
    TransversalStateFeedback,
)
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.feedback_linearization import TransverseFeedbackLinearization
from polystab_drake.systems.path_following import NestedPathFollowing
from polystab_drake.systems.robust import TransversalLyapunovRedesign, TransversalPID
from polystab_drake.systems.selector import FacetSelector
from polystab_drake.systems.tool_orientation import FacetNormalBlend
from polystab_drake.systems.tracking import (
    ExosystemTracking,
    StraightLineExosystem,
    SurfaceExosystemTracking,
    SurfaceReference,
    SurfaceReferenceError,
)

from .parts import FixedFacetIndex, MakeSurfacePath


def MakeTransversalController(config, control_period: float) -> LeafSystem:
    """The transversal law of `config` (``!PD``, ``!LQR``, ``!PID``, ``!LyapunovRedesign``).

    With sampled control (`control_period` > 0) the integrals are discrete at the control
    period (continuous ones would put the Python controller into every derivative evaluation
    of the stiff friction model).
    """
    if isinstance(config, schema.PD):
        return TransversalStateFeedback(config.kp, config.kd)
    if isinstance(config, schema.LQR):
        return TransversalStateFeedback.Lqr(config.state_cost, config.input_cost)
    if isinstance(config, schema.PID):
        return TransversalPID(
            config.kp,
            config.ki,
            config.kd,
            reset_on_facet_switch=config.reset_on_facet_switch,
            integral_limit=config.integral_limit,
            integration_period=control_period,
        )
    if isinstance(config, schema.LyapunovRedesign):
        return TransversalLyapunovRedesign(
            config.kp,
            config.ki,
            config.kd,
            bound=config.bound,
            boundary_layer=config.boundary_layer,
            reset_on_facet_switch=config.reset_on_facet_switch,
            integral_limit=config.integral_limit,
            integration_period=control_period,
        )
    raise ScenarioError(f"transversal: unknown controller {type(config).__name__}")


def MakeTangentialController(
    config,
    polytope: Polytope,
    fixed_facet: int | None,
    control_period: float,
    path=None,
    reference=None,
) -> LeafSystem:
    """The tangential task of `config`: point target, damped motion, nested path following
    or exosystem tracking (`path` and `reference`: the `SurfacePath` or `SurfaceReference`
    if the caller built it already).

    Raises:
        ScenarioError: an invalid surface reference, or straight-line tracking without a
            fixed facet.
    """
    if isinstance(config, schema.PointTarget):
        return TangentialPointController(config.target, config.kp, config.kd)
    if isinstance(config, schema.DampedMotion):
        return TangentialDamping(config.damping)
    if isinstance(config, schema.PathFollowing):
        path = path if path is not None else MakeSurfacePath(config.path, polytope)
        return NestedPathFollowing(
            path,
            config.speed,
            config.kp,
            config.kd,
            config.kd_speed,
            config.ridge_slowdown,
            config.ridge_speed_fraction,
            ki=config.ki,
            integral_limit=config.integral_limit,
            redesign_bound=config.redesign_bound,
            redesign_boundary_layer=config.redesign_boundary_layer,
            ki_speed=config.ki_speed,
            speed_integral_limit=config.speed_integral_limit,
            polytope=polytope,
            route_kp=config.route_kp,
            route_kd=config.route_kd,
            integration_period=control_period,
        )
    if isinstance(config, schema.Coverage):
        if path is None:
            raise ScenarioError("tangential: a coverage course is made by Resolve (its spacing)")
        return NestedPathFollowing(
            path,
            config.speed,
            config.kp,
            config.kd,
            config.kd_speed,
            polytope=polytope,
            integration_period=control_period,
        )
    if isinstance(config, schema.Tracking) and config.way_points is not None:
        reference = reference if reference is not None else MakeSurfaceReference(config, polytope)
        return SurfaceExosystemTracking(reference, config.poles)
    if isinstance(config, schema.Tracking):
        if fixed_facet is None:
            raise ScenarioError(
                "tangential: !Tracking without way_points runs on one facet: set "
                "selection.fixed_facet or selection.fixed_facet_normal"
            )
        Q = polytope.tangent_bases[fixed_facet]
        A2, D1, D2 = StraightLineExosystem()
        initial = np.concatenate([Q @ np.asarray(config.start), Q @ np.asarray(config.velocity)])
        return ExosystemTracking(A2, initial, D1, D2, config.poles)
    raise ScenarioError(f"tangential: unknown controller {type(config).__name__}")


def MakeSurfaceReference(config: schema.Tracking, polytope: Polytope) -> SurfaceReference:
    """The polyline reference of a ``!Tracking`` config with `way_points`."""
    try:
        return SurfaceReference(
            config.way_points,
            config.speed,
            polytope,
            tolerance=1e-6,
            rest_at_way_points=config.rest_at_way_points,
        )
    except SurfaceReferenceError as error:
        raise ScenarioError(f"tangential.way_points: {error}") from error


def MakeRedundantController(scenario: Scenario) -> RedundantJointPD:
    """The PD on the redundant joints of a resolved scenario (set-points default to their
    initial angles): the selected joints, or (``!NullSpace``) every joint's posture, whose
    acceleration the feedback linearization projects into the null space of J."""
    config = scenario.redundant
    if isinstance(config, schema.NullSpace):
        posture = config.posture if config.posture is not None else scenario.initial_positions
        return RedundantJointPD(posture, config.kp, config.kd)
    setpoints = config.setpoints
    if setpoints is None:
        setpoints = [scenario.initial_positions[j] for j in config.joints]
    return RedundantJointPD(setpoints, config.kp, config.kd)


def AddFacetSelector(
    builder: DiagramBuilder, scenario: Scenario, polytope: Polytope, end_effector_state: OutputPort
) -> FacetSelector:
    """Adds the scenario's switching `FacetSelector` as ``facet_selector``, reading
    `end_effector_state` (y, ydot in the task frame)."""
    selection = scenario.selection
    selector = builder.AddNamedSystem(
        "facet_selector",
        FacetSelector(
            polytope,
            period=SelectorPeriod(scenario),
            dwell_time=selection.dwell_time,
            epsilon=selection.epsilon,
            hysteresis=selection.hysteresis,
            hysteresis_speed=selection.hysteresis_speed,
            distance_method=selection.distance_method,
            ridge_score=selection.ridge_score,
        ),
    )
    builder.Connect(end_effector_state, selector.get_end_effector_state_input_port())
    return selector


def AddFacetSource(
    builder: DiagramBuilder,
    scenario: Scenario,
    polytope: Polytope,
    linearization: TransverseFeedbackLinearization,
) -> tuple[OutputPort, OutputPort | None]:
    """The facet signal into the feedback linearization, from ``facet_selector``: a constant
    for a fixed facet, else the switching `FacetSelector` reading the end-effector state.
    Returns (facet, the selector's switch count or None)."""
    fixed_facet = FixedFacetIndex(scenario, polytope)
    if fixed_facet is not None:
        source = builder.AddNamedSystem(
            "facet_selector", ConstantVectorSource(PackPolytopeFacet(polytope, fixed_facet))
        )
        facet, switch_count = source.get_output_port(), None
    else:
        end_effector_state = linearization.get_end_effector_state_output_port()
        selector = AddFacetSelector(builder, scenario, polytope, end_effector_state)
        facet, switch_count = (
            selector.get_facet_output_port(),
            selector.get_switch_count_output_port(),
        )
    builder.Connect(facet, linearization.get_facet_input_port())
    return facet, switch_count


def AddTransversalLaw(
    builder: DiagramBuilder, scenario: Scenario, facet: OutputPort
) -> LeafSystem:
    """Adds ``transversal_controller`` (reading the facet if it resets on a switch); its state
    and command are wired by `ConnectTransversal`."""
    transversal = builder.AddNamedSystem(
        "transversal_controller",
        MakeTransversalController(scenario.transversal, scenario.control_period),
    )
    if transversal.HasInputPort("facet"):
        builder.Connect(facet, transversal.GetInputPort("facet"))
    return transversal


def AddTangentialLaw(
    builder: DiagramBuilder,
    scenario: Scenario,
    polytope: Polytope,
    linearization: TransverseFeedbackLinearization,
    facet: OutputPort,
    path=None,
    reference=None,
) -> LeafSystem:
    """Adds ``tangential_controller`` between the linearization's tangential state and
    command (reading the facet if it needs it); its logged outputs: `TangentialSignals`."""
    tangential = builder.AddNamedSystem(
        "tangential_controller",
        MakeTangentialController(
            scenario.tangential,
            polytope,
            FixedFacetIndex(scenario, polytope),
            scenario.control_period,
            path=path,
            reference=reference,
        ),
    )
    builder.Connect(
        linearization.get_tangential_state_output_port(),
        tangential.GetInputPort("tangential_state"),
    )
    if tangential.HasInputPort("facet"):
        builder.Connect(facet, tangential.GetInputPort("facet"))
    builder.Connect(
        tangential.GetOutputPort("tangential_command"),
        linearization.get_tangential_command_input_port(),
    )
    return tangential


def TangentialSignals(tangential: LeafSystem) -> dict[str, OutputPort]:
    """The tangential law's logged signals (`SIGNALS` names) it has: path following's
    ``path_state``, tracking's ``tracking_reference`` and ``tracking_error``."""
    signals = {}
    for signal, port in (
        ("path_state", "path_state"),
        ("tracking_reference", "reference"),
        ("tracking_error", "tracking_error"),
    ):
        if tangential.HasOutputPort(port):
            signals[signal] = tangential.GetOutputPort(port)
    return signals


def ConnectTransversal(
    builder: DiagramBuilder,
    scenario: Scenario,
    linearization: TransverseFeedbackLinearization,
    transversal: LeafSystem,
    tangential: LeafSystem,
) -> OutputPort | None:
    """transversal_state -> transversal controller -> transversal_command; for surface tracking
    with `transversal_reference`, through the reference's normal part (the controller sees
    the error to the reference, and a rddot is added to its command). Returns that error's
    port, or None."""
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


def AddToolAxisLaw(
    builder: DiagramBuilder,
    scenario: Scenario,
    linearization: TransverseFeedbackLinearization,
    facet: OutputPort,
) -> dict[str, OutputPort]:
    """With a tool axis, the PD on its two angles (``orientation_controller``) and, for a
    per-facet target blended after a switch, ``tool_target_blend`` reading the facet.
    Returns the logged signals (``orientation_state``, ``tool_axis``, ``tool_target``), or
    none without a tool axis."""
    if not linearization.has_tool_axis():
        return {}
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
            "tool_target_blend",
            FacetNormalBlend(
                SelectorPeriod(scenario),
                config.blend_time,
                transport=config.angles_frame == "transported",
            ),
        )
        builder.Connect(facet, blend.get_facet_input_port())
        builder.Connect(
            blend.get_blend_output_port(), linearization.get_tool_target_signal_input_port()
        )
    return {
        name: linearization.GetOutputPort(name)
        for name in ("orientation_state", "tool_axis", "tool_target")
    }


def AddRedundantLaw(
    builder: DiagramBuilder, scenario: Scenario, linearization: TransverseFeedbackLinearization
) -> OutputPort:
    """Adds ``redundant_controller`` (`MakeRedundantController`) between the linearization's
    redundant state and command; returns its command."""
    redundant = builder.AddNamedSystem("redundant_controller", MakeRedundantController(scenario))
    builder.Connect(
        linearization.get_redundant_state_output_port(),
        redundant.get_redundant_state_input_port(),
    )
    command = redundant.get_redundant_command_output_port()
    builder.Connect(command, linearization.get_redundant_command_input_port())
    return command
