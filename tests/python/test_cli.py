"""One command line for everyone: the ``rocketgram`` console script of the package and
``python -m rocketgram`` are the Rust ``rocketgram`` binary's command line (the same clap
definitions), with the drawing commands added; and the unit parsers behind it."""

from __future__ import annotations

import importlib.metadata
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_results import pdf_pages

import rocketgram
from conftest import catalog_dir, cli_binary

FT = 0.3048  # m, the international foot
OZ = 0.028349523125  # kg, the avoirdupois ounce


def console_script() -> Path:
    """The ``rocketgram`` command ``pip install`` wrote for the package (from its RECORD, so
    it is this package's script whichever scheme pip installed into)."""
    files = importlib.metadata.distribution("rocketgram").files or []
    scripts = [f for f in files if f.name == "rocketgram" and f.parent.name in ("bin", "Scripts")]
    if not scripts:
        pytest.fail("the installed package has no rocketgram console script")
    return Path(str(scripts[0].locate())).resolve()


def commands() -> dict[str, list[str]]:
    """The three ways to run the command line: the Rust binary, the console script, the
    module."""
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    return {
        "binary": [str(exe)],
        "script": [str(console_script())],
        "module": [sys.executable, "-m", "rocketgram"],
    }


def run(how: list[str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*how, *args], capture_output=True, text=True, check=False)


def run_all(*args: str) -> dict[str, subprocess.CompletedProcess[str]]:
    return {name: run(how, *args) for name, how in commands().items()}


def subcommands(help_text: str) -> list[str]:
    """The subcommands a clap help lists under ``Commands:``."""
    section = help_text.split("Commands:", 1)[1].split("Options:", 1)[0]
    names = re.findall(r"^  (\w[\w-]*)", section, flags=re.MULTILINE)
    return [n for n in names if n != "help"]


def test_every_subcommand_has_the_same_help_everywhere() -> None:
    top = run_all("--help")
    assert {p.returncode for p in top.values()} == {0}
    assert top["script"].stdout == top["binary"].stdout == top["module"].stdout
    names = subcommands(top["binary"].stdout)
    assert names == [
        "catalog",
        "flight",
        "calibrate",
        "guide",
        "limits",
        "nomograms",
        "render",
        "site",
    ]
    nested = subcommands(run_all("catalog", "--help")["binary"].stdout)
    assert nested == ["list", "show", "check", "fetch"]
    for args in [[n] for n in names] + [["catalog", n] for n in nested] + [["--version"]]:
        if args == ["catalog"]:
            continue
        done = run_all(*args, "--help") if args != ["--version"] else run_all(*args)
        texts = {name: (p.returncode, p.stdout) for name, p in done.items()}
        assert texts["script"] == texts["binary"] == texts["module"], args
        assert texts["binary"][0] == 0, args
    # The options of one command, declared once: the PDF options of `nomograms`, the flight
    # settings the Python command lacked before (--gravity, --rho, --steps).
    help_text = run_all("nomograms", "--help")["script"].stdout
    for option in ("--png", "--dpi", "--jobs", "--results", "--gravity", "--rho", "--steps"):
        assert option in help_text, option


def test_the_same_results_everywhere(tmp_path: Path) -> None:
    cat = str(catalog_dir())
    flight = run_all(
        "--catalog",
        cat,
        "flight",
        "--motor",
        "J350W",
        "--mass",
        "4.5kg",
        "--diameter",
        "120mm",
        "--cd",
        "0.75",
        "--site-altitude",
        "1400m",
        "--json",
    )
    assert {p.returncode for p in flight.values()} == {0}
    assert flight["script"].stdout == flight["binary"].stdout == flight["module"].stdout
    listed = run_all(
        "--catalog", cat, "catalog", "list", "--manufacturer", "AeroTech", "--class", "J"
    )
    assert listed["script"].stdout == listed["binary"].stdout == listed["module"].stdout
    assert "J350W" in listed["binary"].stdout
    files = {}
    for name, how in commands().items():
        out = tmp_path / f"{name}.mcap"
        done = run(
            how,
            "--catalog",
            cat,
            "nomograms",
            "--motor",
            "H128W",
            "--motor",
            "J350W",
            "--grid",
            "10",
            "--threads",
            "1",
            "-o",
            str(out),
        )
        assert done.returncode == 0, done.stderr
        files[name] = out.read_bytes()
    assert files["script"] == files["binary"] == files["module"]


