"""`EndEffectorPosition`: a plant's end-effector point in the task frame, from its state.

    arm_state (q, v) --> CalcPointsPositions(end-effector frame, p_FE) --> X_TW --> y

The feedback linearization's ``end_effector_state`` is computed from the state it is given:
with measurement noise, a delay or a state predictor that is not the plant's. This system
reads the plant's own state and kinematics, so the log holds where the end-effector really
is (docs/sweeps.md).
"""

from __future__ import annotations

from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import LeafSystem

from polystab_drake.systems.plant_context import DeclarePlantContextCache
from polystab_drake.systems.task_kinematics import TaskKinematicsCalculator


class EndEffectorPosition(LeafSystem):
    """The end-effector point y = X_TW p_WE(q) of `plant` at the state on its input.

    .. pydrake_system::

        name: EndEffectorPosition
        input_ports:
        - arm_state
        output_ports:
        - end_effector_position

    Args:
        plant: a finalized MultibodyPlant (the simulated one: its kinematics, the masses do
            not enter); this system keeps its own context of it in a cache entry.
        frame: the end-effector frame F of `plant`.
        p_FE: the end-effector point in F (m).
        X_WT: the task frame in the world; the output is in the task frame.
    """

    def __init__(self, plant: MultibodyPlant, frame: Frame, p_FE, X_WT: RigidTransform):
        super().__init__()
        self._kinematics = TaskKinematicsCalculator(plant, frame, p_FE, X_WT.inverse())
        self._arm_state_port = self.DeclareVectorInputPort(
            "arm_state", plant.num_positions() + plant.num_velocities()
        )
        self._plant_context_cache = DeclarePlantContextCache(self, plant, self._arm_state_port)
        self._end_effector_position_port = self.DeclareVectorOutputPort(
            "end_effector_position",
            3,
            self._CalcEndEffectorPosition,
            {self._plant_context_cache.ticket()},
        )

    def get_arm_state_input_port(self):
        return self._arm_state_port

    def get_end_effector_position_output_port(self):
        return self._end_effector_position_port

    def _CalcEndEffectorPosition(self, context, output):
        output.SetFromVector(self._kinematics.Position(self._plant_context_cache.Eval(context)))
