"""Non-convex CAD parts (issue 23, part 1): meshes as they are, facets, ridges, named errors,
and exact distance, closest point and containment against brute force."""

import dataclasses as dc
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import polystab_drake as ps
from polystab_drake.geometry import MeshPart, Polytope, PolytopeError, mesh_reference

CUBE_CORNERS = np.array([[x, y, z] for x in (0.1, 0.2) for y in (0.1, 0.2) for z in (0.1, 0.2)])
CUBE_FACES = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1)]
CUBE_FACES += [(2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]


def WriteObj(path, vertices, faces):
    path.write_text(
        "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in np.asarray(vertices, float).tolist())
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)
    )
    return path


@pytest.fixture(scope="module")
def parts(diagrams_dir):
    meshes = diagrams_dir / "meshes"
    return {
        "l_bracket": MeshPart.FromFile(meshes / "l_bracket.obj"),
        "u_channel": MeshPart.FromFile(meshes / "u_channel.obj"),
        "stepped": MeshPart.FromFile(meshes / "stepped.obj"),
        "bowl": MeshPart.FromFile(meshes / "bowl.obj", solid=False),
    }


# ----------------------------------------------------------------------- facets and ridges


def test_the_l_bracket_has_its_eight_faces_and_one_concave_ridge(parts, diagrams_dir):
    bracket = parts["l_bracket"]
    assert bracket.is_solid and not bracket.is_convex
    assert bracket.num_facets == 8  # the hull has 7: the notch's two faces become one
    assert (
        Polytope.from_mesh(diagrams_dir / "meshes/l_bracket.obj", convex_hull=True).num_facets == 7
    )
    assert bracket.volume == pytest.approx(0.2 * (0.2 * 0.04 + 0.04 * 0.16), rel=1e-12)
    concave = bracket.ridge_facets[~bracket.ridge_convex]
    assert len(concave) == 1
    i, j = concave[0]
    # The notch: the foot's top (z = 0.04, normal +z) and the wall's inner face (x = 0.04, +x).
    normals = {tuple(np.round(bracket.normals[k], 12)) for k in (i, j)}
    assert normals == {(0.0, 0.0, 1.0), (1.0, 0.0, 0.0)}
    np.testing.assert_allclose(
        bracket.ridge_midpoints[~bracket.ridge_convex][0], [0.04, 0.1, 0.04]
    )
    assert not bracket.RidgeIsConvex(int(i), int(j))


def test_the_channel_steps_and_bowl(parts):
    assert (parts["u_channel"].num_facets, int((~parts["u_channel"].ridge_convex).sum())) == (
        10,
        2,
    )
    assert (parts["stepped"].num_facets, int((~parts["stepped"].ridge_convex).sum())) == (10, 2)
    bowl = parts["bowl"]
    assert not bowl.is_solid and np.isnan(bowl.volume)
    assert bool(np.all(~bowl.ridge_convex))  # worked from inside, every ridge is concave
    assert bowl.num_facets == 12 * 4  # no two neighbouring triangles of the cap are coplanar


def test_routing_crosses_the_notch(parts):
    bracket = parts["l_bracket"]
    normals = np.round(bracket.normals, 12)
    foot_top = int(
        np.flatnonzero((normals == [0, 0, 1]).all(1) & np.isclose(bracket.offsets, -0.04))[0]
    )
    wall_inner = int(
        np.flatnonzero((normals == [1, 0, 0]).all(1) & np.isclose(bracket.offsets, -0.04))[0]
    )
    assert bracket.route(foot_top, wall_inner) == [foot_top, wall_inner]  # across the notch


def test_a_convex_mesh_gives_the_same_polytope_as_its_hull(tmp_path):
    path = WriteObj(tmp_path / "cube.obj", CUBE_CORNERS, CUBE_FACES)
    part = MeshPart.FromFile(path)
    assert part.is_convex and part.num_facets == 6 and bool(part.ridge_convex.all())
    as_is, hull = Polytope.from_mesh(path), Polytope.from_mesh(path, convex_hull=True)
    for name in ("vertices", "normals", "offsets", "ridge_facets"):
        np.testing.assert_array_equal(getattr(as_is, name), getattr(hull, name))


