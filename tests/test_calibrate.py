"""The joint calibration: file model, space, distance, pruner, and a tiny run end to end."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from calibrate_files import tiny_file
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import ScenarioError
from uavintercept.experiments.calibrate import space
from uavintercept.experiments.calibrate.distance import (
    LOG_FLOOR,
    MISSING_GAP,
    distance,
    gap,
    met,
    outside,
    standard_error,
)
from uavintercept.experiments.calibrate.evaluate import evaluate
from uavintercept.experiments.calibrate.model import (
    CalibrationError,
    Param,
    Target,
    load_calibration,
)
from uavintercept.experiments.paired import run_experiment
from uavintercept.rules.search.plan import SearchPlan

ROOT = Path(__file__).resolve().parents[1]
optuna = pytest.importorskip("optuna")

KEY = "unknown scenario key 'capture_km'"
GUARD = '[[param]]\nkey = "defense.guard_mode"\nchoices = ["dr_only", "x"]\n'
HEAD = 'name = "x"\n[[target]]\nstatistic = "paired.max"\nstudy = "max_gain_s"\n'
PARAM = '[[param]]\nkey = "capture_radius_km"\nrange = [0.5, 2.0]\n'
BAD_FILES = {
    "unknown statistic": (HEAD.replace("paired.max", "paired.maxx") + PARAM, "unknown statistic"),
    "unknown study key": (HEAD.replace('"max_gain_s"', '"gain"') + PARAM, "'gain' is not a key"),
    "empty range": (HEAD + PARAM.replace("[0.5, 2.0]", "[2.0, 0.5]"), "low < high"),
    "log from zero": (HEAD + PARAM.replace("0.5", "0") + "log = true\n", "low > 0"),
    "no targets": ('name = "x"\n' + PARAM, "target"),
    "unknown scenario key": (HEAD + PARAM.replace("capture_radius_km", "capture_km"), KEY),
    "capture radius past the threat radius": (
        HEAD + PARAM.replace("2.0]", "6.0]"), "allow_capture_radius_above_threat"
    ),
    "both key and derived": (HEAD + PARAM + 'derived = "turn_step_deg"\n', "exactly one of key"),
    "unknown derived": (HEAD + '[[param]]\nderived = "nope"\nrange = [1, 2]\n', "unknown 'nope'"),
    "bad choice": (HEAD + GUARD, "guard_mode"),
    "same name twice": (HEAD + PARAM + PARAM, "appear twice"),
    "unknown field": (HEAD + PARAM + "[budget]\nrung = [3]\n", "unknown key 'budget.rung'"),
    "rungs not increasing": (HEAD + PARAM + "[budget]\nrungs = [6, 3]\n", "strictly increasing"),
    "z gap without a standard error": (
        HEAD + 'gap = "z"\n' + PARAM, "gap = 'z' for 'paired.max' (not a proportion) needs"
    ),
    "z gap at a proportion of 1": (
        HEAD.replace("paired.max", "paired.both_captured_share").replace('"max_gain_s"', "1.0")
        + 'gap = "z"\n' + PARAM,
        "(a proportion at the study's value 1) needs a standard error",
    ),
    "range without the study's value": (
        HEAD + "range = [6.0, 7.0]\n" + PARAM, "must hold the study's value 5.84"
    ),
    "range reversed": (HEAD + "range = [7.0, 5.0]\n" + PARAM, "low < high"),
    "se off a z gap": (HEAD + "se = 0.5\n" + PARAM, "se applies to gap = 'z' only"),
    "se not positive": (HEAD + 'gap = "z"\nse = 0\n' + PARAM, "target[0].se"),
    "unknown gap": (HEAD + 'gap = "zz"\n' + PARAM, "target[0].gap"),
}  # fmt: skip


@pytest.mark.parametrize("text, message", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_bad_files_are_one_line_naming_the_field(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(CalibrationError, match="bad.toml") as err:
        load_calibration(path)
    assert message in str(err.value) and "\n" not in str(err.value)
    res = CliRunner().invoke(app, ["calibrate", str(path), "--check"])
    assert res.exit_code == 2 and message in res.output


def test_the_example_file_loads():
    cal, mc, fig8 = load_calibration(ROOT / "examples" / "calibrate-study.toml")
    assert [t.statistic for t in cal.target][:3] == [
        "fig8.engagement_share",
        "paired.p_positive",
        "paired.max",
    ]
    assert not mc.allow_capture_radius_above_threat and fig8.attackers.start_km == [(180.0, 80.0)]
    assert len(cal.param) >= 15
    # the capture radius is searched inside the threat radius, every target by its z-score
    radius = next(p for p in cal.param if p.key == "capture_radius_km")
    assert radius.range[1] < mc.threat_radius_km
    assert {t.gap for t in cal.target} == {"z"} and all(t.range for t in cal.target)


def test_the_example_file_without_the_opt_in_refuses_a_range_past_the_threat_radius(tmp_path):
    text = (ROOT / "examples" / "calibrate-study.toml").read_text()
    path = tmp_path / "study.toml"
    path.write_text(text.replace("range = [0.5, 4.99]", "range = [0.5, 8.0]"))
    with pytest.raises(CalibrationError, match="allow_capture_radius_above_threat") as err:
        load_calibration(path)
    assert "capture_radius_km = 8.0" in str(err.value) and "\n" not in str(err.value)


def test_schema_lists_the_sections():
    res = CliRunner().invoke(app, ["calibrate", "--schema"])
    assert res.exit_code == 0
    props = json.loads(res.output)["properties"]
    assert {"target", "param", "budget", "fixed"} <= set(props)


def test_gaps():
    assert gap(0.45, 0.225, "relative") == pytest.approx(1.0)
    assert gap(5.84 * 3, 5.84, "log") == pytest.approx(math.log(3))
    assert gap(5.84 / 3, 5.84, "log") == pytest.approx(math.log(3))
    assert gap(-4.0, 5.84, "log") == pytest.approx(-math.log(LOG_FLOOR))
    assert gap(0.8, 1.0, "absolute", 0.5) == pytest.approx(0.4)
    assert gap(math.nan, 1.0, "relative") == MISSING_GAP == gap(None, 1.0, "log")
    targets = [
        Target(statistic="paired.max", study="max_gain_s", gap="log", weight=2.0),
        Target(statistic="paired.p_positive", study=0.5, label="p"),
    ]
    d, gaps = distance({"paired.max": 5.84 * math.e, "paired.p_positive": 0.75}, targets)
    assert gaps == pytest.approx({"paired.max": 2.0, "p": 0.5}) and d == pytest.approx(2.5)


def test_z_gaps_count_standard_errors_of_the_pairs_played():
    p = Target(statistic="paired.p_positive", study="p_positive", gap="z", range=(0.891, 0.948))
    played = {"paired.pairs": 330.0, "paired.both_captured_share": 326 / 330}
    # binomial at the study's 305/330 over the 326 pairs captured in both arms
    se = math.sqrt((305 / 330) * (25 / 330) / 326)
    assert standard_error(p, played) == pytest.approx(se)
    stats = {**played, "paired.p_positive": 0.847}
    _, gaps = distance(stats, [p])
    assert gaps["P(dT > 0)" if p.label else p.statistic] == pytest.approx((305 / 330 - 0.847) / se)
    assert gaps[p.name] > 5  # 8 points on 330 pairs: more than 5 standard errors
    # fewer pairs, a larger standard error; never below the floor (a quarter of the range)
    few = {"paired.pairs": 66.0, "paired.both_captured_share": 1.0}
    assert standard_error(p, few) == pytest.approx(math.sqrt((305 / 330) * (25 / 330) / 66))
    many = {"paired.pairs": 1e6, "paired.both_captured_share": 1.0}
    assert standard_error(p, many) == pytest.approx((0.948 - 0.891) / 4)
    # a deterministic figure, or one without a binomial model: the floor alone
    share = Target(statistic="fig8.engagement_share", study=0.225, gap="z", range=(0.205, 0.245))
    assert standard_error(share, played) == pytest.approx(0.01)
    top = Target(statistic="paired.max", study=5.84, gap="z", se=0.5)
    assert distance({"paired.max": 6.84}, [top])[0] == pytest.approx(2.0)
    assert distance({"paired.max": math.nan}, [top])[0] == MISSING_GAP
    # met: inside the range where there is one, else a gap at most near
    assert met(p, {**played, "paired.p_positive": 0.9}) and not met(p, stats)
    assert outside([p, share, top], {**stats, "fig8.engagement_share": 0.25}) == [
        "paired.p_positive",
        "fig8.engagement_share",
    ]
    assert met(top, {"paired.max": 5.84 + 0.25 * 0.5}) and not met(top, {"paired.max": 9.0})


def test_derived_anchor_radius_moves_the_starts_and_the_search_sector(fig8):
    p = Param(derived="anchor_radius_km", range=(25.0, 60.0))
    s = space.apply_changes(fig8, space.param_changes(p, 40.0, fig8), "test")
    starts = np.asarray(s.defenders.start_km)
    centre = np.asarray(s.protected_area.center_km)
    chord_point_distance = 40.0 * math.cos(math.radians(30.0))  # bearings 15-75: +-30 deg
    assert np.hypot(*(starts - centre).T).min() > chord_point_distance - 1e-9
    plan = SearchPlan.from_scenario(s)
    assert np.allclose(plan.anchors, starts, atol=1e-9)  # the starts are the anchors


def test_turn_step_follows_the_time_step_and_none_means_absent(fig8):
    params = [
        Param(name="step", choices=[{"dt_s": 1.0}, {"dt_s": 0.2}], labels=["1", "0.2"]),
        Param(derived="turn_step_deg", range=(2.0, 10.0)),
        Param(key="evasion.horizon_s", choices=["none", 60.0]),
        Param(key=["defenders.sensor.range_km", "attackers.sensor.range_km"], range=(15, 30)),
    ]
    values = {"step": "0.2", "turn_step_deg": 5.0, "evasion.horizon_s": "none",
              "defenders.sensor.range_km+attackers.sensor.range_km": 25.0}  # fmt: skip
    changes = space.trial_changes(values, params, fig8)
    s = space.apply_changes(fig8, changes, "test")
    assert s.dt_s == 0.2 and s.defenders.max_turn_rate_deg_s == pytest.approx(25.0)
    assert s.attackers.max_turn_rate_deg_s == pytest.approx(25.0)
    assert s.evasion.horizon_s is None
    assert s.defenders.sensor.range_km == s.attackers.sensor.range_km == 25.0


def test_neighbours():
    lin = Param(key="search.swath_km", range=(20.0, 30.0))
    assert space.neighbours(lin, 29.5, 0.1) == pytest.approx([28.5, 30.0])
    log = Param(key="capture_radius_km", range=(0.5, 8.0), log=True)
    assert space.neighbours(log, 2.0, 0.25) == pytest.approx([1.0, 4.0])
    cat = Param(key="defense.guard_mode", choices=["dr_overlap", "dr_only", "switching"])
    assert space.neighbours(cat, "dr_only", 0.1) == ["dr_overlap", "switching"]


def test_capture_radius_opt_in(fig8):
    with pytest.raises(ScenarioError, match="allow_capture_radius_above_threat"):
        fig8.replace(capture_radius_km=5.0)
    with pytest.warns(UserWarning, match="allow_capture_radius_above_threat"):
        s = fig8.replace(capture_radius_km=6.0, allow_capture_radius_above_threat=True)
    assert s.capture_radius_km == 6.0


def test_rung_pruner_keeps_the_best_third():
    from uavintercept.experiments.calibrate.search import RungPruner

    study = optuna.create_study(direction="minimize")
    pruner = RungPruner([10, 100], 3)
    decisions = []
    for value in [5.0, 3.0, 4.0, 1.0, 2.0, 6.0]:
        trial = study.ask()
        trial.report(value, step=10)
        frozen = study._storage.get_trial(trial._trial_id)
        decisions.append(pruner.prune(study, frozen))
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
    # kept while among the best max(1, n // 3) of the n values reported at step 10
    assert decisions == [False, False, True, False, True, True]
    trial = study.ask()
    trial.report(0.5, step=100)  # the last rung never prunes
    assert not pruner.prune(study, study._storage.get_trial(trial._trial_id))


def test_evaluate_agrees_with_run_experiment(tmp_path, montecarlo, fig8):
    short = {"t_max_s": 1200.0}
    mc, f8 = montecarlo.replace(**short), fig8.replace(**short)
    stats = evaluate(mc, f8, pairs=6, seed=2023, attacker_range=True)
    ref = run_experiment(mc, out=tmp_path / "exp", episodes=6, seed=2023).statistics
    assert ref["n_both_captured"] > 0  # (so that the Delta T statistics exist)
    assert stats["paired.both_captured_share"] == ref["n_both_captured"] / 6
    assert stats["paired.breach_rate_evasion"] == ref["breach_rate"]["evasion"]
    assert stats["paired.max"] == ref["max"] and stats["paired.p_positive"] == ref["p_positive"]
    detect = stats["fig8.first_detection_s"]
    if math.isfinite(detect):  # straight at O until then: the range is R0 - v t
        assert stats["fig8.attacker_range_at_detection_km"] == pytest.approx(
            145.6 - 0.3063 * detect, abs=0.5
        )


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A tiny calibration (3 trials of 3 and 6 pairs), run once through the command line."""
    root = tmp_path_factory.mktemp("cal")
    file, out = tiny_file(root, trials=3), root / "out"
    res = CliRunner().invoke(app, ["calibrate", str(file), "--out", str(out)])
    assert res.exit_code == 0, res.output
    return file, out


