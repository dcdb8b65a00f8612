"""The example notebook runs end to end on a real kernel, with its figure inline."""

import shutil

import pytest

from conftest import ROOT

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")


def test_the_tour_notebook_executes_with_its_plot(tmp_path):
    notebook = nbformat.read(ROOT / "python" / "examples" / "tour.ipynb", as_version=4)
    client = nbclient.NotebookClient(notebook, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    outputs = [cell.get("outputs", []) for cell in notebook.cells if cell.cell_type == "code"]
    magic = outputs[1]
    printed = "".join(o.get("text", "") for o in magic if o.output_type == "stream")
    assert "normal modes" in printed and "3.132092" in printed, printed
    figures = [o for o in magic if o.output_type == "display_data" and "image/svg+xml" in o.data]
    assert len(figures) == 1 and "<svg" in figures[0].data["image/svg+xml"]
    assert (tmp_path / "pendulum.svg").exists()
    frequency = "".join(o.get("text", "") for o in outputs[2])
    assert "omega = 3.132092 rad/s, sqrt(g/l) = 3.132092" in frequency
    moon = "".join(o.get("text", "") for o in outputs[3])
    # Energy is conserved: theta swings between ±0.5.
    assert moon.startswith("201 samples; theta ranges over -0.5 to 0.5"), moon


def test_the_magic_reports_errors_located_and_sets_inputs(capsys):
    from IPython.testing.globalipapp import get_ipython

    import mech

    ip = get_ipython()
    ip.run_line_magic("load_ext", "mech")
    ip.user_ns["k"] = 4.0
    ip.run_cell_magic("mech", "-i k -o spring", "param k = 1\ncoord x\nL = 1/2*x'^2 - 1/2*k*x^2\ninit x = 1\nmodes")
    # ω = √k with the notebook's k = 4, in the cell's output and in the stored model.
    assert "2" in capsys.readouterr().out
    assert ip.user_ns["spring"].modes().omega[0] == pytest.approx(2.0, rel=1e-12)
    with pytest.raises(mech.MechError) as info:
        ip.run_cell_magic("mech", "", "coord x\nL = 1/2*x'^2 - y\n")
    assert info.value.line == 2
