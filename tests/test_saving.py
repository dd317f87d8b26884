"""diffswerve_lite.saving: notebooks are saved without the widget views they cannot show again."""

import copy
import json
import pathlib

import nbformat

from diffswerve_lite import saving

# The clone's server configuration, as environment.txt installs it (tests/browser/browser_harness.py
# serves the browser tests' JupyterLab with it too).
JUPYTER_CONFIG = pathlib.Path(__file__).resolve().parents[1] / "jupyter-config" / "etc" / "jupyter"

VIEW = {"output_type": "display_data", "metadata": {},
        "data": {saving.WIDGET_VIEW: {"model_id": "5d9a", "version_major": 2, "version_minor": 0},
                 "text/plain": "VBox(children=(FloatLogSlider(...),))"}}
TEXT = {"output_type": "stream", "name": "stdout", "text": "K = 0.04\n"}


def model(**metadata):
    nb = nbformat.v4.new_notebook(metadata=metadata, cells=[
        nbformat.v4.new_code_cell("ds.interactive.lqr_explorer().widget()", outputs=[copy.deepcopy(VIEW)]),
        nbformat.v4.new_code_cell("print('K = 0.04')", outputs=[copy.deepcopy(TEXT)])])
    return {"type": "notebook", "format": "json", "content": nb}


def test_a_widget_view_without_its_state_is_not_saved():
    saved = model()
    saving.without_widget_views(model=saved, path="notebooks/04.ipynb", contents_manager=None)
    assert [c["outputs"] for c in saved["content"]["cells"]] == [[], [TEXT]]


def test_a_notebook_with_its_widget_state_is_saved_as_it_is():
    saved = model(widgets={"application/vnd.jupyter.widget-state+json": {"state": {}}})
    untouched = copy.deepcopy(saved)
    saving.without_widget_views(model=saved, path="a.ipynb", contents_manager=None)
    assert saved == untouched


def test_other_files_are_saved_as_they_are():
    for other in ({"type": "file", "format": "text", "content": "x"}, {"type": "notebook", "content": None}):
        untouched = copy.deepcopy(other)
        saving.without_widget_views(model=other, path="a.txt", contents_manager=None)
        assert other == untouched


def test_the_shipped_configuration_enables_the_extension():
    config = json.loads((JUPYTER_CONFIG / "jupyter_server_config.d" / "diffswerve_lite.json").read_text())
    assert config == {"ServerApp": {"jpserver_extensions": {"diffswerve_lite.saving": True}}}
    assert saving._jupyter_server_extension_points() == [{"module": "diffswerve_lite.saving"}]


def test_a_png_beside_a_widget_view_is_kept_and_only_the_view_dropped():
    """An output holding a widget view and a figure lost the figure too (issue 27)."""
    figure = {"output_type": "display_data", "metadata": {},
              "data": {saving.WIDGET_VIEW: {"model_id": "77", "version_major": 2, "version_minor": 0},
                       "image/png": "iVBORw0KGgo=", "text/plain": "<Figure size 640x480 with 1 Axes>"}}
    saved = model()
    saved["content"]["cells"][0]["outputs"].append(copy.deepcopy(figure))
    saving.without_widget_views(model=saved, path="a.ipynb", contents_manager=None)
    outputs = saved["content"]["cells"][0]["outputs"]
    assert outputs == [{"output_type": "display_data", "metadata": {},
                        "data": {"image/png": "iVBORw0KGgo=", "text/plain": "<Figure size 640x480 with 1 Axes>"}}]


def test_refresh_keeps_the_png_too():
    """classroom refresh strips widget views by the same rule."""
    from diffswerve_lite.classroom import cli
    outputs = [copy.deepcopy(VIEW), {"output_type": "display_data", "metadata": {},
                                     "data": {saving.WIDGET_VIEW: {"model_id": "1"}, "image/png": "AA=="}}]
    assert cli.outputs_without_widget_views(outputs) == [{"output_type": "display_data", "metadata": {},
                                                          "data": {"image/png": "AA=="}}]
