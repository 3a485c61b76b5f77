"""A reference of one's own: the tool draws a horizontal circle (radius 5 cm, 10 s, from rest to
rest) by resolved-rate control, the pose a Python function of time; the run reports how far the
tool strayed from the circle and writes its log and figure.

    python examples/circle.py [--out circle.mcap] [--plot circle.png]
"""

import argparse
import sys

import numpy as np
from numpy.typing import NDArray

import ur5

ROBOT = ur5.Robot.ur5()
Q0 = np.array([0.3, -1.2, 1.2, -1.6, -1.5, 0.2])
START = ROBOT.fk(Q0)
RADIUS, PERIOD = 0.05, 10.0


def point(t: float) -> NDArray[np.float64]:
    """The circle's point at time t (s), starting at the tool's position."""
    u = min(max(t, 0.0), PERIOD) / PERIOD
    angle = 2 * np.pi * u * u * (3.0 - 2.0 * u)  # from rest to rest, as the joint limits need
    offset = np.array([np.cos(angle) - 1.0, np.sin(angle), 0.0])
    p: NDArray[np.float64] = START[:3, 3] + RADIUS * offset
    return p


def pose(t: float) -> NDArray[np.float64]:
    """tool0 on the circle at time t, its orientation kept."""
    g = START.copy()
    g[:3, 3] = point(t)
    return g


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the MCAP log here")
    parser.add_argument("--plot", help="write the figure (PNG) here")
    args = parser.parse_args()
    controller = ur5.ResolvedRate(ROBOT, Q0, ur5.PoseFunction(pose, PERIOD))
    steps = list(controller)
    worst = max(np.linalg.norm(s.pose[:3, 3] - point(s.t)) for s in steps)
    outcome = controller.outcome
    assert outcome is not None
    print(f"{len(steps)} ticks, {outcome.message}; largest distance from the circle {worst:.2e} m")
    t = np.array([0.0] + [s.t for s in steps])
    q = np.array([Q0] + [s.q for s in steps])
    desired = np.array([point(x) for x in np.linspace(0, PERIOD, 200)])
    if args.out:
        ur5.write_mcap(args.out, t, q, goal=START, desired=desired)
    if args.plot:
        ur5.plot(args.plot, t, q, goal=START, desired=desired)
    return 0 if outcome.converged and worst < 1e-4 else 1


if __name__ == "__main__":
    sys.exit(main())
