"""Any fully actuated arm from a URDF or SDFormat file: resolve, parse, actuate, weld.

Robot descriptions in the wild differ from ours; each difference is supported or named
(docs/arms.md):

- one material name defined more than once (xacro output): identical robot-level definitions
  merged, conflicting ones (another colour or texture) a named error; a visual's own
  definition of another look renamed (`_ResolveMaterials`);
- no ``<transmission>`` (Drake then adds no actuator): every 1-DOF joint without an
  actuator gets one, its effort limit from the joint's ``<limit effort=...>`` (none: no limit);
- transmissions in another order than the joints' velocities (``so101.urdf``): reordered,
  so the actuators follow the velocities (B = I: a torque in velocity order drives the
  joint it is computed for); a ``<transmission>`` of a joint the file does not have (an arm
  cut out of a robot, ``talos_left_arm.urdf``): dropped;
- continuous joints: revolute joints without position limits, supported;
- fixed joints and extra links (flanges, tool frames): supported;
- gripper fingers and mimic joints: a mimic joint cannot be simulated by Drake's continuous
  plant, so it is a named error unless listed in ``weld_joints`` (welded at zero); a
  ``<mimic>`` on a fixed joint couples nothing and is dropped;
- ball or floating joints: a named error (the arm must be a chain of 1-DOF joints);
- visual meshes Drake's Meshcat cannot draw (``.stl``): listed, so the user knows why a link
  is invisible;
- missing inertias: checked after the plant is finalized (`CheckMassMatrix`);
- collision geometry: dropped (the plant is contact-free; Drake cannot take .stl collision
  meshes anyway).

Package URIs: ``package://polystab_drake/models/...`` is our models folder;
``package://polystab_arm/...`` our arm's own package; ``package://example-robot-data/...``
the PyPI package of that name (the ``[arms]`` extra), when installed.
"""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from polystab_drake.arm import ConfigureParser
from polystab_drake.packages import (  # ExampleRobotDataRoot: re-exported for our callers
    AddExampleRobotData,
    ExampleRobotDataRoot,  # noqa: F401
    PackageError,
    ResolvePackageUri,
)

MESHCAT_MESH_SUFFIXES = (".obj", ".gltf", ".glb", ".dae")


class ArmModelError(ValueError):
    """A robot description cannot be used as a fully actuated arm; the message says why."""


@dataclass
class ArmModel:
    """What the factory needs of a loaded arm."""

    model_instance: object
    end_effector_frame: object
    end_effector_offset: np.ndarray  # p_FE (3,)
    joint_names: list[str]  # the actuated joints, in velocity order
    added_actuators: list[str] = field(default_factory=list)  # joints we actuated
    undrawable_visuals: list[str] = field(default_factory=list)  # links with .stl visuals


def ConfigurePackages(parser: Parser) -> None:
    """Registers our arm's package and, when installed, ``example-robot-data``."""
    ConfigureParser(parser)
    AddExampleRobotData(parser.package_map())


def ResolveModelFile(filename: str, source_directory: str | Path, parser: Parser) -> Path:
    """The model file's path: ``package://`` URIs through the parser's package map
    (``package://polystab_drake/`` is our package), other paths relative to the scenario's
    folder.

    Raises:
        ArmModelError: the file does not exist or the package is unknown.
    """
    if filename.startswith("package://"):
        try:
            return ResolvePackageUri(filename, parser.package_map())
        except PackageError as error:
            raise ArmModelError(str(error)) from error
    path = Path(filename)
    if not path.is_absolute():
        path = Path(source_directory or ".") / path
    if not path.is_file():
        raise ArmModelError(f"model file {filename} does not exist (looked for {path})")
    return path


def _PerturbInertia(root, inertia_perturbation: dict) -> None:
    """Each named link's mass and rotational inertia times its scale, and its centre of mass
    moved by its offset (link frame; the inertia about the centre of mass is kept)."""
    links = {link.get("name"): link for link in root.iter("link")}
    for name, (scale, offset) in inertia_perturbation.items():
        inertial = links[name].find("inertial")
        if inertial is None:
            continue
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", repr(float(mass.get("value")) * scale))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for key, value in inertia.attrib.items():
                inertia.set(key, repr(float(value) * scale))
        origin = inertial.find("origin")
        if origin is None:
            origin = ElementTree.SubElement(inertial, "origin", {"xyz": "0 0 0"})
        xyz = np.fromstring(origin.get("xyz", "0 0 0"), sep=" ") + np.asarray(offset, float)
        origin.set("xyz", " ".join(repr(float(x)) for x in xyz))


