"""The corpus of malformed inputs of the newer commands (issue 30): ``sweep``, ``sweep-plot``,
``calibrate``, ``replay``, ``hj`` and ``reproduce``, their options, their files and the
directories they read back. Used by ``test_fuzz_commands.py``.

A case is a ``fuzz_cases.Case``: ``args`` after ``uavintercept``, ``{f}`` the case's file
(its ``text``), ``{tmp}`` its directory, ``setup`` a named preparation
(``test_fuzz_commands.SETUPS``: a real recorded run, a real finished sweep, a calibration's
directory, each damaged in one way), ``expected`` words of the one error line. Every case is
refused before any work: no trial, cell, solve or episode runs.
"""

from __future__ import annotations

from dataclasses import replace

from calibrate_files import TINY

from fuzz_cases import Case

QUICK_EVERY = 4  # a quarter of the cases run in the default suite, the rest with -m slow

SWEEP_HEAD = '[sweep]\nscenario = "seed-montecarlo"\nepisodes = 4\n'
AXIS = '[[sweep.axis]]\nkey = "capture_radius_km"\nvalues = [1.0, 2.0]\n'
SWEEP_OK = SWEEP_HEAD + AXIS
CALIBRATION = TINY.format(trials=3, t_max=200.0)


def _calibration(old: str, new: str) -> str:
    assert old in CALIBRATION, old
    return CALIBRATION.replace(old, new, 1)


def sweep_file_cases() -> list[Case]:
    """Sweep files that cannot run, each refused before any cell is built."""
    texts = [
        ("empty", "", "missing a required key: 'sweep'"),
        ("no table", "episodes = 3\n", "unknown key 'episodes'"),
        ("sweep not a table", "sweep = 3\n", "sweep"),
        ("no scenario", "[sweep]\nepisodes = 3\n" + AXIS, "missing a required key: 'scenario'"),
        ("no axis", SWEEP_HEAD, "needs at least one [[sweep.axis]]"),
        ("episodes 0", SWEEP_OK.replace("episodes = 4", "episodes = 0"), "sweep.episodes"),
        ("episodes 10^7", SWEEP_OK.replace("episodes = 4", "episodes = 10000000"), "1000000"),
        ("episodes string", SWEEP_OK.replace("episodes = 4", 'episodes = "4"'), "got '4'"),
        ("seed -1", SWEEP_OK + "", "sweep.seed"),
        (
            "unknown design",
            SWEEP_OK.replace("episodes = 4", 'episodes = 4\npaired = "x"'),
            "unknown design 'x'",
        ),
        (
            "unknown key",
            SWEEP_OK.replace("episodes = 4", "episodes = 4\ncolour = 1"),
            "unknown key 'sweep.colour'",
        ),
        (
            "unknown scenario key",
            SWEEP_HEAD + '[[sweep.axis]]\nkey = "nope"\nvalues = [1]\n',
            "'nope' is not a scenario key",
        ),
        (
            "bad cell value",
            SWEEP_HEAD + '[[sweep.axis]]\nkey = "dt_s"\nvalues = [-1.0]\n',
            "dt_s: Input should be greater than 0",
        ),
        ("axis twice", SWEEP_OK + AXIS, "swept twice"),
        (
            "linspace n 0",
            SWEEP_HEAD + '[[sweep.axis]]\nkey = "dt_s"\nlinspace = [0.5, 1, 0]\n',
            "linspace",
        ),
        (
            "linspace nan",
            SWEEP_HEAD + '[[sweep.axis]]\nkey = "dt_s"\nlinspace = [nan, 1, 2]\n',
            "finite",
        ),
        (
            "10^10 cells",
            SWEEP_HEAD
            + "".join(
                f'[[sweep.axis]]\nkey = "{k}"\nlinspace = [1.0, 2.0, 100000]\n'
                for k in ("capture_radius_km", "threat_radius_km")
            ),
            "at most 100,000 cells",
        ),
        (
            "10^6 tasks",
            SWEEP_HEAD.replace("episodes = 4", "episodes = 1000\nblock = 1")
            + '[[sweep.axis]]\nkey = "capture_radius_km"\nlinspace = [1.0, 2.0, 2000]\n',
            "at most 1,000,000 tasks",
        ),
        (
            "10^8 episodes",
            SWEEP_HEAD.replace("episodes = 4", "episodes = 1000000")
            + '[[sweep.axis]]\nkey = "capture_radius_km"\nlinspace = [1.0, 2.0, 200]\n',
            "at most 100,000,000 episodes",
        ),
        (
            "zip lengths",
            SWEEP_HEAD + '[[sweep.axis]]\nkey = "dt_s"\nvalues = [1.0]\nzip = "z"\n'
            '[[sweep.axis]]\nkey = "capture_radius_km"\nvalues = [1.0, 2.0]\nzip = "z"\n',
            "different lengths",
        ),
        (
            "sample range",
            SWEEP_HEAD + '[sweep.sample]\nmethod = "sobol"\ncount = 4\n[[sweep.sample.axis]]\n'
            'key = "dt_s"\nrange = [2.0, 1.0]\n',
            "low < high",
        ),
        (
            "unknown preset",
            SWEEP_OK.replace("seed-montecarlo", "no-such-preset"),
            "unknown scenario",
        ),
        ("a scenario file", "dt_s = 1.0\n[defenders]\ncount = 3\n", "looks like a scenario file"),
        ("a calibration file", CALIBRATION, "looks like a calibration file"),
        ("nested", "a = " + "[" * 400 + "]" * 400, "nested more than 16 deep"),
        ("not UTF-8", b'[sweep]\nscenario = "caf\xe9"\n', "not UTF-8"),
    ]
    cases = []
    for name, text, words in texts:
        if name == "seed -1":
            text = SWEEP_OK.replace("episodes = 4", "episodes = 4\nseed = -1")
            words = "sweep.seed: Input should be greater than or equal to 0"
        cases.append(Case(f"sweep file: {name}", ("sweep", "{f}", "--out", "{tmp}/o"),
                          words, text))  # fmt: skip
    return cases


