"""The compute stage of the factory: a scenario as given -> a resolved `Scenario` of plain
numbers, what the build stage (`diagram.py`) builds from.

    given scenario --ValidateScenario--> controller plant (kinematics, no diagram)
        -> task frame placed (``!Auto``), start solved, redundancy and tool helper chosen
           (`start.ResolveStart`)
        -> reach and rank checked at the start and the target (`CheckScenarioFeasible`)
        -> initial velocities as numbers (`start.InitialVelocities`)
        = resolved scenario: an explicit `TaskFrame`, `initial_positions`,
          `initial_velocities`, `redundant`, the ``tilt_towards`` of ``!NormalToFacet``

Resolving is pure (no `DiagramBuilder`) and idempotent: a resolved scenario resolves to
itself, so ``polystab resolve`` prints a scenario that runs exactly as the given one.
"""

from __future__ import annotations

import collections
import dataclasses as dc

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from polystab_drake import scenarios as schema
from polystab_drake.arm_model import ArmModel
from polystab_drake.geometry import Polytope
from polystab_drake.painting import MakeCoverageCourse
from polystab_drake.paths import SurfacePath
from polystab_drake.placement import ArmReach, PlacementError, SolveInitialPositions
from polystab_drake.scenarios import PointTarget, Scenario, ScenarioError, ValidateScenario
from polystab_drake.systems.tracking import SurfaceReference

from .controllers import MakeSurfaceReference
from .parts import FixedFacetIndex, MakePolytope, MakeSurfacePath, TaskFrameTransform
from .plant import CheckFullyActuated, MakeControllerModel
from .start import CheckDecouplingRank, InitialVelocities, MakeArmTask, ResolveStart


@dc.dataclass
class Resolution:
    """What the compute stage found, and the objects it made on the way, so the build stage
    makes none of them twice.

    Attributes:
        scenario: the scenario as given.
        resolved_scenario: the scenario that runs (`ResolveScenario`).
        polytope: the part, task frame.
        path: the surface path of path following (None otherwise).
        reference: the surface reference of cross-facet tracking (None otherwise).
        placement_margin: with ``task_frame: !Auto``, the margin found (m/rad), else None.
        model: the controller's nominal model of the arm (plant, arm model), finalized, in no
            diagram, its default positions the start.
    """

    scenario: Scenario
    resolved_scenario: Scenario
    polytope: Polytope
    path: SurfacePath | None = None
    reference: SurfaceReference | None = None
    placement_margin: float | None = None
    model: tuple[MultibodyPlant, ArmModel] | None = None


def Resolve(scenario: Scenario, polytope: Polytope | None = None) -> Resolution:
    """The compute stage: validates `scenario` and resolves it (`ResolveScenario`).

    Args:
        scenario: the experiment as given; validated here (`ValidateScenario`), so a
            scenario built or changed in code is checked as a loaded one is.
        polytope: the scenario's polytope if the caller built it already.

    Raises:
        ScenarioError: a bad value, or an infeasible experiment (out of reach, singular).
    """
    ValidateScenario(scenario, where=f"scenario {scenario.name!r}")
    plant, arm = MakeControllerModel(scenario)
    CheckFullyActuated(scenario, plant)
    polytope = polytope if polytope is not None else MakePolytope(scenario)
    path = reference = None
    config = scenario.tangential
    given = scenario
    if isinstance(config, schema.PathFollowing):
        path = MakeSurfacePath(config.path, polytope)
    if isinstance(config, schema.Coverage):
        course = MakeCoverageCourse(scenario, polytope)
        path = course.path
        # The spacing that runs (from the footprint if null; shrunk to an even count).
        scenario = dc.replace(scenario, tangential=dc.replace(config, spacing=course.spacing))
    if isinstance(config, schema.Tracking) and config.way_points is not None:
        reference = MakeSurfaceReference(config, polytope)
    FixedFacetIndex(scenario, polytope)  # a facet that does not exist, named before IK
    resolved, margin = ResolveStart(scenario, plant, arm, polytope, path)
    X_WT = TaskFrameTransform(resolved)
    CheckScenarioFeasible(resolved, plant, arm, polytope, X_WT)
    velocities = InitialVelocities(resolved, plant, arm, X_WT, polytope)
    resolved = dc.replace(
        resolved,
        initial_velocities=[float(v) for v in velocities],
        initial_end_effector_velocity=None,
    )
    return Resolution(given, resolved, polytope, path, reference, margin, (plant, arm))


RESOLUTION_NEUTRAL_FIELDS = (
    "description",
    "duration",
    "log_period",
    "transversal",
    "external_force",
    "divergence_distance",
    "simulator",
    "friction",
    "uncertainty",
    "disturbance_observer",
)
"""Scenario fields the compute stage never reads (the transversal law, the simulated arm's
errors and friction, the simulator, the run's length): scenarios that differ only in them
resolve alike, so a sweep over gains and model errors resolves once (`ResolveShared`)."""

