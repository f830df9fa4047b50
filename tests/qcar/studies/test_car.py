"""qcar.studies.using: the paper's figures for another car, and nothing of one car served for another."""

from pathlib import Path

from qcar import studies
from qcar.cli import main
from qcar.model import Model
from qcar.studies import basins as sb
from qcar.studies import stability as ss

VEHICLES = Path(__file__).resolve().parents[3] / "examples" / "vehicles"


def test_the_studies_take_the_car_and_give_it_back():
    mine = Model(lam=-1.0, alpha=0.1, beta=0.2)
    paper = sb.panel_model("8a")
    with studies.using(mine):
        m = sb.panel_model("8a")
        assert (m.lam, m.alpha, m.beta) == (-1.0, 0.1, 0.2)
        assert (m.b1, m.b2, m.tau, m.F0) == (paper.b1, paper.b2, paper.tau, paper.F0)   # the figure's own case
        assert "not the paper's vehicle" in studies.car_label()
    assert sb.panel_model("8a") == paper and studies.car_label() == ""


def test_cached_results_are_not_served_across_cars():
    before = ss.fig3_charts()[0].alpha
    with studies.using(Model(alpha=0.25)):
        assert ss.fig3_charts()[0].alpha == 0.25
    assert ss.fig3_charts()[0].alpha == before


def test_qcar_figures_for_a_vehicle(tmp_path, capsys):
    assert main(["figures", "--only", "fig2", "fig4", "--vehicle", str(VEHICLES / "softening.toml"),
                 "--out", str(tmp_path / "f")]) == 0
    files = capsys.readouterr().out.split()
    assert [Path(f).name for f in files] == ["fig2.png", "fig4.png"]
    assert all(Path(f).stat().st_size > 10_000 for f in files)
