"""Shared paths: the repository, its scenario files (`DIAGRAMS`) and notebooks (`NOTEBOOKS`),
and the `diagrams_dir` fixture. Nothing Drake is built here: each test module builds its own.

The suite runs on pytest-xdist's workers (pyproject's addopts: `-n auto --dist loadgroup`):
the tests of a module that use one of its module-scoped fixtures (a simulation, a built
diagram) form one group, run by one worker, so that fixture is made once, not once per worker.
"""

from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[1]
DIAGRAMS = REPOSITORY / "diagrams"
NOTEBOOKS = REPOSITORY / "notebooks"


@pytest.fixture(scope="session")
def diagrams_dir() -> Path:
    return DIAGRAMS


def pytest_collection_modifyitems(items):
    for item in items:
        fixtures = getattr(item, "_fixtureinfo", None)  # None: not a Python test function
        if fixtures is None:
            continue
        if any(
            definitions and definitions[-1].scope == "module"
            for definitions in fixtures.name2fixturedefs.values()
        ):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__))