def test_tiny_calibration_writes_its_report_data(tiny_run):
    _, out = tiny_run
    data = json.loads((out / "calibration.json").read_text())
    assert data["trials"]["finished"] == 3 and data["trials"]["complete"] >= 1
    best = data["best"][0]
    assert len(best["per_seed"]) == 2 and best["seeds"] == [1, 2]
    assert best["mean_distance"] == pytest.approx(np.mean(best["distances"]))
    assert [(r["misses"], r["mean_distance"]) for r in data["best"]] == sorted(
        (r["misses"], r["mean_distance"]) for r in data["best"]
    )
    # misses: the figures outside the targets' ranges, seed by seed
    p = [s["paired.p_positive"] for s in best["per_seed"]]
    assert best["misses"] == sum(x is None or not 0.891 <= x <= 0.948 for x in p)
    assert data["sensitivity"]["trial"] == best["trial"] and data["sensitivity"]["rows"]
    assert data["costs"]["trial_cpu_s"] > 0
    assert data["feasibility"]["trials"] == data["trials"]["complete"]
    # the preset is the base scenario with the best changes, and plays the stored figures
    preset = load_scenario(out / "seed-calibrated.toml")
    changes = data["preset"]["changes"]
    again = load_scenario("seed-montecarlo").replace(name="seed-calibrated", **changes)
    assert preset == again
    f8 = load_scenario("seed-fig8").replace(**changes)
    stats = evaluate(preset, f8, pairs=4, seed=1, attacker_range=True)
    stored = best["per_seed"][0]
    for key in ("paired.max", "paired.both_captured_share", "fig8.engagement_share"):
        assert (stats[key] == stored[key]) or (math.isnan(stats[key]) and stored[key] is None)