def test_a_binary_stl_with_shared_corners_is_one_closed_solid(tmp_path):
    path = tmp_path / "cube.stl"
    path.write_bytes(
        b"\0" * 80
        + struct.pack("<I", len(CUBE_FACES))
        + b"".join(
            struct.pack("<12fH", 0, 0, 0, *CUBE_CORNERS[list(face)].ravel(), 0)
            for face in CUBE_FACES
        )
    )
    part = MeshPart.FromFile(path)
    assert part.is_solid and part.is_convex and len(part.vertices) == 8


# ---------------------------------------------------------------------------- named errors


def test_bad_meshes_are_named(tmp_path):
    faces = list(CUBE_FACES)
    cases = {
        "holes": (faces[:-1], "has holes: 3 boundary edges"),
        "flipped": ([faces[0][::-1], *faces[1:]], "inconsistently oriented"),
        "inward": ([face[::-1] for face in faces], "face inward"),
        "degenerate": ([*faces, (0, 1, 1)], "degenerate triangles"),
        "fin": ([*faces, (0, 1, 7)], "non-manifold edges"),
    }
    for name, (case_faces, message) in cases.items():
        path = WriteObj(tmp_path / f"{name}.obj", CUBE_CORNERS, case_faces)
        with pytest.raises(PolytopeError, match=message):
            MeshPart.FromFile(path)
    open_box = WriteObj(tmp_path / "holes.obj", CUBE_CORNERS, faces[:-2])
    assert not MeshPart.FromFile(open_box, solid=False).is_solid  # a surface: no error
    with pytest.raises(PolytopeError, match="holds no faces"):
        MeshPart.FromFile(WriteObj(tmp_path / "points.obj", CUBE_CORNERS, []))


def test_polytope_from_mesh_never_takes_a_silent_hull(diagrams_dir):
    with pytest.raises(PolytopeError, match=r"not convex: 1 concave ridges.*convex_hull: true"):
        Polytope.from_mesh(diagrams_dir / "meshes/l_bracket.obj")


def test_scenario_mesh_file_takes_the_mesh_as_it_is(diagrams_dir):
    from polystab_drake.factory.parts import MakePolytope

    base = "polytope: !MeshFile {filename: %s%s}\nselection: {fixed_facet: 0}"
    bracket = diagrams_dir / "meshes/l_bracket.obj"
    part = MakePolytope(ps.LoadScenario(data=base % (bracket, "")))
    assert isinstance(part, MeshPart) and part.num_facets == 8  # as it is, never its hull
    with pytest.raises(ps.ScenarioError, match="convex_hull"):
        ps.LoadScenario(data=base % (bracket, ", convex_hull: 3"))
    scenario = ps.LoadScenario(data=base % (bracket, ", convex_hull: true"))
    assert scenario.polytope.convex_hull is True
    assert MakePolytope(scenario).num_facets == 7  # the hull, asked for
    defaults = {field.name: field.default for field in dc.fields(type(scenario.polytope))}
    assert defaults["convex_hull"] is False and defaults["solid"] is True
    bowl = diagrams_dir / "meshes/bowl.obj"
    with pytest.raises(ps.ScenarioError, match=r"polytope.filename: .*has holes.*solid: false"):
        ps.LoadScenario(data=base % (bowl, ""))
    assert not MakePolytope(ps.LoadScenario(data=base % (bowl, ", solid: false"))).is_solid
    with pytest.raises(ps.ScenarioError, match="polytope.solid: an open surface has no convex"):
        ps.LoadScenario(data=base % (bowl, ", solid: false, convex_hull: true"))
    with pytest.raises(ps.ScenarioError, match="bool.*solid"):
        ps.LoadScenario(data=base % (bowl, ", solid: 2"))
    with pytest.raises(ps.ScenarioError, match="package 'no-such-package' is not installed"):
        ps.LoadScenario(data=base % ("package://no-such-package/part.stl", ""))
    with pytest.raises(ps.ScenarioError, match=r"polytope.filename: model file .* not exist"):
        ps.LoadScenario(data=base % ("package://polystab_drake/diagrams/meshes/none.obj", ""))
    with pytest.raises(ps.ScenarioError, match=r"polytope.filename: model file .* not exist"):
        ps.LoadScenario(data=base % ("package://drake/no_such_part.obj", ""))


