"""ur5.sweep on an executor: its pairs shared out in chunks to a thread pool, a process pool
and a real dask.distributed LocalCluster of worker processes give the local sweep's result,
pair for pair and summary for summary (but the wall-clock compute_time)."""

import concurrent.futures
import multiprocessing

import pytest

import ur5

OPTIONS = dict(n=24, seed=5, methods=["ik", "rr", "dls"])


def without_times(result):
    tasks = [{k: v for k, v in t.items() if k != "compute_time"} for t in result.tasks]
    summary = result.summary
    for figures in summary["methods"].values():
        figures.pop("compute_time")
    return tasks, summary, result.infeasible


@pytest.fixture(scope="module")
def local():
    return without_times(ur5.sweep(**OPTIONS))


@pytest.mark.parametrize("chunk_size", [1, 5, 24, 1000])
def test_a_thread_pool_gives_the_local_result(local, chunk_size):
    with concurrent.futures.ThreadPoolExecutor(3) as pool:
        result = ur5.sweep(**OPTIONS, executor=pool, chunk_size=chunk_size)
    assert without_times(result) == local


def test_a_process_pool_gives_the_local_result(local):
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=context) as pool:
        result = ur5.sweep(**OPTIONS, executor=pool, chunk_size=7, threads=1)
    assert without_times(result) == local


def test_a_dask_cluster_gives_the_local_result(local):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        result = ur5.sweep(**OPTIONS, executor=client.get_executor(), chunk_size=4)
    assert without_times(result) == local


class Refusing(concurrent.futures.Executor):
    """An executor whose every chunk fails."""

    def submit(self, fn, /, *args, **kwargs):
        future = concurrent.futures.Future()
        future.set_exception(RuntimeError("worker lost"))
        return future


def test_a_failed_chunk_raises_its_error():
    with pytest.raises(RuntimeError, match="worker lost"):
        ur5.sweep(**OPTIONS, executor=Refusing())


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(executor=object()), "^executor: expected a concurrent.futures.Executor"),
        (dict(executor=Refusing(), chunk_size=0), "^chunk_size: expected a whole number"),
        (dict(executor=Refusing(), chunk_size=2.5), "^chunk_size: expected a whole number"),
        (dict(executor=Refusing(), n=0), "^n: expected a whole number"),
    ],
)
def test_bad_executor_arguments_raise(kwargs, message):
    options = {**OPTIONS, **kwargs}
    with pytest.raises(ur5.Ur5Error, match=message):
        ur5.sweep(**options)


def test_chunks_that_do_not_cover_the_sweep_are_refused():
    n, job = ur5._ur5._sweep_job(n=6, methods=["ik"])
    first = ur5._ur5._sweep_chunk(job, 0, 3)
    last = ur5._ur5._sweep_chunk(job, 3, 6)
    assert ur5._ur5._sweep_merge(job, [last, first]).n == 6
    for chunks in ([first], [first, first, last], [first, last, last]):
        with pytest.raises(ur5.Ur5Error, match="^chunks: "):
            ur5._ur5._sweep_merge(job, chunks)
    with pytest.raises(ur5.Ur5Error, match="^start, stop: 4..7"):
        ur5._ur5._sweep_chunk(job, 4, 7)
    # Chunks of another job of as many pairs, or that overlap, are refused.
    _, other = ur5._ur5._sweep_job(n=6, seed=2, methods=["ik"])
    with pytest.raises(ur5.Ur5Error, match="^chunks: the chunk of pairs 0..3"):
        ur5._ur5._sweep_merge(job, [ur5._ur5._sweep_chunk(other, 0, 3), last])
    middle = ur5._ur5._sweep_chunk(job, 2, 6)
    with pytest.raises(ur5.Ur5Error, match="^chunks: the chunk of pairs 2..6"):
        ur5._ur5._sweep_merge(job, [first, middle])


def test_bad_threads_are_refused_before_anything_is_submitted():
    with pytest.raises(ur5.Ur5Error, match="^threads: "):
        ur5.sweep(**OPTIONS, executor=Refusing(), threads=0)
