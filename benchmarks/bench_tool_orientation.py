"""What holding the tool axis costs (docs/arms.md, "The tool axis").

    python benchmarks/bench_tool_orientation.py

1. Real time of the shipped tool-axis scenarios against the same runs without the axis held
   (same resolved frame, start and duration): simulated seconds per wall-clock second.
2. One evaluation of each target's direction and derivatives (median microseconds): the
   smoothed normal on spheres of 1 200 to 100 000 facets (L = 0.5 mm: its cost follows the
   planes within the soft maximum's reach, about 40 L below the top one), the blend.
"""

from __future__ import annotations

import dataclasses as dc
import time

import numpy as np

import polystab_drake as ps
from polystab_drake.systems.tool_orientation import (
    BlendDirection,
    BlendedNormalTarget,
    SmoothedNormalTarget,
)


def _Median(function, repeats: int = 300) -> float:
    function()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        samples.append(time.perf_counter() - start)
    return float(np.median(samples)) * 1e6


def RealTime() -> None:
    print("| scenario | duration (s) | with the axis | without | cost |")
    print("|---|---|---|---|---|")
    for name in ("panda_cube_path_normal", "ur5_sphere_normal"):
        scenario = ps.LoadScenario(filename=name)
        with_axis = ps.simulate(scenario)
        without = ps.simulate(dc.replace(with_axis.resolved_scenario, tool_orientation=None))
        a, b = with_axis.realtime_rate, without.realtime_rate
        print(f"| {name} | {scenario.duration:g} | {a:.1f}x | {b:.1f}x | {b / a:.2f}x |")


def Targets() -> None:
    print("\n| target | facets | planes in the soft max | median us |")
    print("|---|---|---|---|")
    y, v = np.array([0.19, 0.18, 0.17]), np.array([0.1, 0.0, 0.0])
    for facets in (1200, 12000, 100000):
        part = ps.Polytope.sphere(np.full(3, 0.15), 0.05, facets)
        target = SmoothedNormalTarget(part.normals, part.offsets, 0.0005, 0.0, [0, 0, 1])
        kept = target.PlanesCounted(y)
        cost = _Median(lambda target=target: target.Frame(target.Direction(y, v, None)))
        print(f"| smoothed normal + frame | {facets} | {kept} | {cost:.0f} |")
    signal = np.array([1.0, 0, 0, 0, 1.0, 0, 2.0, 0.5])
    target = BlendedNormalTarget(0.0, [0, 0, 1])
    cost = _Median(lambda: target.Frame(BlendDirection(signal, 2.2)), 2000)
    print(f"| blended facet normal + frame | any | - | {cost:.0f} |")


if __name__ == "__main__":
    RealTime()
    Targets()