def sweep_option_cases() -> list[Case]:
    """``sweep``'s options and output places."""
    run = ("sweep", "{f}", "--out", "{tmp}/o")
    schedulers = [
        ("not a scheduler", "must be an address tcp://host:port"),
        ("", "must be an address tcp://host:port"),
        ("tcp://", "must be an address tcp://host:port"),
        ("tcp://127.0.0.1", "must be an address tcp://host:port"),
        ("tcp://127.0.0.1:99999", "--scheduler"),
        ("http://127.0.0.1:8786", "--scheduler"),
        ("tcp://127.0.0.1:1", "nothing listens there"),
        ("tcp://[::1:1", "--scheduler"),
    ]
    cases = [
        Case(f"sweep --scheduler {s!r}", (*run, "--scheduler", s), words, SWEEP_OK)
        for s, words in schedulers
    ]
    for w, words in (("0", "'--workers'"), ("-1", "'--workers'"), ("x", "'--workers'"),
                     ("100000", "--workers: must be from 1 to")):  # fmt: skip
        cases.append(Case(f"sweep --workers {w}", (*run, "--workers", w), words, SWEEP_OK))
    cases += [
        Case(
            "sweep --out a file",
            ("sweep", "{f}", "--out", "{f}"),
            "exists and is not a directory",
            SWEEP_OK,
        ),  # fmt: skip
        Case(
            "sweep --out under a file",
            ("sweep", "{f}", "--out", "{f}/o"),
            "is a file, not a directory",
            SWEEP_OK,
        ),  # fmt: skip
        Case(
            "sweep --out a run",
            ("sweep", "{f}", "--out", "{tmp}/run"),
            "holds a uavintercept run, not a sweep",
            SWEEP_OK,
            setup="run",
        ),  # fmt: skip
        Case(
            "sweep --out foreign",
            ("sweep", "{f}", "--out", "{tmp}/foreign"),
            "was not written by uavintercept",
            SWEEP_OK,
            setup="foreign",
        ),  # fmt: skip
        Case("sweep missing file", ("sweep", "{tmp}/none.toml"), "does not exist"),
        Case("sweep a directory", ("sweep", "{tmp}"), "is a directory"),
        Case("sweep no file", ("sweep",), "Missing argument"),
    ]
    return cases


