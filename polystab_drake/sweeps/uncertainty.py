"""The Monte Carlo model mismatch of a sweep: its `uncertainty` ranges, checked, and one
draw per sample (docs/sweeps.md).

A draw depends on (`seed`, sample) and the arm's number of links only, so every grid point
(and every controller variant) on the same arm meets the same perturbed arms: the
comparison is paired, and a row does not depend on where or when it ran.
"""

from __future__ import annotations

import numpy as np

from polystab_drake import scenarios as schema
from polystab_drake.scenarios import Scenario, ScenarioError

from .fields import CheckNumber

UNCERTAINTY_KEYS = (
    "mass",
    "com",
    "friction",
    "position_noise",
    "velocity_noise",
    "delay",
    "payload_mass",
    "payload_center_of_mass",
)
"""The keys of a sweep's `uncertainty` ranges (the fields of `scenarios.Uncertainty`)."""


def CheckRanges(where: str, ranges: dict, scenario: Scenario) -> dict:
    """A sweep's `uncertainty` as key -> (low, high): a number r is [-r, r] (``delay`` and
    ``payload_mass``: [0, r]; ``payload_center_of_mass``: a radius, (0, r), the centre of
    mass drawn within the ball of radius r); ``position_noise`` and ``velocity_noise`` are a
    fixed standard deviation (low = high).

    Raises:
        ScenarioError: naming ``uncertainty.<key>``.
    """
    if not isinstance(ranges, dict):
        raise ScenarioError(f"{where}: uncertainty: must map keys to ranges")
    result = {}
    for key, value in ranges.items():
        if key not in UNCERTAINTY_KEYS:
            raise ScenarioError(
                f"{where}: uncertainty.{key}: unknown (use {', '.join(UNCERTAINTY_KEYS)})"
            )
        name = f"uncertainty.{key}"
        if key == "payload_center_of_mass":
            radius = CheckNumber(where, name, value)
            if radius < 0:
                raise ScenarioError(f"{where}: {name}: a radius must be >= 0, got {radius}")
            result[key] = (0.0, radius)
            continue
        if key in ("position_noise", "velocity_noise"):
            std = CheckNumber(where, name, value)
            if std < 0:
                raise ScenarioError(f"{where}: {name}: must be >= 0, got {std}")
            result[key] = (std, std)
            continue
        if isinstance(value, list):
            if len(value) != 2:
                raise ScenarioError(f"{where}: {name}: a range is [low, high], got {value}")
            low, high = (CheckNumber(where, name, v) for v in value)
        else:
            half = CheckNumber(where, name, value)
            if half < 0:
                raise ScenarioError(f"{where}: {name}: must be >= 0, got {half}")
            low, high = (0.0, half) if key in ("delay", "payload_mass") else (-half, half)
        if not low <= high:
            raise ScenarioError(f"{where}: {name}: needs low <= high, got [{low}, {high}]")
        if key in ("mass", "friction") and not low > -1:
            raise ScenarioError(f"{where}: {name}: relative errors must be > -1, got {low}")
        if key in ("delay", "payload_mass") and low < 0:
            raise ScenarioError(f"{where}: {name}: must be >= 0, got {low}")
        if key == "friction" and scenario.friction is None and (low, high) != (0.0, 0.0):
            raise ScenarioError(f"{where}: {name}: the scenario has no friction")
        result[key] = (low, high)
    return result


def ArmLinkCount(scenario: Scenario) -> int:
    """How many links of the scenario's arm a joint moves (one per joint): the length of a
    draw's per-link lists. Asks the arm model (the arm's file parsed into a plant of its
    own, no diagram); a scenario that starts from `initial_end_effector_position` has no
    joint positions to count.

    Raises:
        ScenarioError: the arm cannot be loaded (naming the key).
    """
    from polystab_drake.factory import MakeControllerModel, MovingLinkNames

    plant, arm = MakeControllerModel(scenario)
    return len(MovingLinkNames(plant, arm))


def ArmKey(scenario: Scenario) -> str:
    """What `ArmLinkCount` depends on: the arm's config and the folder its file is found
    from (a key to count each arm of a sweep once)."""
    return repr((scenario.arm, str(scenario.source_directory)))


def DrawUncertainty(sweep, sample: int, num_links: int):
    """(Uncertainty, drawn columns) of one Monte Carlo sample: uniform draws from the sweep's
    ranges (`CheckRanges`), from a generator seeded by (seed, sample) only; with no ranges,
    the scenario's own uncertainty and no columns. `num_links`: `ArmLinkCount`."""
    ranges = sweep.uncertainty
    if not ranges:
        return sweep.scenario.uncertainty, {}
    rng = np.random.default_rng([sweep.seed, sample])
    # Always draw every key in the same order, so adding a range keeps the others' draws.
    mass = rng.uniform(*ranges.get("mass", (0.0, 0.0)), size=num_links)
    com = rng.uniform(*ranges.get("com", (0.0, 0.0)), size=(num_links, 3))
    friction = rng.uniform(*ranges.get("friction", (0.0, 0.0)), size=num_links)
    delay = float(rng.uniform(*ranges.get("delay", (0.0, 0.0))))
    noise_seed = int(rng.integers(2**31))
    # Drawn after the others, so a sweep without a tool keeps its draws.
    payload_mass = float(rng.uniform(*ranges.get("payload_mass", (0.0, 0.0))))
    radius = ranges.get("payload_center_of_mass", (0.0, 0.0))[1]
    direction = rng.standard_normal(3)
    direction /= np.linalg.norm(direction)
    payload_com = radius * rng.uniform() ** (1.0 / 3.0) * direction  # uniform in the ball
    uncertainty = schema.Uncertainty(
        mass=mass.tolist(),
        com=com.tolist(),
        friction=friction.tolist(),
        position_noise=ranges.get("position_noise", (0.0, 0.0))[0],
        velocity_noise=ranges.get("velocity_noise", (0.0, 0.0))[0],
        noise_seed=noise_seed,
        delay=delay,
        payload_mass=payload_mass,
        payload_center_of_mass=payload_com.tolist(),
    )
    drawn = {}
    if "mass" in ranges:
        drawn.update({f"mass[{k}]": float(m) for k, m in enumerate(mass)})
    if "com" in ranges:
        for k, offset in enumerate(com):
            for axis, c in zip("xyz", offset, strict=True):
                drawn[f"com[{k}].{axis}"] = float(c)
    if "friction" in ranges:
        drawn.update({f"friction[{k}]": float(f) for k, f in enumerate(friction)})
    if "delay" in ranges:
        drawn["delay"] = delay
    if "payload_mass" in ranges:
        drawn["payload_mass"] = payload_mass
    if "payload_center_of_mass" in ranges:
        for axis, c in zip("xyz", payload_com, strict=True):
            drawn[f"payload_center_of_mass.{axis}"] = float(c)
    if uncertainty.position_noise > 0 or uncertainty.velocity_noise > 0:
        drawn["noise_seed"] = noise_seed
    return uncertainty, drawn
