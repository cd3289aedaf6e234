"""Decision-state features for learners that take a vector (scikit-learn regressors).

Every feature is a function of the :class:`~pushrec.step_location.DecisionState` alone.
Angles enter as cosine and sine so that ±180° is one place.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from pushrec.config import ConfigError
from pushrec.records import DecisionState

FEATURES: dict[str, Callable[[DecisionState], float]] = {
    "velocity_angle_cos": lambda d: float(np.cos(np.radians(d.com_velocity_angle))),
    "velocity_angle_sin": lambda d: float(np.sin(np.radians(d.com_velocity_angle))),
    "com_speed": lambda d: float(np.linalg.norm(d.com_vel[:2])),
    "com_x": lambda d: float(d.com[0] - d.support_pos[0]),
    "com_y": lambda d: float(d.com[1] - d.support_pos[1]),
    "com_distance": lambda d: d.com_distance,
    "lipm_x": lambda d: float(d.lipm_point_rel[0]),
    "lipm_y": lambda d: float(d.lipm_point_rel[1]),
    "time_to_touchdown": lambda d: d.time_to_touchdown,
}


def check(names: Sequence[str]) -> list[str]:
    """Validate feature names; the error lists the known ones and the nearest match."""
    import difflib

    out = list(names)
    for n in out:
        if n not in FEATURES:
            near = difflib.get_close_matches(n, FEATURES, n=1)
            hint = f" Did you mean {near[0]!r}?" if near else ""
            raise ConfigError(f"unknown learner feature {n!r}; known: {sorted(FEATURES)}.{hint}")
    if not out:
        raise ConfigError(f"a learner needs at least one feature; known: {sorted(FEATURES)}")
    return out


def matrix(decisions: Sequence[DecisionState], names: Sequence[str]) -> np.ndarray:
    """Feature matrix (len(decisions), len(names))."""
    return np.array([[FEATURES[n](d) for n in names] for d in decisions], dtype=float)
