"""A plant's context kept in a system's cache, the two ways our systems keep one, and the
plant's actuation matrix as a dense array.

- `DeclarePlantContextCache`: the plant's context at the positions of an ``arm_state`` input
  (q, v), recomputed when the input changes (kinematics of the state on the input:
  `EndEffectorPosition`, `SimulatedDriver`).
- `DeclareScratchPlantContext`: a scratch context of the plant per system context, which the
  system sets itself before each use (model terms at states it computes:
  `JointDisturbanceObserver`, `OnePeriodStatePredictor`). The cache holds a list, so that
  ``Eval(context)[0]`` is the same context object at every call, free to be written.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import CacheEntry, InputPort, LeafSystem, ValueProducer


def DeclarePlantContextCache(system: LeafSystem, plant, arm_state_port: InputPort) -> CacheEntry:
    """A cache entry of `system`: a context of `plant` at the positions q of
    `arm_state_port` (q, v), its prerequisite."""
    num_positions = plant.num_positions()
    plant_context = plant.CreateDefaultContext()

    def CalcPlantContext(context, abstract_value):
        positions = arm_state_port.Eval(context)[:num_positions]
        plant.SetPositions(abstract_value.get_mutable_value(), positions)

    return system.DeclareCacheEntry(
        description="plant context at the input's positions",
        value_producer=ValueProducer(
            allocate=lambda: AbstractValue.Make(plant_context.Clone()),
            calc=CalcPlantContext,
        ),
        prerequisites_of_calc={arm_state_port.ticket()},
    )


def DeclareScratchPlantContext(system: LeafSystem, plant, description: str) -> CacheEntry:
    """A cache entry of `system` holding ``[a context of plant]``, never recomputed (no
    prerequisites): ``Eval(context)[0]`` is that system context's own scratch context."""
    plant_context = plant.CreateDefaultContext()
    return system.DeclareCacheEntry(
        description=description,
        value_producer=ValueProducer(
            allocate=lambda: AbstractValue.Make([plant_context.Clone()]),
            calc=lambda context, value: None,
        ),
        prerequisites_of_calc={system.nothing_ticket()},
    )


def DenseActuationMatrix(plant) -> np.ndarray:
    """B, the plant's actuation matrix (tau = B u), as a dense array (pydrake returns it
    scipy-sparse)."""
    actuation = plant.MakeActuationMatrix()
    return np.asarray(actuation.todense() if hasattr(actuation, "todense") else actuation)
