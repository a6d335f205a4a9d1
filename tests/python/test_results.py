"""``open_results`` on files the CLI writes, against ``rocketgram.nomogram()`` for the same motor
and setup, the catalogue's own files, and the errors for files that are not results files;
``python -m rocketgram render`` page and PNG counts."""

from __future__ import annotations

import hashlib
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rocketgram
from conftest import catalog_dir, cli_binary
from rocketgram import exceptions as exc

MOTORS = ("J350W", "H128W")  # catalogue order: H before J


def run_cli(args: list[str], *, ok: bool = True) -> subprocess.CompletedProcess[str]:
    exe = cli_binary()
    if exe is None:
        pytest.skip("rocketgram CLI not built (cargo build -p rocketgram-cli)")
    done = subprocess.run([str(exe), *args], capture_output=True, text=True, check=False)
    if ok:
        assert done.returncode == 0, done.stderr + done.stdout
    return done


@pytest.fixture(scope="module")
def results_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("results") / "n.mcap"
    args = ["--catalog", str(catalog_dir()), "nomograms", "--manufacturer", "AeroTech"]
    for m in MOTORS:
        args += ["--motor", m]
    args += [
        "--grid",
        "20",
        "--site-altitude",
        "1400m",
        "--apogee-line",
        "1234m",
        "--out",
        str(out),
    ]
    run_cli(args)
    return out


@pytest.fixture(scope="module")
def results(results_file: Path) -> rocketgram.Results:
    return rocketgram.open_results(results_file)


def test_records_in_file_order_with_lookup(results: rocketgram.Results) -> None:
    assert len(results) == 2
    assert results.designations == ["H128W", "J350W"]
    assert [r.designation for r in results] == ["H128W", "J350W"]
    assert [r.index for r in results.records] == [0, 1]
    assert results[-1].designation == "J350W"
    assert results.find("j350w").designation == "J350W"
    assert results.find("J350", manufacturer="aerotech").designation == "J350W"  # common name
    assert "H128W" in results and "K550W" not in results
    with pytest.raises(exc.MotorLookupError, match="K550W"):
        results.find("K550W")
    # The catalogue's lookup rule (io::lookup): a designation prefix, the closest names.
    assert results.find("H12").designation == "H128W"
    with pytest.raises(exc.MotorLookupError, match=r"`J350X` in .*n\.mcap; closest: J350W"):
        results.find("J350X")
    # Selections: file order, no duplicates; a manufacturer alone; an unknown one.
    picked = results.select(["J350W", "h128w", "J350W"])
    assert [r.designation for r in picked] == ["H128W", "J350W"]
    assert [r.index for r in results.select(manufacturer="aerotech")] == [0, 1]
    assert [r.index for r in results.select()] == [0, 1]
    with pytest.raises(exc.MotorLookupError, match="no manufacturer `Estes`"):
        results.select(manufacturer="Estes")
    with pytest.raises(IndexError):
        results[2]
    assert results.failures == []


def test_records_match_nomogram_of_the_same_setup(
    results: rocketgram.Results, catalog: rocketgram.Catalog
) -> None:
    for r in results:
        motor = catalog.find(r.designation, manufacturer=r.manufacturer)
        kwargs = r.nomogram_kwargs()
        # What the command line asked for.
        assert kwargs["grid"] == (20, 20)
        assert kwargs["site_altitude"] == pytest.approx(1400.0)
        assert 1234.0 in kwargs["extra_apogee"]
        assert r.model == kwargs["model"] == "atmosphere"
        mine = rocketgram.nomogram(motor, **kwargs)
        theirs = r.nomogram
        assert type(theirs) is type(mine) is rocketgram.Nomogram
        assert theirs.site_density_kg_m3 == pytest.approx(mine.site_density_kg_m3, rel=1e-15)
        assert r.site_density_kg_m3 == theirs.site_density_kg_m3
        np.testing.assert_array_equal(theirs.surfaces.apogee_m, mine.surfaces.apogee_m)
        for family in ("apogee_lines", "apex_time_lines"):
            a, b = getattr(theirs, family), getattr(mine, family)
            assert [ln.target for ln in a] == [ln.target for ln in b]
            assert any(ln.pieces for ln in a)
            for la, lb in zip(a, b):
                assert len(la.pieces) == len(lb.pieces)
                for pa, pb in zip(la.pieces, lb.pieces):
                    np.testing.assert_array_equal(pa.control, pb.control)
        assert [d.delay_s for d in theirs.delay_lines] == motor.delays_s
        for da, db in zip(theirs.delay_lines, mine.delay_lines):
            for pa, pb in zip(da.center.pieces, db.center.pieces):
                np.testing.assert_array_equal(pa.control, pb.control)


