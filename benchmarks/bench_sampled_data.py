"""Damped motion at the 10 ms hold against continuous control, on shapes no scenario ships.

Run: ``python benchmarks/bench_sampled_data.py [--duration 30] [--only NAME ...]``

Each shape (prisms, random hulls, the cube pushed in several directions; all about the
cube's size and place) runs with `cube_damped`'s controller and start for `--duration`
seconds three ways, interleaved: continuous control, the 10 ms hold with the torque from the
model terms at the sample (``sampled_data_linearization: false``, the law before issue 14)
and at the predicted mid-period state (the default). Reported per run: the decay rate of the
tangential speed fitted on every single-facet stretch (2 s or longer, after 3 s, speed above
0.02 mm/s) as a fraction of the commanded damping, the final speed, and the final distance
to the surface; and the load average.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os
from pathlib import Path

import numpy as np

import polystab_drake as ps
from polystab_drake.scenarios import Vertices

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"
CENTER = np.array([0.15, 0.15, 0.15])


def Prism(sides: int, axis: int, radius: float = 0.05, half_length: float = 0.05, phase=0.0):
    angles = phase + 2 * np.pi * np.arange(sides) / sides
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    points = []
    for end in (-half_length, half_length):
        for u, w in ring:
            p = np.insert(np.array([u, w]), axis, end)
            points.append(CENTER + p)
    return np.array(points)


def RandomHull(seed: int, count: int = 14, radius: float = 0.055):
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return CENTER + radius * rng.uniform(0.8, 1.0, (count, 1)) * directions


def Shapes():
    """name -> (points, initial end-effector velocity) (cube_damped's start above the top)."""
    push = [0.4472, 0.2236, 0.0]
    cube = Prism(4, 2, radius=0.05 * np.sqrt(2), phase=np.pi / 4)
    return {
        "hex_prism_z": (Prism(6, 2), push),
        "hex_prism_x": (Prism(6, 0), push),
        "hex_prism_y": (Prism(6, 1, phase=np.pi / 6), push),
        "tri_prism_x": (Prism(3, 0, phase=np.pi / 2), push),
        "octagon_prism_y": (Prism(8, 1), push),
        "hull_1": (RandomHull(1), push),
        "hull_2": (RandomHull(2), push),
        "hull_3": (RandomHull(3), push),
        "cube_push_-x": (cube, [-0.4472, 0.2236, 0.0]),
        "cube_push_+y": (cube, [0.0, 0.5, 0.0]),
        "cube_push_-y": (cube, [0.1, -0.49, 0.0]),
    }


VARIANTS = {
    "continuous": dict(control_period=0.0),
    "10 ms, at sample": dict(control_period=0.01, sampled_data_linearization=False),
    "10 ms, mid-period": dict(control_period=0.01, sampled_data_linearization=True),
}


def TangentialSpeed(log) -> np.ndarray:
    normals = log.polytope.normals[log.facet]
    ydot = log.end_effector_velocity
    return np.linalg.norm(ydot - normals * np.sum(normals * ydot, axis=1, keepdims=True), axis=1)


def StretchRates(log, start: float = 3.0, shortest: float = 2.0, slowest: float = 2e-5):
    """[(t0, t1, facet, fitted decay rate 1/s)] of the single-facet stretches."""
    speed = TangentialSpeed(log)
    edges = np.concatenate([[0], np.flatnonzero(np.diff(log.facet) != 0) + 1, [len(log.time)]])
    rates = []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        keep = np.arange(a, b)
        # skip the switch transient (0.5 s) and the dwell
        keep = keep[(log.time[keep] >= max(start, log.time[a] + 0.5)) & (speed[keep] > slowest)]
        if len(keep) < 2 or log.time[keep[-1]] - log.time[keep[0]] < shortest:
            continue
        slope = np.polyfit(log.time[keep], np.log(speed[keep]), 1)[0]
        rates.append((log.time[keep[0]], log.time[keep[-1]], int(log.facet[a]), -slope))
    return rates


def Run(base, points, velocity, variant, duration):
    scenario = dc.replace(
        base,
        polytope=Vertices(points=np.asarray(points).tolist()),
        initial_end_effector_velocity=list(velocity),
        **variant,
    )
    return ps.simulate(scenario, duration=duration)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--damping", type=float, default=0.1)
    parser.add_argument("--only", nargs="*")
    args = parser.parse_args()
    base = ps.LoadScenario(filename=DIAGRAMS / "cube_damped.yaml")
    base = dc.replace(base, tangential=dc.replace(base.tangential, damping=args.damping))
    print(f"machine: {os.cpu_count()} cores; damping {args.damping} 1/s, {args.duration} s")
    for name, (points, velocity) in Shapes().items():
        if args.only and name not in args.only:
            continue
        for label, variant in VARIANTS.items():
            try:
                log = Run(base, points, velocity, variant, args.duration)
            except ps.SimulationError as error:
                print(f"{name:<16} {label:<18} failed: {error}")
                continue
            rates = StretchRates(log)
            fractions = [rate / args.damping for *_, rate in rates]
            worst = min(fractions) if fractions else float("nan")
            speed = TangentialSpeed(log)[-1]
            print(
                f"{name:<16} {label:<18} final speed {speed * 1e3:6.3f} mm/s, distance "
                f"{log.distance_to_surface()[-1] * 1e6:7.2f} um, stretches "
                f"{len(rates)}, worst rate {worst:5.2f} x commanded "
                f"({' '.join(f'{f:.2f}' for f in fractions)}), "
                f"load {os.getloadavg()[0]:.2f}"
            )


if __name__ == "__main__":
    main()