def _MaterialLook(material) -> tuple:
    """A material definition as (rgba floats or None, texture file or None)."""
    color, texture = material.find("color"), material.find("texture")
    rgba = None
    if color is not None:
        try:
            rgba = tuple(float(x) for x in color.get("rgba", "").split())
        except ValueError:
            rgba = color.get("rgba")
    return rgba, None if texture is None else texture.get("filename")


def _DescribeLook(look) -> str:
    rgba, texture = look
    parts = [] if rgba is None else [f"colour {' '.join(f'{x:g}' for x in rgba)}"]
    parts += [] if texture is None else [f"texture {texture}"]
    return " and ".join(parts) or "no colour"


def _ResolveMaterials(root, path: Path) -> None:
    """One look per material name, as Drake's parser demands ("Material '...' was
    previously defined"):

    - the robot-level table: a definition repeating an earlier one of the same name and look
      (xacro writes one per macro call) is removed; one of another look is an error, as in
      ROS's parser;
    - inside a ``<visual>``, a definition is that visual's own colour or texture (ROS draws it
      so): one whose name already has another look is renamed ``name_2``, ``name_3``, ... (the
      Kinova arm defines "carbon_fiber" in two colours); a reference to a name the file
      never defines is dropped (the visual gets the default colour).

    Raises:
        ArmModelError: two robot-level definitions of one name differ in colour or texture.
    """
    looks = {}
    for material in list(root.findall("material")):
        name, look = material.get("name"), _MaterialLook(material)
        if name not in looks:
            looks[name] = look
        elif look == looks[name]:
            root.remove(material)
        else:
            raise ArmModelError(
                f"{path.name}: material {name!r} is defined twice with different looks "
                f"({_DescribeLook(looks[name])}, then {_DescribeLook(look)}); rename one"
            )
    names = {material.get("name") for material in root.iter("material")}
    for visual in root.iter("visual"):
        for material in visual.findall("material"):
            if material.find("color") is None and material.find("texture") is None:
                continue  # a reference to a defined material
            name, look = material.get("name"), _MaterialLook(material)
            if not name or looks.setdefault(name, look) == look:
                continue  # unnamed (Drake keeps no table entry), or the name's look
            count = 2
            while f"{name}_{count}" in names and looks.get(f"{name}_{count}") != look:
                count += 1
            material.set("name", f"{name}_{count}")
            names.add(f"{name}_{count}")
            looks[f"{name}_{count}"] = look
    for visual in root.iter("visual"):
        for material in visual.findall("material"):
            if material.get("name") not in looks and not len(material):
                visual.remove(material)  # names a material never defined: Drake's default


def _PreprocessUrdf(
    path: Path, weld_joints: list[str], inertia_perturbation: dict | None = None
) -> tuple[str, dict, list[str]]:
    """(URDF text with one look per material name, `weld_joints` fixed, relative mesh paths
    made absolute and the links' inertia perturbed, effort limits by joint, links whose
    visuals Meshcat cannot draw)."""
    try:
        root = ElementTree.fromstring(path.read_text())
    except (ElementTree.ParseError, UnicodeDecodeError) as error:
        raise ArmModelError(f"{path} is not a URDF file: {error}") from error
    if root.tag != "robot":
        raise ArmModelError(f"{path} is not a URDF file: its root element is <{root.tag}>")
    _ResolveMaterials(root, path)
    joints = {joint.get("name"): joint for joint in root.iter("joint") if joint.get("type")}
    unknown = [name for name in weld_joints if name not in joints]
    if unknown:
        raise ArmModelError(
            f"arm.weld_joints: {', '.join(unknown)} not in {path.name}; its joints: "
            f"{', '.join(joints)}"
        )
    for name in weld_joints:
        joint = joints[name]
        joint.set("type", "fixed")
        for child in list(joint):
            if child.tag in ("mimic", "limit", "axis", "dynamics", "safety_controller"):
                joint.remove(child)
    for joint in joints.values():  # Drake ignores them, with a warning per joint
        for child in joint.findall("safety_controller"):
            joint.remove(child)
    for transmission in list(root.iter("transmission")):
        names = [j.get("name") for j in transmission.iter("joint")]
        # welded, or not in the file (an arm cut out of a robot keeps its first joint's)
        if any(name in weld_joints or name not in joints for name in names):
            root.remove(transmission)
    for name, joint in joints.items():
        mimic = joint.find("mimic")
        if mimic is not None and joint.get("type") == "fixed":
            joint.remove(mimic)  # a fixed joint moves with nothing; Drake rejects the tag
        elif mimic is not None:
            raise ArmModelError(
                f"{path.name}: joint {name} mimics joint {mimic.get('joint')}; Drake's "
                f"continuous plant cannot couple joints: weld both (arm.weld_joints: "
                f"[{mimic.get('joint')}, {name}])"
            )
    efforts = {}
    for name, joint in joints.items():
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") not in (None, "", "0", "0.0"):
            efforts[name] = float(limit.get("effort"))
    # Collision geometry plays no part here (the plant is contact-free: the surface is the
    # controller's), and Drake rejects .stl collision meshes (no convex hull of them).
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)
    undrawable = []
    for link in root.iter("link"):
        for visual in link.iter("visual"):
            for mesh in visual.iter("mesh"):
                name = mesh.get("filename", "")
                if not name.lower().endswith(MESHCAT_MESH_SUFFIXES):
                    undrawable.append(f"{link.get('name')} ({Path(name).name})")
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((path.parent / name).resolve()))
    if inertia_perturbation:
        _PerturbInertia(root, inertia_perturbation)
    return ElementTree.tostring(root, encoding="unicode"), efforts, undrawable


