"""The corpus of malformed inputs (issue 14): scenario files and command lines, each with the
words its one-line error must contain. Used by ``test_fuzz_inputs.py``.

A case is ``(name, args, expected)``: ``args`` is the command line after ``uavintercept``,
with ``{f}`` standing for the case's scenario file (whose text is ``text``) and ``{tmp}`` for
its directory; ``expected`` must appear in the output.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Case:
    name: str
    args: tuple[str, ...]
    expected: str
    text: str | bytes | None = None  # the scenario file {f}, when the case has one
    code: int = 2
    setup: str | None = None  # a named preparation (test_fuzz_inputs.SETUPS)
    extra: dict = field(default_factory=dict)


NUMBER_FIELDS = (
    "seed",
    "dt_s",
    "t_max_s",
    "threat_radius_km",
    "capture_radius_km",
    "protected_area.radius_km",
    "defenders.count",
    "defenders.speed_km_s",
    "defenders.max_turn_rate_deg_s",
    "defenders.sensor.range_km",
    "defenders.sensor.half_angle_deg",
    "attackers.count",
    "attackers.speed_km_s",
    "attackers.start_radius_km",
    "attackers.sensor.half_angle_deg",
    "evasion.multi_factor",
    "evasion.clear_margin_deg",
    "defense.guard_band_km",
    "defense.guard_hysteresis_km",
    "defense.loiter_offset_km",
    "tracking.coast_s",
    "experiment.pairs",
    "experiment.seed",
)
# values wrong for any number: (TOML text, words of the error)
NOT_NUMBERS = (
    ('"7"', "got '7'"),
    ("true", "got true"),
    ("[1.0, [2.0]]", ""),
    ("{ a = 1 }", ""),
    ("nan", "finite"),
    ("inf", "finite"),
    ("-inf", "finite"),
    ("1e300", "at most 1e9"),
    ("123456789012345678901234567890", "beyond 64 bits"),
    ("1979-05-27", "date or time"),
)
BOOL_FIELDS = (
    "evasion.avoid_all_known",
    "evasion.enabled",
    "evasion.lookahead",
    "attackers.share_knowledge",
    "search.randomize_phase",
)
NOT_BOOLS = (('"yes"', "got 'yes'"), ("1", "got 1"), ("0", "got 0"), ("1.0", "got 1.0"), ("[]", ""))
ENUM_FIELDS = (
    "evasion.threat_test",
    "evasion.multi_threat",
    "protected_area.on_breach",
    "defense.guard_rule",
    "defense.guard_mode",
    "defense.roles.hunter",
    "search.region",
    "search.track_direction",
    "tracking.attacker_memory",
    "tracking.velocity",
    "motion.boundary",
)
NOT_ENUMS = (
    ('"nope"', "must be one of"),
    ("1", "must be one of"),
    ("true", "must be one of"),
    ('""', "must be one of"),
)
SEMANTIC = (  # (field, value, words): values of the right type outside what is allowed
    ("dt_s", "0", "greater than 0"),
    ("dt_s", "-1", "greater than 0"),
    ("dt_s", "1e-12", "time steps"),
    ("dt_s", "5e-324", "time steps"),
    ("t_max_s", "-5", "greater than 0"),
    ("t_max_s", "1e15", "at most 1e9"),
    ("seed", "-3", "greater than or equal to 0"),
    ("seed", "9223372036854775808", "beyond 64 bits"),
    ("seed", "9223372036854775807", "ok"),  # (the largest seed: accepted)
    ("defenders.count", "0", "greater than or equal to 1"),
    ("defenders.count", "4097", "less than or equal to 4096"),  # SPEC 11.5
    ("defenders.count", "100001", "less than or equal to 4096"),
    ("attackers.count", "4097", "less than or equal to 4096"),
    ("attackers.count", "-1", "greater than or equal to 1"),
    ("attackers.launch_s", "[0.0, 10.0]", "lists 2 values but count = 1"),  # SPEC 11.1
    ("attackers.launch_s", "-5.0", "launch time >= 0 s"),
    ("attackers.launch_s", "nan", "attackers.launch_s: must be a finite number (got nan)"),
    ("attackers.launch_s", "[inf]", "attackers.launch_s[0]: must be a finite number (got inf)"),
    ("attackers.launch_s", '"soon"', "attackers.launch_s"),
    ("attackers.spread", '"random"', "must be one of 'independent', 'even', got 'random'"),
    (
        "defense.assignment",
        '"auction"',
        "must be one of 'roles', 'nearest', 'hungarian', 'matching', got 'auction'",
    ),
    ("defense.assignment", "2", "defense.assignment"),
    ("defense.reassign_s", "0", "greater than 0"),
    ("defense.reassign_s", "-10", "greater than 0"),
    ("defense.reassign_margin", "-0.1", "greater than or equal to 0"),
    ("saturation.leg_s", "0", "greater than 0"),
    ("saturation.max_offset_deg", "90", "less than 90"),
    ("capture_radius_km", "6.0", "must be larger than capture_radius_km"),
    ("protected_area.radius_km", "500.0", "not inside the region"),
    ("defenders.sensor.half_angle_deg", "181", "less than or equal to 180"),
    ("defenders.sensor.p_detect", "1.5", "defenders.sensor.p_detect: must be a probability"),
    ("defenders.sensor.p_detect", "-0.1", "must be a probability in [0, 1]"),
    ("defenders.sensor.p_detect", "nan", "defenders.sensor.p_detect"),
    ("attackers.sensor.p_detect", "[0.5, 0.9]", "sensor.p_detect lists 2 values but count = 1"),
    ("defenders.sensor.p_detect", "[0.5, 0.9, 1.0, 2.0]", "must be a probability in [0, 1]"),
    ("defenders.sensor.p_detect", "0.0", "ok"),
    ("defenders.sensor.p_detect_far", "nan", "defenders.sensor.p_detect_far"),
    ("attackers.sensor.p_detect_far", "1.01", "must be a probability in [0, 1]"),
    ("defenders.sensor.p_detect_far", '"far"', "defenders.sensor.p_detect_far"),
    ("defenders.sensor.noise_km", "-1.0", "must be a finite standard deviation >= 0 km"),
    ("defenders.sensor.noise_km", "nan", "defenders.sensor.noise_km"),
    ("defenders.sensor.noise_km", "inf", "defenders.sensor.noise_km"),
    ("defenders.sensor.noise_km", "0.5", 'noise_km > 0 needs tracking.filter = "kalman"'),
    ("attackers.sensor.noise_km", "0.5", "needs tracking.attacker_memory"),
    ("tracking.filter", '"particle"', "tracking.filter: must be one of 'exact', 'kalman'"),
    ("tracking.process_noise", "-1e-4", "greater than or equal to 0"),
    ("tracking.process_noise", "nan", "tracking.process_noise"),
    ("comms.range_km", "0.0", "comms.range_km"),
    ("comms.range_km", "-20.0", "greater than 0"),
    ("comms.range_km", "nan", "comms.range_km"),
    ("comms.range_km", "inf", "comms.range_km"),
    ("comms.range_km", '"far"', "comms.range_km"),
    ("comms.range_km", "60.0", "ok"),
    ("comms.delay_s", "-1.0", "greater than or equal to 0"),
    ("comms.delay_s", "nan", "comms.delay_s"),
    ("comms.delay_s", "5000.0", "comms.delay_s: at most 1,000 time steps of delay"),
    ("comms.loss", "1.5", "less than or equal to 1"),
    ("comms.loss", "-0.1", "greater than or equal to 0"),
    ("comms.loss", "nan", "comms.loss"),
    ("comms.attackers_range_km", "-1.0", "greater than 0"),
    ("comms.bandwidth", "3", "comms.bandwidth"),
    ("defenders.max_turn_rate_deg_s", '"fast"', "inf"),
    ("defenders.max_turn_rate_deg_s", "-5", "positive"),
    ("attackers.approach_bearing_deg", "[75.0, 15.0]", "low <= high"),
    ("attackers.approach_bearing_deg", "[15.0, inf]", "finite"),
    ("attackers.approach_bearing_deg", "[15.0]", "approach_bearing_deg"),
    ("attackers.approach_bearing_deg", "[10.0, 200.0]", "needs 0 < high - low < 180 deg"),
    ("attackers.approach_bearing_deg", "[45.0, 45.0]", "needs 0 < high - low < 180 deg"),
    ("defenders.start_km", "[[60.0, 50.0]]", "lists 1 values but count = 4"),
    ("defenders.start_km", "[[999.0, 50.0], [1, 1], [2, 2], [3, 3]]", "outside the region"),
    ("region.vertices_km", "[[0, 0], [1, 1]]", "region"),
    ("region.vertices_km", "[[0, 0], [0, 200], [200, 200], [200, 0]]", "region"),
    ("experiment.pairs", "0", "experiment.pairs"),
    ("experiment.pairs", "100000000", "experiment.pairs"),
    ("experiment.seed", "9223372036854775807", "ok"),
    ("search.area_shares", "[1.0]", "area_shares"),
    ("search.polygon_km", "[[0, 0], [10, 0], [10, 10]]", "polygon"),
    ("name", "1", "name"),
    ("name", "true", "name"),
    ("name", "[]", "name"),
    ("defenders.strategy", '"nope"', "unknown strategy 'nope'"),
    ("defenders.strategy", '"direct"', "is a strategy for the attackers"),
    ("attackers.strategy", '"voronoi-defense"', "is a strategy for the defenders"),
    ("attackers.strategy", "3", "attackers.strategy"),
)
UNKNOWN_KEYS = (
    "colour = 1",
    "dt = 1.0",
    "defenders.speed = 0.3",
    "defenders.sensor.range = 20",
    "attackers.sensors = {}",
    "evasion.enable = true",
    "protected_area.centre_km = [40, 40]",
    "[defence]\nroles = {}",
    "[evasion]\nhorizon = 3",
    "experiment.pair = 3",
)
SYNTAX = (
    ("[[defenders]]\ncount = 2", "defenders: Input should be an object"),
    ("name = [", "not valid TOML"),
    ("name = 'unterminated", "not valid TOML"),
    ('name = "a"\nname = "b"', "not valid TOML"),
    ("= 3", "not valid TOML"),
    ("dt_s = 1.0.0", "not valid TOML"),
    ("[region\nvertices_km = []", "not valid TOML"),
    ("a = { b = 1, }", "not valid TOML"),
    ("dt_s = 0x", "not valid TOML"),
    ('name = "tab\x01char"', "not valid TOML"),
    ("[a]\n[a]", "not valid TOML"),
    ("seed = 1_", "not valid TOML"),
    ("\x00", "not valid TOML"),
)
NESTING = (
    ("a = " + "[" * 5000 + "]" * 5000, "nested more than 16 deep"),
    ("a = " + "{b = " * 3000 + "1" + "}" * 3000, "nested more than 16 deep"),
    ("a = " + "[" * 17 + "]" * 17, "nested more than 16 deep"),
    (".".join(["a"] * 40) + " = 1", "nested more than 16 deep"),
    ("\n".join("[" + ".".join(["t"] * k) + "]" for k in range(1, 30)), "nested more than 16 deep"),
)
ENCODINGS = (
    (b'name = "caf\xe9"\n', "not UTF-8"),
    (b"\xff\xfe n\x00a\x00", "not UTF-8"),
    (b'name = "cr"\rseed = 3\r', "carriage return"),
    (b"# a comment\r\rseed = 1\r\n", "carriage return"),
    (b"", "holds no settings"),
    (b"# only a comment\n\n   \n", "holds no settings"),
    (b"\n\n", "holds no settings"),
)


def scenario_cases() -> list[Case]:
    """Malformed scenario files, each checked by ``scenario validate`` (and a few by ``run``)."""
    cases = []
    kinds = ((NUMBER_FIELDS, NOT_NUMBERS), (BOOL_FIELDS, NOT_BOOLS), (ENUM_FIELDS, NOT_ENUMS))
    for fields, bad_values in kinds:
        for key in fields:
            for value, words in bad_values:
                cases.append(
                    Case(
                        f"{key}={value}",
                        ("scenario", "validate", "{f}"),
                        words or key,
                        f"{key} = {value}\n",
                    )
                )
    for key, value, words in SEMANTIC:
        code = 0 if words == "ok" else 2
        cases.append(
            Case(
                f"{key}={value}", ("scenario", "validate", "{f}"), words, f"{key} = {value}\n", code
            )
        )
    for text in UNKNOWN_KEYS:
        cases.append(
            Case(f"unknown {text!r}", ("scenario", "validate", "{f}"), "unknown key", text + "\n")
        )
    for text, words in SYNTAX + NESTING:
        cases.append(Case(f"syntax {text[:30]!r}", ("scenario", "validate", "{f}"), words, text))
    for raw, words in ENCODINGS:
        cases.append(Case(f"bytes {raw[:20]!r}", ("scenario", "validate", "{f}"), words, raw))
    cases.append(
        Case(
            "too large",
            ("scenario", "validate", "{f}"),
            "at most 1,048,576",
            "# " + "x" * (1 << 20),
        )
    )
    # the same files through the commands that run them
    for text, words in (
        ("seed = 9223372036854775808\n", "beyond 64 bits"),
        ('seed = "7"\n', "got '7'"),
        ("dt_s = 1e-12\n", "time steps"),
        ("", "holds no settings"),
        ("a = " + "[" * 2000 + "]" * 2000, "nested more than 16 deep"),
        ('[attackers]\nstrategy = "direct"\n', "ignores the design's switch"),
    ):
        for cmd in (("run", "{f}"), ("experiment", "{f}"), ("scenario", "show", "{f}")):
            if "design" in words and cmd[0] != "experiment":
                continue
            cases.append(Case(f"{cmd[0]} {text[:20]!r}", cmd, words, text))
    return cases


def path_cases() -> list[Case]:
    """Paths that are not scenario files."""
    long_name = "x" * 300 + ".toml"
    return [
        Case("directory", ("run", "{tmp}/adir.toml"), "is a directory", setup="dir"),
        Case("dev null", ("run", "/dev/null"), "is a character device"),
        Case("dev null validate", ("scenario", "validate", "/dev/null"), "is a character device"),
        Case("fifo", ("run", "{tmp}/fifo"), "is a named pipe", setup="fifo"),
        Case("socket", ("scenario", "show", "{tmp}/sock"), "is a socket", setup="socket"),
        Case("long name", ("run", long_name), "longer than this system allows"),
        Case(
            "long path",
            ("run", "/".join(["d" * 200] * 30) + ".toml"),
            "longer than this system allows",
        ),
        Case(
            "file as parent", ("run", "{f}/x.toml"), "is a file, not a directory", text="seed = 1\n"
        ),
        Case("missing", ("run", "{tmp}/missing.toml"), "does not exist"),
        Case("missing dir", ("scenario", "validate", "{tmp}/no/such.toml"), "does not exist"),
        Case("unknown preset", ("run", "no-such-preset"), "unknown scenario"),
        Case("loop", ("run", "{tmp}/loop.toml"), "symbolic links", setup="loop"),
        Case("nul in name", ("run", "a\x00b"), "unknown scenario"),
    ]


SEED_BAD = ("-1", "9223372036854775808", "1e30", "2**63", "abc", "", "7.5", "0x10")
COUNT_BAD = ("0", "-1", "1000000000000", "1.5", "x", "")


def cli_cases() -> list[Case]:
    """Options out of range or of the wrong type, unknown names: refused before any work."""
    cases = []
    for cmd in (("run",), ("experiment", "seed-montecarlo")):
        for v in SEED_BAD:
            cases.append(Case(f"{cmd[0]} --seed {v!r}", (*cmd, "--seed", v), "'--seed'"))
        for v in COUNT_BAD:
            cases.append(
                Case(f"{cmd[0]} --episodes {v!r}", (*cmd, "--episodes", v), "'--episodes'")
            )
        cases.append(Case(f"{cmd[0]} --nope", (*cmd, "--nope"), "No such option: --nope"))
        cases.append(
            Case(f"{cmd[0]} --attacker", (*cmd, "--attacker", "nope"), "unknown strategy 'nope'")
        )
        cases.append(
            Case(
                f"{cmd[0]} undecodable",
                (*cmd, "--attacker", "\udcff\udcfe"),
                "--attacker: not UTF-8 text",
            )
        )
        cases.append(
            Case(
                f"{cmd[0]} team",
                (*cmd, "--defenders", "vo-evasion"),
                "is a strategy for the attackers",
            )
        )
    for v in ("0", "-1", "100001", "1000000000", "z"):
        cases.append(Case(f"run --batch-size {v}", ("run", "--batch-size", v), "'--batch-size'"))
    for v in ("-1", "10001", "q"):
        cases.append(Case(f"run --record {v}", ("run", "--record", v), "'--record'"))
    for v in ("0", "-4", "100000000"):
        cases.append(
            Case(
                f"experiment --chunk-size {v}",
                ("experiment", "seed-montecarlo", "--chunk-size", v),
                "'--chunk-size'",
            )
        )
    cases += [
        Case(
            "experiment --paired",
            ("experiment", "seed-montecarlo", "--paired", "nope"),
            "unknown design",
        ),
        Case("experiment no arg", ("experiment",), "Missing argument"),
        Case("unknown command", ("rn",), "No such command 'rn'"),
        Case("scenario unknown", ("scenario", "nope"), "No such command 'nope'"),
        Case("reproduce --episodes 0", ("reproduce", "--episodes", "0"), "'--episodes'"),
        Case(
            "reproduce --variants",
            ("reproduce", "--variants", "nope", "--out", "{tmp}/d", "--work", "{tmp}/w"),
            "unknown ['nope']",
        ),
        Case(
            "reproduce --calibration-episodes",
            ("reproduce", "--calibration-episodes", "-2"),
            "--calibration-episodes",
        ),
    ]
    return cases


def output_cases() -> list[Case]:
    """Output places that cannot be used; refused before any simulation."""
    return [
        Case(
            "run --out a file", ("run", "--out", "{f}"), "exists and is not a directory", text="x"
        ),
        Case(
            "run --out under a file",
            ("run", "--out", "{f}/sub"),
            "is a file, not a directory",
            text="x",
            code=2,  # (a path of the wrong kind: the input)
        ),
        Case("run --out /proc", ("run", "--out", "/proc/uavintercept-test"), "/proc", code=1),
        Case(
            "experiment --out /proc",
            ("experiment", "seed-montecarlo", "--episodes", "2", "--out", "/proc/uavintercept-x"),
            "/proc",
            code=1,
        ),
        Case(
            "experiment --out under a file",
            ("experiment", "seed-montecarlo", "--episodes", "2", "--out", "{f}/e"),
            "is a file, not a directory",
            text="x",
            code=2,  # (a path of the wrong kind: the input)
        ),
        Case(
            "reproduce --out /proc",
            ("reproduce", "--episodes", "2", "--out", "/proc/uavintercept-r", "--work", "{tmp}/w"),
            "/proc",
            code=1,
        ),
        Case(
            "reproduce --work under a file",
            ("reproduce", "--episodes", "2", "--out", "{tmp}/d", "--work", "{f}/w"),
            "is a file, not a directory",
            text="x",
            code=2,  # (a path of the wrong kind: the input)
        ),
        Case(
            "run --out foreign",
            ("run", "--out", "{tmp}/foreign"),
            "was not written by uavintercept",
            setup="foreign",
        ),
        Case(
            "run --out experiment",
            ("run", "--out", "{tmp}/exp"),
            "holds a uavintercept experiment, not a run",
            setup="experiment_marker",
        ),
        Case(
            "experiment --out run",
            ("experiment", "seed-montecarlo", "--episodes", "2", "--out", "{tmp}/run"),
            "holds a uavintercept run, not an experiment",
            setup="run_marker",
        ),
        Case(
            "run --out run + notes",
            ("run", "--out", "{tmp}/run"),
            "'notes.txt', which uavintercept run did not write",
            setup="run_marker_notes",
        ),
        Case("two markers", ("run", "--out", "{tmp}/run"), "several kinds", setup="two_markers"),
        Case(
            "bad marker",
            ("run", "--out", "{tmp}/run"),
            "not a marker written by uavintercept",
            setup="bad_marker",
        ),
        Case(
            "reproduce over a user's report",
            ("reproduce", "--episodes", "2", "--out", "{tmp}/docs", "--work", "{tmp}/w"),
            "reproduction.md: exists and was not written by uavintercept reproduce",
            setup="user_report",
        ),
        Case(
            "animate over a user's gif",
            ("animate", "{tmp}", "--out", "{tmp}/mine.gif"),
            "exists and was not written by uavintercept animate",
            setup="user_gif",
        ),
        Case(
            "animate --out a directory",
            ("animate", "{tmp}", "--out", "{tmp}/d.gif"),
            "is a directory",
            setup="dir_gif",
        ),
        Case("animate format", ("animate", "{tmp}", "--out", "{tmp}/a.avi"), "unknown format"),
        Case("animate missing dir", ("animate", "{tmp}/nothing"), "does not exist"),
        Case("animate a file", ("animate", "{f}"), "is not a directory", text="x"),
        Case("animate no trajectories", ("animate", "{tmp}"), "nor trajectories.npz"),
        Case("animate --fps 0", ("animate", "{tmp}", "--fps", "0"), "--fps"),
        Case("animate --fps 99 gif", ("animate", "{tmp}", "--fps", "99"), "--fps: at most 50"),
        Case(
            "animate --dpi huge",
            ("animate", "{tmp}", "--dpi", "100000"),
            "--dpi: must be an integer from 10 to 400",
        ),
        Case(
            "animate --fps huge",
            ("animate", "{tmp}", "--fps", "100000", "--out", "{tmp}/a.mp4"),
            "--fps: must be",
        ),
        Case(
            "animate --duration 1e308",
            ("animate", "{tmp}", "--duration", "1e308"),
            "--duration: must be",
        ),
        Case(
            "animate --duration inf",
            ("animate", "{tmp}", "--duration", "inf"),
            "--duration: must be",
        ),
        Case(
            "animate --episode 2**70",
            ("animate", "{tmp}", "--episode", str(2**70)),
            "nor trajectories.npz",
        ),
        Case("animate --dpi 1", ("animate", "{tmp}", "--dpi", "1"), "--dpi"),
        Case(
            "animate --step-stride 0", ("animate", "{tmp}", "--step-stride", "0"), "--step-stride"
        ),
        Case("animate --duration nan", ("animate", "{tmp}", "--duration", "nan"), "--duration"),
        Case(
            "animate both",
            ("animate", "{tmp}", "--duration", "2", "--step-stride", "3"),
            "give one, not both",
        ),
    ]


def issue_examples() -> list[Case]:
    """Every example of issue 14 that is an input (the rest are tests of their own)."""
    return [
        Case("issue: --seed 2**63", ("run", "--seed", "9223372036854775808"), "'--seed'"),
        Case("issue: --seed 1e30", ("run", "--seed", "1e30"), "'--seed'"),
        Case(
            "issue: seed = 2**63 file",
            ("run", "{f}"),
            "seed: an integer beyond 64 bits",
            "seed = 9223372036854775808\n",
        ),
        Case(
            "issue: experiment --seed 2**63",
            ("experiment", "seed-montecarlo", "--seed", "9223372036854775808"),
            "'--seed'",
        ),
        Case("issue: --episodes 1e12", ("run", "--episodes", "1000000000000"), "'--episodes'"),
        Case(
            "issue: nested arrays",
            ("run", "{f}"),
            "nested more than 16 deep",
            "a = " + "[" * 3000 + "]" * 3000,
        ),
        Case(
            "issue: nested tables",
            ("run", "{f}"),
            "nested more than 16 deep",
            "a = " + "{b = " * 3000 + "1" + "}" * 3000,
        ),
        Case(
            "issue: big integer",
            ("run", "{f}"),
            "beyond 64 bits",
            "dt_s = 123456789012345678901234567890\n",
        ),
        Case("issue: dt 1e-12", ("run", "{f}"), "time steps", "dt_s = 1e-12\n"),
        Case("issue: denormal dt", ("run", "{f}"), "time steps", "dt_s = 5e-324\n"),
        Case("issue: t_max 1e300", ("run", "{f}"), "t_max_s", "t_max_s = 1e300\n"),
        Case("issue: t_max 1e15", ("run", "{f}"), "t_max_s", "t_max_s = 1e15\n"),
        Case(
            "issue: bearing inf",
            ("run", "{f}"),
            "approach_bearing_deg[1]: must be a finite number",
            "attackers.approach_bearing_deg = [15.0, inf]\n",
        ),
        Case("issue: directory", ("run", "{tmp}/adir.toml"), "is a directory", setup="dir"),
        Case("issue: /dev/null", ("run", "/dev/null"), "is a character device"),
        Case("issue: FIFO", ("run", "{tmp}/fifo"), "is a named pipe", setup="fifo"),
        Case(
            "issue: over-long path", ("run", "y" * 5000 + ".toml"), "longer than this system allows"
        ),
        Case(
            "issue: non-UTF-8 strategy",
            ("run", "--attacker", "\udcff"),
            "--attacker: not UTF-8 text (got '\\udcff')",
        ),
        Case(
            "issue: --out under a file",
            ("run", "--out", "{f}/out"),
            "is a file, not a directory",
            "x",
            code=2,  # (a path of the wrong kind: the input)
        ),
        Case("issue: --out in /proc", ("run", "--out", "/proc/out"), "/proc", code=1),
        Case("issue: lone CR", ("run", "{f}"), "carriage return", b'name = "cr"\rseed = 3\r'),
        Case("issue: empty file", ("run", "{f}"), "holds no settings", ""),
        Case("issue: comment only", ("run", "{f}"), "holds no settings", "# nothing\n"),
        Case(
            "issue: seed string",
            ("run", "{f}"),
            "seed: Input should be a valid integer (got '7')",
            'seed = "7"\n',
        ),
        Case(
            "issue: seed bool",
            ("run", "{f}"),
            "seed: Input should be a valid integer (got true)",
            "seed = true\n",
        ),
        Case(
            "issue: dt string",
            ("run", "{f}"),
            "dt_s: Input should be a valid number (got '1.0')",
            'dt_s = "1.0"\n',
        ),
        Case(
            "issue: dt bool",
            ("run", "{f}"),
            "dt_s: Input should be a valid number (got true)",
            "dt_s = true\n",
        ),
        Case(
            "issue: count bool",
            ("run", "{f}"),
            "defenders.count: Input should be a valid integer (got true)",
            "[defenders]\ncount = true\n",
        ),
        Case(
            "issue: ends_episode yes",
            ("run", "{f}"),
            "ends_episode = 'yes' was replaced by on_breach",
            '[protected_area]\nends_episode = "yes"\n',
        ),
    ]


def all_cases() -> list[Case]:
    return scenario_cases() + path_cases() + cli_cases() + output_cases() + issue_examples()
