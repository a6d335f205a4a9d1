#!/usr/bin/env python3
"""Time and size of ``rocketgram.site.write_site`` on a whole results file (issue 18).

Writes the site of the results file (default: the AeroTech folder of the catalogue, computed
first) ``--runs`` times into a temporary folder and prints the wall and CPU time of each run,
their median, and the site's size by part (index, surfaces.js, chart pages, assets). The
issue's targets: under 15 s for the 307 AeroTech motors on 2 cores, under 60 MB. Run from the
repository root::

    python3 benches/site_build.py aerotech.mcap
    python3 benches/site_build.py --catalog ../shared/catalog/thrustcurve.org --runs 5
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
from rocketgram.site import write_site


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("results", nargs="?", help="results file (default: compute AeroTech)")
    p.add_argument(
        "--catalog",
        default=os.environ.get("ROCKETGRAM_CATALOG", "../shared/catalog/thrustcurve.org"),
    )
    p.add_argument("--runs", type=int, default=3)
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
        walls, cpus = [], []
        for run in range(args.runs):
            t, c = time.perf_counter(), time.process_time()
            report = write_site(path, Path(tmp) / "site")  # reads the file each run
            walls.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
            print(
                f"run {run + 1}: {walls[-1]:.2f} s wall, {cpus[-1]:.2f} s CPU, "
                f"{report.motors} motors"
            )
        site = Path(tmp) / "site"
        parts = {
            "index.html": (site / "index.html").stat().st_size,
            "surfaces.js": (site / "surfaces.js").stat().st_size,
            "motors/*.html": sum(f.stat().st_size for f in (site / "motors").iterdir()),
            "assets/": sum(f.stat().st_size for f in (site / "assets").iterdir()),
        }
        total = sum(f.stat().st_size for f in site.rglob("*") if f.is_file())
    print(
        f"\nmedian {statistics.median(walls):.2f} s wall, {statistics.median(cpus):.2f} s CPU "
        f"({os.cpu_count()} cores; target under 15 s)"
    )
    for name, size in parts.items():
        print(f"  {name:<15} {size / 1e6:8.2f} MB")
    print(
        f"  {'total':<15} {total / 1e6:8.2f} MB (target under 60 MB); "
        f"per chart page {parts['motors/*.html'] / report.motors / 1e3:.0f} kB"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
