"""Gymnasium environments: learned policies against the paper's laws, on the same robot.

Importing this package registers the environments with Gymnasium:

- ``"fieldscout/SourceSeeking-v0"`` (`SourceSeekingEnv`): reach the field's highest point;
- ``"fieldscout/ContourTracking-v0"`` (`ContourTrackingEnv`): travel along an isoline;
- ``"fieldscout/Reconnaissance-v0"`` (`ReconnaissanceEnv`): find every significant maximum,
  choosing the next mission atom (a discrete action run until its interrupt).

``gymnasium.make_vec(id, num_envs=N, field=...)`` gives the vector forms of the first two
(`SourceSeekingVectorEnv`, `ContourTrackingVectorEnv`): N robots (on one field, or each on its
own random mixture) stepped in one compiled call of `fieldscout.sim.UnicycleBatch`, and of the
third (`ReconnaissanceVectorEnv`): the robots that chose the same atom run it in one
`fieldscout.simulate_batch` call.

The first two observe only what a robot has (the recent readings, optionally its odometry), act by the
turn rate, and step in the discrete time of `fieldscout.simulate`. `fieldscout.envs.policies`
holds the paper's laws as reference policies.
"""

from __future__ import annotations

import gymnasium as gym

from .contour_tracking import ContourTrackingEnv
from .reconnaissance import ReconnaissanceEnv
from .source_seeking import SourceSeekingEnv
from .vector import ContourTrackingVectorEnv, SourceSeekingVectorEnv
from .vector_recon import ReconnaissanceVectorEnv

__all__ = ["SourceSeekingEnv", "ContourTrackingEnv", "ReconnaissanceEnv", "SourceSeekingVectorEnv",
           "ContourTrackingVectorEnv", "ReconnaissanceVectorEnv", "ENV_IDS"]

#: the registered ids and their entry points (scalar, vector)
ENV_IDS = {
    "fieldscout/SourceSeeking-v0": ("fieldscout.envs.source_seeking:SourceSeekingEnv",
                                    "fieldscout.envs.vector:SourceSeekingVectorEnv"),
    "fieldscout/ContourTracking-v0": ("fieldscout.envs.contour_tracking:ContourTrackingEnv",
                                      "fieldscout.envs.vector:ContourTrackingVectorEnv"),
    "fieldscout/Reconnaissance-v0": ("fieldscout.envs.reconnaissance:ReconnaissanceEnv",
                                     "fieldscout.envs.vector_recon:ReconnaissanceVectorEnv"),
}

for _id, (_entry, _vector) in ENV_IDS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_entry, vector_entry_point=_vector)