SHARED_RESOLUTIONS = 4
"""How many resolutions `ResolveShared` keeps (the least recently used goes first)."""

_shared: collections.OrderedDict[str, Resolution] = collections.OrderedDict()


def ResolveShared(scenario: Scenario, polytope: Polytope | None = None) -> Resolution:
    """`Resolve`, computed once in this process for all scenarios that differ only in
    `RESOLUTION_NEUTRAL_FIELDS`: the scenario with those fields at their defaults is resolved
    (or found resolved before), then its own values are put back. The result equals
    `Resolve(scenario)` (tests/test_resolve.py, on every shipped scenario); the controller's
    model, the polytope and the path are shared by the diagrams built from it (they are
    read, never changed, by the build). A sweep's runs use it (`RunSweepRow`): an ``!Auto``
    arm is placed once per worker, not once per run.

    Raises:
        ScenarioError: as `Resolve`.
    """
    ValidateScenario(scenario, where=f"scenario {scenario.name!r}")
    defaults = Scenario()
    core = dc.replace(
        scenario, **{name: getattr(defaults, name) for name in RESOLUTION_NEUTRAL_FIELDS}
    )
    key = repr(core)  # every field, floats exactly (a YAML dump: 20 ms a run)
    shared = _shared.get(key)
    if shared is None:
        try:
            shared = Resolve(core, polytope)
        except ScenarioError:  # the defaults do not fit the rest: as given (its own error)
            return Resolve(scenario, polytope)
        _shared[key] = shared
        while len(_shared) > SHARED_RESOLUTIONS:
            _shared.popitem(last=False)
    _shared.move_to_end(key)
    own = {name: getattr(scenario, name) for name in RESOLUTION_NEUTRAL_FIELDS}
    return dc.replace(
        shared, scenario=scenario, resolved_scenario=dc.replace(shared.resolved_scenario, **own)
    )


def ResolveScenario(scenario: Scenario, polytope: Polytope | None = None) -> Scenario:
    """The scenario that runs: `scenario` with every computed choice made, as plain numbers.

    The task frame is an explicit ``TaskFrame`` (``!Auto`` placed), `initial_positions` are
    solved (`initial_end_effector_position` None), `initial_velocities` are numbers
    (`initial_end_effector_velocity` None), `redundant` is chosen (its set-points or posture
    None still hold the initial positions), and a ``!NormalToFacet`` tool target has its
    helper ``tilt_towards``. The
    result pickles, prints as YAML (``polystab resolve``) and resolves to itself; building
    it builds the same diagram as building `scenario`.

    Raises:
        ScenarioError: a bad value, or an infeasible experiment (out of reach, singular).
    """
    return Resolve(scenario, polytope).resolved_scenario


def CheckScenarioFeasible(
    scenario: Scenario,
    plant: MultibodyPlant,
    arm: ArmModel,
    polytope: Polytope,
    X_WT: RigidTransform,
) -> None:
    """Named errors before simulating (on the resolved scenario): polytope out of reach,
    singular initial pose or target.

    Raises:
        ScenarioError: with the distance or singular value that fails.
    """
    context = plant.CreateDefaultContext()
    q0 = np.asarray(scenario.initial_positions, dtype=float)
    task = MakeArmTask(plant, arm, scenario.redundant, q0)
    shoulder_W, reach = ArmReach(task, context)
    shoulder_T = X_WT.inverse().multiply(shoulder_W)
    gap = 0.0 if polytope.contains(shoulder_T) else float(polytope.distance_to_surface(shoulder_T))
    if gap > reach:
        raise ScenarioError(
            f"scenario {scenario.name!r}: the polytope lies outside the arm's reach: its "
            f"nearest point is {gap:.3f} m from the shoulder, the arm reaches {reach:.3f} m"
        )
    CheckDecouplingRank(scenario, plant, arm, context, X_WT, "the initial pose")
    if isinstance(scenario.tangential, PointTarget):
        target_W = X_WT.multiply(np.asarray(scenario.tangential.target, dtype=float))
        if np.linalg.norm(target_W - shoulder_W) > reach:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target {scenario.tangential.target} "
                f"is {np.linalg.norm(target_W - shoulder_W):.3f} m from the shoulder; the arm "
                f"reaches {reach:.3f} m"
            )
        try:
            q_target = SolveInitialPositions(task, context, target_W, q0)
        except PlacementError as error:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target: {error}"
            ) from error
        plant.SetPositions(context, q_target)
        CheckDecouplingRank(
            scenario, plant, arm, context, X_WT, f"the target {scenario.tangential.target}"
        )
