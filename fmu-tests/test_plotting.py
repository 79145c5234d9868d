"""fmpy's own plotting of a result, as a user of the venv would call it:
`fmpy.util.plot_result` needs plotly, and to save a file kaleido with a
headless Chromium (all installed by scripts/setup-python and
scripts/install-system-packages)."""

import fmpy.util
from fmpy import simulate_fmu

from conftest import built, fmu_file


def swinging_plant():
    return simulate_fmu(str(built(fmu_file("FlexibleJoint"))), stop_time=2.0, output_interval=1e-2,
                        start_values={"q1_0": 0.3, "dq1_0": 0.5, "q2_0": 0.3, "dq2_0": 0.5})


def test_plot_result_saves_an_image_of_a_result(tmp_path):
    result = swinging_plant()
    svg, png = tmp_path / "plant.svg", tmp_path / "plant.png"
    fmpy.util.plot_result(result, filename=str(svg))
    fmpy.util.plot_result(result, names=["q1", "q2"], filename=str(png))
    text = svg.read_text()
    assert text.startswith("<svg") and all(f"{name} [" in text for name in ("q1", "dq1", "q2", "dq2")), text[:200]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000


def test_the_plotly_figure_of_a_result_writes_html(tmp_path):
    # The interactive form: fmpy's figure, written as a self-contained page.
    html = tmp_path / "plant.html"
    fmpy.util.create_plotly_figure(swinging_plant()).write_html(str(html))
    text = html.read_text()
    assert "<html>" in text and "plotly" in text and '"q1' in text.replace(" ", "")
