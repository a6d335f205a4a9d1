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


def workflow_commands() -> list[list[str]]:
    """The commands of the README's "From the last flight to the next one" block."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## From the last flight to the next one", 1)[1].split("\n## ", 1)[0]
    block = re.findall(r"```sh\n(.*?)```", section, flags=re.DOTALL)[0]
    return [line.split() for line in block.splitlines() if line.strip()]


def test_readme_workflow_runs_and_its_numbers_are_the_engine_s(tmp_path: Path) -> None:
    catalog = catalog_dir()
    commands = workflow_commands()
    assert [c[:2] for c in commands] == [
        ["rocketgram", "calibrate"],
        ["rocketgram", "guide"],
        ["rocketgram", "limits"],
    ]
    outputs = []
    for command in commands:
        done = subprocess.run(
            [sys.executable, "-m", "rocketgram", "--catalog", str(catalog), *command[1:]],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
        )
        assert done.returncode == 0, (command, done.stderr)
        outputs.append(done.stdout)
    assert "Cd = 0.520" in outputs[0]
    assert "AeroTech I211W" in outputs[1]
    assert "0.394" in outputs[2] and "24.3 %" in outputs[2]

    # The numbers the text quotes, from single flights of the engine.
    cat = rocketgram.Catalog.open(catalog)
    h128w, i211w = cat.find("H128W"), cat.find("I211W")
    calibrated = rocketgram.flight(h128w, mass=1.45, diameter=0.054, cd=0.520)
    assert abs(calibrated.h_s - 1847 * 0.3048) < 0.001 * 1847 * 0.3048  # Cd printed to 3 digits
    liftoff = 1.25 + i211w.loaded_mass_kg
    nominal = rocketgram.flight(i211w, mass=liftoff, diameter=0.054, cd=0.52)
    assert round(nominal.h_s) == 1620
    assert round(nominal.ideal_delay_s - 14, 1) == 0.6  # the 14 s delay fires 0.6 s early
    # Heavier than the lightest safe mass stays under the 6000 ft ceiling, lighter goes over.
    ceiling = 6000 * 0.3048
    assert rocketgram.flight(i211w, mass=1.349 * 1.001, diameter=0.054, cd=0.52).h_s < ceiling
    assert rocketgram.flight(i211w, mass=1.349 * 0.999, diameter=0.054, cd=0.52).h_s > ceiling
    at_margin = rocketgram.flight(i211w, mass=liftoff, diameter=0.054, cd=0.394)
    assert abs(at_margin.h_s - ceiling) < 0.002 * ceiling  # Cd printed to 3 digits
