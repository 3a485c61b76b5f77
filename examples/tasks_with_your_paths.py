"""The tasks with paths of one's own: move-and-place carrying the object over an arc (a Python
function of time) instead of the planner's free motion, and the trace task drawing a figure
eight with the pen tilting as it goes (sampled poses), each checked before any motion and
reported against the path it was given.

    python examples/tasks_with_your_paths.py [--method rr] [--plot eight.png]
"""

import argparse
import math
import sys

import numpy as np
from numpy.typing import NDArray

import ur5

ROBOT = ur5.Robot.ur5()
ARC_SECONDS, EIGHT_SECONDS = 12.0, 16.0


def smoothstep(t: float, duration: float) -> float:
    """Progress from rest to rest: 3u^2 - 2u^3 of u = t / duration, held at 0 and 1."""
    u = min(max(t / duration, 0.0), 1.0)
    return u * u * (3.0 - 2.0 * u)


def gripper(x: float, y: float, z: float, yaw: float = 0.0, tilt: float = 0.0) -> NDArray[np.float64]:
    """The gripper at (x, y, z) pointing down, turned by yaw about its pen, tilted about its x."""
    cy, sy, ct, st = math.cos(-yaw), math.sin(-yaw), math.cos(tilt), math.sin(tilt)
    turn = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    lean = np.array([[1.0, 0.0, 0.0], [0.0, ct, -st], [0.0, st, ct]])
    g = np.eye(4)
    g[:3, :3] = np.diag([1.0, -1.0, -1.0]) @ turn @ lean
    g[:3, 3] = [x, y, z]
    return g


def arc(t: float) -> NDArray[np.float64]:
    """From above the default start (0.3, -0.45, 0.15) to above the default target, 10 cm higher
    in the middle."""
    half_turn = math.pi * smoothstep(t, ARC_SECONDS)
    return gripper(0.3 * math.cos(half_turn), -0.45, 0.15 + 0.1 * math.sin(half_turn))


def eight(t: float) -> NDArray[np.float64]:
    """A figure eight 8 cm wide at z = 0.25 m, the pen leaning up to 0.15 rad."""
    angle = 2 * math.pi * smoothstep(t, EIGHT_SECONDS)
    x, y = 0.3 + 0.04 * math.sin(angle), -0.45 + 0.02 * math.sin(2 * angle)
    return gripper(x, y, 0.25, tilt=0.15 * math.sin(angle))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--method", default="rr", choices=["ik", "rr", "dls"])
    parser.add_argument("--plot", help="write the trace's figure (PNG) here")
    args = parser.parse_args()

    placed = ur5.move_place(method=args.method, transfer=ur5.PoseFunction(arc, ARC_SECONDS))
    over = placed.segment == 3
    t = placed.t[over]
    t = t - (t[0] - placed.settings["dt"])
    tips = (ROBOT.fk(placed.q[over]) @ ROBOT.tool)[:, :3, 3]
    off_arc = max(np.linalg.norm(tip - arc(x)[:3, 3]) for tip, x in zip(tips, t))
    print(f"move_place over the arc: converged {placed.converged}, "
          f"largest distance from the arc {off_arc:.2e} m")

    dt = 0.01
    times = np.arange(0.0, EIGHT_SECONDS + dt / 2, dt)
    drawn = ur5.trace(
        reference=ur5.Trajectory(times, np.array([eight(x) for x in times])), method=args.method
    )
    print(f"trace of the eight: converged {drawn.converged}, "
          f"off it by {drawn.max_deviation:.2e} m at most, {drawn.max_rot_error:.2e} rad")
    if args.plot:
        drawn.plot(args.plot)
    good = placed.converged and drawn.converged
    return 0 if good and off_arc < 1e-4 and drawn.max_deviation < 1e-4 else 1


if __name__ == "__main__":
    sys.exit(main())
