"""Where ``package://`` URIs point: ``package://polystab_drake/`` (our ``models/`` and
``diagrams/``), ``example-robot-data`` when installed (the ``[arms]`` extra), and Drake's own
packages. Standard library and pydrake only, so the schema (a mesh file's URI) and the arm's
model loader (a URDF's) share it without the schema loading any system."""

from __future__ import annotations

import site
import sys
from importlib.resources import files
from pathlib import Path

OUR_PACKAGE = "package://polystab_drake/"


class PackageError(ValueError):
    """A ``package://`` URI whose package is not installed or whose file does not exist."""


def ExampleRobotDataRoot() -> Path | None:
    """The ``example-robot-data`` package root (its package.xml's folder), or None."""
    candidates = [*site.getsitepackages(), site.getusersitepackages(), *sys.path]
    for folder in candidates:
        root = Path(folder) / "cmeel.prefix" / "share" / "example-robot-data"
        if (root / "package.xml").is_file():
            return root
    return None


def AddExampleRobotData(package_map) -> None:
    """Registers ``example-robot-data`` in a Drake `PackageMap` when it is installed."""
    root = ExampleRobotDataRoot()
    if root is not None and not package_map.Contains("example-robot-data"):
        package_map.Add("example-robot-data", str(root))


def ResolvePackageUri(uri: str, package_map=None) -> Path:
    """The file a ``package://`` URI names, through `package_map` (a Drake `PackageMap`;
    default: Drake's packages and ``example-robot-data``).

    Raises:
        PackageError: the package is unknown or the file does not exist."""
    if uri.startswith(OUR_PACKAGE):
        folder, _, rest = uri[len(OUR_PACKAGE) :].partition("/")
        if folder not in ("models", "diagrams"):
            raise PackageError(f"{uri}: our package holds models/ and diagrams/ only")
        path = Path(str(files(f"polystab_drake.{folder}"))) / rest
    else:
        if package_map is None:
            from pydrake.multibody.parsing import PackageMap

            package_map = PackageMap()
            AddExampleRobotData(package_map)
        package = uri[len("package://") :].split("/", 1)[0]
        if not package_map.Contains(package):
            hint = (
                " (pip install 'polystab_drake[arms]' installs it)"
                if package == "example-robot-data"
                else ""
            )
            raise PackageError(f"{uri}: package {package!r} is not installed{hint}")
        try:
            path = Path(package_map.ResolveUrl(uri))
        except RuntimeError as error:  # Drake's: no such file, or a package it cannot fetch
            try:
                root = Path(package_map.GetPath(package))
            except RuntimeError:
                reason = str(error).strip().splitlines()[0]
                raise PackageError(f"{uri}: {reason}") from None
            path = root / uri[len("package://") :].split("/", 1)[-1]
    if not path.is_file():
        raise PackageError(f"model file {uri} does not exist (looked for {path})")
    return path