def test_records_carry_the_motor_and_its_provenance(
    results: rocketgram.Results, catalog: rocketgram.Catalog
) -> None:
    for r in results:
        motor = catalog.find(r.designation, manufacturer=r.manufacturer)
        selected = next(c for c in motor.curves if c.selected)
        data = Path(selected.path).read_bytes()
        assert r.source_file == Path(selected.path).name
        assert r.source_sha256 == hashlib.sha256(data).hexdigest()
        assert r.format == selected.format and r.data_source == selected.source
        assert r.manufacturer == "AeroTech" and r.impulse_class == r.designation[0]
        m = r.motor
        assert m.designation == r.designation and m.delays_s == motor.delays_s
        np.testing.assert_array_equal(m.time_s, motor.time_s)
        np.testing.assert_array_equal(m.thrust_n, motor.thrust_n)
        assert m.total_impulse_ns == motor.total_impulse_ns
        assert m.loaded_mass_kg == motor.loaded_mass_kg
        assert r.nomogram.motor.designation == r.designation


def test_failures_are_recorded(tmp_path: Path) -> None:
    # A motor the parser accepts but the flight engine cannot fly (1e300 N on 20 g
    # diverges), next to one that flies.
    maker = tmp_path / "cat" / "Acme"
    maker.mkdir(parents=True)
    (maker / "X1e300_1.eng").write_text(
        "X1e300 29 100 P 0.01 0.02 Acme\n0.0 1e300\n1.0 1e300\n1.1 0\n"
    )
    (maker / "F20_2.eng").write_text("F20 29 100 4-7 0.03 0.08 Acme\n0.0 20\n1.0 20\n1.1 0\n")
    out = tmp_path / "n.mcap"
    done = run_cli(
        ["--catalog", str(tmp_path / "cat"), "nomograms", "--grid", "8", "--out", str(out)],
        ok=False,
    )
    assert done.returncode == 1 and "1 failed" in done.stdout
    res = rocketgram.open_results(out)
    assert res.designations == ["F20"]
    assert len(res.failures) == 1
    f = res.failures[0]
    assert (f.designation, f.manufacturer, f.source_file) == ("X1e300", "Acme", "X1e300_1.eng")
    assert "diverged" in f.error


