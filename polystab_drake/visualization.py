"""Meshcat drawing: the arm, the polytope (translucent), the selected facet, the trail.

A Meshcat recording animates transforms and properties only, not new geometry, so the facet
highlight is pre-created (one object per facet for small parts, a marker disk for large ones)
and switched with `visible` or moved with a transform; the trail is drawn after the run as
segments whose `visible` switches on at their time in the recording.

Framing: the default camera looks at the arm and the part together (`FrameCamera`), and a
part much larger than the arm's work (the 2 m boxes whose one facet is the plane of the
plane_* scenarios) is drawn as a finite patch around the work (`DisplayPatches`): the facets
clipped to a box around the arm, the artificial faces of that box left out.
"""

from __future__ import annotations

import logging
import weakref
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatParams, MeshcatVisualizer, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import LeafSystem

from polystab_drake.geometry import MeshPart, Polytope, PolytopeError
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE, UnpackFacet
from polystab_drake.systems.task_kinematics import TaskKinematicsCalculator

ROOT = "/polystab"
TASK = f"{ROOT}/task_frame"
POLYTOPE_RGBA = Rgba(0.35, 0.55, 0.85, 0.25)
PATCH_RGBA = Rgba(0.35, 0.55, 0.85, 0.45)
EDGE_RGBA = Rgba(0.1, 0.2, 0.4, 1.0)
HIGHLIGHT_RGBA = Rgba(1.0, 0.55, 0.1, 0.7)
TRAIL_RGBA = Rgba(0.85, 0.1, 0.1, 1.0)
PATH_RGBA = Rgba(0.1, 0.65, 0.2, 1.0)
TARGET_RGBA = Rgba(0.1, 0.65, 0.2, 1.0)
# Up to this many facets each facet gets a highlight object of its own.
MAX_PER_FACET_HIGHLIGHTS = 64
# A part whose size exceeds this many times the arm's is drawn as a patch around the arm.
LARGE_PART_RATIO = 2.0
# The patch: the arm's bounding box (task frame) grown by this much on every side (m).
WORK_MARGIN = 0.1
# The camera frames the arm's bodies from this one on (0 is the pedestal's base, 2 the
# shoulder, 3 the elbow) together with the part: the forearm and the tool at the part.
FRAMED_BODIES_FROM = 3
# The arm each Meshcat draws (set by `AddVisualization`), for `DrawTrail` to frame the run's
# end: viewer-side bookkeeping, dropped with the Meshcat; the simulation never reads it.
_ARM_PLANTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
# Meshcat's default camera: vertical field of view (degrees).
CAMERA_FOV_DEGREES = 75.0


@contextmanager
def _QuietDrake():
    """Drake's INFO messages (the Meshcat URL among them) silenced for the block."""
    drake_logger = logging.getLogger("drake")
    level = drake_logger.level
    drake_logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        drake_logger.setLevel(level)


def StartLocalMeshcat(*, announce: bool = False) -> Meshcat:
    """A Meshcat server on localhost only, on a free port (for recordings and tests).

    With `announce` False (the default, for recordings written headless) Drake does not
    print the server's URL: nobody will connect to it, and it is gone when the run ends.
    Notebooks and live viewing pass ``announce=True`` (or print ``meshcat.web_url()``).
    """
    if announce:
        return Meshcat(MeshcatParams(host="localhost", port=0))
    with _QuietDrake():
        return Meshcat(MeshcatParams(host="localhost", port=0))


def FacetTriangles(polytope: Polytope, facets=None) -> np.ndarray:
    """Fan triangulation (T x 3 vertex indices) of the given facets (default: all)."""
    facets = range(polytope.num_facets) if facets is None else facets
    triangles = []
    for i in facets:
        loop = np.asarray(polytope.facet_vertices(i))
        triangles.extend((loop[0], loop[k], loop[k + 1]) for k in range(1, len(loop) - 1))
    return np.asarray(triangles, dtype=np.int32).reshape(-1, 3)


# ------------------------------------------------------------------------------- framing


