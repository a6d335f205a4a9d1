"""Checks a written site in a real browser: the page's readout against the engine.

Used by ``benches/site_interpolation.py`` (every motor of a results file) and by
``tests/python/test_site_browser.py`` (a few motors). Needs Selenium and a Chromium with its
chromedriver on the machine (Debian: ``apt-get install chromium chromium-driver``); nothing is
downloaded: the browser is ``$ROCKETGRAM_CHROMIUM``, else ``chromium`` on ``PATH``, the driver
``$ROCKETGRAM_CHROMEDRIVER``, else ``chromedriver`` on ``PATH``.

The error measured is that of the code that ships: the readouts are computed by the page's own
``assets/surface.js`` inside Chromium, from the data the page loads (``surfaces.js``), and
compared with the engine (:func:`rocketgram.surface`, the same integration as
:func:`rocketgram.flight`) at the centres of the cells between the page's nodes (the
record's grid, refined at the edges), midway between nodes on both axes of the chart's
coordinates, where an interpolation between them is least accurate.
"""

from __future__ import annotations

import itertools
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rocketgram._core import FLAG_NO_LIFTOFF, NomogramRecord
from rocketgram.site._build import _at, engine_grid, node_positions, uniform_runs

__all__ = ["BrowserNotFound", "MotorError", "browser", "cell_centres", "measure", "readouts"]


class BrowserNotFound(RuntimeError):
    """No Chromium, chromedriver or Selenium on this machine."""


def _find(env: str, names: tuple[str, ...], extra: tuple[str, ...] = ()) -> str | None:
    given = os.environ.get(env)
    if given:
        return given if Path(given).is_file() else None
    for n in names:
        found = shutil.which(n)
        if found:
            return found
    for p in extra:
        if Path(p).is_file():
            return p
    return None


def browser(width: int = 1440, height: int = 900, *, mobile: bool = False) -> Any:
    """A headless Chromium driven by Selenium, with the window's CSS size ``width`` x
    ``height``; ``mobile`` emulates a phone (touch, device pixel ratio 2) at that size.

    Raises
    ------
    BrowserNotFound
        Selenium, the browser or its driver is missing (the message says which).
    """
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError as e:
        raise BrowserNotFound(f"Selenium is not installed ({e}): pip install selenium") from None
    binary = _find("ROCKETGRAM_CHROMIUM", ("chromium", "chromium-browser"))
    driver = _find(
        "ROCKETGRAM_CHROMEDRIVER", ("chromedriver",), ("/usr/lib/chromium/chromedriver",)
    )
    if binary is None or driver is None:
        raise BrowserNotFound(
            f"no {'Chromium' if binary is None else 'chromedriver'} found "
            "(apt-get install chromium chromium-driver, or set ROCKETGRAM_CHROMIUM and "
            "ROCKETGRAM_CHROMEDRIVER)"
        )
    # Selenium Manager must not look for (or download) a browser or driver of its own.
    os.environ["SE_OFFLINE"] = "true"
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for arg in (
        "--headless=new",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--hide-scrollbars",
        "--no-first-run",
        f"--window-size={max(width, 500)},{height}",
    ):
        options.add_argument(arg)
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        options.add_argument("--no-sandbox")  # Chromium refuses to run as root otherwise
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(options=options, service=Service(executable_path=driver))
    if mobile or width < 500:
        # A desktop window cannot be narrower than 500 px: emulate the phone's viewport.
        d.execute_cdp_cmd(
            "Emulation.setDeviceMetricsOverride",
            {
                "width": width,
                "height": height,
                "deviceScaleFactor": 2 if mobile else 1,
                "mobile": mobile,
            },
        )
        if mobile:
            d.execute_cdp_cmd("Emulation.setTouchEmulationEnabled", {"enabled": True})
    return d


@dataclass(frozen=True)
class Centres:
    """The engine at the centres of the site's interpolation cells."""

    mass_kg: np.ndarray
    k_kg_m: np.ndarray
    apogee_m: np.ndarray
    apex_time_s: np.ndarray
    flies: np.ndarray


