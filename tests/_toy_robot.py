"""A two-armed MuJoCo model that is not TALOS, with only what the renderer and the replay
read of a compiled robot (``model``, ``qpos_index``, ``make_data``, ``wrist_body_id``):
their tests use it to show that nothing robot-specific is hard-wired."""

from __future__ import annotations

import mujoco
import numpy as np

from spatial_graph.vocabulary import Hand

_TOY = """
<mujoco>
  <worldbody>
    <body name="torso" pos="0 0 0.2">
      <geom type="box" size="0.08 0.12 0.25" rgba="0.3 0.6 0.3 1"/>
      <body name="l_arm" pos="0 0.18 0.15">
        <joint name="l1" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <body name="l_wrist" pos="0.3 0 0">
          <joint name="l2" axis="0 0 1"/>
          <geom type="sphere" size="0.04"/>
        </body>
      </body>
      <body name="r_arm" pos="0 -0.18 0.15">
        <joint name="r1" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <body name="r_wrist" pos="0.3 0 0">
          <joint name="r2" axis="0 0 1"/>
          <geom type="sphere" size="0.04"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


class ToyRobot:
    """A two-armed robot that is not TALOS, with only what the renderer reads."""

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(_TOY)
        self.qpos_index = np.arange(4)

    def make_data(self) -> mujoco.MjData:
        data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, data)
        return data

    def wrist_body_id(self, hand: Hand) -> int:
        return self.model.body("l_wrist" if hand is Hand.LEFT else "r_wrist").id
