"""The robustness sweep on a Dask cluster: the pairs go out in chunks to the workers and come
back merged, the same result as a sweep on one machine. Without --scheduler it starts a local
cluster of worker processes; with one (tcp://host:8786) it uses that cluster, whose workers
need ur5 installed.

    python examples/sweep_on_dask.py --pairs 200 --workers 2
    python examples/sweep_on_dask.py --pairs 1000000 --scheduler tcp://scheduler:8786 --chunk 500
"""

import argparse
import time

# dask.distributed has no type annotations: its calls are marked below for mypy --strict.
from dask.distributed import Client, LocalCluster

import ur5


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=200, help="start/target pairs (200)")
    parser.add_argument("--workers", type=int, default=2, help="local worker processes (2)")
    parser.add_argument("--scheduler", help="the address of a running Dask scheduler")
    parser.add_argument("--chunk", type=int, default=25, help="pairs per task (25)")
    parser.add_argument("--methods", default="ik,rr,tj,dls", help="comma-separated (all four)")
    args = parser.parse_args()
    methods = args.methods.split(",")
    if args.scheduler:
        client = Client(args.scheduler)  # type: ignore[no-untyped-call]
    else:
        cluster = LocalCluster(  # type: ignore[no-untyped-call]
            n_workers=args.workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        )
        client = Client(cluster)  # type: ignore[no-untyped-call]
    with client:
        workers = len(client.scheduler_info()["workers"])
        began = time.perf_counter()
        result = ur5.sweep(
            n=args.pairs,
            methods=methods,
            executor=client.get_executor(),  # type: ignore[no-untyped-call]
            chunk_size=args.chunk,
        )
        elapsed = time.perf_counter() - began
    tasks = len(result.tasks)
    print(result)
    print(f"{tasks} tasks on {workers} workers in {elapsed:.2f} s: {tasks / elapsed:.0f} tasks/s")


if __name__ == "__main__":
    main()