def sweep_plot_cases() -> list[Case]:
    """Directories ``sweep-plot`` cannot read: of another kind, unfinished, damaged."""
    plot = ("sweep-plot", "{tmp}/sw")
    return [
        Case("sweep-plot missing", ("sweep-plot", "{tmp}/none"), "does not exist"),
        Case("sweep-plot a file", ("sweep-plot", "{f}"), "is not a directory", "x"),
        Case("sweep-plot empty dir", ("sweep-plot", "{tmp}"), "not a sweep's directory"),
        Case(
            "sweep-plot a run",
            ("sweep-plot", "{tmp}/run"),
            "holds a uavintercept run, not a sweep",
            setup="run",
        ),  # fmt: skip
        Case(
            "sweep-plot an experiment",
            ("sweep-plot", "{tmp}/exp"),
            "holds a uavintercept experiment, not a sweep",
            setup="experiment_marker",
        ),
        Case("sweep-plot unfinished", plot, "the sweep has not finished", setup="sweep_no_cells"),
        Case(
            "sweep-plot truncated cells",
            plot,
            "cells.parquet: not a readable Parquet file",
            setup="sweep_truncated_cells",
        ),  # fmt: skip
        Case(
            "sweep-plot cells copied in",
            plot,
            "not the cells table of this sweep",
            setup="sweep_foreign_cells",
        ),  # fmt: skip
        Case(
            "sweep-plot cells a directory",
            plot,
            "cells.parquet: not a file",
            setup="sweep_cells_dir",
        ),  # fmt: skip
        Case(
            "sweep-plot no manifest",
            plot,
            "missing (the sweep's manifest)",
            setup="sweep_no_manifest",
        ),  # fmt: skip
        Case("sweep-plot sweep.toml altered", plot, "sweep.toml", setup="sweep_other_toml"),
        Case(
            "sweep-plot scenario.toml damaged", plot, "scenario.toml", setup="sweep_bad_scenario"
        ),  # fmt: skip
    ]


