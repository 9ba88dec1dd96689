"""Benchmark `FacetLocator`: median microseconds per query from Python, and build times.

Run: ``python benchmarks/bench_locator.py [--queries 4000] [--passes 3] [--sizes 6 1200 ...]``.

Shapes: the cube [0.1, 0.2]^3 (6 facets) and Fibonacci-lattice sphere approximations of
radius 0.05 m (n/2 + 2 points, ~n triangles) centred at (0.45, 0, 0.25). Queries:

- independent: random points within 5 cm of the surface, half inside, half outside, each
  queried without a hint;
- trajectory: a smooth curve near the surface sampled at 1 kHz (speed 0.05-0.5 m/s, crossing
  the surface), each query hinted with the previous answer, as a 1 kHz controller does.

"part ms" is the time to build the part as a `Polytope` from points (Qhull, coplanar merge,
facet graph), "build ms" the `FacetLocator`'s (tree, direction map). Both query kinds are
timed raw (``FacetLocator.query``) and through ``Polytope.nearest_facet`` (what the
selector and users call; the part built by ``Polytope.sphere`` or ``Polytope.box``). The first
line gives the floor: a numba function that does nothing, called with the same arguments.

Every query is timed on its own with ``time.perf_counter_ns`` (the call from Python, including
argument conversion and the returned closest-point array); the table shows the smallest
of the passes' medians, because the machine is shared. ``coal`` (BVH distance of
a zero-radius sphere to the triangle mesh, unsigned) is timed the same way when it imports.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from polystab_drake.geometry import Polytope
from polystab_drake.geometry.locator import FacetLocator, PolytopeArrays

CENTRE = np.array([0.45, 0.0, 0.25])
RADIUS = 0.05


def sphere_polytope(facet_count: int, radius: float = RADIUS, centre=CENTRE):
    """(vertices, normals, offsets, triangles) of `Polytope.sphere` (a Fibonacci lattice)."""
    return PolytopeArrays(Polytope.sphere(centre, radius, facet_count))


def part(size: int) -> Polytope:
    """The benchmark's part with about `size` facets, as a `Polytope`."""
    if size == 6:
        return Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    return Polytope.sphere(CENTRE, RADIUS, size)


def cube_polytope(low: float = 0.1, high: float = 0.2):
    """(vertices, normals, offsets, quads) of the cube [low, high]^3."""
    vertices = np.array([[x, y, z] for x in (low, high) for y in (low, high) for z in (low, high)])
    quads = np.array(
        [
            [0, 1, 3, 2],  # x = low
            [4, 6, 7, 5],  # x = high
            [0, 4, 5, 1],  # y = low
            [2, 3, 7, 6],  # y = high
            [0, 2, 6, 4],  # z = low
            [1, 5, 7, 3],  # z = high
        ]
    )
    normals = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1.0]])
    offsets = np.array([low, -high, low, -high, low, -high])
    return vertices, normals, offsets, quads


