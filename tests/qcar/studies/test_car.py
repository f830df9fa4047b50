"""qcar.studies.using: the paper's figures for another car, and nothing of one car served for another."""

from pathlib import Path

from qcar import studies
from qcar.cli import main
from qcar.model import Model
from qcar.studies import basins as sb
from qcar.studies import melnikov as sm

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
    """Every cached study (an lru_cache in qcar.studies) is dropped on the way into another car and out of it:
    Section 4's Fig. 6 search is cached per grid and depends on α (the threshold's 1/α terms)."""
    grid = {"b1": (-2.4, 2.1, 6), "b2": (-1.0, 1.0, 5), "tau": (0.0, 1.0, 4)}

    def found():
        return [(c["n_decreasing"], c["n_in_window"], c["F0c_tau0_range"]) for c in sm.fig6_search(grid)["cases"]]

    paper = found()
    assert sm.fig6_search(grid) is sm.fig6_search(grid)       # served from the cache within one car
    with studies.using(Model(alpha=0.25)):
        mine = found()
        assert mine != paper
        assert sm.fig6_search(grid)["cases"][0]["F0c_tau0_range"] is not None
    assert found() == paper


def test_qcar_figures_for_a_vehicle(tmp_path, capsys):
    assert main(["figures", "--only", "fig2", "fig4", "--vehicle", str(VEHICLES / "softening.toml"),
                 "--out", str(tmp_path / "f")]) == 0
    files = capsys.readouterr().out.split()
    assert [Path(f).name for f in files] == ["fig2.png", "fig4.png"]
    assert all(Path(f).stat().st_size > 10_000 for f in files)
