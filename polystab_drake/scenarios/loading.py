"""Loading: a scenario file (or text) -> a checked `Scenario`, and where a named scenario is.

A scenario is named by a path, by its bare name when shipped with the package
(``plane_point``, ``cube_path_lqr``), or by a package path
(``package://polystab_drake/diagrams/plane_point.yaml``). A bare name is a shipped file's stem
or the key of a scenario inside a shipped file that holds several (``cube_path_lqr`` is in
``cube_path.yaml``); every shipped scenario's name is unique. A file holding several scenarios
runs the one named by `scenario_name`, or, if none is given, the one whose key is the file's
stem (``cube_path.yaml`` -> ``cube_path``); a path that does not exist is an error, never a
silent fallback to a shipped file.
"""

import dataclasses as dc
import os
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from polystab_drake.scenarios.scenario import Scenario, ScenarioError
from polystab_drake.scenarios.validation import ValidateScenario

SCENARIO_SUFFIXES = (".yaml", ".yml")
PACKAGE_PREFIX = "package://polystab_drake/diagrams/"


def LoadScenario(
    *,
    filename: str | os.PathLike | None = None,
    data: str | None = None,
    scenario_name: str | None = None,
) -> Scenario:
    """Loads and checks a scenario from a YAML file or string.

    Args:
        filename: a YAML file (for example ``diagrams/plane_point.yaml``), the bare name of a
            scenario shipped with the package (``plane_point``, ``cube_path_lqr``), or its
            package path (``package://polystab_drake/diagrams/plane_point.yaml``). A path that
            does not exist is an error, never a silent fallback to a shipped file.
        data: YAML text, instead of (or, with `filename`, overriding) the file; with
            `scenario_name`, under that key.
        scenario_name: the top-level key to read, for files holding several scenarios (by
            default the one named as the file, if there is one).

    Raises:
        ScenarioError: the file is missing or malformed, a key is unknown, a value is out of
            range, or `scenario_name` is missing, unknown or a template; the message names
            the file and the key.
    """
    if filename is None and data is None:
        raise ScenarioError("LoadScenario needs a filename or data")
    where = "scenario data"
    scenario = Scenario()
    try:
        if filename is not None:
            path, key = LocateScenario(filename, scenario_name)
            where = str(path)
            scenario = yaml_load_typed(
                schema=Scenario, filename=str(path), child_name=key, defaults=scenario
            )
            scenario.source_directory = str(path.parent.resolve())
        if data is not None:
            scenario = yaml_load_typed(
                schema=Scenario, data=data, child_name=scenario_name, defaults=scenario
            )
    except ScenarioError:
        raise
    except (RuntimeError, ValueError, TypeError, KeyError) as error:
        key_path = _YamlKeyPath(error)
        raise ScenarioError(f"{where}: {key_path}{_FirstLine(error)}") from error
    ValidateScenario(scenario, where=where)
    return scenario


def _YamlKeyPath(error: Exception) -> str:
    """ "a.b.c: " of the field Drake's YAML loader was reading when `error` was raised (from
    its frames' ``name``s, outermost first), or "" if there is none."""
    names = []
    traceback = error.__traceback__
    while traceback is not None:
        frame = traceback.tb_frame
        if frame.f_code.co_name == "_merge_yaml_dict_into_target" and "yaml" in (
            frame.f_code.co_filename
        ):
            name = frame.f_locals.get("name")
            if isinstance(name, str):
                names.append(name)
        traceback = traceback.tb_next
    if not names or names[-1] in str(error):  # none, or the message names it already
        return ""
    return ".".join(names) + ": "


