"""polystab_drake: hold a robot arm's end-effector on a convex polytope and move along it.

Switched transverse feedback linearization (Li, *Stabilization of Polytopes for Fully
Actuated Euler-Lagrange Systems*) on Drake. The public API:

- geometry: `Polytope`, `MeshPart` (a non-convex or open CAD part), `PolytopeError`;
- scenarios: `LoadScenario`, `Scenario`, `ScenarioError`;
- diagrams (the factory): `ResolveScenario` (the scenario that runs, as plain numbers),
  `MakePolytopeStabilizationDiagram`, `BuildPolytopeStabilization`, `SetInitialState`;
- runs: `simulate`, `SimulationLog`, `SimulationError`;
- model mismatch and sweeps: `Uncertainty`, `LoadSweep`, `Sweep`, `RunSweep`, `PlotSweep`.

Names are imported lazily, so ``import polystab_drake`` does not load Drake.
"""

from importlib.metadata import PackageNotFoundError, version

from polystab_drake.geometry import MeshPart, Polytope, PolytopeError

try:
    __version__ = version("polystab_drake")
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "0+unknown"

_LAZY = {
    "LoadScenario": "polystab_drake.scenarios",
    "Scenario": "polystab_drake.scenarios",
    "ScenarioError": "polystab_drake.scenarios",
    "MakePolytopeStabilizationDiagram": "polystab_drake.factory",
    "BuildPolytopeStabilization": "polystab_drake.factory",
    "SetInitialState": "polystab_drake.factory",
    "StabilizationDiagram": "polystab_drake.factory",
    "ResolveScenario": "polystab_drake.factory",
    "simulate": "polystab_drake.simulation",
    "SimulationLog": "polystab_drake.simulation",
    "SimulationError": "polystab_drake.simulation",
    "Uncertainty": "polystab_drake.scenarios",
    "LoadSweep": "polystab_drake.sweeps",
    "RunSweep": "polystab_drake.sweeps",
    "PlotSweep": "polystab_drake.sweeps",
    "Sweep": "polystab_drake.sweeps",
}

__all__ = ["MeshPart", "Polytope", "PolytopeError", "__version__", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'polystab_drake' has no attribute {name!r}")