def test_missing_and_garbage_files(tmp_path: Path, results_file: Path) -> None:
    missing = tmp_path / "none.mcap"
    with pytest.raises(FileNotFoundError) as info:
        rocketgram.open_results(missing)
    assert isinstance(info.value, exc.MissingFileError)
    assert info.value.filename == str(missing)

    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"this is not an MCAP file\n" * 10)
    with pytest.raises(exc.ResultsFileError, match="not an MCAP file") as err:
        rocketgram.open_results(garbage)
    assert err.value.path == str(garbage) and str(garbage) in str(err.value)
    assert isinstance(err.value, exc.RocketgramError)

    cut = tmp_path / "cut.mcap"
    data = results_file.read_bytes()
    cut.write_bytes(data[: len(data) // 2])  # the magic is right, the rest is torn
    with pytest.raises(exc.ResultsFileError) as err:
        rocketgram.open_results(cut)
    assert err.value.path == str(cut)


def pdf_pages(path: Path) -> int:
    return len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", path.read_bytes()))


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", head[16:24])
    return width, height


def test_render_command_writes_pdf_and_pngs(tmp_path: Path, results_file: Path) -> None:
    pdf, pngs = tmp_path / "out" / "at.pdf", tmp_path / "png"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "render",
            str(results_file),
            "-o",
            str(pdf),
            "--png",
            str(pngs),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert pdf_pages(pdf) == 1 + 2  # contents + one per motor
    files = sorted(pngs.iterdir())
    assert [f.name for f in files] == ["002-AeroTech-H128W.png", "003-AeroTech-J350W.png"]
    for f in files:
        assert png_size(f) == (int(11.69 * 150), int(8.27 * 150))  # A4 at 150 dpi
    # Written through a temporary file: nothing else is left beside the PDF.
    assert [p.name for p in pdf.parent.iterdir()] == ["at.pdf"]
    assert "3 pages" in done.stdout

    one = tmp_path / "one.pdf"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "render",
            str(results_file),
            "-o",
            str(one),
            "--motor",
            "J350W",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert pdf_pages(one) == 2


def test_render_command_errors(tmp_path: Path, results_file: Path) -> None:
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "render",
            str(tmp_path / "none.mcap"),
            "-o",
            str(tmp_path / "x.pdf"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 1 and "none.mcap" in done.stderr
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "render",
            str(results_file),
            "-o",
            str(tmp_path / "x.pdf"),
            "--motor",
            "K550W",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 1 and "K550W" in done.stderr
    assert not (tmp_path / "x.pdf").exists()


def test_render_pdf_contents_and_nomograms(
    tmp_path: Path, results: rocketgram.Results, monkeypatch: pytest.MonkeyPatch
) -> None:
    import rocketgram.render
    from rocketgram.render import render_pdf

    # Nomograms straight from rocketgram.nomogram() render too; two rows per contents page
    # make three motors need two contents pages.
    monkeypatch.setattr(rocketgram.render, "CONTENTS_ROWS", 2)
    nomos = [results[0].nomogram, results[1].nomogram, results[0]]
    report = render_pdf(nomos, tmp_path / "many.pdf", progress=False)
    assert report.contents_pages == 2
    assert report.pages == 2 + 3 == pdf_pages(tmp_path / "many.pdf")
    with pytest.raises(ValueError, match="no records"):
        render_pdf([], tmp_path / "none.pdf", progress=False)
    with pytest.raises(TypeError, match="NomogramRecord"):
        render_pdf(["J350W"], tmp_path / "bad.pdf", progress=False)  # type: ignore[list-item]
    assert not (tmp_path / "none.pdf").exists() and not (tmp_path / "bad.pdf").exists()


def test_pages_drawn_by_worker_processes_equal_pages_drawn_here(
    tmp_path: Path, results_file: Path, results: rocketgram.Results
) -> None:
    from rocketgram.render import render_pdf

    pypdf = pytest.importorskip("pypdf")
    records = [results[1], results[0], results[1], results[0]]  # any order, repeats too
    serial = render_pdf(records, tmp_path / "s.pdf", png_dir=tmp_path / "s", progress=False)
    parallel = render_pdf(
        records,
        tmp_path / "p.pdf",
        png_dir=tmp_path / "p",
        progress=False,
        source=results_file,
        workers=2,
    )
    assert parallel.pages == serial.pages == 1 + 4
    assert len(pypdf.PdfReader(tmp_path / "p.pdf").pages) == 5 == pdf_pages(tmp_path / "p.pdf")
    # The same pages, in the same order: the PNGs of both are byte for byte the same.
    assert [p.name for p in parallel.pngs] == [p.name for p in serial.pngs]
    for a, b in zip(parallel.pngs, serial.pngs):
        assert a.read_bytes() == b.read_bytes(), a.name
    text = pypdf.PdfReader(tmp_path / "p.pdf").pages[2].extract_text()
    assert results[0].designation in text
    # Only the two PDFs and the PNG folders are left: the worker chunks are removed.
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p", "p.pdf", "s", "s.pdf"]
