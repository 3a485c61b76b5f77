"""Rigid motions in SE(3): poses as 4x4 homogeneous matrices (float64 NumPy arrays), twists as
6-vectors (v, w), linear part first, as everywhere in ur5.

``exp``, ``log``, ``adjoint``, ``inv``, ``hat`` and ``vee`` take one item or a batch along a
leading axis (``xi`` of shape (6,) or (N, 6), ``g`` of shape (4, 4) or (N, 4, 4)):

>>> import numpy as np
>>> from ur5 import se3
>>> xi = np.array([0.1, -0.2, 0.3, 0.0, 0.0, np.pi / 2])
>>> g = se3.exp(xi)
>>> bool(np.allclose(se3.log(g), xi))
True
>>> bool(np.allclose(se3.inv(g) @ g, np.eye(4)))
True
>>> se3.exp(np.zeros((5, 6))).shape
(5, 4, 4)

The adjoint maps twists between frames: ``adjoint(g) @ xi`` is the twist ``xi`` of the frame
``g`` expressed in the frame ``g`` is given in, so that ``hat(adjoint(g) @ xi)`` equals
``g @ hat(xi) @ inv(g)``:

>>> bool(np.allclose(se3.hat(se3.adjoint(g) @ xi), g @ se3.hat(xi) @ se3.inv(g)))
True

The teach pendant's form of a pose, ``p[x, y, z, rx, ry, rz]`` (metres and a rotation vector in
radians, in the controller's ``base``), converts both ways:

>>> pose = se3.from_ur_pose([0.3, -0.45, 0.2, 0.0, np.pi, 0.0])
>>> bool(abs(pose[2, 2] + 1.0) < 1e-15)
True
>>> [round(float(x), 6) for x in se3.to_ur_pose(pose)]
[0.3, -0.45, 0.2, 0.0, 3.141593, 0.0]
"""

from ._ur5 import from_ur_pose, to_ur_pose
from ._ur5 import se3_adjoint as adjoint
from ._ur5 import se3_exp as exp
from ._ur5 import se3_hat as hat
from ._ur5 import se3_inv as inv
from ._ur5 import se3_log as log
from ._ur5 import se3_vee as vee

__all__ = ["adjoint", "exp", "from_ur_pose", "hat", "inv", "log", "to_ur_pose", "vee"]
