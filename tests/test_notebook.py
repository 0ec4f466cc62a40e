"""examples/teaching.ipynb runs top to bottom in a fresh kernel of this interpreter.

The kernel is this test's own Python (``sys.executable``), through a kernelspec
written to a temporary folder, so the test needs nothing beyond
``pip install -e '.[test]'`` (nbclient, nbformat, ipykernel) and is not fooled
by a user-level ``python3`` kernelspec that points at another interpreter.
The kernel starts in examples/, as Jupyter starts it beside the notebook.
"""

from __future__ import annotations

import json
import math
import re
import sys
import time
from pathlib import Path

import nbformat
import pytest
from jupyter_client.kernelspec import KernelSpecManager
from jupyter_client.manager import AsyncKernelManager
from nbclient import NotebookClient

pytestmark = pytest.mark.xdist_group("notebook")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "teaching.ipynb"
KERNEL_NAME = "tandem-ride-test"
PANEL_MIME = "application/vnd.holoviews_exec.v0+json"  # Panel's and HoloViews' output: a Bokeh document, its comm id
HOLOVIEWS_LOAD_MIME = "application/vnd.holoviews_load.v0+json"  # an extension loading BokehJS (hvplot's, Panel's)
HVPLOT_CELLS = 6  # the code cells tagged "hvplot": bump traces, frequency response, speed sweep, nonlinear, map, Pareto


def _kernel_manager(folder: Path) -> AsyncKernelManager:
    spec = folder / "kernels" / KERNEL_NAME
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "tandem-ride test kernel",
        "language": "python",
    }))
    specs = KernelSpecManager(kernel_dirs=[str(folder / "kernels")], ensure_native_kernel=False)
    return AsyncKernelManager(kernel_name=KERNEL_NAME, kernel_spec_manager=specs)


