"""What pyproject.toml declares: one version, every imported package, a floor that is really tested, and
an installed package that holds the package only (no test or benchmark plumbing, nothing read from the clone)."""

import ast
import importlib.metadata
import pathlib
import re
import sys

import pytest

import diffswerve_lite

REPO = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = REPO / "diffswerve_lite"

tomllib = pytest.importorskip("tomllib", reason="tomllib is in the standard library from Python 3.11")

if not (REPO / "pyproject.toml").is_file():
    pytest.skip("the package is installed outside its clone: no pyproject.toml", allow_module_level=True)

PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
FLOOR = REPO / ".ci" / "floor-constraints.txt"
REQUIREMENT = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*(?:\[[^\]]*\])?\s*(.*)$")


def normalized(name):
    return re.sub(r"[-_.]+", "-", name).lower()


def release(version):
    """'1.26' and '1.26.0' are one release: the numbers without trailing zeros."""
    numbers = [int(n) for n in version.split(".")]
    while numbers and numbers[-1] == 0:
        numbers.pop()
    return tuple(numbers)


def declared():
    """{normalized name: specifier} for the runtime, every extra and the build backend (not 'all')."""
    project = PYPROJECT["project"]
    lines = list(project["dependencies"]) + list(PYPROJECT["build-system"]["requires"])
    for extra, requirements in project["optional-dependencies"].items():
        if extra != "all":
            lines += requirements
    found = {}
    for line in lines:
        name, specifier = REQUIREMENT.match(line).groups()
        found[normalized(name)] = specifier
    return found


def test_every_dependency_has_a_lower_bound_and_the_floor_pins_it():
    floor = {}
    for line in FLOOR.read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, version = line.split("==")
            floor[normalized(name)] = version.strip()
    for name, specifier in declared().items():
        lower = re.search(r">=\s*([0-9][0-9a-z.]*)", specifier)
        assert lower, f"{name}: no lower bound in {specifier!r}"
        if name in ("robotpy-wpimath", "robotpy-wpiutil", "wpilib", "robotpy-commands-v2", "pyfrc",
                    "robotpy-installer"):
            # glibc >= 2.35 wheels: the oracle, sysid and robot extras
            assert name not in floor, "the floor environment runs without the oracle"
            continue
        assert name in floor, f"{name}: declared >={lower.group(1)}, not in the floor"
        assert release(floor[name]) == release(lower.group(1)), (name, lower.group(1), floor[name])
    assert set(floor) <= set(declared()), set(floor) - set(declared())


def test_the_all_extra_is_every_other_extra():
    extras = PYPROJECT["project"]["optional-dependencies"]
    (everything,) = extras["all"]
    listed = re.search(r"\[(.*)\]", everything).group(1).split(",")
    assert normalized(everything.split("[")[0]) == normalized(PYPROJECT["project"]["name"])
    assert sorted(x.strip() for x in listed) == sorted(e for e in extras if e != "all")


def test_the_version_is_written_once():
    assert PYPROJECT["project"]["dynamic"] == ["version"] and "version" not in PYPROJECT["project"]
    assert PYPROJECT["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "diffswerve_lite.__version__"}
    # This clone's install: pip's record of an install from here, or the metadata a build left in it.
    ours = [d for d in importlib.metadata.distributions(name="diffswerve-lite")
            if REPO.as_uri() in (d.read_text("direct_url.json") or "")
            or pathlib.Path(d.locate_file("")).resolve() == REPO]
    if not ours:
        pytest.skip("this clone is not installed (pip install -e .), only importable")
    assert {d.version for d in ours} == {diffswerve_lite.__version__}


def imported_top_level_names():
    for folder in ("diffswerve_lite", "tests", "benchmarks"):
        for path in sorted((REPO / folder).rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    yield from ((alias.name.split(".")[0], path) for alias in node.names)
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    yield node.module.split(".")[0], path


def test_every_imported_package_is_declared():
    local = {"diffswerve_lite"} | {p.stem for folder in ("tests", "benchmarks") for p in (REPO / folder).rglob("*.py")}
    distributions = importlib.metadata.packages_distributions()
    names = declared()
    for module, path in imported_top_level_names():
        if module in sys.stdlib_module_names or module in local:
            continue
        if module not in distributions:
            continue  # not installed here (the oracle in the floor environment): nothing to map it by
        owners = {normalized(d) for d in distributions[module]}
        assert owners & set(names), f"{path.relative_to(REPO)} imports {module} ({owners}), not declared"


def imports_of(path):
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module


TEST_TOOLS = {"pytest", "playwright", "nbval", "hypothesis", "wpimath", "wpilib_oracle", "browser_harness"}


def test_the_package_imports_no_test_tool_and_reads_nothing_of_the_clone():
    for path in sorted(PACKAGE.rglob("*.py")):
        name = path.relative_to(REPO)
        imported = {module.split(".")[0] for module in imports_of(path)}
        assert not imported & TEST_TOOLS, f"{name} imports {imported & TEST_TOOLS}"
        source = path.read_text()
        # The clone's folders are found from the working directory or an option, never from __file__.
        for clue in ("parent.parent", "parents[", '"tests"', "'tests'", '"notebooks" /', "nbval_sanitize"):
            assert clue not in source, f"{name}: {clue}"


def test_every_subpackage_and_data_file_is_in_the_wheel():
    setuptools = PYPROJECT["tool"]["setuptools"]
    subpackages = sorted(".".join(p.parent.relative_to(REPO).parts) for p in PACKAGE.rglob("__init__.py"))
    assert sorted(setuptools["packages"]) == subpackages
    data = [p for p in PACKAGE.rglob("*") if p.is_file() and p.suffix not in (".py", ".pyc")]
    assert data, "no data files found"
    for path in data:
        owner = max((pkg for pkg in subpackages if path.is_relative_to(REPO.joinpath(*pkg.split(".")))), key=len)
        relative = path.relative_to(REPO.joinpath(*owner.split("."))).as_posix()
        patterns = setuptools["package-data"].get(owner, [])
        matched = any(pathlib.PurePosixPath(relative).full_match(g) if hasattr(pathlib.PurePosixPath, "full_match")
                      else fnmatch_glob(relative, g) for g in patterns)
        assert matched, f"{path.relative_to(REPO)} is not declared in [tool.setuptools.package-data] {owner!r}"


def fnmatch_glob(relative, pattern):
    """setuptools' glob (``**`` for any folders) on Pythons without PurePath.full_match (< 3.13)."""
    regex = re.escape(pattern).replace(r"\*\*/", "(?:.*/)?").replace(r"\*\*", ".*").replace(r"\*", "[^/]*")
    return re.fullmatch(regex, relative) is not None
