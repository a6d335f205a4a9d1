"""The README's Python example runs as written, and prints what the engine computes."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

import rocketgram
from conftest import catalog_dir

README = Path(__file__).resolve().parents[2] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


def test_readme_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    catalog = catalog_dir()
    blocks = python_blocks()
    assert blocks, "the README has a Python example"
    out = io.StringIO()
    monkeypatch.setenv("ROCKETGRAM_CATALOG", str(catalog))
    monkeypatch.chdir(tmp_path)
    with contextlib.redirect_stdout(out):
        for block in blocks:
            exec(compile(block, str(README), "exec"), {})
    # The printed apogee is the engine's value for the same rocket.
    motor = rocketgram.Catalog.open(catalog).find("J350W")
    expected = rocketgram.flight(motor, mass=4.5, diameter=0.12, cd=0.75, site_altitude=1400.0)
    assert f"apogee {expected.h_s:.0f} m" in out.getvalue()
    png = tmp_path / "j350w-nomogram.png"
    assert png.stat().st_size > 10_000
