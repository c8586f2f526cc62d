"""The limit proxy alone: bare kinematics with pure pursuit, the rollout fused in one kernel.

The kernel is ``limit_proxy_kernel.pursuit_rollout`` beside this script.

Usage:
    python benchmarks/limit_proxy.py [--episodes 660] [--repeats 5]
"""

from __future__ import annotations

import argparse

from throughput import measure_proxy


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=660)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    r = measure_proxy(episodes=args.episodes, repeats=args.repeats)
    print(
        f"limit proxy, {args.episodes} episodes: {r['wall_s'] * 1e3:.1f} ms, "
        f"{r['agent_steps_per_s']:.3e} agent-steps/s ({r['agent_steps']} agent-steps)"
    )


if __name__ == "__main__":
    main()
