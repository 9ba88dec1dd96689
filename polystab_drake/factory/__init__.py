"""The one factory: the only code that reads a `Scenario` and turns it into systems.

Two stages (docs/design.md, "The factory in two stages"): resolve (`resolve.py`, `start.py`:
the task frame placed, the start solved, the redundancy and the tool target's helper chosen
-> a resolved `Scenario` of plain numbers), then build (`diagram.py`, with one ``Add...`` per
concern in `plant.py`, `feedback.py` and `controllers.py`). `polystab_drake.systems` and
`polystab_drake.geometry` take numbers, arrays, plants and polytopes; the dispatch from
config type to system lives here.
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
    HasInertiaError,
    InertiaPerturbation,
    MakeControllerModel,
    MakeControllerPlant,
    MovingLinkNames,
    PlantEffortLimits,
)
from polystab_drake.factory.resolve import (
    RESOLUTION_NEUTRAL_FIELDS,
    CheckScenarioFeasible,
    Resolution,
    Resolve,
    ResolveScenario,
    ResolveShared,
)
from polystab_drake.factory.start import (
    CheckDecouplingRank,
    InitialVelocities,
    ResolveRedundancy,
    ResolveStart,
)

__all__ = [
    "RESOLUTION_NEUTRAL_FIELDS",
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
    "Resolution",
    "Resolve",
    "ResolveRedundancy",
    "ResolveScenario",
    "ResolveShared",
    "ResolveStart",
    "PerturbedFriction",
    "PlantEffortLimits",
    "SetInitialState",
    "StabilizationDiagram",
    "TaskFrameTransform",
]
