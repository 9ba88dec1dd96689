"""Validation of the scenario fields beyond the thesis's experiments: the model mismatch
(`uncertainty`), the painting course and the spray, the tool as a payload, the disturbance
observer, the limits (`constraints`) and the arm's LCM driver (called by `validation`;
every error names its key)."""

import math

import numpy as np

from polystab_drake.scenarios.arms import (
    IsOurArm,
    Payload,
    Uncertainty,
)
from polystab_drake.scenarios.checker import Checker
from polystab_drake.scenarios.drivers import LcmDriverConfig, Simulated
from polystab_drake.scenarios.laws import (
    Constraints,
    DisturbanceObserver,
    SelectedJoints,
)
from polystab_drake.scenarios.painting import (
    AllFacetsFacing,
    Beta,
    Coverage,
    Gaussian,
    Raster,
    Spiral,
    Spray,
)
from polystab_drake.scenarios.scenario import Scenario


def ValidateCoverage(check: Checker, config: Coverage) -> None:
    facets = config.facets
    if isinstance(facets, AllFacetsFacing):
        direction = check.Vector("tangential.facets.direction", facets.direction, 3)
        if not np.linalg.norm(direction) > 0:
            check.Fail("tangential.facets.direction", "must be a non-zero direction")
        within = check.Nonnegative("tangential.facets.within_degrees", facets.within_degrees)
        if not within < 180:
            check.Fail("tangential.facets.within_degrees", f"must be < 180, got {within:g}")
    else:
        if not isinstance(facets, list) or not facets:
            check.Fail("tangential.facets", f"must be a non-empty list of facets, got {facets!r}")
        for k, facet in enumerate(facets):
            if isinstance(facet, bool) or not isinstance(facet, int) or facet < 0:
                check.Fail(f"tangential.facets[{k}]", f"must be a facet index, got {facet!r}")
    if config.spacing is not None:
        check.Positive("tangential.spacing", config.spacing)
    check.Positive("tangential.speed", config.speed)
    check.Gains("tangential", config, ("kp", "kd", "kd_speed"))
    check.Positive("tangential.clearance", config.clearance)
    if isinstance(config.pattern, Raster | Spiral):
        direction = check.Vector("tangential.pattern.direction", config.pattern.direction, 3)
        if not np.linalg.norm(direction) > 0:
            check.Fail("tangential.pattern.direction", "must be a non-zero direction")
    else:
        check.Fail("tangential.pattern", f"unknown pattern {type(config.pattern).__name__}")


def ValidateCoverageNeeds(check: Checker, scenario: Scenario) -> None:
    config = scenario.tangential
    if not isinstance(config, Coverage):
        return
    if config.spacing is None and scenario.spray is None:
        check.Fail("tangential.spacing", "null (from the footprint) needs a spray")
    epsilon = scenario.selection.epsilon
    if not config.clearance > epsilon:
        check.Fail(
            "tangential.clearance",
            f"must be > selection.epsilon {epsilon:g} (nearer a ridge the selector may take "
            f"the side facet), got {config.clearance:g}",
        )


def ValidateSpray(check: Checker, scenario: Scenario) -> None:
    standoff = check.Nonnegative("standoff", scenario.standoff)
    spray = scenario.spray
    if spray is None:
        return
    if not isinstance(spray, Spray):
        check.Fail("spray", f"unknown kind {type(spray).__name__}")
    footprint = spray.footprint
    if isinstance(footprint, Gaussian):
        check.Positive("spray.footprint.sigma", footprint.sigma)
    elif isinstance(footprint, Beta):
        check.Positive("spray.footprint.radius", footprint.radius)
        check.Number("spray.footprint.beta", footprint.beta, low=1.0)
    else:
        check.Fail("spray.footprint", f"unknown kind {type(footprint).__name__}")
    check.Positive("spray.flow", spray.flow)
    distance = check.Positive("spray.distance", spray.distance)
    if standoff > distance:
        check.Fail("spray.distance", f"must be >= the standoff {standoff:g}, got {distance:g}")
    start = check.Nonnegative("spray.start_time", spray.start_time)
    end = check.Number("spray.end_time", spray.end_time, allow_inf=True)
    if not end > start:
        check.Fail("spray.end_time", f"must be > start_time {start:g}, got {end:g}")
    if spray.cell_size is not None:
        check.Positive("spray.cell_size", spray.cell_size)
    angle = check.Positive(
        "spray.close_beyond_degrees", spray.close_beyond_degrees, allow_inf=True
    )
    if angle != math.inf and not angle < 90:
        check.Fail("spray.close_beyond_degrees", f"must be < 90 (or .inf), got {angle:g}")
    check.Number("spray.close_beyond_edge", spray.close_beyond_edge, low=0.0, allow_inf=True)


