"""``write_nomograms``: the catalogue run from Python is the CLI's run (same bytes), reports
progress in order, and stops cleanly when the progress callback raises."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

import rocketgram
from conftest import catalog_dir, cli_binary

MOTORS = ["H128W", "J350W"]


def run(catalog: rocketgram.Catalog, path: Path, **kwargs: object) -> rocketgram.BatchReport:
    return rocketgram.write_nomograms(
        catalog, path, motors=MOTORS, grid=12, site_altitude=1400.0, **kwargs
    )  # type: ignore[arg-type]


def test_same_file_as_the_cli(catalog: rocketgram.Catalog, tmp_path: Path) -> None:
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    calls: list[tuple[int, int, str, str | None]] = []
    report = run(catalog, tmp_path / "py.mcap", threads=2, progress=lambda *a: calls.append(a))
    cli_out = tmp_path / "cli.mcap"
    subprocess.run(
        [
            str(exe),
            "--catalog",
            str(catalog_dir()),
            "nomograms",
            "--motor",
            "H128W",
            "--motor",
            "J350W",
            "--grid",
            "12",
            "--site-altitude",
            "1400m",
            "--threads",
            "1",
            "--out",
            str(cli_out),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    assert (tmp_path / "py.mcap").read_bytes() == cli_out.read_bytes()
    assert report.total == report.done == 2 and report.failed == []
    assert report.bytes == (tmp_path / "py.mcap").stat().st_size
    assert report.threads == 2 and report.elapsed_s > 0
    # Called once per motor, in catalogue order.
    order = [m.designation for m in catalog.motors() if m.designation in MOTORS]
    assert calls == [(1, 2, order[0], None), (2, 2, order[1], None)]


def test_a_raising_callback_stops_the_run_and_writes_nothing(
    catalog: rocketgram.Catalog, tmp_path: Path
) -> None:
    class Stop(Exception):
        pass

    def progress(done: int, total: int, designation: str, error: str | None) -> None:
        raise Stop(designation)

    with pytest.raises(Stop):
        run(catalog, tmp_path / "x.mcap", progress=progress)
    assert list(tmp_path.iterdir()) == []


def test_bad_arguments(catalog: rocketgram.Catalog, tmp_path: Path) -> None:
    with pytest.raises(rocketgram.InvalidValueError, match="delay tolerance"):
        run(catalog, tmp_path / "x.mcap", delay_tolerance=0.0)
    with pytest.raises(rocketgram.InvalidValueError, match="threads"):
        run(catalog, tmp_path / "x.mcap", threads=0)
    with pytest.raises(rocketgram.MotorLookupError, match="no manufacturer `Nobody`"):
        rocketgram.write_nomograms(catalog, tmp_path / "x.mcap", manufacturer="Nobody")
    with pytest.raises(rocketgram.MotorLookupError, match="Z9999"):
        rocketgram.write_nomograms(catalog, tmp_path / "x.mcap", motors=["Z9999"])
    assert list(tmp_path.iterdir()) == []
