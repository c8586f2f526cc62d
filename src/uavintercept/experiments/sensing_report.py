"""``docs/sensing.md``: imperfect sensing and limited links (SPEC 12) against the study's
defences, one factor at a time.

Plays the sweep ``examples/sweeps/sensing.toml`` (``voronoi-defense`` and ``pure-pursuit``
against ``vo-evasion`` from protocol P1 starts, Kalman tracks; the noise σ, the detection
probability and the links' range each moved away from perfect sensing in turn), then writes
``sensing.md`` (the model, the parameters, the figure, the table and what breaks first),
``sensing.json`` (the figures) and ``figures/sensing.png`` into ``--out`` (``docs/``). The
slow test ``tests/test_sensing_report.py`` reruns it and fails when a figure differs.

Run ``python3 -m uavintercept.experiments.sensing_report --out docs``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

COMMAND = "python3 -m uavintercept.experiments.sensing_report"
SWEEP = Path(__file__).resolve().parents[3] / "examples" / "sweeps" / "sensing.toml"
STRATEGY = "defenders.strategy"
FACTORS = {  # key -> (label, its perfect value, how a value is shown)
    "defenders.sensor.noise_km": ("noise σ (km)", 0.0, "{:g}"),
    "defenders.sensor.p_detect": ("p_detect", 1.0, "{:g}"),
    "comms.range_km": ("link range (km)", 1000.0, "{:g}"),
}
UNLIMITED_KM = 1000.0


def compute(sweep: Path = SWEEP) -> dict:
    """Play the sweep into a temporary directory; its cells as plain numbers."""
    from uavintercept.experiments.sweep.run import run_sweep

    with tempfile.TemporaryDirectory() as tmp:
        res = run_sweep(sweep, out=Path(tmp) / "sweep", workers=1, figures=False)
        cells = res.cells
    keep = [STRATEGY, *FACTORS, "episodes", "capture_share", "capture_share_lo",
            "capture_share_hi", "breach_share", "interception_time_median_s",
            "interception_time_lo_s", "interception_time_hi_s"]  # fmt: skip
    rows = []
    for rec in cells[keep].to_dict("records"):
        rows.append({k: (v if isinstance(v, str) else round(float(v), 6)) for k, v in rec.items()})
    return {"cells": rows}


def factor_of(row: dict) -> str | None:
    """The factor a cell moves away from perfect (None: the perfect cell)."""
    moved = [k for k, (_, perfect, _) in FACTORS.items() if row[k] != perfect]
    return moved[0] if moved else None


def breaks_first(facts: dict) -> list[str]:
    """Per strategy: each factor's first value whose capture interval lies wholly below the
    perfect cell's, and the capture rate there."""
    lines = []
    for strategy in dict.fromkeys(r[STRATEGY] for r in facts["cells"]):
        rows = [r for r in facts["cells"] if r[STRATEGY] == strategy]
        base = next(r for r in rows if factor_of(r) is None)
        found = []
        for key, (label, _, fmt) in FACTORS.items():
            moved = [r for r in rows if factor_of(r) == key]
            worse = [r for r in moved if r["capture_share_hi"] < base["capture_share_lo"]]
            if worse:
                r = worse[0]
                found.append((moved.index(r), label, fmt.format(r[key]), r["capture_share"]))
            else:
                found.append((len(moved), label, None, None))
        parts = [
            f"{label} {value} ({share:.0%} captured)"
            if value is not None
            else f"{label}: at no value of the sweep"
            for _, label, value, share in sorted(found, key=lambda f: f[0])
        ]
        lines.append(
            f"- `{strategy}` (perfect: {base['capture_share']:.0%} captured, interval "
            f"[{base['capture_share_lo']:.0%}, {base['capture_share_hi']:.0%}]): its capture "
            f"interval first lies wholly below the perfect cell's at {'; '.join(parts)}."
        )
    return lines


