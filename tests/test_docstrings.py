"""Every public callable of the package has a numpydoc docstring and full annotations.

In the spirit of python-control's docstring test: for each public function, class, method and property
that a student can reach from ``diffswerve_lite`` (its names and its modules' public names defined in
the package), check

- a one-line summary, then a blank line before anything else;
- a ``Parameters`` section that names exactly the signature's parameters, in its order (self and cls
  excluded; ``*args`` and ``**kwargs`` with or without their stars), and none when there are none;
- a ``Returns`` (or ``Yields``) section when the return annotation is not None (not for properties,
  whose summary says what they are);
- an annotation on every parameter and on the return.

A class documents its constructor's parameters in its own docstring (numpydoc's convention), or in the
docstring of the ``__init__`` it defines.

numpydoc's own parser (numpydoc.docscrape) would be the field's tool, but numpydoc needs Sphinx, a
dependency the package and its test extra do not otherwise have: the small parser below reads only
what is checked here, the section headers and the names in a parameter list.
"""

from __future__ import annotations

import argparse
import dataclasses
import enum
import importlib
import inspect
import pathlib
import pkgutil
import re

import pytest

import diffswerve_lite

# Not imported: running it is the command line (python -m diffswerve_lite.classroom).
NOT_IMPORTED = {"diffswerve_lite.classroom.__main__"}

HEADER = re.compile(r"^(\w[\w ]*)\n-{3,}$", re.MULTILINE)


def sections(doc: str) -> dict[str, str]:
    """The numpydoc sections of a cleaned docstring: {header: body}; the text before them under ""."""
    found = {}
    matches = list(HEADER.finditer(doc))
    found[""] = doc[:matches[0].start()] if matches else doc
    for match, following in zip(matches, matches[1:] + [None]):
        end = following.start() if following is not None else len(doc)
        found[match.group(1)] = doc[match.end():end]
    return found


def documented_names(body: str) -> list[str]:
    """The parameter names of a Parameters section: its unindented lines, before " : "."""
    names = []
    for line in body.splitlines():
        if line.strip() and not line[0].isspace():
            for name in line.split(" : ")[0].split(","):
                names.append(name.strip().replace("\\", "").lstrip("*"))
    return names


def signature_names(signature: inspect.Signature) -> list[str]:
    return [name for name in signature.parameters if name not in ("self", "cls")]


def is_none(annotation) -> bool:
    """True for a return annotation that says nothing is returned (None, or NoReturn: it never returns)."""
    return annotation in (None, "None", type(None), "NoReturn", "typing.NoReturn", "Never", "typing.Never")


def package_modules():
    """Every public module of the package, the lazy ones and the classroom subpackage included."""
    modules = [diffswerve_lite]
    for info in pkgutil.walk_packages(diffswerve_lite.__path__, "diffswerve_lite."):
        if any(part.startswith("_") for part in info.name.split(".")) or info.name in NOT_IMPORTED:
            continue
        modules.append(importlib.import_module(info.name))
    return modules


def constructor(cls):
    """The __init__ (or __new__) the package wrote or a dataclass generated for cls, else None."""
    if issubclass(cls, enum.Enum):
        return None  # members, not a constructor a student calls
    for klass in cls.__mro__:
        if not klass.__module__.startswith("diffswerve_lite"):
            return None
        for name in ("__init__", "__new__"):
            if name in vars(klass):
                return getattr(klass, name)
    return None


