"""``python -m rocketgram nomograms``: a catalogue folder to a PDF in one command, with
unit-aware values; and the unit parsers behind it (the Rust command line's)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rocketgram
from conftest import catalog_dir
from test_results import pdf_pages

FT = 0.3048  # m, the international foot
OZ = 0.028349523125  # kg, the avoirdupois ounce


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rocketgram", "nomograms", *args],
                          capture_output=True, text=True, check=False)


def test_catalogue_to_pdf_in_one_command(catalog: rocketgram.Catalog, tmp_path: Path) -> None:
    pdf, pngs = tmp_path / "out" / "two.pdf", tmp_path / "png"
    done = run("--catalog", str(catalog_dir()), "--motor", "H128W", "--motor", "J350W",
               "--grid", "12", "--site-altitude", "4600ft", "--apogee-line", "1500 ft",
               "-o", str(pdf), "--png", str(pngs), "--no-progress")
    assert done.returncode == 0, done.stderr + done.stdout
    assert pdf_pages(pdf) == 1 + 2
    assert len(list(pngs.iterdir())) == 2
    # The results file is kept beside the PDF, and holds what the API computes for the same
    # setup: 4600 ft is 1402.08 m, the extra line 1500 ft = 457.2 m.
    results = rocketgram.open_results(pdf.with_suffix(".mcap"))
    assert results.designations == ["H128W", "J350W"]
    record = results.find("J350W")
    assert record.site_altitude_m == pytest.approx(4600 * FT, rel=1e-15)
    direct = rocketgram.nomogram(catalog.find("J350W", manufacturer="AeroTech"), grid=12,
                                 site_altitude=4600 * FT, extra_apogee=[1500 * FT])
    got = record.nomogram
    assert [ln.target for ln in got.apogee_lines] == [ln.target for ln in direct.apogee_lines]
    assert any(ln.target == pytest.approx(1500 * FT) for ln in got.apogee_lines)
    np.testing.assert_array_equal(got.surfaces.apogee_m, direct.surfaces.apogee_m)
    assert "computed 2 of 2 motors (0 failed)" in done.stdout
    assert sorted(p.name for p in pdf.parent.iterdir()) == ["two.mcap", "two.pdf"]


def test_bad_values_name_the_option_and_the_units(tmp_path: Path) -> None:
    done = run("--catalog", str(catalog_dir()), "--motor", "J350W", "--site-altitude",
               "12 parsec", "-o", str(tmp_path / "x.pdf"))
    assert done.returncode == 2
    assert "--site-altitude" in done.stderr and "ft" in done.stderr, done.stderr
    done = run("--catalog", str(catalog_dir()), "--motor", "Z9999", "-o", str(tmp_path / "x.pdf"))
    assert done.returncode == 1 and "Z9999" in done.stderr, done.stderr
    done = run("--catalog", str(tmp_path / "nowhere"), "--motor", "J350W",
               "-o", str(tmp_path / "x.pdf"))
    assert done.returncode == 1 and "nowhere" in done.stderr, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nowhere"] or not any(
        tmp_path.iterdir()
    )


def test_unit_parsers_against_the_unit_definitions() -> None:
    assert rocketgram.parse_length("4600ft") == pytest.approx(4600 * FT, rel=1e-15)
    assert rocketgram.parse_length("3 km") == pytest.approx(3000.0, rel=1e-15)
    assert rocketgram.parse_length("1400") == 1400.0
    assert rocketgram.parse_diameter("38") == pytest.approx(0.038, rel=1e-15)  # bare: mm
    assert rocketgram.parse_diameter("4.75in") == pytest.approx(4.75 * 0.0254, rel=1e-15)
    assert rocketgram.parse_mass("12oz") == pytest.approx(12 * OZ, rel=1e-15)
    assert rocketgram.parse_mass("650 g") == pytest.approx(0.65, rel=1e-15)
    with pytest.raises(rocketgram.InvalidValueError, match="parsec") as e:
        rocketgram.parse_length("12 parsec")
    assert e.value.parameter == "length"
    with pytest.raises(rocketgram.InvalidValueError):
        rocketgram.parse_mass("heavy")