def draw(facts: dict, path: Path) -> None:
    """Capture rate (with its Wilson band) and median interception time against each factor."""
    from uavintercept.viz.style import figure

    fig = figure(figsize=(12, 6.4), dpi=110)
    axes = fig.subplots(2, len(FACTORS), sharey="row")
    for col, (key, (label, _, _)) in enumerate(FACTORS.items()):
        for strategy in dict.fromkeys(r[STRATEGY] for r in facts["cells"]):
            rows = [
                r for r in facts["cells"]
                if r[STRATEGY] == strategy and factor_of(r) in (None, key)
            ]  # fmt: skip
            rows.sort(key=lambda r: r[key], reverse=key != "defenders.sensor.noise_km")
            xs = list(range(len(rows)))
            share = [r["capture_share"] for r in rows]
            lo = [r["capture_share_lo"] for r in rows]
            hi = [r["capture_share_hi"] for r in rows]
            (line,) = axes[0, col].plot(xs, share, marker="o", label=strategy)
            axes[0, col].fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2)
            med = [r["interception_time_median_s"] for r in rows]
            axes[1, col].plot(xs, med, marker="o", color=line.get_color(), label=strategy)
            ticks = [
                "∞" if key == "comms.range_km" and r[key] >= UNLIMITED_KM else f"{r[key]:g}"
                for r in rows
            ]
        for row in (0, 1):
            axes[row, col].set_xticks(xs, ticks)
            axes[row, col].grid(alpha=0.3)
        axes[1, col].set_xlabel(label)
    axes[0, 0].set_ylabel("capture rate (95% Wilson band)")
    axes[1, 0].set_ylabel("median interception time (s)")
    axes[0, 0].set_ylim(0, 1.02)
    axes[0, 1].legend(loc="center", bbox_to_anchor=(0.5, 0.74))
    fig.suptitle("Against vo-evasion, protocol P1, Kalman tracks: one factor at a time")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)


MODEL = """\
# Imperfect sensing, tracking and communication

What the defenders know is a model of its own (SPEC §12,
[`SPEC.md`](SPEC.md#12-imperfect-sensing-tracking-and-communication)); every default is
perfect, and reproduces SPEC 5(b) bit for bit (the study's report, `docs/reproduction.md`,
passes its check without being regenerated).

## The model

- **Detection** (12.1): a target inside an observer's fan is detected in a step with
  probability p(r) = `p_detect` + (`p_detect_far` − `p_detect`) r / R, linear in its range r
  (R the fan's range). A detection measures the target's position as z = x + w,
  w ~ N(0, σ² I₂), σ = `noise_km`. Measurements carry the target's identity (no clutter, no
  data association). The draws are counter-based functions of the episode's sensing key,
  the step, the observer and the target (`rules/sensing/draws.py`), so results depend
  neither on the batch size nor on the chunking.
- **Tracking** (12.2): `tracking.filter = "exact"` knows a tracked target's true state
  (5(b)); `"kalman"` keeps a constant-velocity Kalman filter per track (process noise
  `tracking.process_noise`, km²/s³), checked against `filterpy`'s `KalmanFilter` to 1e-9. A
  persistent track (`tracking.defenders = "persistent"`) coasts on its prediction while no
  defender sees the target; `"track_loss"` drops it after `tracking.coast_s`.
- **Links** (12.3, `[comms]`): a link joins two defenders within `range_km`. Every step each
  defender sends its picture (per target: the estimate, its covariance and the time of its
  latest measurement) over each link; a message arrives `delay_s` later (rounded up to whole
  steps) unless lost, with probability `loss`, drawn per message and step. Each defender
  keeps **its own picture**: its own filter, updated by its own measurements, replaced by a
  received estimate whose measurement is later than its own (latest wins), predicted to the
  present. Messages are sent before any is received, so a picture spreads one hop per step
  plus the delay (`tests/test_comms.py`). Defenders know each other's positions exactly.
  With perfect links (the defaults) every picture is the network's track, and a Kalman
  track fuses every defender's measurements in one filter (as a fusion centre would:
  [INTERP] perfect links carry the measurements themselves).
- **Attackers** share what they see (`attackers.share_knowledge`, 10.1) only with attackers
  within `comms.attackers_range_km`.
- **Views** (12.4): `DefenderView` has each defender's picture (`own_tracked` (B, N, M),
  `own_target_pos` and `own_target_vel` (B, N, M, 2), `own_target_cov` (B, N, M, 2, 2)) and
  `pictures_shared` (B,) (every picture is the network's); the network fields (`tracked`,
  `target_pos`, `target_heading`) are "tracked by some picture, at the estimate with the
  latest measurement". Runs record `track_known` (T, E, N, M) and `track_pos`
  (T, E, N, M, 2), each defender's picture.
- **Strategies**: `voronoi-defense`, `pierson` and `area-reduction` (with the roles of 10.1
  or any assignment method of 11.3) plan once per distinct picture, each defender flying its
  own part of the plan made on its own picture; a defender whose picture holds no attacker
  keeps searching. `pure-pursuit` flies at the nearest attacker of its own picture (with an
  assignment, at the attacker the network's assignment gives it, where its own picture
  holds it, else it loiters). `hj-pursuit` plays each defender's optimal pursuit on the
  attackers its own picture tracks, and `hj-voronoi` judges each defender's capture set on
  its own picture. The learning environments observe each defender's own picture;
  `uavintercept.testing.check_strategy` plays a strategy on imperfect sensing with limited
  links too.

## The parameters

| key | default | meaning |
| --- | --- | --- |
| `<team>.sensor.p_detect` | 1 | detection probability at range 0 |
| `<team>.sensor.p_detect_far` | `p_detect` | detection probability at the fan's range |
| `<team>.sensor.noise_km` | 0 | σ of a measured position, km |
| `tracking.filter` | `"exact"` | `"exact"` or `"kalman"` |
| `tracking.process_noise` | 1e-4 | the Kalman filter's q, km²/s³ |
| `comms.range_km` | unset (any distance) | a link's range, km |
| `comms.delay_s` | 0 | a message's delay, s (whole steps, at most 1,000) |
| `comms.loss` | 0 | probability a message is lost |
| `comms.attackers_range_km` | unset (any distance) | range of the attackers' sharing, km |

A sensor field is one value for the team or a list of one per agent. The defenders' noise
needs `tracking.filter = "kalman"`, the attackers' a non-persistent
`tracking.attacker_memory` (else it would go unused). Probabilities outside [0, 1], a
negative or NaN noise, delay or range are refused with one line naming the field (exit
status 2).
"""


