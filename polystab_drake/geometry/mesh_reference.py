"""Reference computations over every triangle of a mesh, independent of the compiled index
(`_mesh_kernels`): the distance from a point to each triangle and the generalized winding
number, the checks `MeshPart`'s queries are tested against (and `MeshPart` uses the winding
number to tell apart the shells of a solid)."""

import numpy as np


def BruteForceDistance(vertices, triangles, point) -> np.ndarray:
    """The distance from one point (3,) to every triangle (T,), computed otherwise than the
    compiled index (`_mesh_kernels`): the plane's foot when it falls inside the triangle, else the
    nearest of the three edges (each a clamped segment projection)."""
    a, b, c = (vertices[triangles[:, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    height = np.einsum("ij,ij->i", point - a, normal)
    foot = point - height[:, None] * normal
    inside = np.ones(len(a), dtype=bool)
    for u, v in ((a, b), (b, c), (c, a)):
        inside &= np.einsum("ij,ij->i", np.cross(v - u, foot - u), normal) >= 0
    best = np.where(inside, np.abs(height), np.inf)
    for u, v in ((a, b), (b, c), (c, a)):
        edge = v - u
        t = np.clip(
            np.einsum("ij,ij->i", point - u, edge) / np.einsum("ij,ij->i", edge, edge), 0, 1
        )
        best = np.minimum(best, np.linalg.norm(point - (u + t[:, None] * edge), axis=1))
    return best


def WindingNumbers(vertices, triangles, points) -> np.ndarray:
    """The generalized winding number of a closed mesh around points (N, 3): 1 inside, 0
    outside (Van Oosterom and Strackee's solid angles over 4 pi), to check containment."""
    result = np.empty(len(points))
    a0, b0, c0 = (vertices[triangles[:, k]] for k in range(3))
    for n, point in enumerate(points):
        a, b, c = a0 - point, b0 - point, c0 - point
        la, lb, lc = (np.linalg.norm(v, axis=1) for v in (a, b, c))
        numerator = np.einsum("ij,ij->i", a, np.cross(b, c))
        denominator = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", b, c) * la
            + np.einsum("ij,ij->i", c, a) * lb
        )
        result[n] = np.sum(np.arctan2(numerator, denominator)) / (2.0 * np.pi)
    return result
