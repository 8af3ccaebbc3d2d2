"""`TransGrasp/PR2GlassGrasp-v1`: v0 with a dense reward that knocking glass over cannot pay.

Everything — scene, actions, observations, arguments, seeding — is v0's
(`pr2_glass_grasp_v0`); what differs is below. v0's dense reward let RL sweep the glass
over (docs/learning.md): a tipped or pushed object cost nothing, and with every step costing
−d, breaking a glass (−10) cost less than a long episode. v0 stays as it was.

## Rewards

`reward_type="sparse"`: v0's (1.0 on the step the target is lifted, else 0.0).
`reward_type="dense"`: each step `−1 + 0.5·(1 − tanh(2·d)) + 0.25·touch + 0.25·touch·min(h / 0.10, 1)`,
in [−1, 0] (`d`, `touch`, `h` as in v0); 0 on the step of success, which ends the costs;
`FAILURE_REWARD` (−100) on the step that fails. Every step costs, so a lift is better than
holding on; failing costs at least as much as the worst the rest of an episode can, for
discounts up to 0.99 (SB3's default).

## Episode end

`terminated`: success, a glass broken (v0's), or an object knocked over: a scene object
other than the target tilted more than 15° or moved more than 3 cm across the table since
the reset, or the target tilted more than 15° while not held (the `grasp_pose` executor's
`knocked_over` thresholds). `info["knocked_over"]` names them. `truncated` as in v0.
"""

from __future__ import annotations

import numpy as np

from transgrasp_env.control.grasp_sequence import KNOCKED_TILT, knocked
from transgrasp_env.control.grasp_success import HELD_FORCE, LIFTED
from transgrasp_env.envs.pr2_glass_grasp_v0 import PR2GlassGraspEnv

FAILURE_REWARD = -100.0


class PR2GlassGraspEnvV1(PR2GlassGraspEnv):
    """`TransGrasp/PR2GlassGrasp-v1` (see the module docstring)."""

    def reset(self, *, seed=None, options=None):
        self._start_xy = None  # the objects' places, taken by the reset's observation
        return super().reset(seed=seed, options=options)

    def step(self, action):
        observation, reward, terminated, truncated, info = super().step(action)
        return observation, reward, terminated or bool(info["knocked_over"]), truncated, info

    def _observe(self):
        observation, info = super()._observe()
        xy, upright = self.data.xpos[self._bodies, :2], self.data.xmat[self._bodies, 8]
        if self._start_xy is None:
            self._start_xy = xy.copy()
        over = knocked(self._start_xy, xy, upright)
        held = bool(np.all(info["pad_forces"] > HELD_FORCE)) or info["is_success"]
        # the target may move on the table; tipped over, it is knocked unless held
        over[self._target] = upright[self._target] < np.cos(KNOCKED_TILT) and not held
        info["knocked_over"] = tuple(n for n, k in zip(self._names, over) if k)
        return observation, info

    def _reward(self, info: dict) -> float:
        if self.reward_type == "sparse":
            return super()._reward(info)
        if info["is_success"]:
            return 0.0
        if info["broken"] or info["knocked_over"]:
            return FAILURE_REWARD
        distance = self.grasp_point_distance()
        touch = float(np.all(info["pad_forces"] > HELD_FORCE))
        lift = min(max(info["lift_height"], 0.0) / LIFTED, 1.0)
        return float(-1.0 + 0.5 * (1.0 - np.tanh(2.0 * distance)) + 0.25 * touch
                     + 0.25 * touch * lift)