def ValidatePayload(check: Checker, key: str, payload) -> None:
    """A physical rigid body: mass >= 0, the rotational inertia about the centre of mass all
    zero (a point mass) or positive definite with the triangle inequality."""
    if payload is None:
        return
    check.Instance(key, payload, Payload, "a Payload")
    check.Nonnegative(f"{key}.mass", payload.mass)
    check.Vector(f"{key}.center_of_mass", payload.center_of_mass, 3)
    inertia = check.Vector(f"{key}.inertia", payload.inertia, 6)
    if not np.any(inertia):
        return
    moments = inertia[:3]
    matrix = np.diag(moments)
    matrix[0, 1] = matrix[1, 0] = inertia[3]
    matrix[0, 2] = matrix[2, 0] = inertia[4]
    matrix[1, 2] = matrix[2, 1] = inertia[5]
    eigenvalues = np.linalg.eigvalsh(matrix)
    if not eigenvalues[0] > 0:
        check.Fail(
            f"{key}.inertia",
            f"not positive definite (principal moments {np.round(eigenvalues, 9).tolist()} "
            "kg m^2): [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass",
        )
    total = eigenvalues.sum()
    if np.any(2 * eigenvalues > total * (1 + 1e-12)):
        check.Fail(
            f"{key}.inertia",
            f"violates the triangle inequality (principal moments "
            f"{np.round(eigenvalues, 9).tolist()} kg m^2: each at most the sum of the others)",
        )


def ObserverBandwidthLimit(control_period: float) -> float:
    """The largest observer bandwidth a zero-order hold of `control_period` supports (rad/s):
    the Nyquist rate pi / T (docs/observer.md); inf in continuous time."""
    return np.pi / control_period if control_period > 0 else np.inf


def ValidateDisturbanceObserver(check: Checker, scenario: Scenario) -> None:
    observer = scenario.disturbance_observer
    if observer is None:
        return
    check.Instance("disturbance_observer", observer, DisturbanceObserver, "a DisturbanceObserver")
    bandwidth = check.Positive("disturbance_observer.bandwidth", observer.bandwidth)
    limit = ObserverBandwidthLimit(scenario.control_period)
    if not bandwidth < limit:
        check.Fail(
            "disturbance_observer.bandwidth",
            f"{bandwidth:g} rad/s is at or above what the {scenario.control_period:g} s hold "
            f"supports: the Nyquist rate pi / control_period = {limit:.4g} rad/s "
            "(docs/observer.md)",
        )


