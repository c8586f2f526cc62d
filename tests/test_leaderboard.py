"""``uavintercept leaderboard``: the suite, the scores against the episodes they come from,
resuming, the engines, bad input, and the page in Chromium."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from uavintercept import simulate
from uavintercept.errors import DamagedFileError
from uavintercept.experiments.leaderboard import load_suite, make_plan, play, write_board
from uavintercept.experiments.leaderboard.scores import commit
from uavintercept.experiments.leaderboard.suite import SuiteError
from uavintercept.experiments.stats import wilson_interval
from uavintercept.strategies.learned import Policy, save_policy
from uavintercept.strategies.learned.observation import feature_count

ROOT = Path(__file__).resolve().parents[1]
TASKS = ["literal", "hexagon-two"]
EPISODES = 6
ROWS = "rs => rs.map(r => r.dataset.entry)"


def policy_file(path: Path, team: str = "defenders") -> Path:
    own, other = (4, 1) if team == "defenders" else (1, 4)
    w = np.random.default_rng(5).normal(0, 0.7, 2 * feature_count(own, other) + 1)
    start = "voronoi-defense" if team == "defenders" else None
    return save_policy(Policy(team=team, weights=w, own_count=own, opponent_count=other,
                              start_strategy=start), path)  # fmt: skip


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    root = tmp_path_factory.mktemp("lb")
    learned = f"learned:{policy_file(root / 'p.npz')}"
    suite = load_suite("standard-v1")
    plan = make_plan(suite, "defenders", ["voronoi-defense", "pure-pursuit", learned], TASKS,
                     EPISODES)  # fmt: skip
    done = play(plan, out=root / "out", workers=1)
    return plan, root / "out", write_board(plan, root / "out"), done, learned


def test_the_suite_has_its_tasks():
    suite = load_suite("standard-v1")
    names = [t.name for t in suite.tasks]
    assert len(names) >= 7
    assert {"literal", "calibrated", "fast-attacker", "hexagon-two", "swarm-8v4",
            "swarm-32v16-waves"} <= set(names)  # fmt: skip
    hexagon = next(t for t in suite.tasks if t.name == "hexagon-two")
    assert len(hexagon.scenario.region.vertices_km) == 6 and hexagon.scenario.attackers.count == 2
    fast = next(t for t in suite.tasks if t.name == "fast-attacker").scenario
    assert fast.attackers.speed_km_s / fast.defenders.speed_km_s == pytest.approx(1.18, abs=0.01)
    assert any("sensing" in why for why in suite.head.left_out)


def test_version_two_is_version_one_with_the_sensing_task():
    """standard-v2 (the default) adds SPEC 12's task to standard-v1's, which it leaves as
    they were (a task never changes within a version)."""
    from uavintercept.cli.leaderboard import STANDARD as CLI_DEFAULT
    from uavintercept.experiments.leaderboard import STANDARD

    assert CLI_DEFAULT == STANDARD
    one, two = load_suite("standard-v1"), load_suite("standard-v2")
    assert STANDARD == "standard-v2" and two.head.left_out == []
    assert [t.spec for t in two.tasks[: len(one.tasks)]] == [t.spec for t in one.tasks]
    (sensing,) = two.tasks[len(one.tasks) :]
    sc = sensing.scenario
    assert sensing.name == "sensing-links" and sc.tracking.filter.label == "kalman"
    assert (sc.comms.range_km, sc.comms.delay_s, sc.comms.loss) == (60.0, 2.0, 0.1)
    assert sc.defenders.sensor.p_detect == 0.8 and sc.defenders.sensor.noise_km == 0.5


def test_scores_are_those_of_the_episodes(board):
    plan, out, data, done, learned = board
    assert done.blocks_run == len(plan.blocks()) and done.blocks_skipped == 0
    cells = {(r["task"], r["entry"]): r for r in data["results"]}
    for cell in plan.cells:
        eps = simulate(cell.scenario, episodes=EPISODES, seed=cell.seed, record=0).episodes
        r = cells[(cell.task.name, cell.entry)]
        m = cell.scenario.attackers.count
        k = int(eps["attackers_captured"].sum())
        assert r["score"] == k / (EPISODES * m)
        assert (r["score_lo"], r["score_hi"]) == pytest.approx(wilson_interval(k, EPISODES * m))
        assert r["episodes"] == EPISODES and r["seed"] == cell.task.spec.seed
        assert r["capture_share"] == float((eps.outcome == "captured").mean())
    # the 4v1 policy cannot observe two attackers: it skips that task, said so
    assert [(s["task"], s["entry"]) for s in data["skipped"]] == [("hexagon-two", learned)]
    means = {r["entry"]: r["mean_score"] for r in data["ranking"]}
    for entry, mean in means.items():
        mine = [r["score"] for r in data["results"] if r["entry"] == entry]
        assert mean == pytest.approx(np.mean(mine))
    ranked = data["ranking"]
    assert [r["tasks_played"] for r in ranked] == sorted((r["tasks_played"] for r in ranked),
                                                         reverse=True)  # fmt: skip
    for a, b in zip(ranked, ranked[1:], strict=False):
        assert a["overlaps_next"] == (a["mean_score_lo"] <= b["mean_score_hi"])
    for key in ("python", "numba", "numpy", "package_version", "commit"):
        assert key in data["environment"]
    entries = {e["entry"]: e for e in data["entries"]}
    assert list(entries) == list(plan.entries)
    assert entries["pure-pursuit"]["origin"] == "built-in"
    assert entries["pure-pursuit"]["factory"].startswith("uavintercept.strategies.")
    path = Path(learned.removeprefix("learned:"))
    assert entries[learned]["origin"] == "policy file"
    assert entries[learned]["policy_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    assert entries["voronoi-defense"]["policy_sha256"] is None
    text = (out / "leaderboard.md").read_text()
    assert text.startswith("<!-- written by `uavintercept leaderboard`")
    assert "not played" in text


def test_the_commit_is_the_packages_checkouts_only(tmp_path):
    """The commit recorded is the checkout's the package runs from; a package installed in a
    virtual environment inside another repository (a user's project) records none."""
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-C", str(tmp_path)]
    subprocess.run([*git, "init", "-q"], check=True)
    (tmp_path / "tracked.py").write_text("")
    subprocess.run([*git, "add", "tracked.py"], check=True)
    subprocess.run([*git, "commit", "-q", "-m", "x"], check=True)
    head = subprocess.run([*git, "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    (tmp_path / ".venv" / "lib").mkdir(parents=True)
    (tmp_path / ".venv" / "lib" / "scores.py").write_text("")
    assert commit(tmp_path / "tracked.py") == head.strip()
    assert commit(tmp_path / ".venv" / "lib" / "scores.py") is None
    assert commit(Path("/") / "no-such" / "scores.py") is None


def test_rerun_resumes_and_refuses_a_damaged_block(board):
    plan, out, data, _, _ = board
    again = play(plan, out=out, workers=1)
    assert again.blocks_run == 0 and again.blocks_skipped == len(plan.blocks())
    assert write_board(plan, out)["results"] == data["results"]
    block = sorted((out / "episodes").glob("cell=0/*.parquet"))[0]
    saved = block.read_bytes()
    try:
        block.write_bytes(saved[:-40])
        with pytest.raises(DamagedFileError):
            play(plan, out=out, workers=1)
    finally:
        block.write_bytes(saved)


def test_bad_entries_and_tasks_are_refused():
    suite = load_suite("standard-v1")
    with pytest.raises(SuiteError, match="unknown suite 'standard-v9'"):
        load_suite("standard-v9")
    with pytest.raises(SuiteError, match="unknown task 'nope'"):
        make_plan(suite, "defenders", ["pierson"], ["nope"])
    with pytest.raises(SuiteError, match="--defenders: entry 'vo-evasion'.*for the attackers.*"
                       r"\(rank it with --attackers: each side is its own board\)"):  # fmt: skip
        make_plan(suite, "defenders", ["vo-evasion"], ["literal"])
    with pytest.raises(SuiteError, match="for the defenders, not the attackers .rank it with "
                       "--defenders"):  # fmt: skip
        make_plan(suite, "attackers", ["pierson"], ["literal"])
    with pytest.raises(SuiteError, match="unknown strategy 'no-such'"):
        make_plan(suite, "defenders", ["no-such"], ["literal"])


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k.startswith(("NUMBA", "HOME", "UAVINTER"))}
    env |= {"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin:/bin"}
    return subprocess.run([sys.executable, "-m", "uavintercept", "leaderboard", *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=600)  # fmt: skip


def test_cli_bad_input_is_one_line_exit_2(tmp_path):
    policy_file(tmp_path / "att.npz", team="attackers")
    policy_file(tmp_path / "def.npz")
    for args, words in [
        (["--suite", "nope"], "--suite: unknown suite 'nope'"),
        (["--defenders", "voronoi-defense,nope"], "unknown strategy 'nope'"),
        (["--tasks", "literal,bogus"], "--tasks: unknown task 'bogus'"),
        (
            ["--defenders", "learned:att.npz"],
            "trained for the attackers, not the defenders (rank it with --attackers",
        ),
        (["--defenders", "learned:def.npz", "--tasks", "swarm-8v4"], "can play no task"),
        (["--defenders", "learned:missing.npz"], "no such file"),
    ]:
        res = cli("--out", "o", *args, cwd=tmp_path)
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0], (args, res.stderr)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "mine.txt").write_text("x")
    res = cli("--out", "busy", "--tasks", "literal", "--episodes", "2", cwd=tmp_path)
    assert res.returncode == 2 and "busy" in res.stderr and len(res.stderr.splitlines()) == 1


def test_a_missing_sweep_extra_is_said_before_anything_is_played(tmp_path, monkeypatch):
    """Without the sweep extra, one line names it (Dask: a traceback at the cluster's start;
    SciPy: one after every episode was played, at the scores' bootstrap)."""
    import importlib.util

    from typer.testing import CliRunner

    from uavintercept.cli import app

    real = importlib.util.find_spec
    for gone, workers, words in [
        ({"distributed"}, "2", "distributed not installed: pip install 'uavintercept[sweep]' "
                               "(--workers 1 plays in this process, without Dask)"),
        ({"scipy"}, "1", "scipy not installed: pip install 'uavintercept[sweep]'"),
        ({"scipy", "distributed"}, "2", "scipy and distributed not installed"),
    ]:  # fmt: skip

        def find_spec(name, *args, gone=gone):
            return None if name in gone else real(name, *args)

        monkeypatch.setattr(importlib.util, "find_spec", find_spec)
        out = tmp_path / "-".join(sorted(gone))
        args = ["leaderboard", "--tasks", "literal", "--episodes", "1", "--workers", workers]
        res = CliRunner().invoke(app, [*args, "--out", str(out)])
        assert res.exit_code == 2, res.output
        lines = res.output.strip().splitlines()
        assert len(lines) == 1 and words in lines[0], res.output
        assert not (out / "episodes").exists() or not any((out / "episodes").iterdir())


@pytest.mark.slow
def test_a_local_cluster_gives_the_same_board(board, tmp_path):
    plan, _, data, _, _ = board
    play(plan, out=tmp_path / "two", workers=2)
    assert write_board(plan, tmp_path / "two")["results"] == data["results"]


@pytest.mark.browser
def test_the_page_works_offline_and_sorts(board):
    from playwright.sync_api import sync_playwright

    from uavintercept.viz.replay.browser import launch_chromium, open_offline

    _, out, data, _, _ = board
    with sync_playwright() as p:
        browser = launch_chromium(p)
        page, log = open_offline(browser, out / "leaderboard.html", replay=False)
        page.wait_for_load_state("load")
        entries = page.eval_on_selector_all("#ranking tbody tr", ROWS)
        assert entries == [r["entry"] for r in data["ranking"]]
        marks = page.eval_on_selector_all("#ranking tbody tr td:last-child",
                                          "ts => ts.map(t => t.textContent)")  # fmt: skip
        assert marks == ["overlaps" if r["overlaps_next"] else "" for r in data["ranking"]]
        page.click("#ranking th[data-key=entry]")
        entries = page.eval_on_selector_all("#ranking tbody tr", ROWS)
        assert entries == sorted(entries)
        page.click("#ranking th[data-key=entry]")
        entries2 = page.eval_on_selector_all("#ranking tbody tr", ROWS)
        assert entries2 == entries[::-1]
        for task in data["tasks"]:
            bars = page.eval_on_selector_all(
                f"div[data-task='{task['name']}'] rect", "b => b.length"
            )
            assert bars == sum(r["task"] == task["name"] for r in data["results"])
        assert all(allowed for _, allowed in log.requests)
        assert log.console_errors() == []
        page.context.close()
        browser.close()
