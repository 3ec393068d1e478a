"""The backend layer: the same results locally and on Ray, retries of failed and lost tasks, clear errors."""

from __future__ import annotations

import functools
import sys

import pytest

from auh_runner.distributed import (
    INSTALL_HINT,
    BackendUnavailableError,
    TaskFailedError,
    check_backend,
    map_unordered,
)
from tests.faults import CountedPickles, FailOnce, counted_value, square


def _collect(it):  # type: ignore[no-untyped-def]
    out = dict(it)
    return [out[i] for i in range(len(out))]


def test_local_and_ray_give_the_same_results(ray_local):
    items = list(range(12))
    expected = [x * x for x in items]
    assert _collect(map_unordered(square, items)) == expected
    assert _collect(map_unordered(square, items, jobs=2)) == expected
    assert _collect(map_unordered(square, items, backend="ray")) == expected
    assert list(map_unordered(square, [], backend="ray")) == []


@pytest.mark.parametrize("backend", ["local", "ray"])
def test_a_task_that_fails_once_is_retried(backend, tmp_path, ray_local):
    fault = FailOnce(str(tmp_path / "fail"), square)
    assert _collect(map_unordered(fault, list(range(5)), backend=backend, max_retries=1)) == [0, 1, 4, 9, 16]
    assert fault.attempts() == 6  # five tasks, one of them twice


def test_a_task_whose_worker_dies_is_run_again(tmp_path, ray_local):
    fault = FailOnce(str(tmp_path / "crash"), square, crash=True)
    assert _collect(map_unordered(fault, list(range(4)), backend="ray", max_retries=1)) == [0, 1, 4, 9]
    assert fault.attempts() == 5


@pytest.mark.parametrize("backend", ["local", "ray"])
def test_a_task_that_keeps_failing_stops_the_run_naming_it(backend, tmp_path, ray_local):
    fault = FailOnce(str(tmp_path / "always"), square, always=True)
    with pytest.raises(TaskFailedError, match=r"task piece-0 failed 3 time\(s\); last error: RuntimeError: injected"):
        list(map_unordered(fault, [0], backend=backend, max_retries=2, labels=["piece-0"]))
    assert fault.attempts() == 3


def _bad_input(log: str, x: int) -> int:
    with open(log, "a") as fh:
        fh.write("attempt\n")
    raise ValueError(f"x = {x}; allowed: none")


@pytest.mark.parametrize("backend", ["local", "ray"])
def test_bad_input_is_raised_as_it_is_and_not_retried(backend, tmp_path, ray_local):
    log = tmp_path / "attempts"
    with pytest.raises(ValueError, match=r"^x = 3; allowed: none$"):
        list(map_unordered(functools.partial(_bad_input, str(log)), [3], backend=backend, max_retries=2))
    assert log.read_text().count("attempt") == 1


def test_local_tasks_carry_only_their_own_item():
    """Each local task pickles its own item once, not the whole list (a closure over it cost ~15 % of a build)."""
    CountedPickles.pickled.clear()
    items = [CountedPickles(i) for i in range(40)]
    assert _collect(map_unordered(counted_value, items, jobs=2)) == list(range(40))
    assert sorted(CountedPickles.pickled) == list(range(40))
    assert max(CountedPickles.pickled.values()) == 1, CountedPickles.pickled


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match=r"backend = 'dask'; allowed: \['local', 'ray'\]"):
        check_backend("dask")
    with pytest.raises(ValueError, match="max_retries = -1; allowed: ≥ 0"):
        list(map_unordered(square, [1], max_retries=-1))
    with pytest.raises(ValueError, match="jobs = 0; allowed: ≥ 1"):
        list(map_unordered(square, [1], jobs=0))


def test_without_ray_the_commands_say_how_to_install_it(monkeypatch, tmp_path, capsys):
    from agents.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as if it were not installed
    with pytest.raises(BackendUnavailableError, match=r"pip install 'auh-recovery\[distributed\]'"):
        check_backend("ray")
    assert _collect(map_unordered(functools.partial(pow, 2), [3])) == [8]  # the local backend needs no Ray
    cmds = [["hydro", "build", "--config", "configs/hydro/default.yaml", "--out", str(tmp_path / "db.nc"),
             "--backend", "ray"],
            ["evaluate", "--policy", "pid", "--out", str(tmp_path / "e.json"), "--backend", "ray"],
            ["sweep", "--algo", "ppo", "--seeds", "0", "--out", str(tmp_path / "sw"), "--backend", "ray"]]
    for cmd in cmds:
        assert main(cmd) == 2, cmd
        assert INSTALL_HINT in capsys.readouterr().err
    assert not (tmp_path / "db.nc").exists() and not (tmp_path / "sw").exists()
