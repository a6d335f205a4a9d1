"""``python -m rocketgram site`` and ``rocketgram.site.write_site`` without a browser: the folder,
the documented data layout decoded in Python against the records and the engine, and the
atomic, refusing writes. (The pages in a real browser: test_site_browser.py.)"""

from __future__ import annotations

import base64
import html
import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rocketgram
from rocketgram.site import COORD_SCALE, FORMAT, VERSION, SiteError, write_site

MOTORS = ["C3.4T", "J350W", "L400W"]


@pytest.fixture(scope="module")
def results_path(catalog: rocketgram.Catalog, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("site-data") / "three.mcap"
    report = rocketgram.write_nomograms(catalog, path, motors=MOTORS, manufacturer="AeroTech")
    assert report.done == 3
    return path


@pytest.fixture(scope="module")
def site(results_path: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site-out") / "site"
    report = write_site(rocketgram.open_results(results_path), out)
    assert report.motors == 3
    assert report.bytes == sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    return out


def _embedded(page: Path, data_id: str) -> Any:
    text = page.read_text(encoding="utf-8")
    m = re.search(
        rf'<script type="application/json" id="{data_id}">(.*?)</script>', text, re.DOTALL
    )
    assert m, page
    return json.loads(m.group(1))


def _decode(q: dict[str, Any], shape: tuple[int, int]) -> np.ndarray:
    codes = np.frombuffer(base64.b64decode(q["codes"]), dtype="<u2").reshape(shape)
    values = q["offset"] + q["step"] * codes.astype(float)
    return np.where(codes == 65535, np.nan, values)


def test_folder_layout_and_catalog(site: Path, results_path: Path) -> None:
    names = sorted(p.relative_to(site).as_posix() for p in site.rglob("*") if p.is_file())
    assert names == sorted(
        ["index.html", "surfaces.js", "rocketgram-site.json"]
        + [
            f"assets/{a}"
            for a in (
                "rocketgram.css",
                "units.js",
                "surface.js",
                "rocket.js",
                "index.js",
                "chart.js",
            )
        ]
        + [f"motors/AeroTech-{m}.html" for m in MOTORS]
    )
    catalog = _embedded(site / "index.html", "rg-catalog")
    assert (catalog["format"], catalog["version"]) == (FORMAT, VERSION)
    records = list(rocketgram.open_results(results_path))
    for row, record in zip(catalog["motors"], records):
        m = record.motor
        assert row["designation"] == m.designation
        assert row["total_impulse_ns"] == m.total_impulse_ns
        assert row["loaded_mass_kg"] == m.loaded_mass_kg
        assert row["delays_s"] == m.delays_s and row["plugged"] == m.plugged
        assert (site / row["page"]).is_file()
    assert catalog["site"]["density_kg_m3"] == records[0].site_density_kg_m3
    # No page reaches outside the folder or the machine: every src/href is relative.
    for page in [site / "index.html", *(site / "motors").iterdir()]:
        refs = re.findall(r'(?:src|href)="([^"]*)"', page.read_text(encoding="utf-8"))
        # (data: URLs are inline: the empty favicon that spares servers a 404)
        assert refs and all(not re.match(r"^(?!data:)[a-z]+:|^/", r) for r in refs), (page, refs)


def test_surfaces_decode_to_the_record_and_the_engine(site: Path, results_path: Path) -> None:
    """The 16-bit surfaces hold the record's values within half a step (under 1e-5 of the
    largest), and the added edge nodes are the engine's values there."""
    js = (site / "surfaces.js").read_text(encoding="utf-8")
    assert js.startswith("RG.receiveSurfaces(") and js.rstrip().endswith(");")
    data = json.loads(js.strip()[len("RG.receiveSurfaces(") : -2])
    assert (data["format"], data["version"]) == (FORMAT, VERSION)
    for block, record in zip(data["surfaces"], rocketgram.open_results(results_path)):
        s = record.nomogram.surfaces
        nodes_m, nodes_k = block["mass"]["nodes"], block["k"]["nodes"]
        shape = (len(nodes_k), len(nodes_m))
        cols = [nodes_m.index(i) for i in range(len(s.mass_kg))]
        rows = [nodes_k.index(j) for j in range(len(s.k_kg_m))]
        for key, ref in (("apogee_m", s.apogee_m), ("apex_time_s", s.apex_time_s)):
            q = block[key]
            got = _decode(q, shape)[np.ix_(rows, cols)]
            fly = ~s.no_liftoff
            assert np.all(np.isnan(got[~fly]))
            assert np.max(np.abs(got[fly] - ref[fly])) <= 0.5 * q["step"] * (1 + 1e-9)
            assert q["step"] < 2e-5 * np.max(ref[fly])
        flags = np.frombuffer(base64.b64decode(block["flags"]), dtype=np.uint8).reshape(shape)
        np.testing.assert_array_equal(flags[np.ix_(rows, cols)], s.flags)
        # The coast time the page derives (apex time - burn time) is the record's.
        assert block["burn_time_s"] == record.motor.burn_time_s
        np.testing.assert_allclose(
            s.apex_time_s[fly] - block["burn_time_s"], s.coast_time_s[fly], atol=1e-9
        )
        # An edge node (half a step in from the lightest mass and lowest K) is the engine's.
        assert nodes_m[:3] == [0, 0.5, 1] and nodes_k[:3] == [0, 0.5, 1]
        m = 0.5 * (s.mass_kg[0] + s.mass_kg[1])
        k = float(np.sqrt(s.k_kg_m[0] * s.k_kg_m[1]))
        kw = record.nomogram_kwargs()
        ref_f = rocketgram.flight(
            record.motor, mass=m, k=k, site_altitude=kw["site_altitude"], model=kw["model"]
        )
        h = _decode(block["apogee_m"], shape)[1, 1]
        if ref_f.status == "apex":
            assert h == pytest.approx(ref_f.h_s, abs=0.5 * block["apogee_m"]["step"] + 1e-6)


def test_level_lines_are_the_records_control_points(site: Path, results_path: Path) -> None:
    record = rocketgram.open_results(results_path).find("J350W")
    chart = _embedded(site / "motors" / "AeroTech-J350W.html", "rg-chart")
    assert (chart["format"], chart["version"]) == (FORMAT, VERSION)
    s = record.nomogram.surfaces
    m0, m1 = s.mass_kg[0], s.mass_kg[-1]
    y0, y1 = np.log10(s.k_kg_m[0]), np.log10(s.k_kg_m[-1])
    lines = record.nomogram.apogee_lines
    assert [ln["target"] for ln in chart["lines"]["apogee"]] == [ln.target for ln in lines]
    for got, line in zip(chart["lines"]["apogee"], lines):
        assert len(got["pieces"]) == len(line.pieces)
        for flat, piece in zip(got["pieces"], line.pieces):
            c = np.asarray(piece.control)
            pts = np.concatenate([c[:1, 0], c[:, 1:].reshape(-1, 2)])
            xy = np.asarray(flat, dtype=float).reshape(-1, 2) / COORD_SCALE
            np.testing.assert_allclose(
                xy[:, 0] * (m1 - m0) + m0, pts[:, 0], atol=0.6 / COORD_SCALE * (m1 - m0)
            )
            np.testing.assert_allclose(
                xy[:, 1] * (y1 - y0) + y0, np.log10(pts[:, 1]), atol=0.6 / COORD_SCALE * (y1 - y0)
            )
    delays = [d["delay_s"] for d in chart["lines"]["delays"]]
    assert delays == [d.delay_s for d in record.nomogram.delay_lines]
    assert chart["thrust"]["t"][-1] == pytest.approx(record.motor.time_s[-1], abs=1e-4)


def test_replaces_a_site_and_refuses_other_folders(results_path: Path, tmp_path: Path) -> None:
    results = rocketgram.open_results(results_path)
    out = tmp_path / "site"
    write_site(results, out)
    (out / "stale.txt").write_text("left from before")
    write_site([results.find("J350W")], out)
    assert not (out / "stale.txt").exists()
    assert sorted(p.name for p in (out / "motors").iterdir()) == ["AeroTech-J350W.html"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["site"]  # no temporary left

    other = tmp_path / "photos"
    other.mkdir()
    (other / "keep.jpg").write_bytes(b"x")
    with pytest.raises(SiteError, match="not a rocketgram site"):
        write_site(results, other)
    assert [p.name for p in other.iterdir()] == ["keep.jpg"]
    with pytest.raises(SiteError, match="no records"):
        write_site([], tmp_path / "empty")
    (tmp_path / "file").write_text("x")
    with pytest.raises(SiteError, match="not a folder"):
        write_site(results, tmp_path / "file")


def test_cli_site(results_path: Path, tmp_path: Path) -> None:
    out = tmp_path / "web"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "site",
            str(results_path),
            "-o",
            str(out),
            "--motor",
            "J350W",
            "--motor",
            "L400W",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "2 motor charts" in done.stdout and str(out / "index.html") in done.stdout
    assert sorted(p.name for p in (out / "motors").iterdir()) == [
        "AeroTech-J350W.html",
        "AeroTech-L400W.html",
    ]
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "site",
            str(tmp_path / "none.mcap"),
            "-o",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert bad.returncode == 1 and "none.mcap" in bad.stderr, bad.stderr
    assert not (tmp_path / "x").exists()


def test_masks_are_the_records_regions(site: Path, results_path: Path) -> None:
    """Each chart's masks are rocketgram.masks' regions of its record (loops and boundary
    pieces, normalised control points within rounding), in the order of MASKS; L400W keeps
    the cells of its rockets that sink back before burnout; the CSS takes the masks' colours
    and opacities from the same table."""
    from rocketgram.masks import MASKS, mask_regions

    for record in rocketgram.open_results(results_path):
        chart = _embedded(site / "motors" / f"AeroTech-{record.designation}.html", "rg-chart")
        block = chart["surface"]
        nomo = record.nomogram
        assert block["heaviest_liftoff_mass_kg"] == nomo.heaviest_liftoff_mass_kg
        assert [m["name"] for m in block["masks"]] == [m.name for m in MASKS]
        assert [m["bit"] for m in block["masks"]] == [m.bit for m in MASKS]
        regions = {r.mask.name: r for r in mask_regions(nomo)}
        s = nomo.surfaces
        m0, m1 = s.mass_kg[0], s.mass_kg[-1]
        y0, y1 = np.log10(s.k_kg_m[0]), np.log10(s.k_kg_m[-1])
        for got in block["masks"]:
            assert got["traced"] is True
            region = regions.get(got["name"])
            if region is None:
                assert got["loops"] == [] and got["boundary"] == [] and got["cells"] is False
                continue
            assert got["cells"] == (region.cells is not None)
            for key, pieces in (("loops", region.loops), ("boundary", region.boundary)):
                assert len(got[key]) == len(pieces)
                for flat, c in zip(got[key], pieces):
                    pts = np.concatenate([c[:1, 0], c[:, 1:].reshape(-1, 2)])
                    xy = np.asarray(flat, dtype=float).reshape(-1, 2) / COORD_SCALE
                    np.testing.assert_allclose(
                        xy[:, 0] * (m1 - m0) + m0, pts[:, 0], atol=0.6 / COORD_SCALE * (m1 - m0)
                    )
                    np.testing.assert_allclose(
                        xy[:, 1] * (y1 - y0) + y0,
                        np.log10(pts[:, 1]),
                        atol=0.6 / COORD_SCALE * (y1 - y0),
                    )
        if record.designation == "L400W":
            nl = next(m for m in block["masks"] if m["name"] == "no_liftoff")
            assert nl["cells"] is True and nl["loops"] == []
    css = (site / "assets" / "rocketgram.css").read_text(encoding="utf-8")
    for m in MASKS:
        assert f"--mask-{m.css}: {m.color};" in css
        assert f".mask.{m.css} {{ fill: var(--mask-{m.css}); fill-opacity: {m.alpha:g}; }}" in css
    page = (site / "motors" / "AeroTech-J350W.html").read_text(encoding="utf-8")
    for m in MASKS:
        assert html.escape(m.label) in page
