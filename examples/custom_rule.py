"""A control rule of one's own, in Python, run with the library's stepper: damped least
squares with a damping that grows near singularities, fed forward along a moving reference,
within the motion limits of a real arm (5 rad/s², 50 rad/s³). The stepper shapes each step
into the limits and checks it (joint limits, floor) before it runs it.

    python examples/custom_rule.py
"""

import sys

import numpy as np
from numpy.typing import NDArray

import ur5

ROBOT = ur5.Robot.ur5()
Q0 = np.array([0.3, -1.2, 1.2, -1.6, -1.5, 0.2])
GAIN, DT = 2.0, 0.008

Array = NDArray[np.float64]


def damped(q: Array, J: Array, xi: Array, feedforward: Array) -> Array:
    """dq = J^T (J J^T + l^2 I)^-1 (feedforward - K dt xi), l^2 = 1e-4 / sigma_min."""
    sigma_min = np.linalg.svd(J, compute_uv=False)[-1]
    damping = 1e-4 / max(sigma_min, 1e-9)
    b = feedforward - GAIN * DT * xi
    result: Array = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), b)
    return result


def main() -> int:
    start = ROBOT.fk(Q0)
    # Down 10 cm and across 15 cm at 5 cm/s, the tool's orientation kept.
    points = start[:3, 3] + np.array([[0, 0, 0], [0, 0, -0.1], [0.15, 0, -0.1]])
    path = ur5.Waypoints(points, 0.05, start[:3, :3])
    controller = ur5.JacobianController(
        ROBOT, Q0, path, damped, max_joint_acceleration=5.0, max_joint_jerk=50.0
    )
    steps = list(controller)
    outcome = controller.outcome
    assert outcome is not None
    q = np.array([Q0] + [s.q for s in steps])
    qd = np.diff(q, axis=0) / DT
    qdd = np.diff(np.vstack([np.zeros(6), qd]), axis=0) / DT
    worst = max(np.linalg.norm(s.pose[:3, 3] - path.pose(s.t)[:3, 3]) for s in steps)
    print(f"{outcome.message} after {len(steps)} ticks; largest distance from the path {worst:.2e} m")
    print(f"peak joint speed {np.abs(qd).max():.3f} rad/s, acceleration {np.abs(qdd).max():.3f} rad/s²")
    within = np.abs(qd).max() <= 1.0 + 1e-9 and np.abs(qdd).max() <= 5.0 * (1 + 1e-9)
    return 0 if outcome.converged and within else 1


if __name__ == "__main__":
    sys.exit(main())