def ArmPointsInWorld(plant, q=None, end_effector=None) -> np.ndarray:
    """(B, 3) the origins of the arm's bodies and the end-effector point in the world, at `q`
    (default: the plant's default positions, the scenario's start); `end_effector` is
    (frame, point in it), by default our arm's end-effector frame if the plant has one."""
    from pydrake.multibody.tree import BodyIndex

    from polystab_drake.arm import END_EFFECTOR_FRAME

    context = plant.CreateDefaultContext()
    if q is not None:
        plant.SetPositions(context, np.asarray(q, dtype=float))
    points = [
        plant.get_body(BodyIndex(index)).EvalPoseInWorld(context).translation()
        for index in range(1, plant.num_bodies())  # body 0 is the world
    ]
    if end_effector is None and plant.HasFrameNamed(END_EFFECTOR_FRAME):
        end_effector = (plant.GetFrameByName(END_EFFECTOR_FRAME), np.zeros(3))
    if end_effector is not None:
        points.append(TaskKinematicsCalculator(plant, *end_effector).Position(context))
    return np.asarray(points)


def _ToTask(X_WT: RigidTransform, points_W: np.ndarray) -> np.ndarray:
    return (X_WT.inverse().multiply(np.asarray(points_W, dtype=float).T)).T


def _ToWorld(X_WT: RigidTransform, points_T: np.ndarray) -> np.ndarray:
    return (X_WT.multiply(np.asarray(points_T, dtype=float).T)).T


def _MeshFacetTriangles(part: MeshPart, facet: int) -> np.ndarray:
    """(t, 3, 3) the corners of a `MeshPart` facet's triangles (counter-clockwise from the
    front)."""
    return part.vertices[part.triangles[part.TrianglesOf(facet)]]


def _DrawMeshPart(meshcat: Meshcat, part: MeshPart) -> None:
    """A non-convex part: its triangles, and its ridges (the triangle edges between two
    facets)."""
    meshcat.SetTriangleMesh(
        f"{TASK}/polytope/faces",
        np.asfortranarray(part.vertices.T),
        np.asfortranarray(part.triangles.T.astype(np.int32)),
        POLYTOPE_RGBA,
    )
    triangles = part.triangles
    edges = np.stack([triangles, np.roll(triangles, -1, axis=1)], axis=2).reshape(-1, 2)
    facets = np.repeat(part.triangle_facet, 3)
    key = np.sort(edges, axis=1)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    # An edge is on a ridge when the facets of its triangles differ (or it is a border).
    low = np.full(len(first), np.iinfo(np.int64).max)
    high = np.full(len(first), -1)
    np.minimum.at(low, inverse, facets)
    np.maximum.at(high, inverse, facets)
    count = np.bincount(inverse, minlength=len(first))
    ridge = key[first][(low != high) | (count == 1)]
    meshcat.SetLineSegments(
        f"{TASK}/polytope/ridges",
        np.asfortranarray(part.vertices[ridge[:, 0]].T),
        np.asfortranarray(part.vertices[ridge[:, 1]].T),
        1.0,
        EDGE_RGBA,
    )


def DisplayPatches(polytope: Polytope, work_T: np.ndarray | None = None) -> dict[int, np.ndarray]:
    """{facet: (k, 3) polygon (task frame, counter-clockwise from outside)} to draw.

    Every facet whole, unless the part is more than `LARGE_PART_RATIO` times the size of the
    work (`work_T`, points in the task frame: the arm at its start): then each facet is
    clipped to the work's bounding box grown by `WORK_MARGIN`, and facets outside it are
    left out, so a plane is a finite patch around the arm.
    """
    if isinstance(polytope, MeshPart):  # a non-convex part, drawn whole: its triangles
        return {
            i: _MeshFacetTriangles(polytope, i).reshape(-1, 3) for i in range(polytope.num_facets)
        }
    whole = {i: polytope.vertices[polytope.facet_vertices(i)] for i in range(polytope.num_facets)}
    if work_T is None or len(work_T) == 0:
        return whole
    lower = np.min(work_T, axis=0) - WORK_MARGIN
    upper = np.max(work_T, axis=0) + WORK_MARGIN
    part_size = np.ptp(polytope.vertices, axis=0).max()
    if part_size <= LARGE_PART_RATIO * np.ptp(work_T, axis=0).max():
        return whole
    eye = np.eye(3)
    normals = np.vstack([polytope.normals, eye, -eye])
    offsets = np.concatenate([polytope.offsets, -upper, lower])
    try:
        clipped = Polytope.from_halfspaces(normals, offsets)
    except PolytopeError:  # the box misses the part: draw it whole
        return whole
    patches = {}
    for j in range(clipped.num_facets):
        match = np.flatnonzero(
            (np.abs(polytope.normals @ clipped.normals[j] - 1.0) < 1e-9)
            & (np.abs(polytope.offsets - clipped.offsets[j]) < 1e-9)
        )
        if len(match):
            patches[int(match[0])] = clipped.vertices[clipped.facet_vertices(j)]
    return patches or whole