def test_a_rerun_resumes_the_study(tiny_run, tmp_path):
    file, done = tiny_run
    out = tmp_path / "copy"
    shutil.copytree(done, out)
    runner = CliRunner()
    res = runner.invoke(app, ["calibrate", str(file), "--out", str(out), "--trials", "4"])
    assert res.exit_code == 0, res.output
    assert "(4/4)" in res.output and "(3/4)" not in res.output  # only the new trial is played
    data = json.loads((out / "calibration.json").read_text())
    assert data["trials"]["finished"] == 4
    # a file that only adds a check continues the same study; one that searches otherwise
    # (another fixed t_max) is refused
    checked = tmp_path / "checked.toml"
    check = '[[check]]\nstatistic = "fig8.first_detection_s"\nstudy = "detection_s"\n'
    checked.write_text(file.read_text() + check)
    res = runner.invoke(app, ["calibrate", str(checked), "--out", str(out), "--trials", "4"])
    assert res.exit_code == 0, res.output
    data = json.loads((out / "calibration.json").read_text())
    assert data["trials"]["finished"] == 4 and data["checks"][0]["study"] == pytest.approx(
        144.67, abs=0.01
    )
    other = tiny_file(tmp_path, trials=3, t_max=300.0)
    res = runner.invoke(app, ["calibrate", str(other), "--out", str(out)])
    assert res.exit_code == 2 and "--force" in res.output


