"""Gymnasium environments: learned policies against the paper's laws, on the same robot.

Importing this package registers the environments with Gymnasium:

- ``"fieldscout/SourceSeeking-v0"`` (`SourceSeekingEnv`): reach the field's highest point;
- ``"fieldscout/ContourTracking-v0"`` (`ContourTrackingEnv`): travel along an isoline.

Both observe only what a robot has (the recent readings, optionally its odometry), act by the
turn rate, and step in the discrete time of `fieldscout.simulate`. `fieldscout.envs.policies`
holds the paper's laws as reference policies.
"""

from __future__ import annotations

import gymnasium as gym

from .contour_tracking import ContourTrackingEnv
from .source_seeking import SourceSeekingEnv

__all__ = ["SourceSeekingEnv", "ContourTrackingEnv", "ENV_IDS"]

#: the registered ids and their entry points
ENV_IDS = {
    "fieldscout/SourceSeeking-v0": "fieldscout.envs.source_seeking:SourceSeekingEnv",
    "fieldscout/ContourTracking-v0": "fieldscout.envs.contour_tracking:ContourTrackingEnv",
}

for _id, _entry in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_entry)
