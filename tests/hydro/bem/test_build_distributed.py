"""`auh hydro build --backend ray`: the local build's database; lost workers retried; stopped builds resumed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import xarray as xr

from auh_runner.distributed import TaskFailedError
from hydro.bem.config import FarGridConfig, FrequencyConfig, HydroConfig, NearGridConfig
from tests.conftest import tiny_config
from tests.faults import FailOnce

PROVENANCE = ("created_utc", "build_seconds_this_run", "bem_task_seconds_total")
"""Attributes that record when and how fast a build ran (the only ones allowed to differ)."""


def micro_config() -> HydroConfig:
    """Two near positions, two frequencies, two current speeds: every kind of piece, 28 in all, in seconds.

    The AUH alone at each of its two depths: the two frequencies, the three of its high band and A∞.
    """
    two = FrequencyConfig(min_rad_s=0.8, max_rad_s=1.6, count=2)
    return dataclasses.replace(
        tiny_config(), name="micro", frequencies=two,
        near_grid=NearGridConfig(x_m=(-1.5, 3.5), y_m=(-2.0,), z_m=(-1.5,)), alone_z_m=(-2.5, -1.5),
        far_grid=FarGridConfig(half_width_m=6.0, spacing_m=2.0, z_m=-1.5),
        inflow_speeds_kn=(0.0, 1.0), inflow_positions_m=((3.0, -2.0, -1.5),), inflow_frequencies=two)


def assert_same_database(a_path, b_path) -> None:  # type: ignore[no-untyped-def]
    a, b = xr.open_dataset(a_path), xr.open_dataset(b_path)
    assert set(a.data_vars) == set(b.data_vars) and set(a.coords) == set(b.coords)
    for name in list(a.data_vars) + list(a.coords):
        x, y = a[name].values, b[name].values
        if x.dtype.kind in "fc":
            scale = float(np.nanmax(np.abs(x))) if x.size else 0.0
            np.testing.assert_allclose(y, x, rtol=1e-9, atol=1e-12 * scale, err_msg=name)
        else:
            assert np.array_equal(x, y), name
    assert {k: v for k, v in a.attrs.items() if k not in PROVENANCE} == \
        {k: v for k, v in b.attrs.items() if k not in PROVENANCE}


@pytest.fixture(scope="module")
def local_build(tmp_path_factory):  # type: ignore[no-untyped-def]
    from hydro.bem.build import build_database

    d = tmp_path_factory.mktemp("local")
    return build_database(micro_config(), d / "local.nc", d / "cache", n_jobs=2, progress=False)[0]


def test_ray_build_equals_local_build_with_a_lost_worker(tmp_path, local_build, ray_local):
    from hydro.bem import solve as bem
    from hydro.bem.build import build_database

    cfg = micro_config()
    pieces = bem.plan_pieces(cfg)
    assert len(pieces) == 28 and len({p.key(cfg) for p in pieces}) == 28
    # the worker solving this piece dies on its first attempt; Ray runs the piece again elsewhere
    fault = FailOnce(str(tmp_path / "crash"), bem.solve_item, crash=True, target="near_1_0_0@w1")
    cache, timings = bem.run_tasks(cfg, tmp_path / "cache", backend="ray", progress=False, solve=fault)
    assert fault.attempts() == 2 and sorted(timings) == sorted(p.name for p in pieces)
    path, _ = build_database(cfg, tmp_path / "ray.nc", cache, backend="ray", progress=False)  # all cached now
    assert_same_database(local_build, path)


def test_a_stopped_ray_build_resumes_where_it_stopped(tmp_path, local_build, ray_local):
    from hydro.bem import solve as bem
    from hydro.bem.build import build_database

    cfg = micro_config()
    cache = tmp_path / "cache"
    never = FailOnce(str(tmp_path / "never"), bem.solve_item, always=True, target="ship_1")
    with pytest.raises(TaskFailedError, match=r"task ship_1 failed 2 time\(s\)"):
        bem.run_tasks(cfg, cache, backend="ray", progress=False, max_retries=1, solve=never)
    # the build stopped on its failing piece; what finished before (or alongside) is in the cache
    assert never.attempts() == 2
    done = {p.stem for p in cache.glob("*.npz")}
    names = {p.key(cfg): p.name for p in bem.plan_pieces(cfg)}
    assert done and set(done) <= set(names) and "ship_1" not in {names[k] for k in done}
    _, timings = bem.run_tasks(cfg, cache, backend="ray", progress=False)
    assert sorted(timings) == sorted(n for k, n in names.items() if k not in done)  # only what was missing
    path, _ = build_database(cfg, tmp_path / "resumed.nc", cache, progress=False)
    assert_same_database(local_build, path)


def test_build_command_takes_the_ray_backend(tmp_path, local_build, ray_local):
    import yaml

    from agents.cli import main

    cfg_path = tmp_path / "micro.yaml"
    cfg_path.write_text(yaml.safe_dump(micro_config().to_dict()))
    out = tmp_path / "cli.nc"
    assert main(["hydro", "build", "--config", str(cfg_path), "--out", str(out), "--cache", str(tmp_path / "c"),
                 "--backend", "ray", "--no-progress"]) == 0
    assert_same_database(local_build, out)
