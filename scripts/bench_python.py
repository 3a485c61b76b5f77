"""Per-call times of the Python binding's kinematics, measured from Python with timeit.

Run with the virtual environment's Python after installing the package (a release build):

    CARGO_TARGET_DIR=target .venv/bin/pip install --force-reinstall --no-deps \
        --no-build-isolation ./crates/ur5-py
    .venv/bin/python scripts/bench_python.py [--repeat R] [--batch N]

Each figure is the best of R repeats of a timeit loop sized to about 0.2 s, divided by the
calls in the loop (and, for the batched rows, by the N configurations of a call): the time of a
call with the least interference from the rest of the machine. The inputs are those of the
Rust benches (benches/kinematics.rs): q = (0.1, -1.2, 1.4, -1.8, -1.4, 0.3) rad, a generic pose
with 8 IK solutions; the batch is N random configurations (uniform in [-pi, pi]) in a
C-contiguous float64 (N, 6) array, and for comparison with the Rust bench the same q repeated. Goals: fk <= 300 ns a call, ik <= 1.5 us a call, batched fk <= 60 ns a configuration.
"""

import argparse
import os
import platform
import sys
import timeit

# NumPy's OpenBLAS threads spin after a call and take a core from the calls timed here.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import ur5  # noqa: E402

GOALS_NS = {"fk(q)": 300.0, "ik(pose)": 1500.0, "fk(Q) per configuration": 60.0}


def best_ns(stmt, per_call=1, repeat=7, target_s=0.2):
    """The best of `repeat` timings of `stmt` in ns, per call and per `per_call` items."""
    timer = timeit.Timer(stmt)
    number, elapsed = timer.autorange()
    number = max(1, int(number * target_s / max(elapsed, 1e-9)))
    times = timer.repeat(repeat=repeat, number=number)
    return min(times) / number / per_call * 1e9


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="repeats, best taken (7)")
    parser.add_argument("--batch", type=int, default=100_000, help="batch size N (100000)")
    args = parser.parse_args()

    robot = ur5.Robot.ur5()
    q = np.array([0.1, -1.2, 1.4, -1.8, -1.4, 0.3])
    pose = robot.fk(q)
    assert len(robot.ik(pose)) == 8
    rng = np.random.default_rng(0)
    batch = rng.uniform(-np.pi, np.pi, size=(args.batch, 6))
    repeated = np.tile(q, (args.batch, 1))
    q_list = q.tolist()
    q32 = q.astype(np.float32)
    q_strided = np.repeat(q, 2)[::2]
    batch_strided = np.repeat(batch, 2, axis=1)[:, ::2]
    assert not q_strided.flags.c_contiguous and not batch_strided.flags.c_contiguous

    n = args.batch
    rows = [
        ("fk(q)", lambda: robot.fk(q), 1),
        ("ik(pose)", lambda: robot.ik(pose), 1),
        ("fk(Q) per configuration", lambda: robot.fk(batch), n),
        ("fk(Q of q repeated) per configuration", lambda: robot.fk(repeated), n),
        ("body_jacobian(q)", lambda: robot.body_jacobian(q), 1),
        ("body_jacobian(Q) per configuration", lambda: robot.body_jacobian(batch), n),
        ("fk(list)", lambda: robot.fk(q_list), 1),
        ("fk(float32)", lambda: robot.fk(q32), 1),
        ("fk(strided)", lambda: robot.fk(q_strided), 1),
        ("fk(Q strided) per configuration", lambda: robot.fk(batch_strided), n),
    ]

    print(
        f"ur5 {ur5.__version__}, Python {platform.python_version()}, NumPy {np.__version__}, "
        f"{platform.machine()}, best of {args.repeat} repeats, N = {n:,}"
    )
    print(f"{'call':<40}{'time':>12}  goal")
    missed = []
    for name, stmt, per_call in rows:
        ns = best_ns(stmt, per_call=per_call, repeat=args.repeat)
        goal = GOALS_NS.get(name)
        if goal is None:
            verdict = ""
        elif ns <= goal:
            verdict = f"<= {goal:g} ns, met"
        else:
            verdict = f"<= {goal:g} ns, NOT met"
            missed.append(name)
        print(f"{name:<40}{ns:>9.1f} ns  {verdict}")
    if missed:
        print("goals missed: " + ", ".join(missed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
