"""Smoke test of examples/vo_evasion.py: it runs, writes a real figure, and shows its cases."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np

from uavintercept.rules.evasion.vo import VOCase

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "vo_evasion.py"


def _load_example():
    spec = importlib.util.spec_from_file_location("vo_evasion_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_example_writes_a_nontrivial_png(tmp_path):
    out = tmp_path / "x.png"
    assert _load_example().main(["--out", str(out)]) == out
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 50_000
    image = mpimg.imread(out)
    assert image.shape[0] >= 600 and image.shape[1] >= 1000
    assert image[..., :3].std() > 0.05  # not a blank canvas


def test_example_panels_show_the_cases_their_titles_name():
    example = _load_example()
    cases = [example.explain_case(pos, hd) for _, pos, hd in example.CASES]
    assert [c.case for c in cases] == [
        VOCase.ONE_THREAT,
        VOCase.TWO_THREATS,
        VOCase.TWO_THREATS,
        VOCase.NEAREST_OF_MANY,
        VOCase.MIDPOINT,
    ]
    assert all(c.threats.all() for c in cases)
    for (_, pos, hd), same in zip(example.CASES[1:3], (True, False), strict=True):
        sides = {example.explain_case([p], [h]).side for p, h in zip(pos, hd, strict=True)}
        assert (len(sides) == 1) == same
    assert np.isfinite([c.heading_rad for c in cases]).all()
