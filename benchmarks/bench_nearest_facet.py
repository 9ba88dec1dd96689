"""Nearest facet and distance to the surface, one end-effector position per query, side by side.

Run: ``python benchmarks/bench_nearest_facet.py [--sizes 6 1200 12000 100000] [--queries 400]``

Prints median microseconds per query (wall clock, from Python) for

- ``B.1.1 loop``: the thesis's projection algorithm, facet by facet (``method="projection"``);
- ``B.2.1 cvxpy``: the thesis's convex program through cvxpy + Clarabel (``method="qp"``);
- ``nearest_facets``: ``Polytope.nearest_facets(y)`` (``method="exact"``, the facet index;
  until issue 12 a vectorized numpy scan of the facets);
- ``Drake Projection``: ``HPolyhedron.Projection`` (outside points only: inside, the
  projection onto P is the point itself, which says nothing about the surface);
- ``Drake SceneGraph``: ``QueryObject.ComputeSignedDistanceToPoint`` to a ``Convex`` shape;
- ``coal BVH``: coal's distance from a point to the triangle mesh, when coal is installed;
- ``ours``: ``Polytope.nearest_facet`` (the FacetLocator), independent queries (no hint) and
  the query sequence of a 1 kHz trajectory, each hinted with the previous answer,

and the ratio of each to ours (independent queries). The slow methods run on fewer queries at
large sizes; the count is printed. Parts: the cube [0.1, 0.2]^3 and sphere approximations of
radius 0.05 m. Queries lie within 5 cm of the surface, half inside and half outside.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from polystab_drake.geometry import Polytope

CENTER = np.array([0.15, 0.15, 0.15])


def MakePart(num_facets: int) -> Polytope:
    if num_facets == 6:
        return Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    return Polytope.sphere(CENTER, 0.05, num_facets)


def Queries(polytope: Polytope, count: int, rng) -> np.ndarray:
    """Half inside, half outside, within 5 cm of the surface."""
    points = []
    while len(points) < count:
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        y = CENTER + direction * rng.uniform(0.0, 0.1)
        inside = bool(polytope.contains(y))
        if inside == (len(points) % 2 == 0) and polytope.distance_to_surface(y) <= 0.05:
            points.append(y)
    return np.array(points)


def Trajectory(count: int) -> np.ndarray:
    """A smooth 1 kHz curve wandering across the surface at about 0.1-0.3 m/s."""
    t = np.arange(count) * 1e-3
    radius = 0.05 + 0.01 * np.sin(2.0 * t)
    theta, phi = 2.0 * t, 0.7 + 0.3 * np.sin(1.3 * t)
    return CENTER + radius[:, None] * np.stack(
        [np.sin(phi) * np.cos(theta), np.sin(phi) * np.sin(theta), np.cos(phi)], axis=1
    )


def Median(function, points) -> float:
    """Median microseconds of function(y) over the points y, each call timed on its own."""
    times = []
    for y in points:
        start = time.perf_counter_ns()
        function(y)
        times.append(time.perf_counter_ns() - start)
    return float(np.median(times)) / 1e3


def SceneGraphQuery(polytope: Polytope):
    from pydrake.geometry import (
        Convex,
        FramePoseVector,
        GeometryFrame,
        GeometryInstance,
        MakePhongIllustrationProperties,
        ProximityProperties,
        SceneGraph,
    )
    from pydrake.math import RigidTransform

    from polystab_drake.visualization import FacetTriangles

    directory = Path(tempfile.mkdtemp())
    obj = directory / "part.obj"
    with obj.open("w") as file:
        for v in polytope.vertices:
            file.write(f"v {v[0]:.17g} {v[1]:.17g} {v[2]:.17g}\n")
        for a, b, c in FacetTriangles(polytope) + 1:
            file.write(f"f {a} {b} {c}\n")
    scene_graph = SceneGraph()
    source = scene_graph.RegisterSource("bench")
    frame = scene_graph.RegisterFrame(source, GeometryFrame("part"))
    instance = GeometryInstance(RigidTransform(), Convex(str(obj)), "part")
    instance.set_proximity_properties(ProximityProperties())
    instance.set_illustration_properties(MakePhongIllustrationProperties([1, 1, 1, 1]))
    scene_graph.RegisterGeometry(source, frame, instance)
    context = scene_graph.CreateDefaultContext()
    poses = FramePoseVector()
    poses.set_value(frame, RigidTransform())
    scene_graph.get_source_pose_port(source).FixValue(context, poses)
    query = scene_graph.get_query_output_port().Eval(context)
    keep_alive = (scene_graph, context)  # the QueryObject points into both

    def distance(y):
        assert keep_alive
        return query.ComputeSignedDistanceToPoint(y, 1.0)

    return distance


def CoalQuery(polytope: Polytope):
    import coal

    from polystab_drake.visualization import FacetTriangles

    triangles = FacetTriangles(polytope).astype(np.int64)
    model = coal.BVHModelOBBRSS()
    model.beginModel(len(triangles), len(polytope.vertices))
    model.addVertices(np.asarray(polytope.vertices, dtype=np.float64))
    model.addTriangles(triangles)
    model.endModel()
    sphere = coal.Sphere(0.0)
    request, result = coal.DistanceRequest(), coal.DistanceResult()
    identity = coal.Transform3s()

    def query(y):
        result.clear()
        return coal.distance(
            model, identity, sphere, coal.Transform3s(np.eye(3), y), request, result
        )

    return query


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[6, 1200, 12000, 100000])
    parser.add_argument("--queries", type=int, default=400)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    rows = {}
    for size in args.sizes:
        polytope = MakePart(size)
        points = Queries(polytope, args.queries, rng)
        outside = points[1::2]
        polytope.nearest_facet(points[0])  # build the locator, compile numba
        row = {}
        few = max(1, min(len(points), int(4e5 / (size * 10))))
        row["B.1.1 loop"] = (
            Median(lambda y, p=polytope: p.nearest_facets(y, method="projection"), points[:few]),
            few,
        )
        qp_count = max(1, min(len(points), int(3e4 / size) + 2))
        polytope.nearest_facets(points[0], method="qp")
        row["B.2.1 cvxpy"] = (
            Median(lambda y, p=polytope: p.nearest_facets(y, method="qp"), points[:qp_count]),
            qp_count,
        )
        row["nearest_facets"] = (Median(polytope.nearest_facets, points), len(points))
        from pydrake.geometry.optimization import HPolyhedron

        hpolyhedron = HPolyhedron(polytope.normals, -polytope.offsets)
        row["Drake Projection"] = (Median(hpolyhedron.Projection, outside), len(outside))
        try:
            row["Drake SceneGraph"] = (Median(SceneGraphQuery(polytope), points), len(points))
        except Exception as error:  # a Drake version without Convex point queries
            print(f"  SceneGraph skipped at {size}: {error}")
        try:
            row["coal BVH"] = (Median(CoalQuery(polytope), points), len(points))
        except ImportError:
            pass
        row["ours"] = (Median(polytope.nearest_facet, points), len(points))
        trajectory = Trajectory(4000)

        def hinted(y, nearest_facet=polytope.nearest_facet, hint=[-1]):  # noqa: B006
            hint[0] = nearest_facet(y, hint[0])[0]  # the running hint, as a controller keeps it

        row["ours, trajectory"] = (Median(hinted, trajectory), len(trajectory))
        rows[size] = row
        print(f"  {size} facets done")
    PrintTable("median microseconds per query (queries timed)", rows, Timed)
    PrintTable("ratio to ours (independent queries)", rows, RatioToOurs)


def Timed(value, row) -> str:
    return f"{value[0]:>9.1f}({value[1]})"


def RatioToOurs(value, row) -> str:
    return f"{value[0] / row['ours'][0]:.1f}"


def PrintTable(title: str, rows: dict, cell) -> None:
    """One line per method, one column per part size: cell(value, row), '-' where absent."""
    methods = list(dict.fromkeys(m for row in rows.values() for m in row))
    print(f"\n{title}")
    print(f"{'method':<18}" + "".join(f"{size:>12}" for size in rows))
    for method in methods:
        cells = [cell(row[method], row) if method in row else "-" for row in rows.values()]
        print(f"{method:<18}" + "".join(f"{c:>12}" for c in cells))


if __name__ == "__main__":
    main()
