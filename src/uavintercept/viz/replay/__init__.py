"""The replay page: recorded episodes as one self-contained HTML file (``uavintercept replay``).

``write_replay(results_dir, out, episodes=...)`` reads a run directory and writes the page;
``replay_payload`` is the data it embeds. The page's HTML, style and script are package data
files beside this module, inlined at export time.
"""

from uavintercept.viz.replay.export import replay_payload, write_replay

__all__ = ["replay_payload", "write_replay"]
