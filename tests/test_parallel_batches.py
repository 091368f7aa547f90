"""Batches and warm pools: the same results as one job per task, and caches that hit."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from bimanual.experiments.parallel import (
    InProcess,
    Job,
    JobError,
    ProcessPool,
    batch_sizes,
    batched,
    jobs_in,
    local_executor,
    run_jobs,
    unbatched,
)
from bimanual.experiments.study import load_study, warm_worker
from bimanual.experiments.sweep import run_study
from spatial_graph.errors import ConfigurationError


def _fail_on(x: int, bad: int) -> int:
    if x == bad:
        raise ValueError(f"job {x} is bad")
    return x * x


def _pid_and_cache(_x: int) -> tuple[int, int, int]:
    """This worker's process id and its robot cache's hits and misses after loading talos."""
    from sim.robot import _load_robot_cached, load_robot

    load_robot("talos")
    info = _load_robot_cached.cache_info()
    return os.getpid(), info.hits, info.misses


def _warm_talos() -> None:
    from sim.robot import load_robot

    load_robot("talos")


@pytest.mark.parametrize("n,workers,cap", [(0, 2, 8), (1, 2, 8), (20, 2, 4), (64, 2, 5), (7, 3, 1)])
def test_batch_sizes_cover_every_job_large_first_single_last(
    n: int, workers: int, cap: int
) -> None:
    sizes = batch_sizes(n, workers, cap)
    assert sum(sizes) == n
    assert all(1 <= s <= cap for s in sizes)
    assert sizes == sorted(sizes, reverse=True)
    if n >= 4 * workers:
        assert sizes[-1] == 1 and sizes.count(1) >= workers  # no large batch at the end


def test_batch_sizes_refuse_nonsense() -> None:
    with pytest.raises(ConfigurationError):
        batch_sizes(3, 0, 2)
    with pytest.raises(ConfigurationError):
        batch_sizes(3, 1, 0)
    with pytest.raises(ConfigurationError):
        ProcessPool(2, batch=0)


def test_batched_jobs_give_each_job_its_result_in_process() -> None:
    jobs = [Job(i, pow, (i, 2)) for i in range(23)]
    tasks = batched(jobs, 2, 4)
    assert len(tasks) < len(jobs) and sum(jobs_in(t) for t in tasks) == len(jobs)
    assert batched(jobs, 2, 1) == jobs
    got = [(j.key, e, r) for j, e, r in unbatched(InProcess().run(tasks))]
    assert got == [(i, None, i * i) for i in range(23)]


def test_a_failing_job_in_a_batch_keeps_the_results_before_it() -> None:
    """One worker, a first batch of jobs 0-7 (:func:`batch_sizes`): 0-4 are recorded, the
    failure of 5 stops the study, 6 and 7 are not run."""
    jobs = [Job(i, _fail_on, (i, 5)) for i in range(48)]
    assert batch_sizes(48, 1, 8)[0] == 8
    seen: list[int] = []
    with pytest.raises(JobError) as info:
        run_jobs(
            jobs,
            executor=ProcessPool(1, batch=8),
            desc=None,
            on_result=lambda k, _: seen.append(k),
        )
    assert info.value.key == 5 and "job 5 is bad" in str(info.value)
    assert seen == [0, 1, 2, 3, 4]


def test_batches_in_a_pool_give_the_same_results_as_one_per_task() -> None:
    jobs = [Job(("k", i), pow, (3, i)) for i in range(30)]
    plain = run_jobs(jobs, executor=ProcessPool(2), desc=None)
    in_batches = run_jobs(jobs, executor=ProcessPool(2, batch=6), desc=None)
    assert in_batches == plain == run_jobs(jobs, workers=1, desc=None)


def test_an_open_pool_is_warm_and_its_robot_cache_hits() -> None:
    """Every worker compiles talos once, as it starts: each run after finds it cached."""
    with ProcessPool(2, warm=Job("warm", _warm_talos), batch=2).open() as pool:
        warmed = pool.wait_ready()
        assert len(warmed) == 2 and all(s >= 0 for s in warmed.values())
        first = run_jobs([Job(i, _pid_and_cache, (i,)) for i in range(8)], executor=pool, desc=None)
        again = run_jobs([Job(i, _pid_and_cache, (i,)) for i in range(8)], executor=pool, desc=None)
    pids = {pid for _, (pid, _, _) in first + again}
    assert pids <= set(warmed)  # the same workers served both calls
    assert all(misses == 1 and hits >= 1 for _, (_, hits, misses) in first + again)


def test_batches_on_a_dask_cluster_give_the_same_results() -> None:
    distributed = pytest.importorskip("distributed")
    from bimanual.experiments.cluster import ClusterExecutor

    jobs = [Job(i, pow, (2, i)) for i in range(30)]
    with distributed.LocalCluster(
        n_workers=2, processes=False, protocol="tcp://", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        on_dask = run_jobs(
            jobs, executor=ClusterExecutor(cluster.scheduler_address, batch=5), desc=None
        )
    assert on_dask == run_jobs(jobs, workers=1, desc=None)
    with pytest.raises(ConfigurationError, match="batch size"):
        ClusterExecutor("tcp://127.0.0.1:1", batch=0)


def test_local_executor_passes_warm_and_batch() -> None:
    warm = Job("warm", _warm_talos)
    pool = local_executor(2, 10, warm=warm, batch=3)
    assert pool == ProcessPool(2, warm=warm, batch=3)
    assert local_executor(1, 10, warm=warm, batch=3) == InProcess()


_STUDY = """\
study: batches
tasks: [uni-r, uni-l]
pushes: {hand: [right], force_N: [0, 60], window_s: [[0.1, 0.2]]}
seeds: 3
max_time_s: 0.25
"""


@pytest.mark.slow
def test_a_study_in_warm_batches_has_the_table_of_one_process(tmp_path: Path) -> None:
    path = tmp_path / "batches.yaml"
    path.write_text(_STUDY)
    study = load_study(path)
    assert study.batch_size() == 8 and len(study.warm_args()) == 2
    assert warm_worker(study.warm_args()) == 2
    one = run_study(study, tmp_path / "one", InProcess(), desc=None)
    warm = Job("warm", warm_worker, (study.warm_args(),))
    with ProcessPool(2, warm=warm, batch=study.batch_size()).open() as pool:
        pool.wait_ready()
        pooled = run_study(study, tmp_path / "pool", pool, desc=None)
    assert pooled.rows == one.rows
    for name in ("results.csv", "results.parquet"):
        assert (tmp_path / "pool" / name).read_bytes() == (tmp_path / "one" / name).read_bytes()
    journal = (tmp_path / "pool" / "runs.jsonl").read_text().splitlines()
    assert len(journal) == len(one.rows)  # one journal row per run, batches or not


def _scene_cache_after_run(_x: int) -> tuple[int, int, int]:
    """This worker's process id and its scene cache's hits and misses after a short run
    of the bundled jar-lid task (a task with objects: it runs on a compiled scene)."""
    from bimanual.experiments.study import _validated
    from sim.runner import SimConfig, simulate
    from sim.scene import _load_scene_cached
    from spatial_graph.bundled import bundled_task_path

    validated = _validated(str(bundled_task_path("jar-lid")))
    simulate(validated, (), seed=0, config=SimConfig(max_time_s=0.002))
    info = _load_scene_cached.cache_info()
    return os.getpid(), info.hits, info.misses


@pytest.mark.slow
def test_a_warm_worker_compiles_a_task_scene_once() -> None:
    """The scene of a task with objects is compiled by the warm-up, and found by every run."""
    from spatial_graph.bundled import bundled_task_path

    pairs = ((str(bundled_task_path("jar-lid")), "talos"),)
    warm = Job("warm", warm_worker, (pairs,))
    with ProcessPool(1, warm=warm).open() as pool:
        pool.wait_ready()
        got = run_jobs([Job(i, _scene_cache_after_run, (i,)) for i in range(3)], executor=pool)
    assert [(hits, misses) for _, (_, hits, misses) in got] == [(1, 1), (2, 1), (3, 1)]