def _VelocityOrder(text: str, base_frame: str) -> list[str]:
    """The URDF's 1-DOF joints in the order of their velocities, read from a scratch plant of
    the text (no scene graph: no geometry is loaded), its base welded as `AddArmFromFile`
    welds it; empty if that plant cannot be built (the real parse then names the error)."""
    scratch = MultibodyPlant(0.0)
    parser = Parser(scratch)
    ConfigurePackages(parser)
    try:
        (instance,) = parser.AddModelsFromString(text, "urdf")
        if scratch.HasFrameNamed(base_frame, instance):
            base = scratch.GetFrameByName(base_frame, instance)
            if not _JointsToWorld(scratch, instance, base):
                scratch.WeldFrames(scratch.world_frame(), base)
        scratch.Finalize()
    except (RuntimeError, ValueError):
        return []
    joints = [scratch.get_joint(index) for index in scratch.GetJointIndices(instance)]
    joints = sorted(joints, key=lambda joint: joint.velocity_start())
    return [joint.name() for joint in joints if joint.num_velocities() == 1]


def _JointsToWorld(plant: MultibodyPlant, instance, base) -> list:
    """The model's joints from the world to the `base` frame's body (the file welds it)."""
    joints = [plant.get_joint(index) for index in plant.GetJointIndices(instance)]
    return [
        joint
        for joint in joints
        if joint.parent_body().index() == plant.world_body().index()
        and joint.child_body().index() == base.body().index()
    ]


def _TransmissionsInOrder(text: str, order: list[str]) -> tuple[str, list[str]]:
    """(URDF text, joints given a transmission): one ``<transmission>`` per joint of `order`,
    in that order, each joint's own kept, a SimpleTransmission added where there is none.

    With `order` the velocity order the plant's actuators follow it (Drake numbers them in
    the file's transmission order, which need not be the velocities': so101.urdf lists its
    transmissions tip first), so B = I and a torque computed in velocity order drives the
    joint it is computed for; and a joint without a transmission, for which Drake adds no
    actuator, gets one, its effort limit from its ``<limit effort>``."""
    root = ElementTree.fromstring(text)
    own = {}
    for transmission in root.findall("transmission"):
        names = [joint.get("name") for joint in transmission.findall("joint")]
        if len(names) == 1 and names[0] in order:
            own[names[0]] = transmission
            root.remove(transmission)
    added = []
    for name in order:
        transmission = own.get(name)
        if transmission is None:
            added.append(name)
            transmission = ElementTree.Element("transmission", {"name": f"{name}_transmission"})
            kind = ElementTree.SubElement(transmission, "type")
            kind.text = "transmission_interface/SimpleTransmission"
            joint = ElementTree.SubElement(transmission, "joint", {"name": name})
            interface = ElementTree.SubElement(joint, "hardwareInterface")
            interface.text = "hardware_interface/EffortJointInterface"
            motor = ElementTree.SubElement(transmission, "actuator", {"name": f"{name}_actuator"})
            ElementTree.SubElement(motor, "mechanicalReduction").text = "1"
        root.append(transmission)
    return ElementTree.tostring(root, encoding="unicode"), added


