"""The replay page's size and playback frame rate, against the targets (2 MB, 60 frames/s;
30 frames/s for a swarm).

The episodes: seed-fig8 at dt = 0.5 s cut at 500 s, so 1,000 steps of 5 agents (4 defenders, 1
attacker) with search, detection, roles and evasions; and episode 0 of ``swarm-32v16-waves``
(SPEC 11: 32 defenders, 16 attackers launched in four waves, the assignment lines drawn), its
whole length at dt = 1 s. It is simulated, written as a run
directory and exported with ``write_replay`` into a temporary directory. Then, in headless
Chromium (Debian's ``chromium`` driven by Playwright, network refused):

1. the baseline: the browser's own frame rate, requestAnimationFrame callbacks per second on
   an empty page over the same time (the most any page can draw here);
2. the replay page playing the episode at x60 (120 steps a second: every frame shows a new
   step): frames drawn per second, and the time each frame's drawing took (mean, 95th
   percentile, max), which says how much of the 16.7 ms frame budget is left.

3. the browser's CPU time per frame drawn, from a Chromium trace of one more playback: the
   renderer's main thread (script, style, layout, paint, canvas), its compositor thread and
   the display compositor (software compositing, as with --disable-gpu), summed over their
   tasks. A frame rate below 60 on a busy machine is the machine's; this says whether the
   page itself fits the 16.7 ms frame budget.

1 and 2 are measured ``--repeats`` times, alternately, each replay run in a freshly loaded page;
the medians are printed (the machine is shared: the one-minute load average is printed too).

Usage:
    python3 benchmarks/replay_page.py [--seconds 5] [--repeats 3]

Needs the ``browser`` extra (pip install -e ".[browser]") and /usr/bin/chromium. Nothing here
asserts: it reports.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

TARGET_MB = 2.0
TARGET_FPS = 60.0
SWARM_TARGET_FPS = 30.0  # issue 25: the replay stays smooth for swarm-32v16-waves
SPEED = "60"  # simulated seconds per second: 120 steps/s at dt = 0.5 s

BLANK_RATE = """seconds => new Promise(done => {
  let n = 0, first = 0, last = 0;
  function tick(t) {
    if (!first) first = t;
    last = t; n++;
    if (t - first < seconds * 1000) requestAnimationFrame(tick);
    else done((n - 1) * 1000 / (last - first));
  }
  requestAnimationFrame(tick);
})"""


def build_page(directory: Path, swarm: bool = False) -> tuple[Path, int, int]:
    """Simulate the episode (``swarm``: swarm-32v16-waves'), write its run directory and its
    page; (page, steps, agents)."""
    from uavintercept import load_scenario, simulate
    from uavintercept.run_files import write_run
    from uavintercept.viz.replay import write_replay

    if swarm:
        scenario = load_scenario("swarm-32v16-waves")
    else:
        scenario = load_scenario("seed-fig8").replace(dt_s=0.5, t_max_s=500.0)
    results = simulate(scenario, episodes=1, record=1)
    name = "swarm" if swarm else "fig8"
    write_run(results, directory / name, snapshot=False)
    steps = results.trajectories.steps(0) - 1
    agents = scenario.defenders.count + scenario.attackers.count
    return write_replay(directory / name, directory / f"{name}.html"), steps, agents


def measure_playback(browser, page_path: Path, seconds: float, repeats: int):
    """(blank page's frame rate, the replay's playback stats), medians of ``repeats``, in
    ``browser`` (from ``launch_chromium``)."""
    from uavintercept.viz.replay.browser import open_offline

    baselines, runs = [], []
    for _ in range(repeats):
        blank = browser.new_page()
        blank.set_content("<!DOCTYPE html><title>blank</title>")
        baselines.append(blank.evaluate(BLANK_RATE, seconds))
        blank.close()
        page, log = open_offline(browser, page_path)
        page.select_option("#speed", SPEED)
        page.evaluate("uavReplay.resetStats()")
        page.click("#play")
        page.wait_for_timeout(seconds * 1000)
        runs.append(page.evaluate("uavReplay.stats()"))
        if log.console_errors() or any(not ok for _, ok in log.requests):
            raise RuntimeError(f"the page misbehaved: {log}")
        page.context.close()
    median = {key: statistics.median(r[key] for r in runs) for key in runs[0]}
    return statistics.median(baselines), median


THREADS = {  # Chromium thread names -> what the table calls them
    "CrRendererMain": "renderer main thread",
    "Compositor": "renderer compositor thread",
    "VizCompositorThread": "display compositor",
}


def cpu_per_frame(browser, page_path: Path, seconds: float) -> tuple[dict[str, float], int]:
    """Thread CPU ms per frame drawn while playing, by thread (``THREADS``), and the frames."""
    import json

    from uavintercept.viz.replay.browser import open_offline

    page, _ = open_offline(browser, page_path)
    page.select_option("#speed", SPEED)
    browser.start_tracing(page=page, categories=["toplevel"])
    page.evaluate("uavReplay.resetStats()")
    page.click("#play")
    page.wait_for_timeout(seconds * 1000)
    frames = page.evaluate("uavReplay.stats()")["frames"]
    trace = json.loads(browser.stop_tracing())
    page.context.close()
    events = trace["traceEvents"] if isinstance(trace, dict) else trace
    names = {
        (e["pid"], e["tid"]): e["args"]["name"]
        for e in events
        if e.get("ph") == "M" and e.get("name") == "thread_name"
    }
    busy = dict.fromkeys(THREADS.values(), 0.0)
    for e in events:  # each task a thread ran, with its thread CPU time (tdur, us)
        thread = THREADS.get(names.get((e.get("pid"), e.get("tid"))))
        if thread and e.get("ph") == "X" and e.get("name") == "ThreadControllerImpl::RunTask":
            busy[thread] += e.get("tdur", 0) / 1000
    return {k: v / max(1, frames) for k, v in busy.items()}, frames


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="playing time measured")
    parser.add_argument("--repeats", type=int, default=3, help="measurements (medians shown)")
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    from uavintercept.viz.replay.browser import launch_chromium

    with tempfile.TemporaryDirectory() as tmp:
        pages = [build_page(Path(tmp)), build_page(Path(tmp), swarm=True)]
        load = os.getloadavg()[0]
        results = []
        with sync_playwright() as p:
            browser = launch_chromium(p)
            try:
                for page, _, _ in pages:
                    baseline, stats = measure_playback(browser, page, args.seconds, args.repeats)
                    cpu, traced = cpu_per_frame(browser, page, args.seconds)
                    results.append((page.stat().st_size / 1e6, baseline, stats, cpu, traced))
            finally:
                browser.close()
        load = max(load, os.getloadavg()[0])
    print(f"headless Chromium, medians of {args.repeats} runs of {args.seconds:g} s; "
          f"load average (1 min) up to {load:.1f} on {os.cpu_count()} cores")  # fmt: skip
    names = ("seed-fig8 at dt 0.5 s", "swarm-32v16-waves, episode 0")
    targets = ((TARGET_FPS, f"< {TARGET_MB}"), (SWARM_TARGET_FPS, ""))
    rows = zip(pages, names, targets, results, strict=True)
    for (_, steps, agents), name, target, result in rows:
        report(f"replay page of {name}: {steps} steps, {agents} agents", *target, *result)


def report(title, fps_target, size_target, size_mb, baseline, stats, cpu, traced) -> None:
    """One page's table (the size target is the study's page's)."""
    print()
    print(title)
    print(f"{'quantity':<44}{'measured':>12}{'target':>14}")
    print(f"{'page size (MB)':<44}{size_mb:>12.3f}{size_target:>14}")
    print(f"{'blank page, frames/s (baseline)':<44}{baseline:>12.1f}{'':>14}")
    fps_label = f"playback at x{SPEED}, frames drawn/s"
    print(f"{fps_label:<44}{stats['fps']:>12.1f}{'>= ' + str(fps_target):>14}")
    print(f"{'  frames measured, over s':<44}{stats['frames']:>7.0f} / {stats['seconds']:.1f}")
    budget = f"< {1000 / fps_target:.1f}"
    for key, label in (("draw_ms_mean", "mean"), ("draw_ms_p95", "95th percentile"),
                       ("draw_ms_max", "max")):  # fmt: skip
        print(f"{'  script draw time, ' + label + ' (ms)':<44}{stats[key]:>12.2f}{budget:>14}")
    print(f"browser CPU per frame drawn, traced over {traced} frames (ms):")
    for thread, ms in cpu.items():
        print(f"{'  ' + thread:<44}{ms:>12.2f}")
    print(f"{'  all three':<44}{sum(cpu.values()):>12.2f}{budget:>14}")


if __name__ == "__main__":
    main()