def independent_queries(locator: FacetLocator, count: int, rng: np.random.Generator):
    """Points within 5 cm of the surface, half inside and half outside (by rejection)."""
    low = locator.vertices.min(axis=0) - 0.05
    high = locator.vertices.max(axis=0) + 0.05
    inside, outside = np.empty((0, 3)), np.empty((0, 3))
    while len(inside) < count // 2 or len(outside) < count - count // 2:
        candidates = rng.uniform(low, high, size=(4 * count, 3))
        signed = locator.query_many(candidates)[1]
        inside = np.vstack((inside, candidates[signed < 0.0]))
        outside = np.vstack((outside, candidates[(signed > 0.0) & (signed <= 0.05)]))
    points = np.vstack((inside[: count // 2], outside[: count - count // 2]))
    return points[rng.permutation(len(points))]


def trajectory(locator: FacetLocator, duration: float, rng: np.random.Generator):
    """A smooth 1 kHz path around the part's centre that crosses its surface now and then.

    The direction from the centre turns with an angular rate drawn so that the speed on the
    surface sweeps 0.05-0.5 m/s; the radius oscillates 2 cm about the surface's.
    """
    time_steps = np.arange(0.0, duration, 1e-3)
    centre = locator.vertices.mean(axis=0)
    size = 0.5 * float(np.linalg.norm(locator.vertices.max(axis=0) - locator.vertices.min(axis=0)))
    size /= np.sqrt(3.0) if len(locator.normals) == 6 else 1.0
    speed = 0.05 + 0.45 * 0.5 * (1.0 - np.cos(2.0 * np.pi * time_steps / duration))
    angle = np.cumsum(speed / size) * 1e-3
    tilt = 0.6 * np.sin(0.7 * time_steps + rng.uniform(0.0, np.pi))
    direction = np.column_stack(
        (np.cos(angle) * np.cos(tilt), np.sin(angle) * np.cos(tilt), np.sin(tilt))
    )
    radius = size * (1.0 + 0.02 / size * np.sin(2.0 * np.pi * 0.4 * time_steps))
    return centre + direction * radius[:, None]


def time_queries(call, points, hints=None) -> float:
    """Median microseconds of call(point, hint) over the points, each call timed alone."""
    clock = time.perf_counter_ns
    elapsed = np.empty(len(points))
    for k, y in enumerate(points):
        hint = -1 if hints is None else int(hints[k])
        start = clock()
        call(y, hint)
        elapsed[k] = clock() - start
    return float(np.median(elapsed)) / 1e3


def _ignore_hint(function):
    return lambda y, hint: function(y)


def coal_query(vertices, triangles):
    """A call(y, hint) answering with coal's BVH distance, or None without coal."""
    try:
        import coal
    except ImportError:
        return None
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(triangles), len(vertices))
    model.addVertices(np.asarray(vertices, dtype=np.float64))
    model.addTriangles(np.asarray(triangles, dtype=np.int64))
    model.endModel()
    point = coal.Sphere(0.0)
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    identity, placement = coal.Transform3s(), coal.Transform3s()

    def call(y, hint):
        placement.setTranslation(y)
        result.clear()
        return coal.distance(model, identity, point, placement, request, result)

    return call


def numba_call_floor() -> float:
    """Median microseconds of calling a do-nothing numba function with a query's arguments."""
    from numba import njit

    @njit
    def nothing(point, hint, data, closest):
        return 0, point[0]

    data, closest = np.zeros(100), np.zeros(3)
    nothing(closest, -1, data, closest)
    return time_queries(lambda y, hint: nothing(y, hint, data, closest), np.zeros((2000, 3)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[6, 1200, 12000, 100000])
    parser.add_argument("--queries", type=int, default=4000)
    parser.add_argument("--passes", type=int, default=3)
    arguments = parser.parse_args()
    rng = np.random.default_rng(7)
    print(f"load average: {os.getloadavg()[0]:.1f}")
    print(f"numba call floor: {numba_call_floor():.2f} us")
    header = (
        f"{'facets':>7} {'part ms':>8} {'build ms':>9} {'numpy brute':>12} {'independent':>12} "
        f"{'trajectory':>11} {'nf indep.':>10} {'nf traj.':>9} {'coal':>7}"
    )
    print(header + "   (median us per query; nf: through Polytope.nearest_facet)")
    for size in arguments.sizes:
        start = time.perf_counter()
        polytope = part(size)
        polytope_seconds = time.perf_counter() - start
        shape = cube_polytope() if size == 6 else PolytopeArrays(polytope)
        builds = []
        for _ in range(3):
            start = time.perf_counter()
            locator = FacetLocator(*shape)
            builds.append(time.perf_counter() - start)
        if size == arguments.sizes[0]:
            start = time.perf_counter()
            locator.query(shape[0][0] + 0.01)
            elapsed = time.perf_counter() - start
            print(f"first query (numba compile, or load of its cache): {elapsed:.2f} s")
        points = independent_queries(locator, arguments.queries, rng)
        path = trajectory(locator, arguments.queries * 1e-3, rng)
        hints = np.concatenate(([-1], locator.query_many(path)[0][:-1]))
        brute = _ignore_hint(locator.brute_force)
        coal_call = coal_query(shape[0], shape[3]) if size > 6 else None
        polytope.nearest_facet(points[0])  # build its locator
        passes = {key: [] for key in ("brute", "independent", "trajectory", "nf", "nf_path")}
        passes["coal"] = []
        for _ in range(arguments.passes):
            passes["brute"].append(time_queries(brute, points[:200]))
            passes["independent"].append(time_queries(locator.query, points))
            passes["trajectory"].append(time_queries(locator.query, path, hints))
            passes["nf"].append(time_queries(polytope.nearest_facet, points))
            passes["nf_path"].append(time_queries(polytope.nearest_facet, path, hints))
            if coal_call is not None:
                passes["coal"].append(time_queries(coal_call, points))
        best = {key: min(values) if values else float("nan") for key, values in passes.items()}
        print(
            f"{len(shape[1]):>7} {1e3 * polytope_seconds:>8.0f} {1e3 * min(builds):>9.1f} "
            f"{best['brute']:>12.1f} "
            f"{best['independent']:>12.2f} {best['trajectory']:>11.2f} {best['nf']:>10.2f} "
            f"{best['nf_path']:>9.2f} {best['coal']:>7.2f}"
        )


if __name__ == "__main__":
    main()