def public_callables():
    """(qualified name, module name, kind, object) for every public callable defined in the package."""
    seen = {}
    for module in package_modules():
        for name, value in vars(module).items():
            if name.startswith("_") or getattr(value, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(value):
                seen.setdefault(f"{module.__name__}.{name}", (module.__name__, "function", value))
            elif inspect.isclass(value):
                seen.setdefault(f"{module.__name__}.{name}", (module.__name__, "class", value))
                for attribute, member in vars(value).items():
                    if attribute.startswith("_"):
                        continue
                    qualified = f"{module.__name__}.{name}.{attribute}"
                    if isinstance(member, property):
                        seen.setdefault(qualified, (module.__name__, "property", member.fget))
                    elif isinstance(member, (staticmethod, classmethod)):
                        seen.setdefault(qualified, (module.__name__, "method", getattr(value, attribute)))
                    elif inspect.isfunction(member):
                        seen.setdefault(qualified, (module.__name__, "method", member))
    return [(qualified, *rest) for qualified, rest in sorted(seen.items())]


CALLABLES = public_callables()


def test_the_walk_finds_the_package():
    """The walk reaches the top-level names, the lazy modules and the classroom subpackage."""
    names = {qualified for qualified, *_ in CALLABLES}
    assert "diffswerve_lite.model.plant_model" in names
    assert "diffswerve_lite.model.ModuleConstants.free_speed" in names
    assert "diffswerve_lite.plots.use_style" in names
    assert "diffswerve_lite.classroom.files.read" in names
    assert len(names) > 150


def problems(kind: str, obj) -> list[str]:
    """What is wrong with obj's docstring and annotations (an empty list when nothing is)."""
    # The object's own docstring: inspect.getdoc would let a method inherit its base class's.
    doc = inspect.cleandoc(obj.__doc__ or "")
    if not doc or not doc.strip():
        return ["no docstring"]
    found = []
    lines = doc.splitlines()
    if not lines[0].strip():
        found.append("the summary line is empty")
    if len(lines) > 1 and lines[1].strip():
        found.append("the summary is more than one line (or no blank line after it)")
    parts = sections(doc)
    if kind == "property":
        returns = inspect.signature(obj).return_annotation
        if returns is inspect.Signature.empty or is_none(returns):
            found.append("the property's return is not annotated (or is None)")
        return found
    if kind == "class":
        init = constructor(obj)
        if init is None:
            return found
        signature = inspect.signature(init)
        init_doc = inspect.cleandoc(init.__doc__) if "__init__" in vars(obj) and init.__doc__ else None
        if init_doc and "Parameters" in sections(init_doc):
            parts = sections(init_doc)
        check_returns = False
    else:
        signature = inspect.signature(obj)
        check_returns = True
    expected = signature_names(signature)
    documented = documented_names(parts.get("Parameters", ""))
    if expected and "Parameters" not in parts:
        found.append(f"no Parameters section (the signature has {expected})")
    elif documented != expected:
        found.append(f"Parameters documents {documented}, the signature has {expected}")
    for name in expected:
        if signature.parameters[name].annotation is inspect.Parameter.empty:
            found.append(f"parameter {name} is not annotated")
    returns = signature.return_annotation
    if returns is inspect.Signature.empty:
        found.append("the return is not annotated")
    elif check_returns and not is_none(returns) and not ({"Returns", "Yields"} & set(parts)):
        found.append(f"no Returns section (the return annotation is {returns})")
    return found


@pytest.mark.parametrize(("qualified", "module", "kind", "obj"), CALLABLES, ids=[c[0] for c in CALLABLES])
def test_numpydoc_and_annotations(qualified, module, kind, obj):
    found = problems(kind, obj)
    assert not found, f"{qualified} ({kind}): " + "; ".join(found)


def test_the_checker_finds_what_is_wrong():
    """The checker refuses a docstring that misses a parameter, a Returns, or an annotation."""

    def good(angle: float, *, band: float = 0.02) -> float:
        """The band.

        Parameters
        ----------
        angle : float
            The turn, rad.
        band : float
            The fraction of it.

        Returns
        -------
        float
            The band, rad.
        """
        return angle * band

    def bad(angle, band: float = 0.02):
        """The band
        as a fraction.

        Parameters
        ----------
        angle : float
            The turn, rad.
        """
        return angle * band

    @dataclasses.dataclass(frozen=True)
    class Plain:
        """A pair.

        Parameters
        ----------
        a : float
            One, s.
        """

        a: float
        b: float

    assert problems("function", good) == []
    assert problems("function", bad) == [
        "the summary is more than one line (or no blank line after it)",
        "Parameters documents ['angle'], the signature has ['angle', 'band']",
        "parameter angle is not annotated",
        "the return is not annotated",
    ]
    class Parser(argparse.ArgumentParser):
        def error(self, message: str) -> None:  # no docstring of its own: argparse's is not inherited
            raise SystemExit(message)

    assert problems("method", Parser.error) == ["no docstring"]
    assert constructor(Plain) is None  # defined outside the package: its constructor is not checked
    Plain.__module__ = "diffswerve_lite.example"
    assert problems("class", Plain) == ["Parameters documents ['a'], the signature has ['a', 'b']"]
    assert documented_names("x, y : float\n    Two.\n*args\n    More.\n\\*\\*kwargs : dict\n") == \
        ["x", "y", "args", "kwargs"]


def test_the_package_ships_py_typed():
    """PEP 561: the annotations are the package's to check (test_packaging checks that the wheel carries it)."""
    package = pathlib.Path(diffswerve_lite.__file__).resolve().parent
    assert (package / "py.typed").is_file()
