"""The one factory: the only code that reads a `Scenario` and turns it into systems.

`polystab_drake.systems` and `polystab_drake.geometry` take numbers, arrays, plants and
polytopes; the dispatch from config type to system lives here (docs/design.md).
"""

from polystab_drake.factory.controllers import (
    AddFacetSelector,
    MakeRedundantController,
    MakeSurfaceReference,
    MakeTangentialController,
    MakeTransversalController,
)
from polystab_drake.factory.diagram import (
    SIGNALS,
    BuildPolytopeStabilization,
    MakePolytopeStabilizationDiagram,
    SetInitialState,
    StabilizationDiagram,
)
from polystab_drake.factory.parts import (
    FixedFacetIndex,
    LuGreJointParameters,
    MakePolytope,
    MakeSimulatorConfig,
    MakeSurfacePath,
    PerturbedFriction,
    TaskFrameTransform,
)
from polystab_drake.factory.plant import (
    AddArmPlant,
    AddExternalForce,
    AddJointFriction,
    AddTorqueLimits,
    CheckDecouplingRank,
    CheckScenarioFeasible,
    HasInertiaError,
    InertiaPerturbation,
    InitialVelocities,
    MakeControllerModel,
    MakeControllerPlant,
    MovingLinkNames,
    PlantEffortLimits,
    ResolveRedundancy,
    ResolveStart,
)

__all__ = [
    "SIGNALS",
    "AddArmPlant",
    "AddExternalForce",
    "AddFacetSelector",
    "AddJointFriction",
    "AddTorqueLimits",
    "BuildPolytopeStabilization",
    "CheckDecouplingRank",
    "CheckScenarioFeasible",
    "FixedFacetIndex",
    "HasInertiaError",
    "InitialVelocities",
    "LuGreJointParameters",
    "MakePolytope",
    "MakePolytopeStabilizationDiagram",
    "MakeControllerPlant",
    "MakeRedundantController",
    "MakeSimulatorConfig",
    "MakeSurfacePath",
    "MakeSurfaceReference",
    "MakeTangentialController",
    "MakeTransversalController",
    "InertiaPerturbation",
    "MakeControllerModel",
    "MovingLinkNames",
    "ResolveRedundancy",
    "ResolveStart",
    "PerturbedFriction",
    "PlantEffortLimits",
    "SetInitialState",
    "StabilizationDiagram",
    "TaskFrameTransform",
]