def calibrate_cases() -> list[Case]:
    """Calibration files and options that cannot run, refused before any trial."""
    cal = ("calibrate", "{f}", "--out", "{tmp}/cal")
    files = [
        ("a sweep file", SWEEP_OK, "looks like a sweep file"),
        ("a scenario file", "dt_s = 1.0\n[attackers]\ncount = 1\n", "looks like a scenario file"),
        ("empty", "", "missing required keys: 'name', 'target' and 'param'"),
        ("name only", 'name = "x"\n', "missing required keys: 'target' and 'param'"),
        ("no name", CALIBRATION.replace('name = "tiny"', ""), "missing a required key: 'name'"),
        ("name with a slash", CALIBRATION.replace('name = "tiny"', 'name = "a/b"'), "name"),
        (
            "unknown statistic",
            _calibration('statistic = "paired.max"', 'statistic = "nope"'),
            "unknown statistic 'nope'",
        ),
        (
            "unknown study key",
            _calibration('study = "max_gain_s"', 'study = "nope"'),
            "is not a key of the study's figures",
        ),
        (
            "trials 10^6",
            _calibration("trials = 3", "trials = 1000000"),
            "budget.trials: Input should be less than or equal to 100000",
        ),
        ("trials 0", _calibration("trials = 3", "trials = 0"), "budget.trials"),
        (
            "z gap without a standard error",
            _calibration('study = "max_gain_s"\ngap = "log"', 'study = "max_gain_s"\ngap = "z"'),
            "gap = 'z' for 'paired.max' (not a proportion) needs a standard error",
        ),
        (
            "z gap at a share of 1",
            _calibration('study = 1.0\ngap = "absolute"', 'study = 1.0\ngap = "z"'),
            "(a proportion at the study's value 1) needs a standard error",
        ),
        (
            "range without the study's value",
            _calibration("range = [0.891, 0.948]", "range = [0.5, 0.9]"),
            "range = [0.5, 0.9] must hold the study's value 0.924242",
        ),
        (
            "range reversed",
            _calibration("range = [0.891, 0.948]", "range = [0.948, 0.891]"),
            "must be [low, high] with low < high",
        ),
        (
            "range of one number",
            _calibration("range = [0.891, 0.948]", "range = [0.9]"),
            "target[3].range",
        ),
        (
            "range not numbers",
            _calibration("range = [0.891, 0.948]", 'range = ["a", "b"]'),
            "target[3].range",
        ),
        (
            "se negative",
            _calibration("range = [0.891, 0.948]", "se = -0.1"),
            "target[3].se",
        ),
        (
            "se on a log gap",
            _calibration('gap = "log"', 'gap = "log"\nse = 0.5'),
            "se applies to gap = 'z' only",
        ),
        ("rungs decreasing", _calibration("rungs = [3, 6]", "rungs = [6, 3]"), "strictly"),
        ("rungs empty", _calibration("rungs = [3, 6]", "rungs = []"), "budget.rungs"),
        (
            "17 rungs",
            _calibration("rungs = [3, 6]", f"rungs = {list(range(1, 18))}"),
            "budget.rungs",
        ),
        ("rung 10^8", _calibration("rungs = [3, 6]", "rungs = [3, 100000000]"), "10000000"),
        (
            "10^8 episodes",
            _calibration("rungs = [3, 6]", "rungs = [3, 9000000]").replace(
                "trials = 3", "trials = 10"
            ),  # 10 x (2 x 9,000,003 + 2) episodes
            "at most 100,000,000 episodes a calibration",
        ),
        ("final_top 10^4", _calibration("final_top = 1", "final_top = 10000"), "budget.final_top"),
        (
            "final seeds repeated",
            _calibration("final_seeds = [1, 2]", "final_seeds = [1, 1]"),
            "distinct seeds",
        ),
        (
            "final seed 2**63",
            _calibration("final_seeds = [1, 2]", "final_seeds = [9223372036854775808]"),
            "beyond 64 bits",
        ),  # fmt: skip
        ("sampler_seed -1", _calibration("sampler_seed = 1", "sampler_seed = -1"), "sampler_seed"),
        (
            "reduction_factor 1",
            _calibration("startup_trials = 2", "reduction_factor = 1"),
            "budget.reduction_factor",
        ),
        (
            "param key and derived",
            _calibration('key = "capture_radius_km"', 'key = "capture_radius_km"\nderived = "x"'),
            "param",
        ),  # fmt: skip
        ("param no range", _calibration("range = [0.5, 8.0]\nlog = true\n", ""), "range"),
        (
            "param range reversed",
            _calibration("range = [0.5, 8.0]", "range = [8.0, 0.5]"),
            "low < high",
        ),
        (
            "param log from 0",
            _calibration("range = [0.5, 8.0]", "range = [0.0, 8.0]"),
            "log range needs low > 0",
        ),
        (
            "param one choice",
            _calibration('choices = ["persistent", "visible_only"]', 'choices = ["persistent"]'),
            "at least two choices",
        ),
        ("param unknown key", _calibration('key = "capture_radius_km"', 'key = "nope"'), "nope"),
        (
            "param value refused",
            _calibration("range = [0.5, 8.0]", "range = [-2.0, 8.0]"),
            "param[0]",
        ),
        (
            "unknown budget key",
            _calibration("trials = 3", "trials = 3\nepochs = 2"),
            "unknown key 'budget.epochs'",
        ),
        ("unknown key", "colour = 1\n" + CALIBRATION, "unknown key 'colour'"),
        (
            "fixed unknown key",
            _calibration("t_max_s = 200.0", "t_max_s = 200.0\nnope = 1"),
            "fixed",
        ),
        ("nested", "a = " + "{b = " * 50 + "1" + "}" * 50, "nested more than 16 deep"),
    ]
    cases = [Case(f"calibrate file: {name}", cal, words, text) for name, text, words in files]
    options = [
        ("--trials 0", ("--trials", "0"), "'--trials'"),
        ("--trials 100001", ("--trials", "100001"), "'--trials'"),
        ("--trials x", ("--trials", "x"), "'--trials'"),
        ("--nope", ("--nope",), "No such option: --nope"),
    ]
    cases += [Case(f"calibrate {n}", (*cal, *a), w, CALIBRATION) for n, a, w in options]
    cases += [
        Case("calibrate no file", ("calibrate",), "give a calibration file"),
        Case("calibrate missing file", ("calibrate", "{tmp}/none.toml"), "does not exist"),
        Case("calibrate a directory", ("calibrate", "{tmp}"), "is a directory"),
        Case(
            "calibrate --out a file",
            ("calibrate", "{f}", "--out", "{f}"),
            "exists and is not a directory",
            CALIBRATION,
        ),  # fmt: skip
        Case(
            "calibrate --out a run",
            ("calibrate", "{f}", "--out", "{tmp}/run"),
            "holds a uavintercept run, not a calibration",
            CALIBRATION,
            setup="run",
        ),
        Case(
            "calibrate damaged study",
            cal,
            "study.db: not a readable Optuna study",
            CALIBRATION,
            setup="calibration_bad_db",
        ),  # fmt: skip
        Case(
            "calibrate truncated study",
            cal,
            "study.db: not a readable Optuna study",
            CALIBRATION,
            setup="calibration_truncated_db",
        ),  # fmt: skip
        Case(
            "calibrate study a directory",
            cal,
            "study.db: is not a file",
            CALIBRATION,
            setup="calibration_db_dir",
        ),  # fmt: skip
        Case(
            "calibrate another search",
            cal,
            "holds a calibration of another search",
            CALIBRATION,
            setup="calibration_other",
        ),  # fmt: skip
    ]
    return cases


