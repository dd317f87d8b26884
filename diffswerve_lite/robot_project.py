"""A robotpy project for one differential swerve module: a team's robot code, simulator and tests.

    python -m diffswerve_lite.robot_project OUTDIR --constants CONSTANTS.json [--design DESIGN.json] [--force]

writes into OUTDIR (the templates in ``diffswerve_lite/templates/project``):

- ``robot.py``: a ``commands2.TimedCommandRobot`` with the module and its SysId bindings;
- ``module.py``: the module subsystem (its hardware, ``ModuleIO``) holding the generated controller,
  which runs as the subsystem's default command: reset on every enable, nothing while disabled;
- ``diff_swerve_controller.py``: ``diffswerve_lite.robot.python_code(constants, design)``;
- ``sysid_commands.py``: both modes' ``commands2.sysid.SysIdRoutine``, logged by DataLogManager;
- ``physics.py``: pyfrc's physics engine, the coupled module (per-mode inertia, static friction,
  measurements as old as the CAN status frames, the battery's sag);
- ``hardware.py``: every ID, direction and offset (the bring-up's answers): the team's file, written once
  and never overwritten;
- ``constants.py``: the model, the uncertainty set, SysId's and the simulator's settings (and hardware.py's
  names);
- ``tests/``: pyfrc's standard tests and the module's own (``python -m robotpy test``);
- ``pyproject.toml``: robotpy's project file (``python -m robotpy sync``, ``deploy``).
- ``README.md``: the files, SysId, and the bring-up checklist for the real robot.

CONSTANTS.json holds the module's model in radians and volts, as ``python -m diffswerve_lite.sysid``
writes it: ``{"kv", "ka_common", "ka_differential", "turn_ratio", "ks"}`` (a ``CoupledConstants``), or
the paper's ``{"kv", "ka", "turn_ratio"}`` (a ``ModuleConstants``). DESIGN.json holds ``Design`` fields
that replace the shipped design's (``diffswerve_lite.robot.python_code``'s default).

The command writes only files it owns: it records each file it wrote, with its SHA-256, in
``OUTDIR/.diffswerve-project.json``, and refuses (unless ``--force``) an OUTDIR holding any other file,
or one of its files changed since it wrote it; with ``--force`` it overwrites its own files and leaves
every other file alone. ``hardware.py`` (TEAM_FILES) is written only where it is missing and then
belongs to the team: never refused, never overwritten, not even with ``--force``. What running the
project writes (TOOL_OUTPUT: caches, the data logs in ``logs/``, robotpy's ``.wpilib/``, the simulator
GUI's settings) is neither refused nor touched. It never writes through a symbolic link.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import pathlib
import sys
from collections.abc import Sequence
from dataclasses import fields
from importlib import resources
from importlib.metadata import PackageNotFoundError, version
from string import Template

from . import __version__
from ._checks import OneLineParser
from .coupled import CoupledConstants
from .design import Design
from .model import ModuleConstants

MANIFEST = ".diffswerve-project.json"  # the files this command wrote, each with its SHA-256
# What running the project leaves (folders anywhere, or top-level files), neither refused nor touched:
# pytest's caches, DataLogManager's logs/ (the simulator writes <cwd>/logs), robotpy deploy's .wpilib/
# (the team number) and the simulator GUI's settings.
TOOL_OUTPUT = ("__pycache__", ".pytest_cache", "logs", ".wpilib", "networktables.json", "networktables.json.bck",
               "simgui.json", "simgui-ds.json", "simgui-window.json")
TEAM_FILES = ("hardware.py",)  # written once where missing, then the team's: never overwritten
ROBOTPY_VERSION = "2026.2.2"  # the robotpy the project asks for when neither robotpy nor wpilib is installed here
CONSTANT_FIELDS = {"coupled": ("kv", "ka_common", "ka_differential", "turn_ratio", "ks"),
                   "paper": ("kv", "ka", "turn_ratio")}


class ProjectError(ValueError):
    """Why a project cannot be written: one line, for the command line."""


def read_constants(path: str | os.PathLike) -> CoupledConstants | ModuleConstants:
    """The module's model from a JSON file (radians, volts).

    Parameters
    ----------
    path : str or os.PathLike
        ``{"kv", "ka_common", "ka_differential", "turn_ratio", "ks"}`` or ``{"kv", "ka", "turn_ratio"}``.

    Returns
    -------
    CoupledConstants or ModuleConstants
        The constants.

    Raises
    ------
    ProjectError
        If the file cannot be read, is not JSON, or holds neither set of constants.
    """
    data = _read_json(path, "constants")
    for kind, names in CONSTANT_FIELDS.items():
        if set(names) <= set(data):
            extra = set(data) - set(names) - ({"ka"} if kind == "coupled" else set())
            if extra:
                raise ProjectError(f"constants: {path} has unknown keys {sorted(extra)}; expected {list(names)}")
            values = {name: data[name] for name in names}
            bad = [name for name, value in values.items() if isinstance(value, bool)
                   or not isinstance(value, (int, float))]
            if bad:
                raise ProjectError(f"constants: {', '.join(bad)} in {path} must be numbers")
            try:
                return CoupledConstants(**values) if kind == "coupled" else ModuleConstants(**values)
            except (TypeError, ValueError) as error:
                raise ProjectError(f"constants: {path}: {error}") from None
    raise ProjectError(f"constants: {path} must hold {list(CONSTANT_FIELDS['coupled'])} (or the paper's "
                       f"{list(CONSTANT_FIELDS['paper'])}), got {sorted(data)}")


def read_design(path: str | os.PathLike, base: Design) -> Design:
    """``base`` with the fields a JSON file gives.

    Parameters
    ----------
    path : str or os.PathLike
        ``{field: value}`` for ``Design``'s fields (tuples as lists, ``null`` for no input error).
    base : Design
        The design whose other fields are kept.

    Returns
    -------
    Design
        The design.

    Raises
    ------
    ProjectError
        If the file cannot be read, names an unknown field, or a value is refused by ``Design``.
    """
    data = _read_json(path, "design")
    known = {f.name for f in fields(Design)}
    unknown = set(data) - known
    if unknown:
        raise ProjectError(f"design: {path} has unknown fields {sorted(unknown)}; Design has {sorted(known)}")
    changes = {name: tuple(value) if isinstance(value, list) else value for name, value in data.items()}
    try:
        return base.replace(**changes)
    except (TypeError, ValueError) as error:
        raise ProjectError(f"design: {path}: {error}") from None


def _read_json(path, what) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as error:
        raise ProjectError(f"{what}: cannot read {path}: {error.strerror or error}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ProjectError(f"{what}: {path} is not JSON: {error}") from None
    if not isinstance(data, dict):
        raise ProjectError(f"{what}: {path} must hold a JSON object, got {type(data).__name__}")
    return data


def shipped_design() -> Design:
    """The design the robot code is generated with by default (``diffswerve_lite.robot.python_code``'s).

    Returns
    -------
    Design
        That design.
    """
    from .robot import python_code
    return inspect.signature(python_code).parameters["design"].default


def _model_fields(constants: CoupledConstants | ModuleConstants) -> dict[str, float]:
    if isinstance(constants, CoupledConstants):
        return {"KV": constants.kv, "KA_COMMON": constants.ka_common, "KA_DIFFERENTIAL": constants.ka_differential,
                "TURN_RATIO": constants.turn_ratio, "KS": constants.ks}
    return {"KV": constants.kv, "KA_COMMON": constants.ka, "KA_DIFFERENTIAL": constants.ka,
            "TURN_RATIO": constants.turn_ratio, "KS": 0.0}


def _robotpy_version() -> str:
    """The robotpy installed here (the meta-package, else wpilib, which has robotpy's version)."""
    for name in ("robotpy", "wpilib"):
        try:
            return version(name)
        except PackageNotFoundError:
            continue
    return ROBOTPY_VERSION


def project_files(constants: CoupledConstants | ModuleConstants, design: Design | None = None) -> dict[str, str]:
    """Every file of the project, {path relative to OUTDIR (with /): text}.

    Parameters
    ----------
    constants : CoupledConstants or ModuleConstants
        The module's model (radians, volts).
    design : Design, optional
        The controller's design; ``diffswerve_lite.robot.python_code``'s default when None.

    Returns
    -------
    dict of str to str
        The files.

    Raises
    ------
    TypeError
        If constants or design has the wrong type.
    ValueError
        If the robot code cannot be generated for them (``diffswerve_lite.robot.python_code``).
    """
    from .robot import python_code
    from .robust import UNCERTAINTY

    if not isinstance(constants, (CoupledConstants, ModuleConstants)):
        raise TypeError(f"constants must be a CoupledConstants or a ModuleConstants, got {type(constants).__name__}")
    if design is not None and not isinstance(design, Design):
        raise TypeError(f"design must be a Design or None, got {type(design).__name__}")
    controller = python_code(constants) if design is None else python_code(constants, design)
    shipped = shipped_design() if design is None else design
    substitutions = {name: repr(float(value)) for name, value in _model_fields(constants).items()}
    corners = ",\n    ".join(repr(corner) for corner in UNCERTAINTY.corners())
    substitutions.update(VERSION=__version__, DT=repr(shipped.dt), MAX_VOLTAGE=repr(shipped.max_voltage),
                         SENSOR_STD=repr(tuple(float(s) for s in shipped.meas_std)),
                         UNCERTAINTY=UNCERTAINTY.describe(), CORNERS=f"[\n    {corners},\n]",
                         ROBOTPY_VERSION=_robotpy_version())
    files = {"diff_swerve_controller.py": controller}
    root = resources.files("diffswerve_lite").joinpath("templates", "project")
    for relative, text in _templates(root, ""):
        files[relative] = Template(text).substitute(substitutions) if "$" in text else text
    return files


def _templates(folder, prefix):
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.is_dir():
            yield from _templates(entry, f"{prefix}{entry.name}/")
        elif entry.name.endswith(".txt"):
            yield f"{prefix}{entry.name[:-len('.txt')]}", entry.read_text(encoding="utf-8")


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _no_link(path: pathlib.Path, outdir: pathlib.Path) -> None:
    """Refuse a path (under outdir) that is, or passes through, a symbolic link."""
    current = outdir
    for part in path.relative_to(outdir).parts:
        current = current / part
        if current.is_symlink():
            raise ProjectError(f"{current} is a symbolic link: refusing to write through it")


def _owned(outdir: pathlib.Path) -> tuple[dict[str, str], set[str]]:
    """The manifest: {file this command owns: SHA-256}, and the team's files it wrote once."""
    manifest = outdir / MANIFEST
    if manifest.is_symlink():
        raise ProjectError(f"{manifest} is a symbolic link: refusing to read or write it")
    if not manifest.exists():
        return {}, set()
    try:
        data = json.loads(manifest.read_text(encoding="utf-8"))
        files, team = data["files"], data.get("team", [])
        if not isinstance(files, dict) or not all(isinstance(v, str) for v in files.values()):
            raise TypeError
        if not isinstance(team, list) or not all(isinstance(name, str) for name in team):
            raise TypeError
        return files, set(team)
    except (OSError, ValueError, KeyError, TypeError):
        raise ProjectError(f"{manifest} is not a manifest this command wrote: remove it or use --force") from None


def _existing(outdir: pathlib.Path):
    for path in sorted(outdir.rglob("*")):
        relative = path.relative_to(outdir)
        if (any(part in TOOL_OUTPUT for part in relative.parts[:-1]) or relative.as_posix() == MANIFEST
                or relative.parts[0] in TOOL_OUTPUT):
            continue
        if path.is_symlink() or path.is_file():
            yield relative.as_posix(), path


def write_project(outdir: str | os.PathLike, constants: CoupledConstants | ModuleConstants,
                  design: Design | None = None, *, force: bool = False) -> list[str]:
    """Write the project into ``outdir`` (created if missing); only files this command owns.

    Parameters
    ----------
    outdir : str or os.PathLike
        The project's folder.
    constants : CoupledConstants or ModuleConstants
        The module's model (radians, volts).
    design : Design, optional
        The controller's design; ``diffswerve_lite.robot.python_code``'s default when None.
    force : bool
        Overwrite this command's files even where they were changed, and write beside files it did
        not write (which are left alone). A team file (``TEAM_FILES``) that exists is never written.

    Returns
    -------
    list of str
        The files written, relative to outdir (a team file only when it was missing).

    Raises
    ------
    ProjectError
        If outdir is not a folder or is a link, holds files this command did not write or changed
        since (without force), or a file cannot be written.
    TypeError, ValueError
        As ``project_files``.
    """
    outdir = pathlib.Path(outdir)
    if outdir.is_symlink():
        raise ProjectError(f"{outdir} is a symbolic link: give the folder itself")
    if outdir.exists() and not outdir.is_dir():
        raise ProjectError(f"{outdir} exists and is not a folder")
    files = project_files(constants, design)  # every check of the input before anything is written
    owned, team = _owned(outdir) if outdir.exists() else ({}, set())
    kept = {name for name in TEAM_FILES if (outdir / name).exists() or (outdir / name).is_symlink()}
    if outdir.exists() and not force:
        foreign = [name for name, path in _existing(outdir) if name not in owned and name not in team]
        if foreign:
            raise ProjectError(f"{outdir} holds files this command did not write ({', '.join(foreign[:3])}"
                               f"{', ...' if len(foreign) > 3 else ''}): choose an empty folder or use --force")
        changed = [name for name, path in _existing(outdir)
                   if name in owned and _digest(path.read_bytes()) != owned[name]]
        if changed:
            raise ProjectError(f"{', '.join(changed[:3])} in {outdir} changed since this command wrote it: "
                               "keep your copy elsewhere or use --force")
    files = {name: text for name, text in files.items() if name not in kept}  # the team's: never overwritten
    team |= set(TEAM_FILES)
    for name in files:
        target = outdir / name
        if target.is_symlink() or any(p.is_symlink() for p in target.parents if outdir in (p, *p.parents)):
            raise ProjectError(f"{target} is, or is under, a symbolic link: refusing to write through it")
        if target.exists() and not target.is_file():
            raise ProjectError(f"{target} exists and is not a file")
        if force and target.exists() and name not in owned:
            raise ProjectError(f"{target} was not written by this command: move it away (even --force "
                               "does not overwrite a file it does not own)")
    written = []
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            target = outdir / name
            target.parent.mkdir(parents=True, exist_ok=True)
            _no_link(target, outdir)
            data = text.encode("utf-8")
            temporary = target.with_name(f".{target.name}.tmp")
            descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0), 0o644)
            with os.fdopen(descriptor, "wb") as f:
                f.write(data)
            os.replace(temporary, target)
            if name not in TEAM_FILES:
                owned[name] = _digest(data)
            written.append(name)
    except OSError as error:
        raise ProjectError(f"cannot write {outdir}: {error.strerror or error}") from None
    finally:
        if written:
            manifest = outdir / MANIFEST
            if not manifest.is_symlink():
                manifest.write_text(json.dumps({"generator": f"diffswerve-lite {__version__}", "files": owned,
                                                "team": sorted(team)}, indent=1, sort_keys=True) + "\n",
                                    encoding="utf-8")
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: ``python -m diffswerve_lite.robot_project OUTDIR --constants FILE [--design FILE] [--force]``.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments; ``sys.argv[1:]`` when None.

    Returns
    -------
    int
        The exit status: 0, 1 (an error, one line on stderr) or 130.
    """
    parser = OneLineParser(prog="python -m diffswerve_lite.robot_project",
                     description="Write a robotpy project (robot code, simulator, tests) for one differential "
                                 "swerve module.")
    parser.add_argument("outdir", type=pathlib.Path, help="the project's folder (created if missing)")
    parser.add_argument("--constants", type=pathlib.Path, required=True, metavar="FILE",
                        help='the module\'s model, JSON: {"kv", "ka_common", "ka_differential", "turn_ratio", "ks"} '
                             "(radians, volts), as python -m diffswerve_lite.sysid --constants writes it")
    parser.add_argument("--design", type=pathlib.Path, default=None, metavar="FILE",
                        help="Design fields (JSON) replacing the shipped design's")
    parser.add_argument("--force", action="store_true",
                        help="overwrite this command's own files even if changed; write beside other files "
                             "(never over them, nor over hardware.py)")
    args = parser.parse_args(argv)
    try:
        constants = read_constants(args.constants)
        design = None
        if args.design is not None:
            design = read_design(args.design, shipped_design())
        written = write_project(args.outdir, constants, design, force=args.force)
    except (ProjectError, ValueError, TypeError) as error:
        message = str(error).splitlines()[0] if str(error) else type(error).__name__
        print(f"{parser.prog}: error: {message}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted", file=sys.stderr)
        return 130
    kept = [name for name in TEAM_FILES if name not in written]
    print(f"wrote {len(written)} files into {args.outdir}" + (f" (kept your {', '.join(kept)})" if kept else "")
          + ": python -m robotpy test there, then python -m robotpy deploy")
    return 0


if __name__ == "__main__":
    sys.exit(main())
