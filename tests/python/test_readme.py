"""The README's Python example runs as written in a fresh interpreter, and prints what the
engine computes for the same rocket."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import rocketgram
from conftest import catalog_dir

README = Path(__file__).resolve().parents[2] / "README.md"


def python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.DOTALL)


def test_readme_example_runs(tmp_path: Path) -> None:
    catalog = catalog_dir()
    blocks = python_blocks()
    assert blocks, "the README has a Python example"
    env = dict(os.environ, ROCKETGRAM_CATALOG=str(catalog), MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, "-c", "\n".join(blocks)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    motor = rocketgram.Catalog.open(catalog).find("J350W")
    expected = rocketgram.flight(motor, mass=4.5, diameter=0.12, cd=0.75, site_altitude=1400.0)
    assert f"apogee {expected.h_s:.0f} m" in done.stdout
    assert (tmp_path / "j350w-nomogram.png").stat().st_size > 10_000