@pytest.fixture(scope="module")
def executed(tmp_path_factory):
    """The notebook after execution, and how long it took (s)."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = NotebookClient(
        nb,
        km=_kernel_manager(tmp_path_factory.mktemp("jupyter")),
        timeout=600,
        startup_timeout=120,
        resources={"metadata": {"path": str(NOTEBOOK.parent)}},
    )
    start = time.perf_counter()
    # raises CellExecutionError, with the traceback, on the first failing cell; shuts the kernel down after
    client.execute(cleanup_kc=True)
    elapsed = time.perf_counter() - start
    print(f"\nexamples/teaching.ipynb executed in {elapsed:.1f} s")
    return nb, elapsed


def _stdout(nb) -> str:
    return "".join(o.text for c in nb.cells if c.cell_type == "code" for o in c.outputs
                   if o.output_type == "stream" and o.name == "stdout")


def test_notebook_is_stored_without_outputs():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code), "clear the outputs before committing"


def test_every_cell_runs(executed):
    nb, elapsed = executed
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors, errors
    assert all(c.execution_count for c in nb.cells if c.cell_type == "code")
    stderr = "".join(o.text for c in nb.cells if c.cell_type == "code" for o in c.outputs
                     if o.output_type == "stream" and o.name == "stderr")
    assert "Traceback" not in stderr, stderr


def test_results_printed(executed):
    out = _stdout(executed[0])
    # the walk mode of the walking beam, found and labelled
    walk = re.search(r"walk mode: ([0-9.]+) Hz, damping ratio ([0-9.]+)", out)
    assert walk, out
    assert 3.0 < float(walk[1]) < 15.0 and 0.0 < float(walk[2]) < 0.5
    # random road ISO C: the rear-tire DLC of both variants, finite and inside the linear model's range
    dlc = {v: float(x) for v, x in re.findall(r"(8dof|9dof) worst rear-tire DLC: (\S+)", out)}
    assert set(dlc) == {"8dof", "9dof"}, out
    assert all(math.isfinite(x) and 0.0 < x < 1.0 for x in dlc.values()), dlc
    assert dlc["9dof"] > dlc["8dof"]  # the lightly damped walk mode loads the tandem's tires harder
    # the speed sweep found a limit for both, and the nonlinear run reports modelled lift-off
    assert len(re.findall(r"highest safe speed [0-9.]+ m/s", out)) == 2, out
    assert "9dof, nonlinear: Tire lift-off" in out and "modelled" in out


def test_plots_and_dashboard_render_inline(executed):
    nb = executed[0]
    code = [c for c in nb.cells if c.cell_type == "code"]
    panel_outputs = [o for c in code for o in c.outputs
                     if o.output_type in ("display_data", "execute_result") and PANEL_MIME in o.get("data", {})]
    assert len(panel_outputs) >= HVPLOT_CELLS + 1  # the HoloViews plots and the dashboard (+ the extensions' output)

    dashboard = [c for c in code if "dashboard" in c.metadata.get("tags", [])]
    assert len(dashboard) == 1
    results = [o for o in dashboard[0].outputs if o.output_type == "execute_result"]
    assert results and PANEL_MIME in results[-1].data, dashboard[0].outputs
    html = results[-1].data["text/html"]
    # a rendered Bokeh document of the whole layout: the sidebar's sliders and the tabs are in it
    assert "docs_json" in html, html[:500]
    assert '"name":"Slider"' in html and '"name":"TabPanel"' in html and '"name":"Figure"' in html
    assert "Row" in results[-1].data.get("text/plain", "")


def _figure_ranges(html: str, axis: str) -> list[str]:
    # the ids of the figures' x or y ranges in a rendered Bokeh document: a range shared by several
    # figures is written out once and referred to by its id from the others
    return re.findall(rf'"{axis}_range":{{(?:"type":"object","name":"\w+",)?"id":"([^"]+)"', html)


def test_hvplot_cells_render_holoviews(executed):
    nb = executed[0]
    code = [c for c in nb.cells if c.cell_type == "code"]
    # `import hvplot.pandas` in the first cell loads HoloViews' Bokeh extension into the page
    setup = [o for o in code[0].outputs if o.output_type == "display_data"]
    assert any(HOLOVIEWS_LOAD_MIME in o.get("data", {}) for o in setup), [list(o.get("data", {})) for o in setup]

    tagged = [c for c in code if "hvplot" in c.metadata.get("tags", [])]
    assert len(tagged) == HVPLOT_CELLS
    for cell in tagged:
        assert ".hvplot." in cell.source, cell.source
        results = [o for o in cell.outputs if o.output_type == "execute_result"]
        assert results, cell.source
        data = results[-1].data
        assert PANEL_MIME in data, list(data)
        assert re.match(r":(Layout|Overlay|NdOverlay)", data["text/plain"]), data["text/plain"]  # a HoloViews object
        assert "docs_json" in data["text/html"] and '"name":"Figure"' in data["text/html"]

    # the bump run: four panels, one above the other, sharing the t axis (one x range) but not the y axes
    bump = tagged[0]
    assert '"z_ch"' in bump.source and ".cols(1)" in bump.source
    result = [o for o in bump.outputs if o.output_type == "execute_result"][-1].data
    assert result["text/plain"].startswith(":Layout")
    for name in ("(z_ch)", "(a_z_s)", "(F_t2)", "(F_t3)", "[variant]"):
        assert name in result["text/plain"], result["text/plain"]
    x_ranges, y_ranges = _figure_ranges(result["text/html"], "x"), _figure_ranges(result["text/html"], "y")
    assert len(x_ranges) == 4 and len(set(x_ranges)) == 1, x_ranges
    assert len(set(y_ranges)) == 4, y_ranges

    # the design study: a map (heat maps) and the Pareto front over the scatter of all designs
    study_map, pareto = tagged[4], tagged[5]
    assert "HeatMap" in [o for o in study_map.outputs if o.output_type == "execute_result"][-1].data["text/plain"]
    text = [o for o in pareto.outputs if o.output_type == "execute_result"][-1].data["text/plain"]
    assert "pareto_front(" in pareto.source and text.count(":Scatter") == 2 and ":Curve" in text, text