def test_the_report_renders_the_joint_calibration(tiny_run, tmp_path):
    _, out = tiny_run
    docs = tmp_path / "docs"
    args = ["reproduce", "--episodes", "3", "--variants", "base", "--out", str(docs)]
    args += ["--work", str(tmp_path / "work"), "--calibration", str(out / "calibration.json")]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    text = (docs / "reproduction.md").read_text()
    data = json.loads((out / "calibration.json").read_text())
    best = data["best"][0]
    for heading in (
        "## 4. Joint calibration: 3 trials",
        f"### `seed-calibrated`: trial {best['trial']}",
        "### Parameter importances",
        f"### Sensitivity around trial {best['trial']}",
        "### Which figures are met together",
        "**Joint verdict.**",
        "## 5. What the study's figures require",
        "| first detection | 144.7 s |",
        "| that defender's start, from O, at least | 37.0 km |",
    ):
        assert heading in text
    assert f"| {best['trial']} | {best['mean_distance']:.2f} (" in text
    # the z target's range: the preset's figures against it seed by seed, the verdict on
    # them, and the trade-off figure of P(Delta T > 0) against max Delta T
    assert "Against the study's precision (each target's range; the re-evaluation chose" in text
    assert "| paired.p_positive | 92.4% | 89.1% to 94.8% |" in text
    assert "does not reach the study's precision" in text or "inside the study's" in text
    assert "![P(ΔT > 0) against max ΔT](figures/calibration-tradeoff.png)" in text
    assert (docs / "figures" / "calibration-tradeoff.png").stat().st_size > 0
    assert {"trial", "values", "met"} <= set(data["feasibility"]["points"][0])
    facts = json.loads((docs / "reproduction.json").read_text())
    assert facts["joint"]["rerun"]["seeds"] == [1, 2]
    # the shipped preset is not this tiny calibration's best, and the report says so
    assert not facts["joint"]["rerun"]["matches_best"] and "is **not**" in text


def test_paired_tables_pair_the_episodes(montecarlo):
    from uavintercept.experiments.calibrate.evaluate import paired_tables

    t = paired_tables(montecarlo.replace(t_max_s=300.0), pairs=4, seed=3)
    assert isinstance(t, pd.DataFrame) and t["episode"].tolist() == [0, 1, 2, 3]