# ------------------------------------------------------------- queries against brute force


def Reference(part: MeshPart, point: np.ndarray) -> float:
    return float(brute(part, point).min())


def brute(part, point):
    return mesh_reference.BruteForceDistance(part.vertices, part.triangles, point)


coordinates = st.floats(-0.6, 0.6, allow_nan=False)
near = st.floats(-0.03, 0.03, allow_nan=False)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    name=st.sampled_from(["l_bracket", "u_channel", "stepped", "bowl"]),
    where=st.sampled_from(["far", "near"]),
    seed=st.integers(0, 2**31 - 1),
    offset=st.tuples(near, near, near),
    far=st.tuples(coordinates, coordinates, coordinates),
)
def test_queries_agree_with_brute_force(parts, name, where, seed, offset, far):
    part = parts[name]
    rng = np.random.default_rng(seed)
    if where == "near":  # about a random surface point, concave ridges and corners included
        t = rng.integers(len(part.triangles))
        weights = rng.dirichlet([0.3, 0.3, 0.3])
        point = weights @ part.vertices[part.triangles[t]] + np.array(offset)
    else:
        point = np.array(far) + [0.1, 0.1, 0.1]
    facet, signed, closest = part.Query(point)
    distances = brute(part, point)
    assert abs(abs(signed) - distances.min()) <= 1e-9
    assert abs(np.linalg.norm(point - closest) - abs(signed)) <= 1e-9
    assert brute(part, closest).min() <= 1e-9  # on the surface
    facet_distance = np.full(part.num_facets, np.inf)
    np.minimum.at(facet_distance, part.triangle_facet, distances)
    assert facet_distance[facet] <= distances.min() + 1e-9
    assert facet == np.flatnonzero(facet_distance <= distances.min() + 1e-12).min() or (
        facet_distance[facet] - distances.min() <= 1e-12
    )
    within = part.facets_within(point, 0.05)
    np.testing.assert_array_equal(within, np.flatnonzero(facet_distance <= 0.05))
    if part.is_solid and abs(signed) > 1e-9:
        winding = mesh_reference.WindingNumbers(part.vertices, part.triangles, point[None])[0]
        assert round(winding) in (0, 1)
        assert part.contains(point) == (round(winding) == 1)
        assert (signed < 0) == (round(winding) == 1)


def BumpySphere(count):
    """The benchmark's part, smaller: a sphere of ``count`` triangles pushed radially by
    r = 5 cm (1 + 0.2 sin 5 theta sin 5 phi), closed and non-convex."""
    centre = np.array([0.45, 0.0, 0.25])
    sphere = Polytope.sphere(centre, 0.05, count)
    triangles = np.array([sphere.facet_vertices(i) for i in range(sphere.num_facets)])
    direction = sphere.vertices - centre
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    theta, phi = np.arccos(direction[:, 2]), np.arctan2(direction[:, 1], direction[:, 0])
    radius = 0.05 * (1.0 + 0.2 * np.sin(5 * theta) * np.sin(5 * phi))
    return MeshPart(centre + radius[:, None] * direction, triangles), centre


