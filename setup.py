"""The wheel's packages, found rather than listed; the rest of the metadata is pyproject.toml's.

Three folders ship: ``polystab_drake/`` and, inside it, the repository's ``models/`` and
``diagrams/`` as ``polystab_drake.models`` and ``polystab_drake.diagrams`` (they stay at the
top of the repository, docs/design.md). Every subfolder of each is found (a new subpackage such
as ``polystab_drake/factory/``, or a data folder such as ``diagrams/sweeps/`` or a model's
``meshes/``), so nothing here or in pyproject.toml needs an edit when one is added;
pyproject.toml's ``package-data`` says which file types ship. setuptools' own
``[tool.setuptools.packages.find]`` cannot do this: it names a package after its folder, and
``models/`` must ship as ``polystab_drake.models``.
"""

from setuptools import find_namespace_packages, setup

ROOTS = {
    "polystab_drake": "polystab_drake",
    "polystab_drake.models": "models",
    "polystab_drake.diagrams": "diagrams",
}


def _Packages(name: str, folder: str) -> list[str]:
    """`name` and every subfolder of `folder` as its subpackage (bytecode caches left out)."""
    found = find_namespace_packages(folder, exclude=["__pycache__", "*.__pycache__"])
    return [name] + [f"{name}.{subpackage}" for subpackage in found]


setup(
    packages=[package for name, folder in ROOTS.items() for package in _Packages(name, folder)],
    package_dir=ROOTS,
)
