"""What an export owns in its OUTDIR: a manifest of the files it wrote, with their content hashes.

An export writes only files it owns. Each command records in ``OUTDIR/.diffswerve-lite-export.json``
every file (and asset folder) it wrote, with its SHA-256; a later command replaces one only while
it is unchanged since (its hash is the recorded one). Anything else in the way (a file of the
user's, an edited student copy, an export of an older version without a manifest) is refused,
named, unless ``--force``. No file is ever written through a symbolic link inside OUTDIR.

``plan`` decides, before anything is written, what each target is: written (new), replaced (ours,
unchanged), refused, or, with force, replaced although it is not ours; it also lists what is kept.
"""

from __future__ import annotations

import hashlib
import json
import os
import pathlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

from .files import ClassroomError, shown, write_text_atomically

MANIFEST = ".diffswerve-lite-export.json"
VERSION = 1


def digest(path: pathlib.Path) -> str:
    """The SHA-256 of a file, or of a folder's tree (every file's relative path and hash).

    A symbolic link inside a folder counts as its target's text, never followed.

    Parameters
    ----------
    path : pathlib.Path
        A file or a folder.

    Returns
    -------
    str
        The hex digest.
    """
    if path.is_symlink():
        return "link:" + hashlib.sha256(os.fsencode(os.readlink(path))).hexdigest()
    if path.is_dir():
        tree = hashlib.sha256(b"folder\0")
        for root, folders, names in os.walk(path):  # os.walk does not follow links to folders
            folders.sort()
            for name in sorted(names + [f for f in folders if os.path.islink(os.path.join(root, f))]):
                item = pathlib.Path(root, name)
                tree.update(os.fsencode(item.relative_to(path).as_posix()) + b"\0" + digest(item).encode() + b"\0")
        return tree.hexdigest()
    sha = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            sha.update(block)
    return sha.hexdigest()


def load(outdir: pathlib.Path) -> dict[str, str]:
    """The manifest of OUTDIR: {relative path: digest}; empty when there is none or it is not valid.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.

    Returns
    -------
    dict of str to str
        What earlier commands wrote there.
    """
    path = outdir / MANIFEST
    if path.is_symlink() or not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, dict):
        return {}
    return {name: value for name, value in files.items() if isinstance(name, str) and isinstance(value, str)}


def record(outdir: pathlib.Path, owned: Mapping[str, str]) -> None:
    """Write the manifest of OUTDIR (atomically).

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    owned : mapping of str to str
        {relative path: digest} of every file the exports own there.
    """
    text = json.dumps({"version": VERSION, "note": "files written by python -m diffswerve_lite.classroom; "
                       "each is replaced only while its hash is this one", "files": dict(sorted(owned.items()))},
                      indent=1, ensure_ascii=True)
    write_text_atomically(text + "\n", outdir / MANIFEST)


def link_on_the_way(outdir: pathlib.Path, relative: str) -> pathlib.Path | None:
    """The first symbolic link from OUTDIR down to ``relative`` (itself included), or None.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    relative : str
        A target's path in it, with "/".

    Returns
    -------
    pathlib.Path or None
        The link, if there is one.
    """
    place = outdir
    for part in relative.split("/"):
        place = place / part
        if place.is_symlink():
            return place
        if not place.exists():
            return None
    return None


@dataclass
class Plan:
    """What an export would do in OUTDIR, decided before anything is written.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder.
    write : list of str
        Targets that do not exist yet.
    replace : list of str
        Targets the manifest records, unchanged since.
    forced : list of str
        Targets that are not the exports' (or were changed), replaced because of force.
    refused : list of str
        Targets that are not the exports' (or were changed): the export is refused.
    keep : list of str
        What else is in OUTDIR, left as it is.
    owned : dict of str to str
        The manifest as it is before the export.
    """

    outdir: pathlib.Path
    write: list[str] = field(default_factory=list)
    replace: list[str] = field(default_factory=list)
    forced: list[str] = field(default_factory=list)
    refused: list[str] = field(default_factory=list)
    keep: list[str] = field(default_factory=list)
    owned: dict[str, str] = field(default_factory=dict)

    def lines(self) -> list[str]:
        """The plan as the command prints it, one line per target.

        Returns
        -------
        list of str
            "plan: ..." and then "  write ...", "  replace ...", "  keep ..." lines.
        """
        def at(name):
            return shown(self.outdir / name)
        head = (f"plan for {shown(self.outdir)}: write {len(self.write)}, "
                f"replace {len(self.replace) + len(self.forced)}, keep {len(self.keep)}"
                + (f", refuse {len(self.refused)}" if self.refused else ""))
        return ([head] + [f"  write    {at(n)}" for n in self.write]
                + [f"  replace  {at(n)} (written by an earlier export, unchanged since)" for n in self.replace]
                + [f"  replace  {at(n)} (not an export's or changed since: --force)" for n in self.forced]
                + [f"  refuse   {at(n)} (not written by an export here, or changed since)" for n in self.refused]
                + [f"  keep     {at(n)}" for n in self.keep])

    def check(self) -> None:
        """Raise, naming them, when targets are refused.

        Raises
        ------
        ClassroomError
            If a target is in the way and force was not given.
        """
        if not self.refused:
            return
        names = ", ".join(shown(self.outdir / n) for n in self.refused[:5])
        more = f" and {len(self.refused) - 5} more" if len(self.refused) > 5 else ""
        raise ClassroomError(f"{names}{more}: already there, not written by an export into this OUTDIR or changed "
                             "since; it would be replaced: move it away, choose another OUTDIR, or pass --force to "
                             "replace it")


def plan(outdir: pathlib.Path, targets: Iterable[str], force: bool = False) -> Plan:
    """Decide, for each target (a path relative to OUTDIR, with "/"), what an export does with it.

    Parameters
    ----------
    outdir : pathlib.Path
        The export's folder (it may not exist yet).
    targets : iterable of str
        The files and asset folders the export writes.
    force : bool
        Replace targets that are not the exports' (never through a symbolic link).

    Returns
    -------
    Plan
        The plan; ``Plan.check`` raises if something is refused.

    Raises
    ------
    ClassroomError
        If a symbolic link is on the way to a target (never followed out of OUTDIR, even with force),
        or two targets have one name.
    """
    targets = list(targets)
    seen = set()
    for name in targets:
        if name in seen:
            raise ClassroomError(f"{shown(outdir / name)}: two notebooks would be exported to this one file; "
                                 "rename one of them")
        seen.add(name)
    result = Plan(outdir, owned=load(outdir) if outdir.is_dir() else {})
    for name in targets + [MANIFEST]:
        link = link_on_the_way(outdir, name)
        if link is not None:
            raise ClassroomError(f"{shown(link)}: a symbolic link, which the export does not write through (it "
                                 "could lead out of OUTDIR); remove it or choose another OUTDIR")
    for name in targets:
        path = outdir / name
        if not path.exists():
            result.write.append(name)
        elif name in result.owned and result.owned[name] == digest(path):
            result.replace.append(name)
        else:
            (result.forced if force else result.refused).append(name)
    if outdir.is_dir():
        tops = {name.split("/")[0] for name in targets} | {MANIFEST}
        result.keep = sorted(p.name for p in outdir.iterdir() if p.name not in tops)
    return result
