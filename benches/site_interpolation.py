#!/usr/bin/env python3
"""The web page's readout against the engine, for every motor of a results file (issue 18).

Writes the site of the results file into a temporary folder, opens its index page in headless
Chromium, and has the page's own interpolation (``assets/surface.js``, run by the browser on
the data the page loads) read every motor at the centres of its grid cells, where an
interpolation between grid points is least accurate; the engine (``rocketgram.surface``, the
same integration as ``rocketgram.flight``) computes the same points. Prints, per motor, the
worst relative apogee error and the worst apex-time error over the flying region (cells whose
four corners lift off), the counts of points read bicubically, by the bilinear fallback and
not at all, and a summary against ``rocketgram.site.INTERPOLATION_BOUND``; exits with status 1
if a motor exceeds it. Run from the repository root::

    python3 benches/site_interpolation.py aerotech.mcap        # every motor of the file
    python3 benches/site_interpolation.py --catalog DIR        # computes AeroTech first

Needs Selenium, Chromium and chromedriver (``apt-get install chromium chromium-driver``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import rocketgram
from rocketgram.site import INTERPOLATION_BOUND, write_site
from rocketgram.site.check import browser, measure, open_index


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("results", nargs="?", help="results file (default: compute AeroTech)")
    p.add_argument(
        "--catalog",
        default=os.environ.get("ROCKETGRAM_CATALOG", "../shared/catalog/thrustcurve.org"),
    )
    p.add_argument("--rows", type=int, default=20, help="motors listed (worst first)")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = args.results
        if path is None:
            path = os.path.join(tmp, "aerotech.mcap")
            t = time.perf_counter()
            rocketgram.write_nomograms(
                rocketgram.Catalog.open(args.catalog), path, manufacturer="AeroTech"
            )
            print(f"computed {path} in {time.perf_counter() - t:.1f} s")
        results = rocketgram.open_results(path)
        records = list(results)
        site = Path(tmp) / "site"
        write_site(records, site)
        driver = browser()
        try:
            open_index(driver, site)
            t = time.perf_counter()
            errors = measure(driver, records, list(range(len(records))))
            elapsed = time.perf_counter() - t
        finally:
            driver.quit()
    bound_h, bound_t = INTERPOLATION_BOUND["apogee_rel"], INTERPOLATION_BOUND["apex_time_s"]
    points = sum(e.points for e in errors)
    print(
        f"{len(errors)} motors, {points} cell centres where the engine flies, "
        f"measured in {elapsed:.1f} s\n"
    )
    print(
        f"{'motor':<14} {'points':>6} {'bicubic':>7} {'bilin.':>6} {'unread':>6} "
        f"{'apogee':>9} {'apex t (s)':>10} {'worst at m, K':>22}"
    )
    for e in sorted(errors, key=lambda e: -max(e.apogee_rel / bound_h, e.apex_time_s / bound_t))[
        : args.rows
    ]:
        print(
            f"{e.designation:<14} {e.points:>6} {e.bicubic:>7} {e.bilinear:>6} {e.unread:>6} "
            f"{e.apogee_rel * 100:>8.4f}% {e.apex_time_s:>10.5f} "
            f"{e.worst_at[0]:>9.3f} kg {e.worst_at[1]:.3g}"
        )
    h = [e.apogee_rel for e in errors]
    tt = [e.apex_time_s for e in errors]
    print()
    print(
        f"apogee, worst over every motor:      {max(h) * 100:.4f} % "
        f"(median motor {statistics.median(h) * 100:.5f} %; bound {bound_h * 100:g} %)"
    )
    print(
        f"apex time, worst over every motor:   {max(tt):.5f} s "
        f"(median motor {statistics.median(tt):.5f} s; bound {bound_t:g} s)"
    )
    print(
        f"bicubic points only: apogee {max(e.apogee_rel_bicubic for e in errors) * 100:.4f} %, "
        f"apex time {max(e.apex_time_s_bicubic for e in errors):.5f} s"
    )
    print(
        f"read bicubically {sum(e.bicubic for e in errors)}, bilinear "
        f"{sum(e.bilinear for e in errors)}, no reading {sum(e.unread for e in errors)} "
        f"of {points}"
    )
    over = [e.designation for e in errors if e.apogee_rel > bound_h or e.apex_time_s > bound_t]
    if over:
        print(f"over the stated bound: {', '.join(over)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