def test_the_oriented_boxes_and_the_start_grid_keep_the_answer_exact():
    # The search prunes by oriented boxes and starts from the start grid's triangle: on a
    # curved non-convex part, points deep inside, near, far outside and beyond the grid get
    # the brute force's distance, and the facet the tie rule names, whatever the start.
    from polystab_drake.geometry import _mesh_kernels
    from polystab_drake.geometry._locator_kernels import TIE_TOLERANCE

    part, centre = BumpySphere(4000)
    rng = np.random.default_rng(11)
    direction = rng.normal(size=(240, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    radius = np.concatenate([rng.uniform(0.0, 0.1, 200), rng.uniform(0.15, 0.4, 40)])
    points = centre + radius[:, None] * direction  # the last 40 beyond the start grid
    answer = part.QueryMany(points)
    (corners, boxes, frames, _, _, _, order, children, ranges, facet_of, _) = (
        _mesh_kernels._Unpack(part._data)
    )
    stack, gaps, closest = np.empty(128, dtype=np.int64), np.empty(128), np.empty(3)
    for n, point in enumerate(points):
        distances = brute(part, point)
        assert abs(abs(answer.signed[n]) - distances.min()) <= 1e-12
        facet_distance = np.full(part.num_facets, np.inf)
        np.minimum.at(facet_distance, part.triangle_facet, distances)
        assert facet_distance[answer.facets[n]] <= distances.min() + 1e-12
        for start in (-1, *rng.integers(len(part.triangles), size=3)):
            facet, distance, _, _, _ = _mesh_kernels._Nearest(
                point, corners, order, boxes, frames, children, ranges, facet_of,
                TIE_TOLERANCE, closest, stack, gaps, start,
            )  # fmt: skip
            assert (facet, distance) == (answer.facets[n], abs(answer.signed[n]))
            np.testing.assert_array_equal(closest, answer.closest[n])
    # Over 512 points `QueryMany` orders them by start triangle: the same answers, in order.
    many = part.QueryMany(np.vstack([points, points[::-1], points]))
    for got, want in zip(many, answer, strict=True):
        np.testing.assert_array_equal(got, np.concatenate([want, want[::-1], want]))
    assert part.contains(centre) and not part.contains(centre + [0.1, 0, 0])


def test_containment_by_a_ray_agrees_with_the_sign_of_the_distance(parts, tmp_path):
    # `contains` answers a solid by the winding number along a ray, the query by the
    # pseudo-normal sign: they must agree everywhere, on the surface too (vertices, edges,
    # faces: the ray is too close to call there and the query answers), and on the
    # axis-aligned lines through a CAD part's vertices (rays along faces, through edges).
    from polystab_drake.geometry import _mesh_kernels

    outer = CUBE_CORNERS * 3.0 - 0.3
    inner_faces = [tuple(f + 8 for f in face[::-1]) for face in CUBE_FACES]
    path = WriteObj(
        tmp_path / "hollow.obj", np.vstack([outer, CUBE_CORNERS]), CUBE_FACES + inner_faces
    )
    solids = [parts[name] for name in ("l_bracket", "u_channel", "stepped")]
    solids.append(MeshPart.FromFile(path))
    rng = np.random.default_rng(7)
    for part in solids:
        corners = part.vertices[part.triangles]
        on = np.vstack([part.vertices, corners.mean(axis=1), corners[:, :2].mean(axis=1)])
        lower, upper = part.vertices.min(axis=0), part.vertices.max(axis=0)
        points = [on, rng.uniform(lower - 0.05, upper + 0.05, (300, 3))]
        for scale in (1e-13, 1e-9, 1e-6):
            step = rng.normal(size=on.shape)
            step *= scale / np.linalg.norm(step, axis=1)[:, None]
            points += [on + step, on - step]
        levels = [np.unique(part.vertices[:, k]) for k in range(3)]
        for free in range(3):  # two coordinates on the part's grid, the third anywhere
            line = np.empty((100, 3))
            for k in range(3):
                line[:, k] = (
                    rng.uniform(lower[k] - 0.02, upper[k] + 0.02, 100)
                    if k == free
                    else rng.choice(levels[k], 100)
                )
            points.append(line)
        points = np.vstack(points)
        for point in points:
            assert part.contains(point) == (part.SignedDistance(point) <= 0.0), point
        # Off the surface the ray decides by itself, and counts the winding number.
        clear = points[np.abs(part.QueryMany(points).signed) > 1e-6]
        stack = np.empty(128, dtype=np.int64)
        counted = [_mesh_kernels._Crossings(point, part._data, stack) for point in clear]
        assert sum(unsure for _, unsure in counted) <= 0.01 * len(clear)
        reference = mesh_reference.WindingNumbers(part.vertices, part.triangles, clear)
        np.testing.assert_array_equal(
            [winding for winding, unsure in counted if not unsure],
            np.round(reference)[[not unsure for _, unsure in counted]],
        )


def test_the_bowl_is_worked_from_inside(parts):
    bowl = parts["bowl"]
    above = bowl.SignedDistance([0.0, 0.0, 0.05])  # in front (inside), over the bottom fan
    assert 0.049 < above < 0.05
    assert bowl.SignedDistance([0.0, 0.0, -0.02]) == pytest.approx(-0.02, abs=1e-15)  # behind
    assert bowl.contains([0.0, 0.0, -0.02]) and not bowl.contains([0.0, 0.0, 0.05])
    many = bowl.QueryMany(np.array([[0.0, 0.0, 0.05], [0.0, 0.0, -0.02]]))
    np.testing.assert_allclose(many.signed, [above, -0.02])


def test_a_real_cad_link_agrees_with_brute_force():
    from polystab_drake.arm_model import ExampleRobotDataRoot

    root = ExampleRobotDataRoot()
    if root is None:
        pytest.skip("example-robot-data is not installed")
    ur5 = root / "robots/ur_description/meshes/ur5/collision"
    with pytest.raises(PolytopeError, match="its 6 shells overlap"):  # cylinders, unmerged
        MeshPart.FromFile(ur5 / "forearm.stl")
    panda = root / "robots/panda_description/meshes/collision"
    forearm = MeshPart.FromFile(panda / "link4.stl")  # one shell, 15 concave ridges
    assert forearm.is_solid and not forearm.is_convex and not forearm.ridge_convex.all()
    rng = np.random.default_rng(23)
    surface = rng.integers(len(forearm.triangles), size=60)
    weights = rng.dirichlet([0.5, 0.5, 0.5], size=60)
    near = np.einsum("nk,nkj->nj", weights, forearm.vertices[forearm.triangles[surface]])
    near += rng.normal(scale=0.005, size=near.shape)
    lower, upper = forearm.vertices.min(axis=0), forearm.vertices.max(axis=0)
    far = rng.uniform(lower - 0.1, upper + 0.1, size=(40, 3))
    points = np.vstack([near, far])
    answer = forearm.QueryMany(points)
    reference = np.array([brute(forearm, point).min() for point in points])
    np.testing.assert_allclose(np.abs(answer.signed), reference, rtol=0, atol=1e-9)
    winding = mesh_reference.WindingNumbers(forearm.vertices, forearm.triangles, points)
    clear = np.abs(answer.signed) > 1e-9
    np.testing.assert_array_equal((answer.signed < 0)[clear], (np.round(winding) == 1)[clear])
    assert 0 < np.count_nonzero(answer.signed < 0) < len(points)  # both sides sampled


def test_a_hollow_solid_of_two_shells_is_one_part(tmp_path):
    # A box [0, 0.3]^3 with a cavity [0.1, 0.2]^3: the inner shell faces the cavity.
    outer = CUBE_CORNERS * 3.0 - 0.3
    inner_faces = [tuple(f + 8 for f in face[::-1]) for face in CUBE_FACES]
    path = WriteObj(
        tmp_path / "hollow.obj", np.vstack([outer, CUBE_CORNERS]), CUBE_FACES + inner_faces
    )
    hollow = MeshPart.FromFile(path)
    assert hollow.num_shells == 2 and hollow.num_facets == 12 and not hollow.is_convex
    assert hollow.volume == pytest.approx(0.3**3 - 0.1**3, rel=1e-12)
    assert int((~hollow.ridge_convex).sum()) == 12  # the cavity's edges, seen from the cavity
    assert not hollow.contains(np.array([0.15, 0.15, 0.15]))  # in the cavity: outside
    assert hollow.SignedDistance([0.15, 0.15, 0.15]) == pytest.approx(0.05)
    assert hollow.contains(np.array([0.05, 0.15, 0.15]))  # in the wall
    with pytest.raises(PolytopeError, match="not convex"):
        Polytope.from_mesh(path)


def test_a_fine_convex_stl_in_float32_is_still_convex(tmp_path):
    sphere = Polytope.sphere([0.3, 0.1, 0.2], 0.05, 4000)
    triangles = np.array([sphere.facet_vertices(i) for i in range(sphere.num_facets)])
    path = tmp_path / "sphere.stl"
    path.write_bytes(
        b"\0" * 80
        + struct.pack("<I", len(triangles))
        + b"".join(
            struct.pack("<12fH", 0, 0, 0, *sphere.vertices[face].ravel(), 0) for face in triangles
        )
    )
    part = MeshPart.FromFile(path)
    assert part.is_convex, part.ConvexityProblem()
    assert (
        Polytope.from_mesh(path).num_facets
        == Polytope.from_mesh(path, convex_hull=True).num_facets
    )