def CameraPose(points_W: np.ndarray, reach_W, facing_W=None) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, target) in the world that frames `points_W` (the arm and the
    part): seen from the side of the arm's reach (`reach_W`, the end-effector at the
    start; the arm's base is the world origin), on the side `facing_W` points to (the
    start facet's outward normal), from above, close enough that the points' bounding box
    fills the view."""
    points_W = np.asarray(points_W, dtype=float)
    low, high = points_W.min(axis=0), points_W.max(axis=0)
    target = 0.5 * (low + high)
    radius = max(0.5 * float(np.linalg.norm(high - low)), 0.05)
    along = np.array([reach_W[0], reach_W[1], 0.0])
    along = along / np.linalg.norm(along) if np.linalg.norm(along) > 1e-6 else np.array([1, 0, 0])
    side = np.array([-along[1], along[0], 0.0])
    if facing_W is not None and float(np.dot(side, facing_W)) > 1e-6:
        pass
    elif facing_W is not None and float(np.dot(side, facing_W)) < -1e-6:
        side = -side
    else:
        side = -side  # default: from the -y side of a part in front of the arm (+x)
    direction = side + 0.8 * along + 0.6 * np.array([0.0, 0.0, 1.0])
    direction /= np.linalg.norm(direction)
    distance = 0.9 * radius / np.sin(np.radians(CAMERA_FOV_DEGREES) / 2)
    return target + distance * direction, target


def FrameCamera(meshcat: Meshcat, points_W: np.ndarray, reach_W, facing_W=None) -> None:
    """Points Meshcat's default camera at `points_W` (see `CameraPose`)."""
    camera, target = CameraPose(points_W, reach_W, facing_W)
    meshcat.SetCameraPose(camera, target)


def _StartFacing(polytope: Polytope, X_WT: RigidTransform, end_effector_T) -> np.ndarray:
    facet = polytope.nearest_facet(np.asarray(end_effector_T, dtype=float))[0]
    return X_WT.rotation().multiply(polytope.normals[facet])


def _ScenePoints(polytope, X_WT, patches, arm_W) -> np.ndarray:
    """What the camera frames: the drawn part and the arm from its elbow on (the upper
    arm and the pedestal may leave the view)."""
    part_W = _ToWorld(X_WT, np.vstack(list(patches.values())))
    return np.vstack([part_W, arm_W[FRAMED_BODIES_FROM:]])


# ------------------------------------------------------------------------------- drawing


