"""Workspace report: conditioning of the decoupling matrix over every experiment's targets.

For each entry of ``polystab_drake.arm.RECOMMENDED_PLACEMENTS`` this samples the experiment's
targets in the task frame (plane region, circle, cube surface, sphere surface, tracking
segment, plus the straight run from each documented start to the surface), places them in
the world with the recommended task frame, solves the wrist-fixed inverse kinematics by
continuation along the samples, and prints the smallest singular value of D = [J; e4^T]
and the smallest distance to a joint limit over the set.

    python benchmarks/workspace_report.py            # table for the recommended placements
    python benchmarks/workspace_report.py --search   # grid search that produced them
    python benchmarks/workspace_report.py --fine     # denser sampling (cube step 5 mm)
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from polystab_drake.arm import (
    RECOMMENDED_PLACEMENTS,
    DecouplingMatrixSingularValues,
    MakeArmPlant,
    SolveArmPositions,
)

# Task-frame geometry of the experiments (docs/design.md, "Experiments").
PLANE_Y = -0.1  # plane y = -0.1: a = [0, 1, 0], b = 0.1
PLANE_TARGET = np.array([0.075, -0.1, -0.15])
CIRCLE_CENTRE = np.array([0.075, -0.1, -0.15])
CIRCLE_RADIUS = 0.05
CUBE_LOWER, CUBE_UPPER = 0.1, 0.2
SPHERE_CENTRE = np.array([0.15, 0.15, 0.15])
SPHERE_RADIUS = 0.05
TRACKING_PLANE_Z = -0.15  # plane with normal e3: a = [0, 0, 1], b = 0.15
TRACKING_START = np.array([0.025, -0.1, -0.15])
TRACKING_END = np.array([0.125, -0.1, -0.15])


def _Segment(start, end, step):
    start, end = np.asarray(start, float), np.asarray(end, float)
    count = max(2, int(np.ceil(np.linalg.norm(end - start) / step)) + 1)
    return np.linspace(start, end, count)


def PlanePointTargets(step=0.01):
    """The plane y = -0.1 within 6 cm of the tangential target point."""
    offsets = np.arange(-0.06, 0.06 + 1e-12, step)
    points = [
        PLANE_TARGET + [dx, 0.0, dz]
        for dx, dz in itertools.product(offsets, offsets)
        if dx * dx + dz * dz <= 0.06**2 + 1e-12
    ]
    return np.array(points)


def CircleTargets(count=72):
    s = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    return CIRCLE_CENTRE + CIRCLE_RADIUS * np.column_stack([np.cos(s), 0 * s, np.sin(s)])


def CubeSurfaceTargets(step=0.01):
    """Grid over all six facets of [0.1, 0.2]^3, edges and corners included."""
    ticks = np.linspace(CUBE_LOWER, CUBE_UPPER, int(round(0.1 / step)) + 1)
    points = {
        tuple(np.round(p, 9))
        for p in itertools.product(ticks, ticks, ticks)
        if any(abs(c - CUBE_LOWER) < 1e-12 or abs(c - CUBE_UPPER) < 1e-12 for c in p)
    }
    return np.array(sorted(points))


def SphereSurfaceTargets(latitudes=13, longitudes=24):
    theta = np.linspace(0.0, np.pi, latitudes)
    phi = np.linspace(0.0, 2 * np.pi, longitudes, endpoint=False)
    points = [
        SPHERE_CENTRE
        + SPHERE_RADIUS * np.array([np.sin(t) * np.cos(f), np.sin(t) * np.sin(f), np.cos(t)])
        for t in theta
        for f in (phi if 0 < t < np.pi else phi[:1])
    ]
    return np.array(points)


def TrackingTargets(step=0.01):
    """The tracking segment on z = -0.15, and a 3 cm band around it on the plane."""
    points = []
    for offset in np.arange(-0.03, 0.03 + 1e-12, step):
        points.extend(
            _Segment(TRACKING_START + [0, offset, 0], TRACKING_END + [0, offset, 0], step)
        )
    return np.array(points)


def _NearestSurfacePoint(name, start):
    """Where a start point's run to the surface ends (for sampling the approach)."""
    start = np.asarray(start, float)
    if name in ("plane_point", "plane_circle"):
        return np.array([start[0], PLANE_Y, start[2]])
    if name == "plane_tracking":
        return np.array([start[0], start[1], TRACKING_PLANE_Z])
    if name == "cube":
        return np.clip(start, CUBE_LOWER, CUBE_UPPER)
    if name == "sphere":
        d = start - SPHERE_CENTRE
        return SPHERE_CENTRE + SPHERE_RADIUS * d / np.linalg.norm(d)
    raise KeyError(name)


def ExperimentTargets(name, fine=False):
    """Task-frame sample points (K x 3) for one experiment of RECOMMENDED_PLACEMENTS."""
    step = 0.005 if fine else 0.01
    surface = {
        "plane_point": lambda: PlanePointTargets(step),
        "plane_circle": lambda: CircleTargets(144 if fine else 72),
        "cube": lambda: CubeSurfaceTargets(step),
        "sphere": lambda: SphereSurfaceTargets(*((25, 48) if fine else (13, 24))),
        "plane_tracking": lambda: TrackingTargets(step),
    }[name]()
    runs = [
        _Segment(start, _NearestSurfacePoint(name, start), step)
        for start in RECOMMENDED_PLACEMENTS[name]["initial_end_effector_positions"].values()
    ]
    return np.vstack([surface, *runs]) if runs else surface


