"""The scenario schema: a YAML file in `diagrams/` describes one experiment.

This package is the schema and nothing else: the config dataclasses (`parts` the polytope and
the task frame, `arms` the arm and what acts on it, `laws` the control laws, `scenario` the
whole experiment), `loading` (`LoadScenario` and where a named scenario is) and `validation`.
It builds no system; `polystab_drake.factory` is the one place that turns a `Scenario` into a
diagram (docs/design.md). Every public name is imported from here:
``from polystab_drake.scenarios import Scenario, LoadScenario``.

`LoadScenario` reads a file with Drake's `yaml_load_typed` (a misspelled key is an error
that names it) and then checks every value it can without simulating: signs, finiteness,
index ranges, list lengths, enum strings, the polytope constructible. Every problem is a
`ScenarioError` naming the key path (``transversal.kp``) and the file. Scenarios are plain
data: they pickle and compare equal, so a sweep can ship them to worker processes.

Variants (polytope kind, transversal law, tangential task) are YAML tags::

    polytope: !Box {lower: [-1, -0.1, -1], upper: [1, 0.5, 1]}
    transversal: !LQR {state_cost: 10, input_cost: 1}
    tangential: !DampedMotion {damping: 0.1}

A file may hold several scenarios, one per top-level key, sharing a base through YAML
anchors and merge keys (``<<: *base``); its ``templates:`` list names the keys that are
bases only, not runnable scenarios.
"""

from polystab_drake.scenarios.arms import (
    OUR_ARM_JOINTS,
    OUR_ARM_START,
    ArmConfig,
    ExternalForce,
    IsOurArm,
    JointFriction,
    LuGreJoint,
    Payload,
    Pose,
    Sdf,
    Uncertainty,
    Urdf,
)
from polystab_drake.scenarios.drivers import (
    LOCAL_LCM_URL,
    DriverConfig,
    IiwaLcm,
    LcmDriverConfig,
    PandaLcm,
    Simulated,
)
from polystab_drake.scenarios.laws import (
    LQR,
    PD,
    PID,
    Circle,
    Constraints,
    DampedMotion,
    DisturbanceObserver,
    FacetSelection,
    FixedDirection,
    LyapunovRedesign,
    NormalToFacet,
    NullSpace,
    PathFollowing,
    PointTarget,
    Polyline,
    RedundancyConfig,
    RedundantJoints,
    SelectedJoints,
    SurfacePathConfig,
    TangentialConfig,
    ToolOrientationConfig,
    Tracking,
    TransversalConfig,
)
from polystab_drake.scenarios.loading import (
    PACKAGE_PREFIX,
    SCENARIO_SUFFIXES,
    LoadScenario,
    LocateScenario,
    ResolveScenarioPath,
    ScenarioNamesInFile,
    ShippedScenarioDirectory,
    ShippedScenarioNames,
    TemplateNamesInFile,
)
from polystab_drake.scenarios.painting import (
    AllFacetsFacing,
    Beta,
    Coverage,
    FootprintConfig,
    Gaussian,
    Raster,
    Spiral,
    Spray,
)
from polystab_drake.scenarios.parts import (
    Auto,
    Box,
    Halfspaces,
    MeshFile,
    PolytopeConfig,
    Sphere,
    TaskFrame,
    TaskFrameConfig,
    Vertices,
)
from polystab_drake.scenarios.scenario import Scenario, ScenarioError, SimulatorSettings
from polystab_drake.scenarios.validation import (
    DISTANCE_METHODS,
    FRICTION_IMPLEMENTATIONS,
    LEVEL_SETS,
    RIDGE_SCORES,
    MeshPath,
    SelectorPeriod,
    ValidateForArm,
    ValidateScenario,
)

__all__ = [
    "DISTANCE_METHODS",
    "FRICTION_IMPLEMENTATIONS",
    "LEVEL_SETS",
    "LOCAL_LCM_URL",
    "LQR",
    "OUR_ARM_JOINTS",
    "OUR_ARM_START",
    "PACKAGE_PREFIX",
    "PD",
    "PID",
    "RIDGE_SCORES",
    "SCENARIO_SUFFIXES",
    "ArmConfig",
    "AllFacetsFacing",
    "Auto",
    "Beta",
    "Box",
    "Circle",
    "Coverage",
    "Constraints",
    "DampedMotion",
    "DriverConfig",
    "ExternalForce",
    "FacetSelection",
    "FixedDirection",
    "FootprintConfig",
    "Gaussian",
    "Halfspaces",
    "IiwaLcm",
    "IsOurArm",
    "JointFriction",
    "LcmDriverConfig",
    "LoadScenario",
    "LocateScenario",
    "LuGreJoint",
    "LyapunovRedesign",
    "MeshFile",
    "MeshPath",
    "NormalToFacet",
    "NullSpace",
    "PandaLcm",
    "PathFollowing",
    "PointTarget",
    "Polyline",
    "Raster",
    "PolytopeConfig",
    "Pose",
    "RedundancyConfig",
    "RedundantJoints",
    "ResolveScenarioPath",
    "Scenario",
    "ScenarioError",
    "ScenarioNamesInFile",
    "Sdf",
    "SelectedJoints",
    "SelectorPeriod",
    "ShippedScenarioDirectory",
    "ShippedScenarioNames",
    "Simulated",
    "SimulatorSettings",
    "Sphere",
    "Payload",
    "DisturbanceObserver",
    "Spiral",
    "Spray",
    "SurfacePathConfig",
    "TangentialConfig",
    "TaskFrame",
    "TaskFrameConfig",
    "TemplateNamesInFile",
    "ToolOrientationConfig",
    "Tracking",
    "TransversalConfig",
    "Uncertainty",
    "Urdf",
    "ValidateForArm",
    "ValidateScenario",
    "Vertices",
]