def DrawPolytope(
    meshcat: Meshcat, polytope: Polytope, X_WT: RigidTransform, patches=None
) -> dict[int, np.ndarray]:
    """The polytope, translucent, with its edges, in the task frame; `patches` (from
    `DisplayPatches`, default every facet whole) are the polygons drawn. Returns them."""
    patches = DisplayPatches(polytope) if patches is None else patches
    if isinstance(polytope, MeshPart):
        meshcat.SetTransform(TASK, X_WT)
        _DrawMeshPart(meshcat, polytope)
        return patches
    clipped = len(patches) < polytope.num_facets or any(
        len(loop) != len(polytope.facet_vertices(i)) for i, loop in patches.items()
    )
    meshcat.SetTransform(TASK, X_WT)
    if not clipped:
        meshcat.SetTriangleMesh(
            f"{TASK}/polytope/faces",
            np.asfortranarray(polytope.vertices.T),
            np.asfortranarray(FacetTriangles(polytope).T),
            POLYTOPE_RGBA,
        )
        if polytope.num_facets <= 5000:
            ridges = np.asarray(polytope.ridges)
            ends = ridges[:, -2:] if ridges.shape[1] > 2 else ridges
            start = np.asfortranarray(polytope.vertices[ends[:, 0]].T)
            end = np.asfortranarray(polytope.vertices[ends[:, 1]].T)
            meshcat.SetLineSegments(f"{TASK}/polytope/ridges", start, end, 1.0, EDGE_RGBA)
        return patches
    vertices, triangles, starts, ends = _PolygonMesh(patches.values())
    meshcat.SetTriangleMesh(
        f"{TASK}/polytope/faces",
        np.asfortranarray(vertices.T),
        np.asfortranarray(triangles.T),
        PATCH_RGBA,
    )
    meshcat.SetLineSegments(
        f"{TASK}/polytope/ridges",
        np.asfortranarray(starts.T),
        np.asfortranarray(ends.T),
        1.0,
        EDGE_RGBA,
    )
    return patches


def _PolygonMesh(loops, lift=None):
    """(vertices, fan triangles, edge starts, edge ends) of polygons; each lifted by `lift`
    along its own normal if given."""
    vertices, triangles, starts, ends = [], [], [], []
    for loop in loops:
        loop = np.asarray(loop, dtype=float)
        if lift is not None:
            normal = np.cross(loop[1] - loop[0], loop[2] - loop[0])
            loop = loop + lift * normal / np.linalg.norm(normal)
        base = sum(len(v) for v in vertices)
        vertices.append(loop)
        triangles.extend((base, base + k, base + k + 1) for k in range(1, len(loop) - 1))
        starts.append(loop)
        ends.append(np.roll(loop, -1, axis=0))
    return (
        np.vstack(vertices),
        np.asarray(triangles, dtype=np.int32).reshape(-1, 3),
        np.vstack(starts),
        np.vstack(ends),
    )


class FacetHighlighter(LeafSystem):
    """Highlights the selected facet in Meshcat, live and in recordings.

    .. pydrake_system::

        name: FacetHighlighter
        input_ports:
        - facet
    """

    def __init__(self, meshcat: Meshcat, polytope: Polytope, publish_period: float, patches=None):
        super().__init__()
        self._meshcat = meshcat
        self._polytope = polytope
        self._patches = DisplayPatches(polytope) if patches is None else patches
        self._per_facet = polytope.num_facets <= MAX_PER_FACET_HIGHLIGHTS
        self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._Publish)
        self.DeclareInitializationPublishEvent(self._Initialize)
        # Which facet is drawn is a side effect on the viewer, not simulation state: it never
        # feeds back into the dynamics, so simulating twice still gives the same result.
        self._drawn = -1
        if self._per_facet:
            for i, loop in self._patches.items():
                if isinstance(polytope, MeshPart):  # its triangles, lifted off the facet
                    corners = _MeshFacetTriangles(polytope, i) + 1e-4 * polytope.normals[i]
                    vertices = corners.reshape(-1, 3)
                    triangles = np.arange(len(vertices), dtype=np.int32).reshape(-1, 3)
                else:
                    vertices, triangles, _, _ = _PolygonMesh([loop], lift=1e-4)
                meshcat.SetTriangleMesh(
                    self._Path(i),
                    np.asfortranarray(vertices.T),
                    np.asfortranarray(triangles.T),
                    HIGHLIGHT_RGBA,
                )
                meshcat.SetProperty(self._Path(i), "visible", False)
        else:
            # A disk on the selected facet, large enough to see on a part of thousands of
            # tiny facets (3 % of the part's size at least).
            size = float(np.sqrt(np.median(polytope.facet_areas)))
            part = float(np.ptp(polytope.vertices, axis=0).max())
            radius = max(0.6 * size, 0.03 * part)
            meshcat.SetObject(
                f"{TASK}/selected_facet/disk", Cylinder(radius, 0.15 * radius), HIGHLIGHT_RGBA
            )

    def _Path(self, facet: int) -> str:
        return f"{TASK}/selected_facet/{facet}"

    def _Initialize(self, context):
        self._drawn = -1
        self._Publish(context)

    def _Publish(self, context):
        facet = UnpackFacet(self._facet_port.Eval(context)).index
        if facet == self._drawn:
            return
        t = context.get_time()
        if self._per_facet:
            if self._drawn in self._patches:
                self._meshcat.SetProperty(self._Path(self._drawn), "visible", False, t)
            if facet in self._patches:
                self._meshcat.SetProperty(self._Path(facet), "visible", True, t)
        else:
            normal = self._polytope.normals[facet]
            centroid = self._polytope.facet_centroids[facet]
            # Drake's Cylinder's axis is z: rotate z onto the facet's normal.
            X = RigidTransform(RotationMatrix.MakeFromOneVector(normal, 2), centroid)
            self._meshcat.SetTransform(f"{TASK}/selected_facet", X, t)
        self._drawn = facet

    def get_facet_input_port(self):
        return self._facet_port


