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
    TaskFrameTransform,
)
from polystab_drake.factory.plant import (
    AddArmPlant,
    AddExternalForce,
    AddJointFriction,
    AddTorqueLimits,
    CheckDecouplingRank,
    CheckScenarioFeasible,
    InitialVelocities,
    PlantEffortLimits,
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
    "InitialVelocities",
    "LuGreJointParameters",
    "MakePolytope",
    "MakePolytopeStabilizationDiagram",
    "MakeRedundantController",
    "MakeSimulatorConfig",
    "MakeSurfacePath",
    "MakeSurfaceReference",
    "MakeTangentialController",
    "MakeTransversalController",
    "PlantEffortLimits",
    "SetInitialState",
    "StabilizationDiagram",
    "TaskFrameTransform",
]
