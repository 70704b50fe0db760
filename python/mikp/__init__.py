"""mikp: multiple inverse kinematics and stable whole-body posture planning.

A robot is an immutable kinematic tree (:class:`Robot`), loaded from URDF or built in
(:func:`mikp.models.nao`). Configurations ``q`` are 1-D float arrays in ``robot.joint_names``
order. Every exception mikp raises on purpose derives from :class:`MikpError`.

Example:
    >>> import mikp
    >>> nao = mikp.models.nao()
    >>> nao.dof
    23
    >>> hand = nao.link_pose(nao.neutral(), "r_gripper")[:3, 3]
    >>> sol = nao.solve([mikp.Target("r_gripper", hand + [0.0, 0.0, 0.05])],
    ...                 supports=[mikp.Support("l_sole"), mikp.Support("r_sole")])
    >>> sol.success
    True
"""

from mikp import _pickle, batch, interop, maps, models
from mikp._mikp import (
    METHODS,
    Collision,
    ComCentring,
    JointChange,
    Obstacle,
    PairDistance,
    Plan,
    Posture,
    Robot,
    SelfCollision,
    Solution,
    Stability,
    Step,
    Support,
    Target,
    Tracker,
    __version__,
)
from mikp.exceptions import MikpError, ModelError, ModelWarning, UnknownJointError, UnknownLinkError

_pickle.register()

__all__ = [
    "Collision",
    "ComCentring",
    "JointChange",
    "METHODS",
    "MikpError",
    "ModelError",
    "ModelWarning",
    "Obstacle",
    "PairDistance",
    "Plan",
    "Posture",
    "Robot",
    "SelfCollision",
    "Solution",
    "Stability",
    "Step",
    "Support",
    "Target",
    "Tracker",
    "UnknownJointError",
    "UnknownLinkError",
    "__version__",
    "batch",
    "interop",
    "maps",
    "models",
]