def AddVisualization(
    builder, scene_graph, meshcat, polytope, X_WT, facet_output, period, end_effector=None
):
    """Adds the arm's MeshcatVisualizer, draws the polytope (a patch around the arm if it is
    much larger than the arm's work), highlights the facet, and frames the camera on the
    arm and the part (and the `end_effector`, see `ArmPointsInWorld`)."""
    meshcat.Delete(ROOT)
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
    plant = builder.GetSubsystemByName("plant")
    _ARM_PLANTS[meshcat] = (plant, end_effector)
    arm_W = ArmPointsInWorld(plant, end_effector=end_effector)
    patches = DisplayPatches(polytope, _ToTask(X_WT, arm_W[FRAMED_BODIES_FROM:]))
    DrawPolytope(meshcat, polytope, X_WT, patches)
    FrameCamera(
        meshcat,
        _ScenePoints(polytope, X_WT, patches, arm_W),
        arm_W[-1],
        _StartFacing(polytope, X_WT, _ToTask(X_WT, arm_W[-1:])[0]),
    )
    highlighter = builder.AddNamedSystem(
        "facet_highlighter",
        FacetHighlighter(meshcat, polytope, max(period, 1.0 / 64), patches),
    )
    builder.Connect(facet_output, highlighter.get_facet_input_port())


