import json

import numpy as np
import pytest
from typer.testing import CliRunner

from xrl_core.cli import app
from xrl_core.experiments.navigation import run_navigation, summarise

ACTIONS = ["left", "right", "stay"]
pytestmark = pytest.mark.slow  # the README's reproduction (20 x 300), and 100-agent runs


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("nav")
    result = CliRunner().invoke(app, ["reproduce", "navigation", "--agents", "20",
                                      "--episodes", "300", "--seed", "0", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out, json.loads((out / "navigation_results.json").read_text())


def test_writes_every_file(reproduction):
    out, _ = reproduction
    for name in ["navigation_results.json", "navigation_tables.md",
                 "navigation_deterministic.png", "navigation_stochastic.png",
                 "navigation_deterministic_correlation.png",
                 "navigation_stochastic_correlation.png"]:
        assert (out / name).stat().st_size > 1000, name
    tables = (out / "navigation_tables.md").read_text()
    assert "0.0117" in tables and "0.0045" in tables  # the paper's numbers beside ours


def test_results_have_the_documented_shape(reproduction):
    _, results = reproduction
    assert set(results) == {"deterministic", "stochastic"}
    for r in results.values():
        assert set(r["mse_vs_memory"]) == {"learning", "introspection", "noisy"}
        assert set(r["mse_vs_exact"]) == {"memory", "learning", "introspection"}
        assert set(r["final"]) == {"memory", "learning", "introspection", "exact"}
        for block in (r["mse_vs_memory"], r["mse_vs_exact"], r["final"]):
            for per_action in block.values():
                assert list(per_action) == ACTIONS
        labels = r["pearson"]["labels"]
        assert labels[:4] == ["L_m", "R_m", "S_m", "L_l"] and labels[-1] == "S_n"
        matrix = np.array(r["pearson"]["matrix"])
        assert matrix.shape == (12, 12)
        np.testing.assert_allclose(matrix, matrix.T, atol=1e-6)
        assert r["elapsed_s"] > 0


@pytest.mark.parametrize("sigma", [0.0, 0.1])
def test_estimators_beat_the_noisy_control(sigma):
    # The paper's finding (Tables 1-2), averaged over the three actions. The learning-based
    # MSE sits close to the control's: with 20 agents it wins in 9 seeds of 10, with 100 in
    # all 10 we tried, so this checks it where the average over agents is steady.
    r = summarise(run_navigation(sigma, 100, 300, seed=0), np.random.default_rng(1))
    m = r["mse_vs_memory"]
    noisy = np.mean(list(m["noisy"].values()))
    for method in ("learning", "introspection"):
        assert np.mean(list(m[method].values())) < noisy, method
    # The three methods correlate strongly with each other, much less with the noise.
    matrix = np.array(r["pearson"]["matrix"])
    assert matrix[0, 3] > 0.9 and matrix[0, 6] > 0.9  # L_m with L_l and with L_p
    assert matrix[0, 9] < matrix[0, 6]


def test_converged_estimates_approach_the_exact_truth(reproduction):
    _, results = reproduction
    for r in results.values():
        for a in ACTIONS:
            assert abs(r["final"]["memory"][a] - r["final"]["exact"][a]) < 0.1
            assert abs(r["final"]["learning"][a] - r["final"]["exact"][a]) < 0.1
    # Stochastic transitions lower the achievable probability of success.
    assert results["stochastic"]["final"]["exact"]["right"] < \
        results["deterministic"]["final"]["exact"]["right"]


def test_other_sigma_and_many_agents(tmp_path):
    result = CliRunner().invoke(app, ["reproduce", "navigation", "--agents", "200",
                                      "--episodes", "20", "--sigma", "0.3", "--no-plots",
                                      "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    results = json.loads((tmp_path / "navigation_results.json").read_text())
    assert list(results) == ["sigma_0.3"]
    assert results["sigma_0.3"]["agents"] == 200


def test_same_seed_reproduces():
    a = summarise(run_navigation(0.1, 5, 30, seed=9), np.random.default_rng(0))
    b = summarise(run_navigation(0.1, 5, 30, seed=9), np.random.default_rng(0))
    a.pop("elapsed_s"), b.pop("elapsed_s")
    assert a == b


def test_repeats_report_the_spread(tmp_path):
    from xrl_core.experiments.navigation import reproduce

    results = reproduce(agents=5, episodes=30, seed=3, sigmas=[0.1], out=tmp_path,
                        plots=False, repeats=3)
    rep = results["stochastic"]["repeats"]
    assert rep["repeats"] == 3
    stats = rep["mse_vs_memory"]["learning"]["left"]
    assert stats["sd"] > 0 and stats["mean"] > 0
    assert 0.0 <= rep["below_noisy"]["introspection"] <= 1.0
    assert "Over 3 independent seeds" in (tmp_path / "navigation_tables.md").read_text()
