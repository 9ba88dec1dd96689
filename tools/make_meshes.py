"""Write the simple non-convex parts of diagrams/meshes/ (OBJ, metres): an L-bracket, a
U-channel and a stepped part (polygon profiles in the x-z plane extruded along y), a bowl
(an open faceted spherical cap whose front side, its triangle normals, faces its inside) and
a tray (a block with a square pocket).

    python tools/make_meshes.py            # rewrites diagrams/meshes/*.obj
"""

from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

OUT = Path(__file__).resolve().parents[1] / "diagrams" / "meshes"

# Profiles (x, z) counter-clockwise, in metres.
PROFILES = {
    "l_bracket": [(0.0, 0.0), (0.2, 0.0), (0.2, 0.04), (0.04, 0.04), (0.04, 0.2), (0.0, 0.2)],
    "u_channel": [
        (0.0, 0.0), (0.3, 0.0), (0.3, 0.15), (0.26, 0.15), (0.26, 0.04),
        (0.04, 0.04), (0.04, 0.15), (0.0, 0.15),
    ],
    "stepped": [
        (0.0, 0.0), (0.3, 0.0), (0.3, 0.05), (0.2, 0.05), (0.2, 0.1),
        (0.1, 0.1), (0.1, 0.15), (0.0, 0.15),
    ],
}  # fmt: skip
DEPTH = 0.2  # extrusion along y (m)


def _triangulate(polygon: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles (counter-clockwise) of a simple polygon: the Delaunay triangles of its
    corners whose centroid lies inside it (enough for these profiles, whose edges are all
    Delaunay edges; `MeshPart` checks the result is closed)."""
    inside = []
    for triangle in Delaunay(polygon).simplices:
        centroid = polygon[triangle].mean(axis=0)
        x, z = polygon[:, 0], polygon[:, 1]
        x2, z2 = np.roll(x, -1), np.roll(z, -1)
        crosses = ((z > centroid[1]) != (z2 > centroid[1])) & (
            centroid[0] < x + (centroid[1] - z) * (x2 - x) / np.where(z2 == z, 1.0, z2 - z)
        )
        if np.count_nonzero(crosses) % 2:
            a, b, c = polygon[triangle]
            turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
            inside.append(tuple(triangle) if turn > 0 else tuple(triangle[::-1]))
    return inside


def extrusion(profile) -> tuple[np.ndarray, list]:
    """A prism over an (x, z) profile, y from 0 to DEPTH, triangles ccw from outside."""
    profile = np.asarray(profile, dtype=float)
    n = len(profile)
    # The profile is ccw in (x, z); seen from -y (the y = 0 cap's outside) (x, z) is
    # right-handed, so the y = 0 cap keeps that order and the y = DEPTH cap reverses it.
    front = np.column_stack([profile[:, 0], np.zeros(n), profile[:, 1]])
    back = front + [0.0, DEPTH, 0.0]
    vertices = np.vstack([front, back])
    faces = []
    for i, j, m in _triangulate(profile):
        faces.append((i, j, m))
        faces.append((n + i, n + m, n + j))
    for i in range(n):
        j = (i + 1) % n
        faces.append((i, n + i, n + j))
        faces.append((i, n + j, j))
    return vertices, faces


def bowl(radius: float = 0.15, rings: int = 4, sectors: int = 12) -> tuple[np.ndarray, list]:
    """An open spherical cap (the lower 60 degrees of latitude of a sphere of ``radius``,
    centre at height ``radius``), faceted; its triangles face the centre (the inside)."""
    vertices = [(0.0, 0.0, 0.0)]
    faces = []
    for ring in range(1, rings + 1):
        polar = np.radians(60.0) * ring / rings
        for s in range(sectors):
            azimuth = 2.0 * np.pi * s / sectors
            across = radius * np.sin(polar)
            height = radius * (1.0 - np.cos(polar))
            vertices.append((across * np.cos(azimuth), across * np.sin(azimuth), height))

    def index(ring, s):
        return 1 + (ring - 1) * sectors + s % sectors

    for s in range(sectors):  # the bottom fan, ccw seen from above (normals up, inward)
        faces.append((0, index(1, s), index(1, s + 1)))
    for ring in range(1, rings):
        for s in range(sectors):
            a, b = index(ring, s), index(ring, s + 1)
            c, d = index(ring + 1, s), index(ring + 1, s + 1)
            faces.append((a, c, d))
            faces.append((a, d, b))
    return np.array(vertices), faces


def tray(size: float = 0.1, height: float = 0.04, wall: float = 0.02, depth: float = 0.03):
    """A block ``size`` x ``size`` x ``height`` with a square pocket ``depth`` deep whose
    walls are ``wall`` thick: the pocket's four inner corners are concave 90-degree ridges."""
    outer = np.array([(0.0, 0.0), (size, 0.0), (size, size), (0.0, size)])  # ccw from above
    inner = wall + (size - 2 * wall) * outer / size
    floor = height - depth
    layers = [(outer, 0.0), (outer, height), (inner, height), (inner, floor)]
    vertices = np.vstack([np.column_stack([xy, np.full(4, z)]) for xy, z in layers])
    bottom, top, rim, pocket = 0, 4, 8, 12  # the first vertex of each layer
    faces = [(bottom, bottom + 2, bottom + 1), (bottom, bottom + 3, bottom + 2)]
    faces += [(pocket, pocket + 1, pocket + 2), (pocket, pocket + 2, pocket + 3)]
    for k in range(4):
        m = (k + 1) % 4
        faces += [(bottom + k, bottom + m, top + m), (bottom + k, top + m, top + k)]  # sides
        faces += [(top + k, top + m, rim + m), (top + k, rim + m, rim + k)]  # the rim
        faces += [(pocket + k, rim + k, rim + m), (pocket + k, rim + m, pocket + m)]  # walls
    return vertices, faces


def write_obj(path: Path, vertices: np.ndarray, faces: list, comment: str) -> None:
    lines = [f"# {comment}", "# written by tools/make_meshes.py (metres)"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, profile in PROFILES.items():
        vertices, faces = extrusion(profile)
        write_obj(OUT / f"{name}.obj", vertices, faces, f"{name}: profile {profile} along y")
    vertices, faces = bowl()
    write_obj(OUT / "bowl.obj", vertices, faces, "bowl: open spherical cap, normals inward")
    vertices, faces = tray()
    write_obj(OUT / "tray.obj", vertices, faces, "tray: a block with a square pocket")


if __name__ == "__main__":
    main()