def cell_centres(record: NomogramRecord) -> Centres:
    """The engine's apogee and apex time at the centres of the cells between the site's
    nodes (the record's grid refined at the edges), in the chart's coordinates (mass midway,
    log K midway on a log axis), on the record's site and model."""
    s = record.nomogram.surfaces
    nm, nk = len(s.mass_kg), len(s.k_kg_m)
    nodes_m, nodes_k = node_positions(nm), node_positions(nk)
    mid_m = [0.5 * (a + b) for a, b in itertools.pairwise(nodes_m)]
    mid_k = [0.5 * (a + b) for a, b in itertools.pairwise(nodes_k)]
    _, _, g = engine_grid(record, uniform_runs(mid_m), uniform_runs(mid_k))
    log = s.k_scale == "log"
    m_lo, m_hi = float(s.mass_kg[0]), float(s.mass_kg[-1])
    k_lo, k_hi = float(s.k_kg_m[0]), float(s.k_kg_m[-1])
    mass = np.array([_at(m_lo, m_hi, nm, False, p) for p in mid_m])
    k = np.array([_at(k_lo, k_hi, nk, log, p) for p in mid_k])
    return Centres(mass, k, g["apogee_m"], g["apex_time_s"], (g["flags"] & FLAG_NO_LIFTOFF) == 0)


def readouts(driver: Any, index: int, points: np.ndarray) -> list[dict[str, Any]]:
    """The page's readouts (``RG.surface.readout``) for motor ``index`` of the site's index
    page open in ``driver`` (its surfaces loaded), at ``points`` ``[[m, K], ...]``."""
    out: list[dict[str, Any]] = driver.execute_script(
        "var s = RG.surface.load(RG.siteSurfaces[arguments[0]]);"
        "return RG.surface.readoutMany(s, arguments[1]).map(function (r) {"
        "  return {status: r.status, apogee: r.apogee, apexTime: r.apexTime}; });",
        index,
        points.tolist(),
    )
    return out


def open_index(driver: Any, site: str | os.PathLike[str]) -> None:
    """Opens the site's index page and loads its surfaces (as entering a rocket does)."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(Path(site).resolve().as_uri() + "/index.html")
    driver.execute_script(
        "var s = document.createElement('script'); s.src = 'surfaces.js';"
        "document.head.appendChild(s);"
    )
    WebDriverWait(driver, 30).until(
        lambda d: d.execute_script("return !!(window.RG && RG.siteSurfaces)")
    )


@dataclass(frozen=True)
class MotorError:
    """The readout's error on one motor at the cell centres of its flying region."""

    designation: str
    #: Cell centres where the engine flies.
    points: int
    #: Of these, read by the bicubic (status "ok") and by the bilinear fallback.
    bicubic: int
    bilinear: int
    #: Centres where the engine flies but the page gives no reading (a cell with a corner
    #: that does not lift off).
    unread: int
    #: Worst relative apogee error and worst absolute apex-time error (s), over all read
    #: points, and over the bicubic ones.
    apogee_rel: float
    apex_time_s: float
    apogee_rel_bicubic: float
    apex_time_s_bicubic: float
    #: Where the worst apogee error is: (m, K).
    worst_at: tuple[float, float]


def measure(driver: Any, records: list[NomogramRecord], indices: list[int]) -> list[MotorError]:
    """The readout's error for each record, motor ``indices[i]`` of the index open in
    ``driver`` (see :func:`open_index`)."""
    out = []
    for record, index in zip(records, indices):
        c = cell_centres(record)
        mm, kk = np.meshgrid(c.mass_kg, c.k_kg_m)
        pts = np.column_stack([mm.ravel(), kk.ravel()])
        got = readouts(driver, index, pts)
        status = np.array([g["status"] for g in got])
        apogee = np.array([np.nan if g["apogee"] is None else g["apogee"] for g in got])
        apex = np.array([np.nan if g["apexTime"] is None else g["apexTime"] for g in got])
        flies = c.flies.ravel()
        read = flies & np.isin(status, ["ok", "approximate"])
        cubic = read & (status == "ok")
        h_ref, t_ref = c.apogee_m.ravel(), c.apex_time_s.ravel()
        eh = np.abs(apogee - h_ref) / np.maximum(np.abs(h_ref), 1e-300)
        et = np.abs(apex - t_ref)
        worst = int(np.nanargmax(np.where(read, eh, -1.0))) if read.any() else 0
        out.append(
            MotorError(
                designation=record.designation,
                points=int(flies.sum()),
                bicubic=int(cubic.sum()),
                bilinear=int((read & (status == "approximate")).sum()),
                unread=int((flies & ~read).sum()),
                apogee_rel=float(eh[read].max()) if read.any() else 0.0,
                apex_time_s=float(et[read].max()) if read.any() else 0.0,
                apogee_rel_bicubic=float(eh[cubic].max()) if cubic.any() else 0.0,
                apex_time_s_bicubic=float(et[cubic].max()) if cubic.any() else 0.0,
                worst_at=(float(pts[worst, 0]), float(pts[worst, 1])),
            )
        )
    return out