def replay_cases() -> list[Case]:
    """Directories ``replay`` cannot read, and its options."""
    rp = ("replay", "{tmp}/run", "--out", "{tmp}/p.html")
    return [
        Case("replay missing", ("replay", "{tmp}/none"), "does not exist"),
        Case("replay a file", ("replay", "{f}"), "is not a directory", "x"),
        Case("replay empty dir", ("replay", "{tmp}"), "nothing was recorded"),
        Case(
            "replay an experiment",
            ("replay", "{tmp}/exp"),
            "holds a uavintercept experiment, not a run",
            setup="experiment_marker",
        ),
        Case(
            "replay a sweep",
            ("replay", "{tmp}/sw"),
            "holds a uavintercept sweep, not a run",
            setup="sweep",
        ),  # fmt: skip
        Case(
            "replay truncated episodes",
            rp,
            "episodes.parquet: not a readable episode table",
            setup="run_truncated_episodes",
        ),  # fmt: skip
        Case(
            "replay junk attackers",
            rp,
            "attackers.parquet: not a readable attacker table",
            setup="run_junk_attackers",
        ),  # fmt: skip
        Case("replay episode as text", rp, "column 'episode' holds", setup="run_text_episode"),
        Case("replay no column", rp, "no column 'end_time_s'", setup="run_no_column"),
        Case("replay no scenario", rp, "no scenario.toml", setup="run_no_scenario"),
        Case(
            "replay other scenario", rp, "recorded for another scenario", setup="run_other_scenario"
        ),  # fmt: skip
        Case("replay damaged index", rp, "index.json", setup="run_bad_index"),
        Case(
            "replay episode not recorded",
            (*rp, "--episode", "7"),
            "episode 7 was not recorded",
            setup="run",
        ),  # fmt: skip
        Case(
            "replay 101 episodes",
            (*rp, *[a for k in range(101) for a in ("--episode", str(k))]),
            "at most 100 episodes a page",
            setup="run",
        ),  # fmt: skip
        Case("replay --episode x", (*rp, "--episode", "x"), "'--episode'", setup="run"),
        Case(
            "replay --out .txt",
            ("replay", "{tmp}/run", "--out", "{tmp}/p.txt"),
            "must end in .html",
            setup="run",
        ),  # fmt: skip
        Case(
            "replay --out a directory",
            ("replay", "{tmp}/run", "--out", "{tmp}/d.html"),
            "is a directory",
            setup="run_dir_html",
        ),  # fmt: skip
        Case(
            "replay over a user's page",
            ("replay", "{tmp}/run", "--out", "{tmp}/mine.html"),
            "was not written by uavintercept replay",
            setup="run_user_page",
        ),  # fmt: skip
    ]


