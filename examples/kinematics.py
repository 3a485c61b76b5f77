"""Kinematics of a UR arm from Python: forward kinematics, every inverse-kinematics branch (one
pose and an array batch), the controllers' safety checks and rigid motions in SE(3).

    python examples/kinematics.py [MODEL]      (default ur5e)
"""

import sys

import numpy as np

import ur5
from ur5 import se3


def main(model: str) -> None:
    robot = ur5.Robot.ur(model)  # type: ignore[arg-type]
    q = np.array([0.1, -1.2, 1.4, -1.8, -1.4, 0.3])
    pose = robot.fk(q)
    print(f"{robot.name}: tool0 at {np.round(pose[:3, 3], 4)} m")
    print(f"as the pendant shows it: p{np.round(se3.to_ur_pose(pose), 4).tolist()}")
    for s in robot.ik(pose):
        error = np.linalg.norm(robot.fk(s.q)[:3, 3] - pose[:3, 3])
        print(f"  {np.round(s.q, 4)}  {s.shoulder:5} {s.elbow:4} {s.wrist:4}  fk error {error:.1e} m")
        assert error < 1e-9

    # A batch as arrays: 10,000 random configurations back through IK.
    qs = np.random.default_rng(0).uniform(-np.pi, np.pi, (10_000, 6))
    solved = robot.ik_array(robot.fk(qs))
    found = solved["valid"].sum(axis=1)
    print(f"ik_array: {found.mean():.2f} solutions per pose on average, shape {solved['q'].shape}")

    # Would the controllers execute these configurations?
    checked = robot.check(qs)
    print(f"check: {checked['ok'].mean():.1%} pass the floor, limit and singularity checks")
    print(f"  the first that does not: {next(v for v in checked['violation'] if v)}")

    # SE(3): the twist from the pose to another, and back.
    moved = pose @ se3.exp([0.0, 0.0, 0.05, 0.0, 0.0, 0.2])
    xi = se3.log(se3.inv(pose) @ moved)
    print(f"twist from the pose to the moved one (v, w): {np.round(xi, 6).tolist()}")
    assert np.allclose(pose @ se3.exp(xi), moved, atol=1e-12)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "ur5e")
