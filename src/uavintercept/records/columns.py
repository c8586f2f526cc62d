"""What every outcome and every column of the result tables means (``docs/outputs.md`` says
the same for readers; tests/test_several_attackers.py checks that each column is named there).

An ``episodes`` column that combines the attackers says how; each attacker's own value is in
the ``attackers`` table (SPEC 10.1).
"""

OUTCOMES = {
    "captured": "episode: every attacker was captured; attacker: a defender came within "
    "capture_radius_km of it",
    "breached": "episode: some attacker entered the protected area (SPEC 10.1); attacker: it "
    "entered the protected area",
    "timeout": "episode: t_max_s was reached with an attacker still in play and none breached; "
    "attacker: still in play at t_max_s",
    "running": "attacker only: still in play when another attacker's breach ended the episode "
    '(protected_area.on_breach = "end")',
}

EPISODE_COLUMNS = {
    "episode": "episode number k (its generator is SeedSequence([seed, k]))",
    "seed": "the run's seed",
    "outcome": "captured / breached / timeout (OUTCOMES)",
    "end_time_s": "time the episode ended, s",
    "interception_time_s": "the last capture time, s, when the episode is captured "
    "(SPEC 10.1); empty (NaN) otherwise",
    "attackers_captured": "number of attackers captured",
    "attackers_breached": "number of attackers that breached",
    "first_detection_by_defenders_s": "earliest over the attackers of the first time a "
    "defender's fan held it, s (NaN: never)",
    "first_detection_by_attacker_s": "earliest over the attackers of the first time an "
    "attacker's fan held a defender, s (NaN: never)",
    "engagement_time_s": "end_time_s - first_detection_by_defenders_s, s",
    "in_fan_time_s": "longest over the attackers of the time inside at least one defender "
    "fan (tau_FOV), s; each attacker's is in attackers.parquet",
    "capturing_defender": "the defender that made the last capture of a captured episode "
    "(-1 otherwise)",
    "first_detector": "the defender that first detected the earliest-detected attacker (the "
    "lowest-numbered of attackers first seen together; the nearest defender on a tie; -1: "
    "none was detected)",
    "min_clearance_km": "smallest over the attackers and the episode of the distance to the "
    "protected area's edge, km (negative: inside)",
    "attacker_start_bearing_deg": "bearing of attacker 0's start from the protected area's "
    "centre, deg counter-clockwise from +x",
    "attackers_launched": "attackers whose launch time (attackers.launch_s, SPEC 11.1) came "
    "before the episode ended",
    "first_breach_s": "earliest over the attackers of the first time inside the protected "
    "area, s (NaN: none breached)",
}

ATTACKER_COLUMNS = {
    "episode": "episode number",
    "attacker": "attacker index j (0 .. M-1)",
    "outcome": "captured / breached / timeout / running (OUTCOMES)",
    "end_time_s": "time it left the game (captured or breached), s; NaN if it did not",
    "interception_time_s": "time it was captured, s; NaN if it was not",
    "capturing_defender": "the defender that captured it (-1: none)",
    "breach_time_s": "first time inside the protected area, s (also when breaches do not "
    'remove it, on_breach = "ignore"); NaN: never',
    "first_detection_by_defenders_s": "first time a defender's fan held it, s (NaN: never)",
    "first_detector": "the defender that first detected it (the nearest on a tie; -1: none)",
    "in_fan_time_s": "its time inside at least one defender fan (tau_FOV), s",
    "min_clearance_km": "its smallest distance to the protected area's edge, km",
    "start_bearing_deg": "bearing of its start from the protected area's centre, deg",
    "launch_s": "its launch time: not in play before it (SPEC 11.1), s",
}