def hj_cases() -> list[Case]:
    """``hj`` options refused before any solve (and before JAX is imported)."""
    grids = [
        ("100000,100000,100000", "at most 8 GiB"),
        ("2000,2000,200", "at most 8 GiB"),
        ("61,61", "three integers NX,NY,NPSI"),
        ("61,61,36,4", "three integers NX,NY,NPSI"),
        ("a,b,c", "three integers NX,NY,NPSI"),
        ("", "three integers NX,NY,NPSI"),
        ("3,61,36", "at least 5 nodes"),
        ("-61,61,36", "at least 5 nodes"),
        ("1e3,61,36", "three integers NX,NY,NPSI"),
    ]
    cases = [Case(f"hj solve --grid {g!r}", ("hj", "solve", "--grid", g), w) for g, w in grids]
    for h, w in (("0", "--horizon"), ("-1", "--horizon"), ("nan", "--horizon"),
                 ("inf", "--horizon"), ("1e9", "at most 8 GiB"), ("x", "'--horizon'")):  # fmt: skip
        cases.append(Case(f"hj solve --horizon {h}", ("hj", "solve", "--horizon", h), w))
    for b in ("0", "-1", "nan", "inf"):
        cases.append(Case(f"hj solve --box {b}", ("hj", "solve", "--box", b), "--box"))
    cases += [
        Case("hj solve --accuracy", ("hj", "solve", "--accuracy", "best"), "--accuracy: must be"),
        Case("hj solve --set no =", ("hj", "solve", "--set", "x"), "--set: expected KEY=VALUE"),
        Case("hj solve --set unknown", ("hj", "solve", "--set", "nope=1"), "unknown key 'nope'"),
        Case("hj solve --set bad value", ("hj", "solve", "--set", "dt_s=-1"), "dt_s"),
        Case("hj solve unknown preset", ("hj", "solve", "no-such"), "unknown scenario"),
        Case("hj solve missing file", ("hj", "solve", "{tmp}/none.toml"), "does not exist"),
        Case(
            "hj solve per-agent speeds",
            ("hj", "solve", "--set", "defenders.speed_km_s=[0.4, 0.5, 0.4, 0.4]"),
            "one value for the whole team",
        ),
        Case(
            "hj solve inf turn rate",
            ("hj", "solve", "--set", 'attackers.max_turn_rate_deg_s="inf"'),
            "finite turn rate",
        ),  # fmt: skip
    ]
    plot = ("hj", "plot", "--out", "{tmp}/s.png")
    cases += [
        Case(
            "hj plot --compare unknown",
            (*plot, "--compare", "nope=1"),
            "--compare 'nope=1': seed-fig8: unknown key 'nope'",
        ),  # fmt: skip
        Case("hj plot --compare empty", (*plot, "--compare", ";"), "--compare: expected"),
        Case(
            "hj plot --compare bad",
            (*plot, "--compare", "capture_radius_km=-1"),
            "--compare 'capture_radius_km=-1'",
        ),  # fmt: skip
        Case(
            "hj plot --compare grid",
            (*plot, "--grid", "1,1", "--compare", "dt_s=1"),
            "--grid: three integers",
        ),  # fmt: skip
        Case(
            "hj plot 8 --compare",
            (*plot, *[a for k in range(8) for a in ("--compare", f"capture_radius_km={k + 1}")]),
            "at most 7 further rows",
        ),
        Case("hj plot --psi x", (*plot, "--psi", "x"), "--psi: comma-separated degrees"),
        Case("hj plot --psi nan", (*plot, "--psi", "0,nan"), "--psi: finite degrees"),
        Case("hj plot --psi 37", (*plot, "--psi", ",".join(["1"] * 37)), "at most 36 headings"),
        Case("hj plot --extent 0", (*plot, "--extent", "0"), "--extent: must be a positive"),
        Case("hj plot --extent nan", (*plot, "--extent", "nan"), "--extent"),
        Case("hj plot --out .avi", ("hj", "plot", "--out", "{tmp}/s.avi"), "must end in .png"),
        Case(
            "hj plot --out a directory",
            ("hj", "plot", "--out", "{tmp}/d.png"),
            "is a directory",
            setup="dir_png",
        ),  # fmt: skip
        Case(
            "hj plot --out under a file",
            ("hj", "plot", "--out", "{f}/s.png"),
            "is a file, not a directory",
            "x",
        ),  # fmt: skip
        Case("hj plot big grid", (*plot, "--grid", "999,999,999"), "at most 8 GiB"),
    ]
    cc = ("hj", "crosscheck")
    for opts, words in (
        (("--step", "0"), "--step: must be a positive"),
        (("--step", "-1"), "--step: must be a positive"),
        (("--step", "nan"), "--step"),
        (("--step", "5e-324"), "at most 100,000"),
        (("--step", "0.001"), "at most 100,000"),
        (("--psi-count", "0"), "--psi-count: must be from 1 to 360"),
        (("--psi-count", "100000"), "--psi-count"),
        (("--x-from", "5", "--x-to", "1"), "x-from < x-to"),
        (("--y-to", "-1"), "--y-to"),
        (("--min-agreement", "101"), "--min-agreement"),
        (("--heuristics-band", "0"), "--heuristics-band"),
        (tuple(a for _ in range(9) for a in ("--grid", "9,9,8")), "--grid: at most 8"),
        (("--grid", "9,9,8", "--grid", "9,9"), "--grid: three integers"),
    ):
        cases.append(Case(f"hj crosscheck {' '.join(opts)[:40]}", (*cc, *opts), words))
    cmp_ = ("hj", "compare")
    for opts, words in (
        (("--defenders", "nope"), "--defenders: unknown strategy 'nope'"),
        (("--attackers", "nope"), "--attackers: unknown strategy 'nope'"),
        (("--defenders", "direct"), "is a strategy for the attackers"),
        (("--defenders", "voronoi-defense,"), "--defenders"),
        (("--episodes", "0"), "'--episodes'"),
        (("--episodes", "100000000"), "'--episodes'"),
        (("--seed", "-1"), "--seed"),
        (
            ("--defenders", ",".join(["pierson"] * 11), "--attackers", ",".join(["direct"] * 10)),
            "110 pairings; at most 100",
        ),
    ):
        cases.append(Case(f"hj compare {' '.join(opts)[:40]}", (*cmp_, *opts), words))
    return cases