def test_errors_and_exit_statuses_are_the_same_everywhere(tmp_path: Path) -> None:
    cat = str(catalog_dir())
    cases = [
        # (arguments, exit status, text the one-line message holds)
        (["nomograms", "--site-altitude", "12 parsec", "-o", str(tmp_path / "x.pdf")], 2, "ft"),
        (
            ["flight", "--motor", "J350W", "--mass", "4kg", "--k", "0.01", "--model", "rk45"],
            2,
            "rk45",
        ),
        (["catalog", "show", "Z9999"], 1, "no motor named `Z9999`"),
        (["catalog", "show", "C6"], 1, "(--manufacturer NAME)"),
    ]
    for args, status, text in cases:
        done = run_all("--catalog", cat, *args)
        for name, p in done.items():
            assert (p.returncode, text in p.stderr) == (status, True), (name, args, p.stderr)
        assert done["script"].stderr == done["binary"].stderr == done["module"].stderr, args
    # Drawing needs the Python package: the binary says so, before any work.
    pdf = tmp_path / "x.pdf"
    done = run(
        commands()["binary"], "--catalog", cat, "nomograms", "--motor", "J350W", "-o", str(pdf)
    )
    assert done.returncode == 1
    assert "pip install 'rocketgram[plot]'" in done.stderr
    assert not any(tmp_path.iterdir())


def test_catalogue_to_pdf_in_one_command(catalog: rocketgram.Catalog, tmp_path: Path) -> None:
    pdf, pngs = tmp_path / "out" / "two.pdf", tmp_path / "png"
    done = run(
        [str(console_script())],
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
        "4600ft",
        "--apogee-line",
        "1500 ft",
        "-o",
        str(pdf),
        "--png",
        str(pngs),
        "--no-progress",
    )
    assert done.returncode == 0, done.stderr + done.stdout
    assert pdf_pages(pdf) == 1 + 2
    assert len(list(pngs.iterdir())) == 2
    # The results file is kept beside the PDF, and holds what the API computes for the same
    # setup: 4600 ft is 1402.08 m, the extra line 1500 ft = 457.2 m.
    results = rocketgram.open_results(pdf.with_suffix(".mcap"))
    assert results.designations == ["H128W", "J350W"]
    record = results.find("J350W")
    assert record.site_altitude_m == pytest.approx(4600 * FT, rel=1e-15)
    direct = rocketgram.nomogram(
        catalog.find("J350W", manufacturer="AeroTech"),
        grid=12,
        site_altitude=4600 * FT,
        extra_apogee=[1500 * FT],
    )
    got = record.nomogram
    assert [ln.target for ln in got.apogee_lines] == [ln.target for ln in direct.apogee_lines]
    assert any(ln.target == pytest.approx(1500 * FT) for ln in got.apogee_lines)
    np.testing.assert_array_equal(got.surfaces.apogee_m, direct.surfaces.apogee_m)
    assert "2 of 2 motors done, 0 failed" in done.stdout
    assert "wrote " in done.stdout and "3 pages" in done.stdout
    assert sorted(p.name for p in pdf.parent.iterdir()) == ["two.mcap", "two.pdf"]


def test_render_options_are_checked_by_clap(tmp_path: Path) -> None:
    # The clap definition allows 10 to 1200 dpi: a usage error before any work.
    done = run(
        [str(console_script())],
        "render",
        str(tmp_path / "none.mcap"),
        "-o",
        str(tmp_path / "x.pdf"),
        "--dpi",
        "5000",
    )
    assert done.returncode == 2 and "5000" in done.stderr
    assert not any(tmp_path.iterdir())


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