def render(facts: dict) -> str:
    """The Markdown page of ``facts`` (see ``compute``)."""
    lines = [
        MODEL,
        "## Against the study's defences",
        "",
        f"Generated by `{COMMAND} --out docs` (the figures are in `sensing.json`;",
        "`tests/test_sensing_report.py` reruns it in the slow suite and fails when a figure",
        "differs). It plays the sweep `examples/sweeps/sensing.toml` (rerun it with",
        "`uavintercept sweep examples/sweeps/sensing.toml --out results/sensing`): each cell",
        "330 episodes of protocol P1 against `vo-evasion`, with Kalman tracks, one factor",
        f"moved at a time from perfect sensing (links of {UNLIMITED_KM:g} km reach every",
        "defender at once and play as unlimited links).",
        "",
        "![Capture rate and median interception time against each factor](figures/sensing.png)",
        "",
        "| defence | noise σ (km) | p_detect | link range (km) | captured (95%) | breached | "
        "median T (s) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in facts["cells"]:
        rng = "∞" if r["comms.range_km"] >= UNLIMITED_KM else f"{r['comms.range_km']:g}"
        lines.append(
            f"| `{r[STRATEGY]}` | {r['defenders.sensor.noise_km']:g} | "
            f"{r['defenders.sensor.p_detect']:g} | {rng} | {r['capture_share']:.1%} "
            f"[{r['capture_share_lo']:.1%}, {r['capture_share_hi']:.1%}] | "
            f"{r['breach_share']:.1%} | {r['interception_time_median_s']:.1f} |"
        )
    lines += ["", "## What breaks first", "", *breaks_first(facts), "", *WHY, ""]
    return "\n".join(lines)


WHY = [
    "Why (read from the model, not measured here): with exact tracks a defender knows the",
    "attacker's true state from its first detection on, even when no fan sees it; a Kalman",
    "track out of every fan coasts on its estimated velocity, and a noisy estimate drifts.",
    "Pure pursuit, a long tail chase at nearly equal speeds, loses its closing speed to any",
    "aim error; the Voronoi roles close in on cells and hold a guard between the attacker",
    "and the protected area, and lose most where the links break the team apart.",
]


def write(out: Path, sweep: Path = SWEEP) -> dict:
    """Compute, then write ``sensing.md``, ``sensing.json`` and ``figures/sensing.png``."""
    from uavintercept.files import write_atomically

    facts = compute(sweep)
    out.mkdir(parents=True, exist_ok=True)
    data = {"command": f"{COMMAND} --out docs", **facts}
    draw(facts, out / "figures" / "sensing.png")
    write_atomically(out / "sensing.json", json.dumps(data, indent=1, sort_keys=True) + "\n")
    write_atomically(out / "sensing.md", render(facts))
    return data


def main(argv: list[str] | None = None) -> None:
    """``python3 -m uavintercept.experiments.sensing_report [--out DIR]``."""
    parser = argparse.ArgumentParser(prog=COMMAND, description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs"), help="where to write")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    write(args.out)
    print(f"wrote {args.out / 'sensing.md'} in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
