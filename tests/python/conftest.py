"""Fixtures: the real ThrustCurve.org catalogue and matplotlib's Agg backend."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

import rocketgram

REPO = Path(__file__).resolve().parents[2]


def catalog_dir() -> Path:
    """``$ROCKETGRAM_CATALOG``, else ``../shared/catalog/thrustcurve.org`` beside the repo."""
    env = os.environ.get("ROCKETGRAM_CATALOG")
    path = Path(env) if env else REPO.parent / "shared" / "catalog" / "thrustcurve.org"
    if not path.is_dir():
        pytest.fail(f"no catalogue at {path}; set ROCKETGRAM_CATALOG")
    return path


def cli_binary() -> Path | None:
    """The ``rocketgram`` CLI: ``$ROCKETGRAM_CLI``, else a cargo build, else on ``PATH``."""
    candidates = [os.environ.get("ROCKETGRAM_CLI")]
    target = os.environ.get("CARGO_TARGET_DIR", str(REPO / "target"))
    candidates += [str(Path(target) / p / "rocketgram") for p in ("debug", "release")]
    candidates.append(shutil.which("rocketgram"))
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    return None


@pytest.fixture(scope="session")
def catalog() -> rocketgram.Catalog:
    return rocketgram.Catalog.open(catalog_dir())


@pytest.fixture(scope="session")
def j350w(catalog: rocketgram.Catalog) -> rocketgram.Motor:
    return catalog.find("J350W", manufacturer="AeroTech")


@pytest.fixture(autouse=True, scope="session")
def agg_backend() -> None:
    import matplotlib

    matplotlib.use("Agg")
