"""Robots that ship with mikp (no files needed)."""

from mikp._mikp import Robot
from mikp._mikp import nao as _nao
from mikp._mikp import nao_independent_hips as _nao_independent_hips

__all__ = ["nao"]


def nao(*, coupled_hips: bool = True) -> Robot:
    """The NAO H25 V5 of the seed's Appendix A, rooted at the ``torso`` frame.

    Five D-H chains (Head, LArm, RArm, LLeg, RLeg) with Aldebaran's dimensions, joint ranges,
    masses and centres of mass; link names as in the ros-naoqi URDF, plus the effector frames
    ``l_gripper``/``r_gripper`` and ``l_sole``/``r_sole`` (whose contact points are the sole
    outline). The hands' open/close joints are not modelled. Its collision model, for
    :class:`mikp.SelfCollision`, is a capsule per limb link along Aldebaran's link lengths
    (radii half the sections of B-Human's simulated NAO), and B-Human's torso box, head sphere
    and foot boxes (sources in ``docs/collision.md``).

    Args:
        coupled_hips: When true (the real robot: one motor), ``RHipYawPitch`` follows
            ``LHipYawPitch`` as a mimic joint and ``dof == 23``; when false both are
            independent, as in the seed, and ``dof == 24``.

    Returns:
        The robot.

    Example:
        >>> robot = nao()
        >>> round(robot.total_mass, 5)
        5.30535
        >>> nao(coupled_hips=False).dof
        24
    """
    return _nao() if coupled_hips else _nao_independent_hips()