def _SetTube(meshcat, path, start, end, radius, rgba) -> None:
    """A cylinder of `radius` from `start` to `end` (task frame)."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        meshcat.SetObject(path, Sphere(radius), rgba)
        meshcat.SetTransform(path, RigidTransform(start))
        return
    meshcat.SetObject(path, Cylinder(radius, length), rgba)
    rotation = RotationMatrix.MakeFromOneVector(axis / length, 2)
    meshcat.SetTransform(path, RigidTransform(rotation, 0.5 * (start + end)))


def _Polyline(meshcat, path, points, radius, rgba, max_pieces=120) -> None:
    points = np.asarray(points, dtype=float)
    if len(points) > max_pieces + 1:
        points = points[np.linspace(0, len(points) - 1, max_pieces + 1).round().astype(int)]
    for k in range(len(points) - 1):
        _SetTube(meshcat, f"{path}/{k}", points[k], points[k + 1], radius, rgba)


def _ReferencePoints(log) -> np.ndarray | None:
    """(K, 3) what the end-effector is asked to follow (task frame): the path, the tracking
    reference, or the target point; None for damped motion."""
    from polystab_drake import scenarios as schema

    config = log.scenario.tangential
    if log.path is not None:
        points = log.path.Sample()
        return np.vstack([points, points[:1]])
    if log.reference is not None:
        return log.reference.Positions(log.time)
    if isinstance(config, schema.Tracking):
        start = np.asarray(config.start, dtype=float)
        return start + np.outer(log.time, np.asarray(config.velocity, dtype=float))
    if isinstance(config, schema.PointTarget):
        return np.asarray(config.target, dtype=float)[None, :]
    return None


def DrawTrail(meshcat: Meshcat, log, X_WT: RigidTransform, recording: bool, segments: int = 200):
    """The end-effector's trail (red tubes that appear at their time in the recording), the
    path, reference or target it is asked to follow (green), and the camera framed on the
    arm, the drawn part and the trail."""
    points = log.end_effector
    plant, end_effector = _ARM_PLANTS.get(meshcat, (None, None))  # the run's arm
    if plant is not None and plant.num_positions() == log.q.shape[1]:
        arm_start = ArmPointsInWorld(plant, log.q[0], end_effector)
        arm_end = ArmPointsInWorld(plant, log.q[-1], end_effector)
    else:  # a Meshcat the factory did not draw in: frame the part and the trail
        arm_start = arm_end = np.zeros((0, 3))
    patches = DisplayPatches(log.polytope, _ToTask(X_WT, arm_start[FRAMED_BODIES_FROM:]))
    part_size = float(np.ptp(np.vstack(list(patches.values())), axis=0).max())
    radius = float(np.clip(0.008 * part_size, 1e-3, 3e-3))
    chunks = np.array_split(np.arange(len(points)), min(segments, max(1, len(points) - 1)))
    for k, chunk in enumerate(chunks):
        start = points[chunk[0]]
        end = points[min(chunk[-1] + 1, len(points) - 1)]
        path = f"{TASK}/trail/{k}"
        _SetTube(meshcat, path, start, end, radius, TRAIL_RGBA)
        if recording:
            meshcat.SetProperty(path, "visible", False, 0.0)
            meshcat.SetProperty(path, "visible", True, float(log.time[chunk[0]]))
    reference = _ReferencePoints(log)
    if reference is not None and len(reference) == 1:
        meshcat.SetObject(f"{TASK}/target", Sphere(3 * radius), TARGET_RGBA)
        meshcat.SetTransform(f"{TASK}/target", RigidTransform(reference[0]))
    elif reference is not None:
        _Polyline(meshcat, f"{TASK}/path", reference, 0.6 * radius, PATH_RGBA)
    # Frame the camera on the whole run: the arm at its start and end, the part, the trail.
    scene = np.vstack(
        [
            _ScenePoints(log.polytope, X_WT, patches, arm_start),
            arm_end[FRAMED_BODIES_FROM:],
            _ToWorld(X_WT, points),
        ]
    )
    FrameCamera(
        meshcat, scene, _ToWorld(X_WT, points[:1])[0], _StartFacing(log.polytope, X_WT, points[0])
    )


def SaveRecording(meshcat: Meshcat, html_path) -> Path:
    """Stops the recording and writes it as one self-contained HTML file."""
    meshcat.StopRecording()
    meshcat.PublishRecording()
    path = Path(html_path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(meshcat.StaticHtml())
    return path


# ------------------------------------------------------------------------------- notebooks


def IsHeadless() -> bool:
    """True when no one is watching: ``POLYSTAB_HEADLESS`` is set (the test suite sets it
    when it executes the notebooks)."""
    import os

    return bool(os.environ.get("POLYSTAB_HEADLESS"))


def NotebookMeshcat() -> Meshcat | None:
    """A live Meshcat for a notebook, its URL shown as a link (open it to watch the run);
    None when headless (`IsHeadless`): the run then only writes its recording."""
    if IsHeadless():
        return None
    meshcat = StartLocalMeshcat(announce=False)
    try:
        from IPython.display import HTML, display

        url = meshcat.web_url()
        display(HTML(f'Live view: <a href="{url}" target="_blank">{url}</a>'))
    except ImportError:  # not in IPython
        print(f"Live view: {meshcat.web_url()}")
    return meshcat


def ShowRecording(html_path, height: int = 480) -> None:
    """Shows the recording at `html_path` inline in a notebook (an iframe holding the whole
    self-contained page, so it plays with no server and no network); headless, prints a
    line naming the file."""
    path = Path(html_path)
    if IsHeadless():
        print(f"recording written to {path}")
        return
    import html as html_escape

    from IPython.display import HTML, display

    page = html_escape.escape(path.read_text(), quote=True)
    display(
        HTML(
            f'<iframe srcdoc="{page}" style="width: 100%; height: {height}px; border: 0"></iframe>'
            f"<div>recording: {html_escape.escape(str(path))}</div>"
        )
    )
