"""A Jupyter server extension: a notebook is saved without the widget views it cannot show again.

A widget's output in a notebook is only a reference (a model id) to a model that lives in the running
kernel. Saved without the widgets' state (JupyterLab does not save it by default), that reference
shows "Error displaying widget: model not found" once the notebook is reopened, and it changes the
file on every run (a random id): RISE saves the notebook each time a slideshow starts (Alt+R), and
JupyterLab autosaves. This extension drops such outputs before any notebook is written, as
``classroom refresh`` does, so that presenting a notebook that was run leaves it as it is stored.
A notebook that carries its widgets' state (metadata "widgets") is saved untouched.

pip installs ``jupyter-config/jupyter_server_config.d/diffswerve_lite.json`` into the environment's
``etc/jupyter``, which enables it for every ``jupyter lab`` started from that environment.
"""

from __future__ import annotations

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def without_widget_views(model: dict, path: str | None = None, contents_manager: object = None,
                         **kwargs: object) -> None:
    """A pre-save hook (jupyter_server's ContentsManager): drop the widget views a notebook cannot show.

    Every widget-view output of a notebook model whose widget state is not saved with it is
    removed, in place; any other model is left alone.

    Parameters
    ----------
    model : dict
        The contents model being saved (jupyter_server's: "type", "content", ...).
    path : str, optional
        Its path (unused: the hook's signature).
    contents_manager : object, optional
        The ContentsManager saving it (unused).
    **kwargs : object
        Whatever else jupyter_server passes (unused).
    """
    if model.get("type") != "notebook" or not isinstance(model.get("content"), dict):
        return
    notebook = model["content"]
    if notebook.get("metadata", {}).get("widgets"):
        return
    for cell in notebook.get("cells", []):
        if cell.get("cell_type") == "code" and cell.get("outputs"):
            cell["outputs"] = outputs_without_widget_views(cell["outputs"])


def outputs_without_widget_views(outputs: list) -> list:
    """The outputs, each without its widget view; one left with only the widget's text is dropped.

    An output that also holds an image or HTML (a figure shown beside a widget, say) keeps them:
    only its widget view goes. One whose only other entry is text/plain (the widget's repr, such as
    "IntSlider(value=3)") is dropped as a whole, as that text only stands in for the widget.

    Parameters
    ----------
    outputs : list of dict
        A code cell's outputs (nbformat's dicts, or NotebookNodes).

    Returns
    -------
    list of dict
        The outputs kept (the others are the same objects, changed in place).
    """
    kept = []
    for output in outputs:
        data = output.get("data") if isinstance(output, dict) else None
        if not isinstance(data, dict) or WIDGET_VIEW not in data:
            kept.append(output)
            continue
        del data[WIDGET_VIEW]
        if set(data) - {"text/plain"}:
            kept.append(output)
    return kept


def _jupyter_server_extension_points():
    return [{"module": "diffswerve_lite.saving"}]


def _load_jupyter_server_extension(server_app) -> None:
    server_app.contents_manager.register_pre_save_hook(without_widget_views)
    server_app.log.info("diffswerve_lite.saving: notebooks are saved without widget views they cannot show")
