"""``import diffswerve_lite`` is lazy (diffswerve_lite/__init__.py): every public name is its module's own,
and the commands that need no math start without python-control, scipy or matplotlib."""

import importlib
import os
import pathlib
import subprocess
import sys

import pytest

import diffswerve_lite as ds

CLONE = pathlib.Path(__file__).resolve().parents[1]


def loaded_in_a_fresh_process(statement):
    """Which of the heavy libraries a fresh interpreter has imported after ``statement``."""
    code = (f"import sys; {statement}; "
            "print(' '.join(m for m in ('control', 'scipy', 'matplotlib') if m in sys.modules))")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(CLONE), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=CLONE,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


@pytest.mark.parametrize("statement", ["import diffswerve_lite", "import diffswerve_lite.classroom.cli",
                                       "import diffswerve_lite.saving"])
def test_the_package_the_classroom_cli_and_the_server_extension_import_no_math_library(statement):
    # python-control's import alone is most of the classroom CLI's start (diffswerve_lite/__init__.py)
    assert loaded_in_a_fresh_process(statement) == []


def test_a_public_name_imports_its_module_and_the_math_with_it():
    # python-control imports matplotlib's pyplot itself (0.10.1 and 0.10.2)
    assert loaded_in_a_fresh_process("import diffswerve_lite as ds; ds.ModuleConstants") == [
        "control", "scipy", "matplotlib"]


def test_every_public_name_is_its_modules_own_and_listed():
    for module, names in ds.NAMES_BY_MODULE.items():
        home = importlib.import_module(f"diffswerve_lite.{module}")
        for name in names:
            assert getattr(ds, name) is getattr(home, name), f"ds.{name} is not diffswerve_lite.{module}.{name}"
    names = {name for names in ds.NAMES_BY_MODULE.values() for name in names}
    assert set(ds.__all__) == names | {"printing", "robust"}
    assert names | set(ds.NAMES_BY_MODULE) | set(ds.LAZY_MODULES) <= set(dir(ds))
    assert ds.printing.fmt is ds.fmt and ds.plots.__name__ == "diffswerve_lite.plots"


def test_an_unknown_name_is_an_attribute_error_naming_it():
    with pytest.raises(AttributeError, match="has no attribute 'ModuleConstant'"):
        ds.ModuleConstant  # noqa: B018
