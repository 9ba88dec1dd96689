"""Scenario configs -> controller systems: config type -> system, in one place.

Every function here takes a config dataclass of `polystab_drake.scenarios` and returns a
`LeafSystem` of `polystab_drake.systems` (or adds one to a builder). The systems take
numbers, arrays and polytopes only, so a user can build any of them without a scenario.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder, LeafSystem, OutputPort

from polystab_drake import scenarios as schema
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import Scenario, ScenarioError, SelectorPeriod
from polystab_drake.systems.controllers import (
    RedundantJointPD,
    TangentialDamping,
    TangentialPointController,
    TransversalStateFeedback,
)
from polystab_drake.systems.path_following import NestedPathFollowing
from polystab_drake.systems.robust import TransversalLyapunovRedesign, TransversalPID
from polystab_drake.systems.selector import FacetSelector
from polystab_drake.systems.tracking import (
    ExosystemTracking,
    StraightLineExosystem,
    SurfaceExosystemTracking,
    SurfaceReference,
    SurfaceReferenceError,
)

from .parts import MakeSurfacePath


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
