"""Issue 14 (part B) in Python: every size has a limit with an InvalidValueError (not an abort,
not minutes of work, not a PanicException), invalid extra lines are refused, messages are
Python's (no CLI flags, short numbers), PDFs honour SOURCE_DATE_EPOCH."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import rocketgram
from rocketgram import exceptions as exc


@pytest.mark.parametrize(
    ("kwargs", "parameter"),
    [
        ({"support_points": 10**6}, "support points"),
        ({"support_points": 641}, "support points"),
        ({"grid": 100_000}, "mass grid points"),
        ({"grid": (64, 1025)}, "K grid points"),
        ({"max_lines": 101}, "max lines"),
        ({"extra_apogee": [1.0] * 101}, "extra apogee lines"),
        ({"extra_apogee": [math.nan]}, "extra apogee line"),
        ({"extra_apogee": [-1.0]}, "extra apogee line"),
        ({"extra_apogee": [0.0]}, "extra apogee line"),
        ({"extra_apex_time": [math.nan]}, "extra apex-time line"),
        ({"extra_apex_time": [math.inf]}, "extra apex-time line"),
    ],
)
def test_nomogram_sizes_and_lines_are_refused(
    j350w: rocketgram.Motor, kwargs: dict[str, object], parameter: str
) -> None:
    with pytest.raises(exc.InvalidValueError) as info:
        rocketgram.nomogram(j350w, **kwargs)  # type: ignore[arg-type]
    assert info.value.parameter == parameter
    assert len(str(info.value)) < 200


def test_surface_grid_is_capped(j350w: rocketgram.Motor) -> None:
    with pytest.raises(exc.InvalidValueError, match="2 to 1024"):
        rocketgram.surface(j350w, grid=100_000)


@pytest.mark.parametrize("threads", [0, 257, 8192, 65_535])
def test_threads_are_capped(catalog: rocketgram.Catalog, tmp_path: Path, threads: int) -> None:
    out = tmp_path / "x.mcap"
    with pytest.raises(exc.InvalidValueError, match="threads = .* 1 to 256") as info:
        rocketgram.write_nomograms(catalog, out, motors=["J350W"], threads=threads)
    assert info.value.parameter == "threads"
    assert not out.exists()


def test_monte_carlo_samples_are_capped(catalog: rocketgram.Catalog) -> None:
    rocket = rocketgram.Rocket(dry_mass=1.0, diameter="54mm", mount_diameter="29mm", cd=0.5)
    with pytest.raises(exc.InvalidValueError, match="1 to 100000"):
        rocketgram.guide(catalog, rocket, monte_carlo=100_001)


def test_numbers_in_messages_are_short(j350w: rocketgram.Motor) -> None:
    with pytest.raises(exc.InvalidValueError) as info:
        rocketgram.flight(j350w, mass=4.5, k=0.01, site_altitude=1e300)
    assert "= 1e300 is out of range" in str(info.value)
    assert len(str(info.value)) < 200
    with pytest.raises(exc.InvalidValueError, match=r"g0 = 1e-300 is out of range: 0\.1 to 100"):
        rocketgram.flight(j350w, mass=4.5, k=0.01, g0=1e-300)


def test_ambiguity_error_names_no_cli_flag(catalog: rocketgram.Catalog) -> None:
    # C6 is made by several manufacturers.
    with pytest.raises(exc.MotorLookupError) as info:
        catalog.find("C6")
    message = str(info.value)
    assert "--" not in message, message
    assert "manufacturer=" in message, message


def test_pdf_is_reproducible_with_source_date_epoch(
    j350w: rocketgram.Motor, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from rocketgram.render import render_pdf

    nomo = rocketgram.nomogram(j350w, grid=16)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    first, second = tmp_path / "a.pdf", tmp_path / "b.pdf"
    render_pdf([nomo], first, progress=False)
    render_pdf([nomo], second, progress=False)
    assert first.read_bytes() == second.read_bytes()
    # 1700000000 s after 1970 is 2023-11-14 22:13:20 UTC.
    assert b"20231114221320Z" in first.read_bytes()
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "yesterday")
    with pytest.raises(exc.InvalidValueError, match="SOURCE_DATE_EPOCH"):
        render_pdf([nomo], tmp_path / "c.pdf", progress=False)
