"""examples/tour.ipynb runs top to bottom in a real Jupyter kernel (nbclient), and says what it shows."""

from __future__ import annotations

import nbformat
from nbclient import NotebookClient

from tests.ctools import EXAMPLES, ROOT


def _text(cell) -> str:
    out = []
    for o in cell.get("outputs", []):
        out.append(o.get("text", ""))
        data = o.get("data", {})
        out.append(data.get("text/plain", ""))
        out.append(data.get("text/html", ""))
    return "\n".join(out)


def test_the_tour_notebook_executes():
    nb = nbformat.read(EXAMPLES / "tour.ipynb", as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit the tour without outputs"
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors
    text = "\n".join(_text(c) for c in code)
    assert "lamda1" in text  # the bad spec's problem, with its line
    assert "example1_controller.c" in text
    assert "Signals(code=0" in text
    assert "<table>" in text and "exit" in text  # the verify report rendered as a table
    assert "image/png" in {k for c in code for o in c.get("outputs", []) for k in o.get("data", {})}
    assert "use umf" in text or ">umf<" in text  # the advice for the 0 < L_1 < H_1 band
