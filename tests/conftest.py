"""Shared fixtures: a small synthetic hydrodynamic database built by the project's own pipeline."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("CAPYTAINE_CACHE_DIR", str(ROOT / ".cache" / "capytaine"))

from hydro.bem.config import (  # noqa: E402
    AUHConfig,
    BlendConfig,
    FarGridConfig,
    FrequencyConfig,
    HydroConfig,
    NearGridConfig,
    ShipConfig,
)


def tiny_config() -> HydroConfig:
    """A 4 m ship, a coarse AUH, 4 frequencies: a full database in well under a minute."""
    return HydroConfig(
        name="tiny",
        auh=AUHConfig(n_profile=6, n_theta=12),
        ship=ShipConfig(length_m=4.0, beam_m=1.0, draft_m=0.3, panel_size_m=0.5, lid_panel_size_m=0.5),
        frequencies=FrequencyConfig(min_rad_s=0.5, max_rad_s=2.0, count=4),
        headings_deg=(0.0, 45.0, 90.0, 135.0, 180.0),
        near_grid=NearGridConfig(x_m=(-3.5, -1.5, 0.0, 1.5, 3.5), y_m=(-2.0, -1.0, 0.0), z_m=(-1.5,),
                                 low_stride=0),  # every 2nd frequency and the last throughout: [0, 2, 3]
        far_grid=FarGridConfig(half_width_m=12.0, spacing_m=1.0, z_m=-1.5),
        blend=BlendConfig(inner_m=0.5, outer_m=1.5),
        alone_z_m=(-4.0, -2.5, -1.5, -1.0),
        alone_high_frequencies=FrequencyConfig(min_rad_s=3.0, max_rad_s=6.0, count=3),
    )


@pytest.fixture(scope="session")
def tiny_cfg() -> HydroConfig:
    return tiny_config()


@pytest.fixture(scope="session")
def tiny_db_path(tmp_path_factory: pytest.TempPathFactory, tiny_cfg: HydroConfig) -> Path:
    from hydro.bem.build import build_database

    out = tmp_path_factory.mktemp("db") / "tiny.nc"
    cache = ROOT / ".cache" / "hydro-tests"
    path, _ = build_database(tiny_cfg, out, cache, n_jobs=2, progress=False)
    return path


@pytest.fixture(scope="session")
def tiny_db(tiny_db_path: Path):  # type: ignore[no-untyped-def]
    from hydro.bem.database import HydroDatabase

    return HydroDatabase(tiny_db_path)


@pytest.fixture(scope="session")
def default_db():  # type: ignore[no-untyped-def]
    from hydro.bem.database import HydroDatabase

    path = ROOT / "data" / "hydro" / "default.nc"
    if not path.exists():
        pytest.fail(f"the shipped database {path} is missing; build it with `make database`")
    return HydroDatabase(path)


@pytest.fixture(scope="session")
def ray_local():  # type: ignore[no-untyped-def]
    """A local Ray instance with 2 CPUs for the whole session (the code under test reuses a connected session).

    Ray is part of the test install (``make setup`` installs the ``distributed`` extra): without it these
    tests fail rather than skip.
    """
    import ray

    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=256 * 2**20, log_to_driver=False)
    yield ray
    ray.shutdown()