def _FirstLine(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


# --- the scenarios of a file -----------------------------------------------------------------
def _ReadTopLevel(path: Path) -> dict:
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    # Scenario files use Drake's variant tags (!Box, !PD, ...): read them as plain data.
    _Loader.add_multi_constructor("!", lambda loader, suffix, node: None)
    try:
        top = yaml.load(path.read_text(), Loader=_Loader)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {_FirstLine(error)}") from error
    except OSError as error:
        raise ScenarioError(f"{path}: cannot be read: {error.strerror}") from error
    if not isinstance(top, dict):
        raise ScenarioError(f"{path}: a scenario file holds a mapping, got {type(top).__name__}")
    return top


def _Templates(path: Path, top: dict) -> list[str]:
    templates = top.get("templates", [])
    if not isinstance(templates, list) or not all(isinstance(t, str) for t in templates):
        raise ScenarioError(f"{path}: templates: must be a list of top-level keys")
    return list(templates)


def _Runnable(top: dict, templates: list[str]) -> list[str | None]:
    # One scenario: its top-level keys are `Scenario` fields (a multi-scenario file's are
    # the scenarios' names), or it holds no mapping at all.
    fields = {field.name for field in dc.fields(Scenario)}
    if any(key in fields for key in top) or not any(
        isinstance(value, dict) for value in top.values()
    ):
        return [None]
    return [
        key
        for key, value in top.items()
        if isinstance(value, dict) and key not in templates and key != "templates"
    ]


def TemplateNamesInFile(filename: str | os.PathLike) -> list[str]:
    """The keys a multi-scenario file lists under ``templates:`` (bases, not runnable)."""
    path = ResolveScenarioPath(filename)
    return _Templates(path, _ReadTopLevel(path))


def ScenarioNamesInFile(filename: str | os.PathLike) -> list[str | None]:
    """[None] for a one-scenario file; the runnable top-level keys of a multi-scenario file
    (one whose top-level mapping has no `name` but holds mappings), templates left out.
    `filename` as `LoadScenario` takes it (a bare scenario name: the file that holds it)."""
    path = ResolveScenarioPath(filename)
    top = _ReadTopLevel(path)
    return _Runnable(top, _Templates(path, top))


def ShippedScenarioNames() -> dict[str, tuple[Path, str | None]]:
    """Every runnable scenario shipped with the package, by name: its file and its top-level
    key (None in a one-scenario file, whose name is the file's stem), in file order."""
    names = {}
    for path in sorted(ShippedScenarioDirectory().glob("*.yaml")):
        for key in ScenarioNamesInFile(path):
            names[path.stem if key is None else key] = (path, key)
    return names


def LocateScenario(
    filename: str | os.PathLike, scenario_name: str | None = None
) -> tuple[Path, str | None]:
    """The file and the top-level key (None: a one-scenario file) that `LoadScenario` reads
    for `filename` and `scenario_name` (see there).

    Raises:
        ScenarioError: the file does not exist, or `scenario_name` is unknown, a template, or
            missing where the file holds several scenarios and none is named as the file.
    """
    path, key = _ResolveName(os.fspath(filename))
    if key is not None:  # a bare name of a scenario inside a file
        if scenario_name not in (None, key):
            raise ScenarioError(
                f"scenario_name {scenario_name!r} does not apply: {os.fspath(filename)} names "
                f"the scenario {key!r} of {path}"
            )
        scenario_name = key
    top = _ReadTopLevel(path)  # read once for both lists
    templates = _Templates(path, top)
    names = _Runnable(top, templates)
    listed = ", ".join(str(name) for name in names)
    if names == [None]:
        own = top.get("name", path.stem)
        if scenario_name not in (None, own):
            raise ScenarioError(
                f"{path} holds one scenario ({own}): scenario_name {scenario_name!r} "
                "(--scenario-name) does not apply"
            )
        return path, None
    if scenario_name is None:
        if path.stem not in names:
            raise ScenarioError(
                f"{path} holds several scenarios: pick one with scenario_name "
                f"(--scenario-name on the command line): {listed}"
            )
        scenario_name = path.stem
    if scenario_name in templates:
        raise ScenarioError(
            f"{path}: {scenario_name!r} is a template, not a runnable scenario; runnable: {listed}"
        )
    if scenario_name not in names:
        raise ScenarioError(f"{path}: no scenario {scenario_name!r}; runnable: {listed}")
    return path, scenario_name


# --- where a file is -------------------------------------------------------------------------
def ShippedScenarioDirectory() -> Path:
    """The folder of the scenarios shipped with the package (``diagrams/``)."""
    from importlib.resources import files

    return Path(str(files("polystab_drake.diagrams")))


def ResolveScenarioPath(filename: str | os.PathLike) -> Path:
    """The scenario file's path.

    ``filename`` is a path to a file (it must exist), the bare name of a shipped scenario
    (``plane_point`` or ``plane_point.yaml``, no folder; ``cube_path_lqr``: the file holding
    it, ``cube_path.yaml``), or a package path ``package://polystab_drake/diagrams/NAME.yaml``.
    """
    return _ResolveName(os.fspath(filename))[0]


def _ResolveName(text: str) -> tuple[Path, str | None]:
    """(file, key): key is the scenario a bare name picks inside a multi-scenario file."""
    if text.startswith("package://"):
        if not text.startswith(PACKAGE_PREFIX):
            raise ScenarioError(
                f"scenario {text}: only {PACKAGE_PREFIX}NAME.yaml package paths are known"
            )
        shipped = ShippedScenarioDirectory() / text[len(PACKAGE_PREFIX) :]
        if not shipped.is_file():
            raise ScenarioError(f"scenario {text} is not shipped with the package")
        return shipped, None
    path = Path(text)
    if path.is_file():
        return path, None
    if path.is_dir():
        raise ScenarioError(f"scenario {text} is a folder, not a scenario file")
    stem = path.name[: -len(path.suffix)] if path.suffix in SCENARIO_SUFFIXES else path.name
    if path.parent == Path(".") and path.suffix in ("", *SCENARIO_SUFFIXES):
        shipped = ShippedScenarioDirectory() / f"{stem}.yaml"
        if shipped.is_file():
            return shipped, None
        names = ShippedScenarioNames()
        if stem in names:
            return names[stem]
        raise ScenarioError(
            f"scenario file {text} does not exist (nor is it a shipped scenario: "
            f"{', '.join(sorted(names))})"
        )
    hint = ""
    if path.suffix in SCENARIO_SUFFIXES and stem in ShippedScenarioNames():
        hint = f" (the shipped scenario of that name runs by its bare name: {stem})"
    raise ScenarioError(f"scenario file {text} does not exist{hint}")
