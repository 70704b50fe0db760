"""The exceptions mikp raises, under a stable public path.

- :class:`MikpError`: base of every mikp exception.
- :class:`ModelError`: an invalid or unreadable robot description; the message names the
  element (``joint 'elbow': lower limit 2 is above upper limit 1``).
- :class:`UnknownLinkError` / :class:`UnknownJointError`: a name the robot does not have; also
  a :class:`KeyError`, and the message lists close matches.
- :class:`ModelWarning`: a :class:`UserWarning` (not an exception mikp raises) that the URDF
  loaders emit for what loads but looks wrong, naming the element: a non-physical inertia
  tensor (mikp does not use it), a leader's limits narrowed by its mimic follower's.

Bad argument shapes, dtypes or non-finite values raise :class:`ValueError` or
:class:`TypeError`.
"""

from mikp._mikp import MikpError, ModelError, ModelWarning, UnknownJointError, UnknownLinkError

__all__ = ["MikpError", "ModelError", "ModelWarning", "UnknownJointError", "UnknownLinkError"]
