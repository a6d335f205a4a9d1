"""Ctrl-C and SIGTERM with real signals sent to a subprocess: long Python calls raise
KeyboardInterrupt promptly; ``python -m rocketgram nomograms`` exits with 130 on SIGINT and 143
on SIGTERM and leaves no ``.part`` temporary file and no results file (issue 14, items 4-5)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import catalog_dir

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")

#: How long a stopped computation may take to wind down.
STOP_WITHIN_S = 10.0


def _python(code: str, cwd: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "ROCKETGRAM_CATALOG": str(catalog_dir())}
    return subprocess.Popen(
        [sys.executable, "-c", code],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _stop(proc: subprocess.Popen[str], signum: int) -> tuple[int, str, float]:
    """Sends ``signum`` once the child printed ``started``; its status, stderr and the time
    it took to end after the signal."""
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "started"
    time.sleep(1.0)
    assert proc.poll() is None, "finished before the signal: make the work longer"
    sent = time.monotonic()
    proc.send_signal(signum)
    try:
        _, err = proc.communicate(timeout=STOP_WITHIN_S + 20)
    finally:
        proc.kill()
    return proc.returncode, err, time.monotonic() - sent


SETUP = """
import rocketgram, sys
cat = rocketgram.Catalog.open()
m = cat.find("J350W", manufacturer="AeroTech")
print("started", flush=True)
"""


@pytest.mark.parametrize(
    "call",
    [
        "rocketgram.nomogram(m, grid=1024)",
        "rocketgram.surface(m, grid=1024)",
        (
            "rocketgram.guide(cat, rocketgram.Rocket(dry_mass=1.0, diameter='54mm', "
            "mount_diameter='38mm', cd=0.5), monte_carlo=100000)"
        ),
    ],
)
def test_long_calls_raise_keyboard_interrupt(tmp_path: Path, call: str) -> None:
    proc = _python(SETUP + call + "\nprint('finished')", tmp_path)
    status, err, took = _stop(proc, signal.SIGINT)
    assert "KeyboardInterrupt" in err, err
    assert status != 0
    assert took < STOP_WITHIN_S, took


def test_write_nomograms_interrupted_leaves_nothing(tmp_path: Path) -> None:
    code = SETUP + (
        "rocketgram.write_nomograms(cat, 'all.mcap', manufacturer='AeroTech', threads=1, grid=96)\n"
    )
    proc = _python(code, tmp_path)
    _, err, took = _stop(proc, signal.SIGINT)
    assert "KeyboardInterrupt" in err, err
    assert took < STOP_WITHIN_S, took
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_cli_nomograms_stops_cleanly(tmp_path: Path, signum: int, status: int) -> None:
    env = {**os.environ, "ROCKETGRAM_CATALOG": str(catalog_dir())}
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "rocketgram",
            "nomograms",
            "--manufacturer",
            "AeroTech",
            "--threads",
            "1",
            "--no-progress",
            "-o",
            "all.mcap",
        ],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not any(p.name.endswith(".part") for p in tmp_path.iterdir()):
        assert time.monotonic() < deadline, "the run did not start"
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    time.sleep(0.5)
    sent = time.monotonic()
    proc.send_signal(signum)
    try:
        _, err = proc.communicate(timeout=STOP_WITHIN_S + 20)
    finally:
        proc.kill()
    assert proc.returncode == status, err
    assert "interrupted" in err, err
    assert time.monotonic() - sent < STOP_WITHIN_S
    assert list(tmp_path.iterdir()) == []