def AddArmFromFile(
    plant: MultibodyPlant,
    filename: str,
    *,
    file_format: str = "urdf",
    end_effector_frame: str,
    end_effector_offset=(0.0, 0.0, 0.0),
    base_frame: str,
    X_WB: RigidTransform | None = None,
    weld_joints=(),
    source_directory: str | Path = ".",
    inertia_perturbation: dict | None = None,
) -> ArmModel:
    """Parses an arm into `plant` (not yet finalized), welds its base to the world and
    actuates every 1-DOF joint. Returns the `ArmModel`.

    `inertia_perturbation` (link name -> (scale, centre-of-mass offset)) rewrites the links'
    inertia before parsing: the simulated arm of a model-mismatch study (URDF only).

    Raises:
        ArmModelError: naming the problem (the file, a frame with the list of frames, a
            mimic or ball joint, a parse error's first line).
    """
    parser = Parser(plant)
    ConfigurePackages(parser)
    path = ResolveModelFile(filename, source_directory, parser)
    weld_joints = list(weld_joints)
    efforts: dict = {}
    undrawable: list[str] = []
    added: list[str] = []  # joints we actuated
    order: list[str] = []  # the 1-DOF joints in velocity order, when known before Finalize
    if file_format == "urdf":
        text, efforts, undrawable = _PreprocessUrdf(path, weld_joints, inertia_perturbation)
        order = _VelocityOrder(text, base_frame)
        text, added = _TransmissionsInOrder(text, order)
    elif weld_joints or inertia_perturbation:
        raise ArmModelError("arm.weld_joints and mass errors are supported for URDF arms only")
    try:
        if file_format == "urdf":
            (instance,) = parser.AddModelsFromString(text, "urdf")
        else:
            (instance,) = parser.AddModels(str(path))
    except RuntimeError as error:
        first = str(error).strip().splitlines()[0] if str(error).strip() else "parse error"
        raise ArmModelError(f"{path.name} cannot be parsed: {first}") from error
    except ValueError as error:  # one model instance expected
        raise ArmModelError(f"{path.name}: expected one robot model ({error})") from error

    frames = [plant.get_frame(index) for index in plant.GetFrameIndices(instance)]
    frame_names = [frame.name() for frame in frames]

    def FrameNamed(name: str, key: str):
        if not plant.HasFrameNamed(name, instance):
            raise ArmModelError(
                f"{key}: no frame {name!r} in {path.name}; its frames: {', '.join(frame_names)}"
            )
        return plant.GetFrameByName(name, instance)

    base = FrameNamed(base_frame, "arm.base_frame")
    end_effector = FrameNamed(end_effector_frame, "arm.end_effector_frame")
    joints = [plant.get_joint(index) for index in plant.GetJointIndices(instance)]
    welded_to_world = _JointsToWorld(plant, instance, base)
    if welded_to_world:
        if X_WB is not None and not X_WB.IsExactlyIdentity():
            raise ArmModelError(
                f"arm.base_pose: {path.name} welds {base_frame} to the world already (joint "
                f"{welded_to_world[0].name()}): move the part with task_frame instead"
            )
    else:
        plant.WeldFrames(plant.world_frame(), base, X_WB if X_WB is not None else RigidTransform())
    # GetJointActuatorIndices(model_instance) is empty before Finalize: filter all of them.
    actuated = {
        plant.get_joint_actuator(index).joint().index()
        for index in plant.GetJointActuatorIndices()
        if plant.get_joint_actuator(index).model_instance() == instance
    }
    names = []
    for joint in joints:
        if joint.num_velocities() == 0:
            continue
        if joint.num_velocities() > 1:
            raise ArmModelError(
                f"{path.name}: joint {joint.name()} is a {joint.type_name()} joint; the arm "
                "must be a chain of 1-DOF (revolute, continuous or prismatic) joints"
            )
        names.append(joint.name())
        if joint.index() not in actuated:
            effort = efforts.get(joint.name(), np.inf)
            plant.AddJointActuator(f"{joint.name()}_actuator", joint, effort)
            added.append(joint.name())
    return ArmModel(
        model_instance=instance,
        end_effector_frame=end_effector,
        end_effector_offset=np.asarray(end_effector_offset, dtype=float),
        joint_names=order or names,
        added_actuators=added,
        undrawable_visuals=undrawable,
    )


def CheckMassMatrix(plant: MultibodyPlant, plant_context, model_instance) -> None:
    """Raises `ArmModelError` naming the massless links if M(q) is not positive definite
    (a URDF link without ``<inertial>`` gets no mass)."""
    M = plant.CalcMassMatrix(plant_context)
    eigenvalues = np.linalg.eigvalsh(0.5 * (M + M.T))
    if eigenvalues[0] > 1e-12 * max(1.0, eigenvalues[-1]):
        return
    massless = [
        plant.get_body(index).name()
        for index in plant.GetBodyIndices(model_instance)
        if plant.get_body(index).default_mass() == 0.0
    ]
    raise ArmModelError(
        f"the arm's mass matrix is singular (smallest eigenvalue {eigenvalues[0]:.2e}): links "
        f"without mass or inertia: {', '.join(massless) or 'none found'} (give them <inertial>)"
    )
