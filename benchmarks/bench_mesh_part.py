"""Benchmark `MeshPart` (a non-convex part) beside the convex `Polytope` of the same size.

Run: ``python benchmarks/bench_mesh_part.py [--facets 100000] [--queries 2000]``.

The convex part is `Polytope.sphere(CENTRE, 0.05, n)`; the non-convex one is the same
triangles with every vertex pushed radially by r = 0.05 (1 + 0.2 sin 5 theta sin 5 phi)
(star-shaped, so still a closed manifold mesh; thousands of concave ridges), as a `MeshPart`.
Queries: random points within 5 cm of the surface (half inside; a row within 5 mm), one per
call, timed with
``time.perf_counter_ns`` each (median of the smallest of the passes, the machine is shared),
and arrays of 20 000 points (time per point).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from polystab_drake.geometry import MeshPart, Polytope

CENTRE = np.array([0.45, 0.0, 0.25])
RADIUS = 0.05


def parts(facets: int) -> tuple[Polytope, MeshPart]:
    convex = Polytope.sphere(CENTRE, RADIUS, facets)
    triangles = np.array([convex.facet_vertices(i) for i in range(convex.num_facets)])
    direction = convex.vertices - CENTRE
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    theta = np.arccos(np.clip(direction[:, 2], -1, 1))
    phi = np.arctan2(direction[:, 1], direction[:, 0])
    radius = RADIUS * (1.0 + 0.2 * np.sin(5 * theta) * np.sin(5 * phi))
    return convex, MeshPart(CENTRE + radius[:, None] * direction, triangles)


def CoalMeshQuery(mesh: MeshPart):
    """coal's distance from a point (a sphere of radius 0) to the mesh's triangles (its
    OBBRSS tree; unsigned, no facet, no sign), or None without coal (the [bench] extra)."""
    try:
        import coal
    except ImportError:
        return None
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(mesh.triangles), len(mesh.vertices))
    model.addVertices(np.asarray(mesh.vertices, dtype=np.float64))
    model.addTriangles(np.asarray(mesh.triangles, dtype=np.int64))
    model.endModel()
    sphere, identity = coal.Sphere(0.0), coal.Transform3s()
    request, result = coal.DistanceRequest(), coal.DistanceResult()

    def query(y):
        result.clear()
        return coal.distance(
            model, identity, sphere, coal.Transform3s(np.eye(3), y), request, result
        )

    return query


def points(count: int, seed: int = 0, band: float = 0.05) -> np.ndarray:
    """Random points within ``band`` of the unperturbed sphere, half inside."""
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(count, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    return CENTRE + (RADIUS + rng.uniform(-band, band, count))[:, None] * direction


def median_us(call, queries: np.ndarray, passes: int) -> float:
    best = np.inf
    for _ in range(passes):
        times = np.empty(len(queries))
        for n, y in enumerate(queries):
            start = time.perf_counter_ns()
            call(y)
            times[n] = time.perf_counter_ns() - start
        best = min(best, float(np.median(times)) / 1e3)
    return best


def per_point_us(call, array: np.ndarray, passes: int) -> float:
    best = np.inf
    for _ in range(passes):
        start = time.perf_counter_ns()
        call(array)
        best = min(best, (time.perf_counter_ns() - start) / 1e3 / len(array))
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--facets", type=int, default=100_000)
    parser.add_argument("--queries", type=int, default=2000)
    parser.add_argument("--passes", type=int, default=3)
    args = parser.parse_args()
    start = time.perf_counter()
    convex, _ = parts(args.facets)
    convex.nearest_facet(CENTRE + [RADIUS, 0, 0])
    convex_build = time.perf_counter() - start
    start = time.perf_counter()
    _, mesh = parts(args.facets)
    mesh_build = time.perf_counter() - start
    queries, array = points(args.queries), points(20_000, seed=1)
    mesh.Query(queries[0]), mesh.QueryMany(array[:2]), mesh.facets_within(queries[0], 0.01)
    print(f"{mesh!r}; build s: convex {convex_build:.2f}, mesh {mesh_build:.2f}")
    rows = [
        ("nearest facet, signed distance, closest point", convex.nearest_facet, mesh.Query),
        ("distance_to_surface", convex.distance_to_surface, mesh.distance_to_surface),
        ("contains", convex.contains, mesh.contains),
        ("facets_within(y, 0.01)", lambda y: convex.facets_within(y, 0.01),
         lambda y: mesh.facets_within(y, 0.01)),
    ]  # fmt: skip
    print("| query (us) | convex | non-convex | ratio |\n|---|---|---|---|")
    for name, convex_call, mesh_call in rows:
        a = median_us(convex_call, queries, args.passes)
        b = median_us(mesh_call, queries, args.passes)
        print(f"| {name} | {a:.1f} | {b:.1f} | {b / a:.2f} |")
    near = points(args.queries, seed=2, band=0.005)
    a = median_us(convex.nearest_facet, near, args.passes)
    b = median_us(mesh.Query, near, args.passes)
    print(f"| nearest facet, points within 5 mm | {a:.1f} | {b:.1f} | {b / a:.2f} |")
    coal_query = CoalMeshQuery(mesh)
    if coal_query is not None:  # coal's BVH distance (unsigned) on the same triangles
        for label, sample in (("5 cm band", queries), ("within 5 mm", near)):
            c = median_us(coal_query, sample, args.passes)
            m = median_us(mesh.Query, sample, args.passes)
            row = f"coal's distance (column 1) and MeshPart.Query (2), {label}"
            print(f"| {row} | {c:.1f} | {m:.1f} | {m / c:.2f} |")
    a = per_point_us(convex.distance_to_surface, array, args.passes)
    b = per_point_us(lambda y: mesh.QueryMany(y), array, args.passes)
    print(f"| array of 20 000, per point | {a:.2f} | {b:.2f} | {b / a:.2f} |")
    # The selector's decision (epsilon 1 cm, within 1 mm of the surface, sliding at 3 cm/s):
    # J from the part's index, then its rule (the concave-ridge rule on the MeshPart).
    from polystab_drake.systems.selector import FacetSelector

    surface = points(args.queries, seed=3, band=0.001)
    velocity = np.array([0.03, 0.01, 0.0])
    times = []
    for part in (convex, mesh):
        selector = FacetSelector(part, period=0.01, epsilon=0.01)
        current = {tuple(y): int(part.nearest_facet(y)[0]) for y in surface}
        times.append(
            median_us(
                lambda y, s=selector, c=current: s.SelectFacet(y, velocity, c[tuple(y)]),
                surface,
                args.passes,
            )
        )
    a, b = times
    print(f"| the selector's decision (epsilon 1 cm) | {a:.1f} | {b:.1f} | {b / a:.2f} |")


if __name__ == "__main__":
    main()
