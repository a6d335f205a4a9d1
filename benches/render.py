"""Times the catalogue PDF: the render of a results file, and the README's main job end to end.

Run from the repository root with the package installed (``maturin develop --release`` or
``pip install .``)::

    python benches/render.py                      # AeroTech render, 5 runs
    python benches/render.py --end-to-end         # and the README's main job, 5 runs
    python benches/render.py --quick              # 3 motors, 1 run each (tests/run)
    python benches/render.py --baseline DIR       # alternate runs with the package in DIR

Every run is a whole process (``python -m rocketgram ...``), timed from start to exit, so
imports, helper processes and the final rename are included. The results file is computed
once into a temporary folder (``rocketgram.write_nomograms``) unless ``--results`` names
one. The catalogue is ``--catalog``, else ``$ROCKETGRAM_CATALOG``, else
``../shared/catalog/thrustcurve.org``. The machine's load average is printed with the
numbers: on a shared machine, compare only runs made alternately in the same window
(``--baseline``). Nothing is written outside a temporary folder.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The motors of the quick mode: short, medium and long burns (as the Rust catalogue bench).
QUICK_MOTORS = ("G339N", "J350W", "K185W")


def _catalog(arg: str | None) -> Path:
    path = Path(arg or os.environ.get("ROCKETGRAM_CATALOG") or "../shared/catalog/thrustcurve.org")
    if not path.is_dir():
        sys.exit(f"benches/render.py: no catalogue at {path}; set ROCKETGRAM_CATALOG or --catalog")
    return path


def _env(package_dir: Path | None) -> dict[str, str]:
    env = dict(os.environ)
    if package_dir is not None:
        env["PYTHONPATH"] = os.pathsep.join(
            [str(package_dir), *filter(None, [env.get("PYTHONPATH")])]
        )
    return env


def _timed(cmd: list[str], env: dict[str, str], cwd: Path) -> float:
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"benches/render.py: {' '.join(cmd)} failed ({done.returncode}):\n{done.stderr}")
    return seconds


def _load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} cores"


def _series(
    name: str,
    cmd_of: dict[str, list[str]],
    envs: dict[str, dict[str, str]],
    runs: int,
    work: Path,
    pages: int | None,
) -> dict[str, list[float]]:
    """Runs each variant's command ``runs`` times, alternating variants; prints the stats."""
    times: dict[str, list[float]] = {v: [] for v in cmd_of}
    print(f"== {name}: {runs} run(s) per variant, {_load()}", flush=True)
    for r in range(runs):
        for variant, cmd in cmd_of.items():
            t = _timed(cmd, envs[variant], work)
            times[variant].append(t)
            print(f"  run {r + 1} {variant}: {t:.2f} s", flush=True)
    for variant, ts in times.items():
        med = statistics.median(ts)
        rate = f", {pages / med:.1f} pages/s" if pages else ""
        print(
            f"{name} [{variant}]: median {med:.2f} s, min {min(ts):.2f} s, max {max(ts):.2f} s"
            f"{rate} ({len(ts)} runs)"
        )
    if len(times) == 2:
        (a, ta), (b, tb) = times.items()
        print(f"{name}: {b} / {a} = {statistics.median(tb) / statistics.median(ta):.2f}")
    print(f"   ({_load()})", flush=True)
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--catalog", help="catalogue folder (default: $ROCKETGRAM_CATALOG)")
    parser.add_argument("--manufacturer", default="AeroTech", help="default: AeroTech")
    parser.add_argument("--results", help="an existing results file to render (else computed)")
    parser.add_argument("--runs", type=int, help="runs per variant (default 5, quick 1)")
    parser.add_argument(
        "--jobs",
        type=int,
        default=os.cpu_count() or 1,
        help="--jobs of the render (default: every core)",
    )
    parser.add_argument(
        "--end-to-end",
        action="store_true",
        help="also time `python -m rocketgram nomograms ... -o x.pdf`",
    )
    parser.add_argument("--no-render", action="store_true", help="skip the render timing")
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"only {', '.join(QUICK_MOTORS)}, one run, both timings",
    )
    parser.add_argument(
        "--baseline",
        type=Path,
        metavar="DIR",
        help="a folder holding another `rocketgram` package: alternate runs",
    )
    args = parser.parse_args(argv)
    runs = args.runs or (1 if args.quick else 5)
    if runs < 1:
        parser.error("--runs must be at least 1")
    if args.baseline is not None and not (args.baseline / "rocketgram").is_dir():
        parser.error(f"--baseline {args.baseline}: no rocketgram package in it")
    catalog = _catalog(args.catalog)

    import rocketgram

    envs = {"this": _env(None)}
    if args.baseline is not None:
        envs = {"baseline": _env(args.baseline.resolve()), "this": _env(None)}
    motor_args = [a for m in QUICK_MOTORS for a in ("--motor", m)] if args.quick else []

    with tempfile.TemporaryDirectory(prefix="rocketgram-bench-render.") as tmp:
        work = Path(tmp)
        if not args.no_render:
            results = Path(args.results) if args.results else work / "results.mcap"
            if args.results is None:
                cat = rocketgram.Catalog.open(str(catalog))
                start = time.perf_counter()
                which = (
                    {"motors": list(QUICK_MOTORS)}
                    if args.quick
                    else {"manufacturer": args.manufacturer}
                )
                report = rocketgram.write_nomograms(cat, str(results), **which)
                print(
                    f"computed {report.done} nomograms in {time.perf_counter() - start:.1f} s "
                    f"into a temporary results file"
                )
            pages = len(rocketgram.open_results(str(results)))
            cmd = [
                sys.executable,
                "-m",
                "rocketgram",
                "render",
                str(results),
                "-o",
                str(work / "render.pdf"),
                "--jobs",
                str(args.jobs),
                "--no-progress",
            ]
            _series("render", {v: cmd for v in envs}, envs, runs, work, pages)
        if args.end_to_end or args.quick:
            cmd = [
                sys.executable,
                "-m",
                "rocketgram",
                "nomograms",
                "--catalog",
                str(catalog),
                *(motor_args or ["--manufacturer", args.manufacturer]),
                "-o",
                str(work / "main-job.pdf"),
                "--no-progress",
            ]
            _series("end to end", {v: cmd for v in envs}, envs, runs, work, None)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