def ValidateDriver(check: Checker, scenario: Scenario) -> None:
    """``driver``: its kind and numbers; an LCM driver runs a real arm, so what describes a
    simulated one (friction, model mismatch, a push) and a continuous controller are
    refused."""
    driver = scenario.driver
    if isinstance(driver, Simulated):
        return
    if not isinstance(driver, LcmDriverConfig):
        check.Fail("driver", f"unknown kind {type(driver).__name__}")
    for key in ("status_channel", "command_channel", "lcm_url"):
        if not isinstance(getattr(driver, key), str) or not getattr(driver, key):
            check.Fail(
                f"driver.{key}", f"must be a non-empty string, got {getattr(driver, key)!r}"
            )
    if not driver.lcm_url.startswith(("udpm://", "memq://")):
        check.Fail("driver.lcm_url", f"must be a udpm:// or memq:// URL, got {driver.lcm_url!r}")
    for key in ("status_period", "watchdog_periods", "startup_timeout", "start_tolerance"):
        check.Positive(f"driver.{key}", getattr(driver, key))
    check.Positive("driver.torque_rate_limit", driver.torque_rate_limit, allow_inf=True)
    check.Gains("driver", driver, ("hold_kp", "hold_kd"))
    if not isinstance(driver.gravity_compensation, bool):
        check.Fail("driver.gravity_compensation", "must be true or false")
    kind = type(driver).__name__
    if not scenario.control_period > 0:
        check.Fail("control_period", f"driver !{kind} needs a sampled controller (> 0)")
    if not scenario.control_period >= driver.status_period:
        check.Fail("control_period", f"must be at least driver.status_period with !{kind}")
    for key in ("friction", "uncertainty", "external_force"):
        if getattr(scenario, key) is not None:
            check.Fail(key, f"describes a simulated arm: remove it to run with driver !{kind}")


def ValidateUncertainty(check: Checker, scenario: Scenario) -> None:
    uncertainty = scenario.uncertainty
    if uncertainty is None:
        return
    check.Instance("uncertainty", uncertainty, Uncertainty, "an Uncertainty")
    for key in ("mass", "friction"):
        values = getattr(uncertainty, key)
        array = check.Vector(f"uncertainty.{key}", values)
        if not np.all(array > -1):
            check.Fail(f"uncertainty.{key}", f"relative errors must be > -1, got {list(values)}")
        if key == "friction" and scenario.friction is None and np.any(array != 0):
            check.Fail("uncertainty.friction", "needs the scenario's friction (it has none)")
    check.Points("uncertainty.com", uncertainty.com, minimum=1)
    check.Nonnegative("uncertainty.position_noise", uncertainty.position_noise)
    check.Nonnegative("uncertainty.velocity_noise", uncertainty.velocity_noise)
    seed = uncertainty.noise_seed
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        check.Fail("uncertainty.noise_seed", f"must be an integer >= 0, got {seed!r}")
    check.Nonnegative("uncertainty.delay", uncertainty.delay)
    check.Nonnegative("uncertainty.payload_mass", uncertainty.payload_mass)
    check.Vector("uncertainty.payload_center_of_mass", uncertainty.payload_center_of_mass, 3)


def ValidateUncertaintyForArm(check: Checker, uncertainty, num_joints: int) -> None:
    if uncertainty is None:
        return
    for key in ("mass", "com", "friction"):
        count = len(getattr(uncertainty, key))
        if count not in (1, num_joints):
            check.Fail(
                f"uncertainty.{key}",
                f"has {count} entries: give one per link ({num_joints}) or a single entry "
                "for every link",
            )


def ValidateConstraints(check: Checker, scenario: Scenario) -> None:
    config = scenario.constraints
    if config is None:
        return
    check.Instance("constraints", config, Constraints, "a mapping of limits")
    for key in ("joint_limits", "velocity_limits", "torque_limits"):
        check.Bool(f"constraints.{key}", getattr(config, key))
    check.Nonnegative("constraints.margin", config.margin)
    if config.braking_acceleration is not None:
        check.Positive("constraints.braking_acceleration", config.braking_acceleration)
        if not config.joint_limits:
            check.Fail("constraints.braking_acceleration", "needs joint_limits: true")
    if not scenario.control_period > 0:
        check.Fail(
            "constraints", "needs control_period > 0 (the limits are kept one period ahead)"
        )
    if isinstance(scenario.redundant, SelectedJoints) or (
        scenario.redundant is None and IsOurArm(scenario.arm)
    ):
        check.Fail(
            "constraints",
            "needs the null-space redundancy (redundant: !NullSpace {...}): the selected "
            "joints' PD has no freedom to give way",
        )
