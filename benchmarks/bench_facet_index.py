"""The documented geometry queries through the facet index, side by side with coal, one run.

Run: ``python benchmarks/bench_facet_index.py [--sizes 12000 100000 1000000] [--queries 400]``

Prints median microseconds per point (wall clock, from Python) of

- ``nearest_facet``, ``distance_to_surface``, ``closest_point``, ``nearest_facets(y)`` and
  ``nearest_facets(y, tolerance=0.01)`` for one point within 5 cm of a sphere's surface (half
  inside, half outside, radius uniform in [0, 0.1 m] from the centre);
- ``nearest_facet, scattered``: points uniform in a box three times the part's size;
- ``facets_within(y, 0.01)`` (the selector's J) and ``contains`` near the surface;
- the array forms on 600 x 50 = 30 000 points (the median of 5 passes, per point; 600 points
  for ``nearest_facets(Y, tolerance=0.01)``, whose answer holds thousands of facets a point);
- coal's BVH distance (unsigned, triangles) on the same near-surface points, if installed
  (``pip install -e ".[bench]"``);

and the time to build each part (``Polytope.sphere``) and its index, with the resident memory
after the build (Linux ``ru_maxrss``: the peak of the process so far). The parts are
``Polytope.sphere`` of radius 0.05 m (a 1 000 000-facet part has 500 002 vertices).
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np
from bench_nearest_facet import CoalQuery, Median  # coal's BVH, as that table builds it

from polystab_drake.geometry import Polytope

CENTER = np.array([0.15, 0.15, 0.15])
RADIUS = 0.05


def NearPoints(count: int, rng) -> np.ndarray:
    """Within 5 cm of the sphere's surface, alternately inside and outside."""
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    inside = np.arange(count) % 2 == 0
    radius = np.where(inside, rng.uniform(0.0, RADIUS, count), rng.uniform(RADIUS, 0.1, count))
    return CENTER + direction * radius[:, None]


def ScatteredPoints(count: int, rng) -> np.ndarray:
    """Uniform in a box three times the part's size, centred on it."""
    return CENTER + rng.uniform(-3.0 * RADIUS, 3.0 * RADIUS, (count, 3))


def PerPoint(function, points, passes: int = 5) -> float:
    times = []
    for _ in range(passes):
        start = time.perf_counter_ns()
        function(points)
        times.append(time.perf_counter_ns() - start)
    return float(np.median(times)) / 1e3 / len(points)


def MaxResidentGiB() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[12000, 100000, 1000000])
    parser.add_argument("--queries", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    arguments = parser.parse_args()
    rng = np.random.default_rng(arguments.seed)
    print(f"load average {os.getloadavg()}, {os.cpu_count()} cores")
    # Compile / load every kernel on a small part first, outside the timings.
    small = Polytope.sphere(CENTER, RADIUS, 200)
    warm = NearPoints(600, rng)
    small.nearest_facets(warm, 0.01), small.facets_within(warm, 0.01), small.contains(warm)
    small.distance_to_surface(warm), small.nearest_facets(warm[0], 0.01)
    small.facets_within(warm[0], 0.01), small.contains(warm[0]), small.closest_point(warm[0])
    rows = {}
    for size in arguments.sizes:
        start = time.perf_counter()
        polytope = Polytope.sphere(CENTER, RADIUS, size)
        part = time.perf_counter() - start
        start = time.perf_counter()
        polytope.locator  # noqa: B018  (the index, built on first use)
        index = time.perf_counter() - start
        near = NearPoints(arguments.queries, rng)
        scattered = ScatteredPoints(arguments.queries, rng)
        array = NearPoints(30000, rng)
        row = {
            "build part + index (s)": part + index,
            "  of which the index (s)": index,
            "peak resident memory (GiB)": MaxResidentGiB(),
            "nearest_facet": Median(polytope.nearest_facet, near),
            "distance_to_surface": Median(polytope.distance_to_surface, near),
            "closest_point": Median(polytope.closest_point, near),
            "nearest_facets(y)": Median(polytope.nearest_facets, near),
            "nearest_facets(y, tolerance=0.01)": Median(
                lambda y, p=polytope: p.nearest_facets(y, 0.01), near
            ),
            "facets_within(y, 0.01)": Median(lambda y, p=polytope: p.facets_within(y, 0.01), near),
            "contains": Median(polytope.contains, near),
            "nearest_facet, scattered": Median(polytope.nearest_facet, scattered),
            "array: distance_to_surface": PerPoint(polytope.distance_to_surface, array),
            "array: closest_point": PerPoint(polytope.closest_point, array),
            "array: nearest_facets": PerPoint(polytope.nearest_facets, array),
            # J at 1 cm holds thousands of facets a point (50 000 at 1M facets): 600 points.
            "array (600 points): nearest_facets, tolerance=0.01": PerPoint(
                lambda Y, p=polytope: p.nearest_facets(Y, 0.01), array[:600]
            ),
            "array: contains": PerPoint(polytope.contains, array),
        }
        try:
            row["coal BVH distance"] = Median(CoalQuery(polytope), near)
            row["coal BVH distance, scattered"] = Median(CoalQuery(polytope), scattered)
        except ImportError:
            pass
        rows[size] = row
        print(f"  {size} facets done (load {os.getloadavg()[0]:.2f})", flush=True)
        del polytope
    names = list(dict.fromkeys(name for row in rows.values() for name in row))
    print("\nmedian microseconds per point (arrays: per point of 30 000)")
    print(f"| query | {' | '.join(f'{size:,}'.replace(',', ' ') for size in rows)} |")
    print("|---|" + "---|" * len(rows))
    for name in names:
        cells = [f"{row[name]:.2f}" if name in row else "-" for row in rows.values()]
        print(f"| {name} | {' | '.join(cells)} |")
    print(f"load average {os.getloadavg()}")


if __name__ == "__main__":
    main()
