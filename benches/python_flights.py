#!/usr/bin/env python3
"""Python's vectorised ``rocketgram.flights`` against the engine's own grid, in one run.

Per rocket on J350W (``atmosphere`` model, 2 threads by default), alternating the three in
each of ``--repeats`` rounds and printing the medians:

- ``surface``: ``rocketgram.surface(grid=100)``, the engine's amortised grid apex (10,000
  rockets, rows of equal mass in lockstep lanes; the same computation the criterion ``surface``
  bench times, with its numpy conversion);
- ``flights grid``: ``rocketgram.flights`` on the same 100 x 100 rockets (a mass column
  against a ``K`` row), so equal masses fly in lanes;
- ``flights random``: 10,000 rockets of random mass and ``K`` over the same ranges (Monte
  Carlo inputs: no two masses equal, flown in lanes of four neighbouring masses);
- ``flight loop``: one ``rocketgram.flight`` call per rocket (1,000 rockets).

The ratio ``flights grid / surface`` is the issue's target (at most 1.3). Run from the repository
root after ``pip install .``: ``python3 benches/python_flights.py`` (``--quick``: 3 rounds).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import rocketgram

REPO = Path(__file__).resolve().parents[1]


def catalog_dir() -> Path:
    env = os.environ.get("ROCKETGRAM_CATALOG")
    return Path(env) if env else REPO.parent / "shared" / "catalog" / "thrustcurve.org"


def per_rocket_us(run: Callable[[], object], rockets: int) -> float:
    start = time.perf_counter()
    run()
    return (time.perf_counter() - start) / rockets * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    repeats = 3 if args.quick else args.repeats

    motor = rocketgram.Catalog.open(catalog_dir()).find("J350W")
    n = 100
    surf = rocketgram.surface(motor, grid=n)
    masses, ks = np.asarray(surf.mass_kg), np.asarray(surf.k_kg_m)
    rng = np.random.default_rng(1)
    random_m = rng.uniform(masses[0], masses[-1], n * n)
    random_k = rng.uniform(ks[0], ks[-1], n * n)
    loop = 1000

    # What is timed is the same computation: the grid from flights equals the surface's, bit
    # for bit (surface grids are (K, mass); flights follow the inputs' broadcast shape).
    grid = rocketgram.flights(motor, mass=masses[:, None], k=ks[None, :])
    if not np.array_equal(grid.h_s.T, np.asarray(surf.apogee_m)):
        raise SystemExit("flights and surface disagree on the same rockets")

    runs: dict[str, Callable[[], float]] = {
        "surface (engine grid)": lambda: per_rocket_us(
            lambda: rocketgram.surface(motor, grid=n), n * n
        ),
        "flights grid": lambda: per_rocket_us(
            lambda: rocketgram.flights(motor, mass=masses[:, None], k=ks[None, :]), n * n
        ),
        "flights random": lambda: per_rocket_us(
            lambda: rocketgram.flights(motor, mass=random_m, k=random_k), n * n
        ),
        "flight loop": lambda: per_rocket_us(
            lambda: [
                rocketgram.flight(motor, mass=float(m), k=float(k))
                for m, k in zip(random_m[:loop], random_k[:loop], strict=True)
            ],
            loop,
        ),
    }
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            times[name].append(run())
    med = {name: statistics.median(v) for name, v in times.items()}
    base = med["surface (engine grid)"]
    print(f"J350W, atmosphere, {repeats} rounds, {os.cpu_count()} cores; median per rocket:")
    for name, us in med.items():
        print(f"  {name:<22} {us:8.2f} us   {us / base:5.2f} x surface")


if __name__ == "__main__":
    main()
