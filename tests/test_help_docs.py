"""Help and docs that are true (issue 13, item 8): what --help says, scenario show, errors."""

from __future__ import annotations

import re
import tomllib

import typer
from typer.testing import CliRunner

from uavintercept.cli import app
from uavintercept.cli.display import summary_table
from uavintercept.cli.errors import user_errors
from uavintercept.config.loading import load_scenario
from uavintercept.config.scenario import Scenario
from uavintercept.defaults import ATTACKER_STRATEGIES, DEFENDER_STRATEGIES
from uavintercept.records.output import OutputError
from uavintercept.strategies.registry import _builtins

runner = CliRunner()


def help_of(*path: str) -> str:
    res = runner.invoke(app, [*path, "--help"])
    assert res.exit_code == 0, res.output
    return res.output


def flat(text: str) -> str:
    """Help text on one line, words that the wrapping broke at a hyphen joined again."""
    return re.sub(r"-\s+", "-", " ".join(text.split()))


def test_the_help_lists_name_the_registered_strategies():
    for team, names in (("defenders", DEFENDER_STRATEGIES), ("attackers", ATTACKER_STRATEGIES)):
        assert set(names) == {k for k, v in _builtins().items() if v.team == team}
    text = flat(help_of("run"))
    for name in (*DEFENDER_STRATEGIES, *ATTACKER_STRATEGIES):
        assert name in text


def test_run_help_says_the_defaults_and_what_record_does():
    text = flat(help_of("run"))
    assert "results/<scenario name>" in text
    assert "0 keeps none" in text and "snapshot.png" in text and "at most 10" in text
    text = flat(help_of("reproduce"))
    assert "--calibration-episodes" in text and "pairs per calibration variant" in text


def test_no_help_text_holds_markup():
    from test_cli_light import command_paths

    for path in command_paths():
        text = help_of(*path)
        assert "`" not in text and "[/" not in text, (path, text)


def test_scenario_show_prints_every_field_arrays_on_one_line():
    res = runner.invoke(app, ["scenario", "show", "seed-fig8"])
    assert res.exit_code == 0
    text = res.stdout
    assert "vertices_km = [[0.0, 0.0], [200.0, 0.0], [200.0, 200.0], [0.0, 200.0]]" in text
    assert "# start_heading_deg: not set (optional)" in text
    assert "# horizon_s: not set (optional)" in text
    assert 'on_breach = "end"' in text
    assert not any(
        line.strip().rstrip(",").replace(".", "").isdigit() for line in text.splitlines()
    )
    assert Scenario.from_dict(tomllib.loads(text)) == load_scenario("seed-fig8")


def test_the_replaced_ends_episode_key_says_what_replaced_it(tmp_path):
    old = tmp_path / "old.toml"
    old.write_text("[protected_area]\nends_episode = false\n")
    res = runner.invoke(app, ["scenario", "validate", str(old)])
    assert res.exit_code == 2
    assert "on_breach" in res.output and '"ignore"' in res.output


def test_strategy_errors_name_their_file_or_option(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text('[attackers]\nstrategy = "nope"\n')
    for args in (["run", str(bad)], ["scenario", "validate", str(bad)]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2
        assert f"error: {bad}: attackers.strategy: unknown strategy 'nope'" in res.output
    res = runner.invoke(app, ["run", "--defenders", "direct"])
    assert res.exit_code == 2
    assert "error: --defenders: 'direct' is a strategy for the attackers" in res.output
    assert not (tmp_path / "results").exists()


def test_an_error_message_keeps_its_brackets():
    tiny = typer.Typer()

    @tiny.command()
    @user_errors
    def fail() -> None:
        raise OutputError("--out x.mp4: needs imageio: pip install 'uavintercept[anim]'")

    res = runner.invoke(tiny, [])
    assert res.exit_code == 2
    assert "pip install 'uavintercept[anim]'" in res.output


def test_summary_statistics_say_min_and_max():
    stats = {"count": 3, "median": 2.0, "min": 1.0, "max": 3.0}
    summary = {"scenario_name": "x", "episodes": 3, "seed": 0, "outcomes": {"captured": 3}}
    summary |= {k: stats for k in ("interception_time_s", "first_detection_by_defenders_s")}
    summary |= {k: {"count": 0} for k in ("engagement_time_s", "in_fan_time_s", "end_time_s")}
    summary["wall_s"] = 1.0
    from rich.console import Console

    console = Console(record=True, width=120)
    console.print(summary_table(summary))
    assert "median 2.00 (min 1.00, max 3.00)" in console.export_text()
