"""The stored notebooks are fresh, and nbval really catches a changed number."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
RAISES = ("raises-exception",)


def load(path):
    return json.loads(path.read_text(encoding="utf-8"))


def code_cells(nb):
    return [c for c in nb["cells"] if c["cell_type"] == "code" and "".join(c["source"]).strip()]


def test_there_is_one_notebook_per_section():
    names = [p.stem for p in NOTEBOOKS]
    for expected in ("01_model", "02_validation", "03_step_and_forced_response",
                     "04_feedforward_and_lqr", "05_kalman", "06_closed_loop"):
        assert expected in names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
class TestFresh:
    def test_kernelspec_is_python3(self, path):
        assert load(path)["metadata"]["kernelspec"]["name"] == "python3"

    def test_execution_counts_run_1_to_n_in_order(self, path):
        counts = [c["execution_count"] for c in code_cells(load(path))]
        assert counts == list(range(1, len(counts) + 1)), "re-run the refresh command"

    def test_no_unrun_cell_and_no_timing_metadata(self, path):
        for cell in code_cells(load(path)):
            assert cell["execution_count"] is not None
            assert "execution" not in cell["metadata"], "timing metadata: refresh with record_timing off"

    def test_no_stored_error_without_a_raises_tag(self, path):
        for cell in code_cells(load(path)):
            tags = cell["metadata"].get("tags", [])
            source = "".join(cell["source"])
            if any(o["output_type"] == "error" for o in cell["outputs"]):
                assert any(t in tags for t in RAISES) or "NBVAL_RAISES_EXCEPTION" in source

    def test_setup_cell_comes_first(self, path):
        first = code_cells(load(path))[0]
        assert {"setup", "nbval-ignore-output"} <= set(first["metadata"].get("tags", []))
        assert "".join(first["source"]).startswith("%matplotlib inline")
        assert "ds.print_versions()" in "".join(first["source"])

    def test_no_test_plumbing_in_what_students_see(self, path):
        for cell in load(path)["cells"]:
            assert "NBVAL_" not in "".join(cell["source"]), "use an nbval-* cell tag, not a comment marker"

    def test_kernelspec_is_the_one_ipykernel_writes(self, path):
        # Any other display name is rewritten on opening, which marks the notebook modified.
        assert load(path)["metadata"]["kernelspec"] == {
            "display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}

    def test_one_tag_per_display_block(self, path):
        # MathJax refuses a second \tag in one block ("Multiple \tag") and shows raw TeX.
        for i, cell in enumerate(load(path)["cells"]):
            if cell["cell_type"] == "markdown":
                for block in re.findall(r"\$\$(.*?)\$\$", "".join(cell["source"]), re.S):
                    assert block.count("\\tag") <= 1, f"cell {i}: two \\tag in one $$ block"

    def test_no_stored_widget_view(self, path):
        # The refresh command strips them (test_classroom.py runs it on a notebook with a widget).
        for cell in code_cells(load(path)):
            for output in cell["outputs"]:
                assert "application/vnd.jupyter.widget-view+json" not in output.get("data", {})

    def test_each_exercise_has_a_placeholder_solution_and_check(self, path):
        cells = code_cells(load(path))
        for i, cell in enumerate(cells):
            if "solution" in cell["metadata"].get("tags", []):
                placeholder = "".join(cells[i - 1]["source"])
                check = "".join(cells[i + 1]["source"])
                assert "= None" in placeholder, f"cell before solution {i} is not a placeholder"
                assert "check_" in check, f"no checker after solution {i}"


def run_nbval(notebook, package_dir, tmp_path):
    # No outer pytest settings: .ci/run's PYTEST_ADDOPTS (-n 2) spread this run's cells over two workers.
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")}
    env.update(PYTHONPATH=str(package_dir), MPLBACKEND="agg")
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=",
         "--nbval", "--nbval-current-env", "--nbval-sanitize-with",
         str(REPO / "tests" / "nbval_sanitize.cfg"), str(notebook)],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.notebooks
@pytest.mark.slow
def test_changing_ka_makes_nbval_fail(tmp_path):
    """Regression demonstration: a copy of the package with ka = 0.0011 fails notebook 01,
    while the unchanged copy passes."""
    notebook = shutil.copy(REPO / "notebooks" / "01_model.ipynb", tmp_path / "01_model.ipynb")
    for variant, ka in (("same", "0.001"), ("changed", "0.0011")):
        package = tmp_path / variant
        shutil.copytree(REPO / "diffswerve_lite", package / "diffswerve_lite",
                        ignore=shutil.ignore_patterns("__pycache__"))
        model = package / "diffswerve_lite" / "model.py"
        text = model.read_text()
        assert "ka: float = 0.001\n" in text
        model.write_text(text.replace("ka: float = 0.001\n", f"ka: float = {ka}\n"))
        result = run_nbval(notebook, package, tmp_path)
        if variant == "same":
            assert result.returncode == 0, result.stdout[-3000:]
        else:
            assert result.returncode == 1, result.stdout[-3000:]
            assert "-23.0000" in result.stdout and "-20.9091" in result.stdout  # -kv/ka before/after