def reproduce_cases() -> list[Case]:
    """``reproduce``'s places: the same rule as ``run --out`` (a path of the wrong kind: 2)."""
    r = ("reproduce", "--episodes", "2", "--out", "{tmp}/docs", "--variants", "base")
    return [
        Case("reproduce --work a file", (*r, "--work", "{f}"), "is a file, not a directory", "x"),
        Case(
            "reproduce --work a run",
            (*r, "--work", "{tmp}/run"),
            "holds a uavintercept run, not a reproduction's work directory",
            setup="run",
        ),
        Case(
            "reproduce --work foreign",
            (*r, "--work", "{tmp}/foreign"),
            "holds 'mine.txt', which uavintercept reproduce did not write",
            setup="foreign",
        ),
        Case(
            "reproduce --work an experiment",
            (*r, "--work", "{tmp}/exp"),
            "holds a uavintercept experiment",
            setup="experiment_marker",
        ),  # fmt: skip
        Case(
            "reproduce --out a file",
            ("reproduce", "--episodes", "2", "--out", "{f}", "--work", "{tmp}/w"),
            "is a file, not a directory",
            "x",
        ),  # fmt: skip
        Case("reproduce --episodes x", ("reproduce", "--episodes", "x"), "'--episodes'"),
    ]


def other_kind_cases() -> list[Case]:
    """A file given to the wrong command, named for what it looks like."""
    return [
        Case("run a sweep file", ("run", "{f}"), "looks like a sweep file", SWEEP_OK),
        Case(
            "run a calibration file", ("run", "{f}"), "looks like a calibration file", CALIBRATION
        ),  # fmt: skip
        Case(
            "experiment a sweep file", ("experiment", "{f}"), "looks like a sweep file", SWEEP_OK
        ),  # fmt: skip
        Case(
            "scenario validate a calibration file",
            ("scenario", "validate", "{f}"),
            "uavintercept calibrate FILE",
            CALIBRATION,
        ),  # fmt: skip
        Case(
            "hj solve a sweep file", ("hj", "solve", "{f}"), "looks like a sweep file", SWEEP_OK
        ),  # fmt: skip
    ]


def command_cases() -> list[Case]:
    """Every case of this corpus; every ``QUICK_EVERY``-th is in the quick suite."""
    cases = (
        sweep_file_cases()
        + sweep_option_cases()
        + sweep_plot_cases()
        + calibrate_cases()
        + replay_cases()
        + hj_cases()
        + reproduce_cases()
        + other_kind_cases()
    )
    return [replace(c, extra={"quick": k % QUICK_EVERY == 0}) for k, c in enumerate(cases)]