def SolveAlong(plant, context, targets_world, wrist_angle, seed, stop_on_failure=False):
    """IK for each target by continuation: each solve starts from its nearest solved sample.

    Returns (positions K x N, failures) with NaN rows for targets that were not reached.
    """
    order = np.argsort(np.linalg.norm(targets_world - targets_world.mean(axis=0), axis=1))
    positions = np.full((len(targets_world), plant.num_positions()), np.nan)
    failures = 0
    solved = []
    for k in order:
        if solved:
            nearest = min(
                solved, key=lambda j: np.linalg.norm(targets_world[j] - targets_world[k])
            )
            guess = positions[nearest]
        else:
            guess = seed
        try:
            positions[k] = SolveArmPositions(plant, context, targets_world[k], wrist_angle, guess)
            solved.append(k)
        except ValueError:
            failures += 1
            if stop_on_failure:
                break
    return positions, failures


def Evaluate(plant, context, targets_task, translation, wrist_angle, seed, stop_on_failure=False):
    """Returns (min singular value of D, min joint-limit margin, failures, positions)."""
    targets_world = targets_task + np.asarray(translation)
    positions, failures = SolveAlong(
        plant, context, targets_world, wrist_angle, seed, stop_on_failure
    )
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    good = ~np.isnan(positions[:, 0])
    if not good.any():
        return 0.0, -np.inf, failures, positions
    smallest = min(DecouplingMatrixSingularValues(plant, context, q)[-1] for q in positions[good])
    margin = float(np.min(np.minimum(positions[good] - lower, upper - positions[good])))
    # An elbow that flips sign along a set is a branch switch (a singular crossing).
    if np.ptp(np.sign(positions[good, 2])) > 0:
        smallest = 0.0
    return float(smallest), margin, failures, positions


def Report(fine=False):
    plant = MakeArmPlant()
    context = plant.CreateDefaultContext()
    print(
        f"{'experiment':<15} {'targets':>7} {'p_WT (m)':>24} {'wrist':>6} "
        f"{'min sigma(D)':>12} {'limit margin':>12} {'fail':>4} {'start sigma(D)':>14}"
    )
    for name, placement in RECOMMENDED_PLACEMENTS.items():
        targets = ExperimentTargets(name, fine)
        smallest, margin, failures, _ = Evaluate(
            plant,
            context,
            targets,
            placement["task_frame_translation"],
            placement["wrist_angle"],
            placement["nominal_positions"],
        )
        start_sigma = min(
            DecouplingMatrixSingularValues(plant, context, q)[-1]
            for q in placement["initial_positions"].values()
        )
        translation = ", ".join(f"{x:+.3f}" for x in placement["task_frame_translation"])
        print(
            f"{name:<15} {len(targets):>7} {translation:>24} {placement['wrist_angle']:>6.2f} "
            f"{smallest:>12.4f} {margin:>12.3f} {failures:>4} {start_sigma:>14.4f}"
        )


def Search(groups=("plane", "cube_sphere")):
    """Coarse grid search over the world position of each experiment's centre and the wrist.

    Maximizes the smallest singular value of D over a coarse sampling of the targets, with
    every target reached and at least 0.3 rad from every joint limit.
    """
    plant = MakeArmPlant()
    context = plant.CreateDefaultContext()
    coarse = {
        "plane": np.vstack([PlanePointTargets(0.03), CircleTargets(16), TrackingTargets(0.03)]),
        "cube_sphere": np.vstack([CubeSurfaceTargets(0.05), SphereSurfaceTargets(5, 8)]),
    }
    for group in groups:
        targets = coarse[group]
        centre = 0.5 * (targets.min(axis=0) + targets.max(axis=0))
        best = None
        started = time.time()
        for x, y, z, wrist in itertools.product(
            np.arange(0.15, 0.46, 0.05),
            np.arange(-0.25, 0.26, 0.05),
            np.arange(0.05, 0.56, 0.05),
            np.arange(-1.2, 1.21, 0.6),
        ):
            centre_world = np.array([x, y, z])
            seed = np.array([np.arctan2(y, x), 0.3, 1.8, wrist])
            # Cheap reachability screen: shoulder at (0, 0, 0.30), reach 0.3 + 0.25 + 0.09.
            reach = np.linalg.norm(targets - centre + centre_world - [0, 0, 0.30], axis=1)
            if reach.max() > 0.62:
                continue
            smallest, margin, failures, _ = Evaluate(
                plant, context, targets, centre_world - centre, wrist, seed, stop_on_failure=True
            )
            if failures or margin < 0.3:
                continue
            if best is None or smallest > best[0]:
                best = (smallest, margin, centre_world, wrist)
        print(
            f"{group}: best min sigma {best[0]:.4f} (margin {best[1]:.2f} rad) with centre at "
            f"world {np.round(best[2], 3).tolist()}, "
            f"p_WT = {np.round(best[2] - centre, 3).tolist()}, wrist {best[3]:.2f} "
            f"[{time.time() - started:.0f} s]"
        )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--search", action="store_true", help="run the placement grid search")
    parser.add_argument("--group", choices=["plane", "cube_sphere"], help="search one group")
    parser.add_argument("--fine", action="store_true", help="denser target sampling")
    args = parser.parse_args()
    if args.search:
        Search((args.group,) if args.group else ("plane", "cube_sphere"))
    else:
        Report(fine=args.fine)


if __name__ == "__main__":
    main()
