"""The LCM messages of the two drivers, as numbers: drake-franka-driver's `lcmt_panda_status`
/ `lcmt_panda_command` (torque mode) and drake-iiwa-driver's `lcmt_iiwa_status` /
`lcmt_iiwa_command`, Drake's own message types (the ``drake`` module of the wheel).

Each codec reads a status into an `ArmStatus` and writes a torque command, and the other way
round for the simulated driver. Times are the driver's ``utime`` (microseconds)."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from drake import lcmt_iiwa_command, lcmt_iiwa_status, lcmt_panda_command, lcmt_panda_status
from pydrake.manipulation import PandaControlMode


@dc.dataclass
class ArmStatus:
    """What a status message says: the driver's time (us), q (rad), v (rad/s), the torque
    the driver applies (N m)."""

    utime: int
    positions: np.ndarray
    velocities: np.ndarray
    torques: np.ndarray

    @property
    def state(self) -> np.ndarray:
        """(q, v), the controller's ``arm_state``."""
        return np.concatenate([self.positions, self.velocities])


class PandaMessages:
    """drake-franka-driver in torque mode."""

    name = "Panda"
    status_type = lcmt_panda_status
    command_type = lcmt_panda_command
    TORQUE_MODE = int(PandaControlMode.kTorque)

    @staticmethod
    def ReadStatus(message: lcmt_panda_status) -> ArmStatus:
        return ArmStatus(
            int(message.utime),
            np.asarray(message.joint_position, float),
            np.asarray(message.joint_velocity, float),
            np.asarray(message.joint_torque, float),
        )

    @classmethod
    def MakeStatus(cls, utime: int, positions, velocities, torques) -> lcmt_panda_status:
        message = lcmt_panda_status()
        n = len(positions)
        message.utime = message.robot_utime = int(utime)
        message.num_joints = n
        message.joint_position = message.joint_position_desired = list(map(float, positions))
        message.joint_velocity = message.joint_velocity_desired = list(map(float, velocities))
        message.joint_acceleration_desired = [0.0] * n
        message.joint_torque = message.joint_torque_desired = list(map(float, torques))
        message.joint_torque_external = [0.0] * n
        message.control_command_success_rate = 1.0
        message.control_mode = cls.TORQUE_MODE
        return message

    @classmethod
    def MakeCommand(cls, utime: int, positions, torques) -> lcmt_panda_command:
        """A torque-mode command (the positions are not sent in torque mode)."""
        message = lcmt_panda_command()
        message.utime = int(utime)
        message.control_mode_expected = cls.TORQUE_MODE
        message.num_joint_position = message.num_joint_velocity = 0
        message.joint_position = message.joint_velocity = []
        message.num_joint_torque = len(torques)
        message.joint_torque = list(map(float, torques))
        return message

    @staticmethod
    def ReadCommandTorque(message: lcmt_panda_command) -> np.ndarray:
        return np.asarray(message.joint_torque, float)


class IiwaMessages:
    """drake-iiwa-driver in torque mode: the command carries the measured positions (the
    driver's position command, so its own joint impedance adds nothing) and the torque."""

    name = "iiwa"
    status_type = lcmt_iiwa_status
    command_type = lcmt_iiwa_command

    @staticmethod
    def ReadStatus(message: lcmt_iiwa_status) -> ArmStatus:
        return ArmStatus(
            int(message.utime),
            np.asarray(message.joint_position_measured, float),
            np.asarray(message.joint_velocity_estimated, float),
            np.asarray(message.joint_torque_commanded, float),
        )

    @staticmethod
    def MakeStatus(utime: int, positions, velocities, torques) -> lcmt_iiwa_status:
        message = lcmt_iiwa_status()
        n = len(positions)
        message.utime = int(utime)
        message.num_joints = n
        message.joint_position_measured = list(map(float, positions))
        message.joint_position_commanded = list(map(float, positions))
        message.joint_position_ipo = [0.0] * n
        message.joint_velocity_estimated = list(map(float, velocities))
        message.joint_torque_measured = list(map(float, torques))
        message.joint_torque_commanded = list(map(float, torques))
        message.joint_torque_external = [0.0] * n
        return message

    @staticmethod
    def MakeCommand(utime: int, positions, torques) -> lcmt_iiwa_command:
        message = lcmt_iiwa_command()
        message.utime = int(utime)
        message.num_joints = len(positions)
        message.joint_position = list(map(float, positions))
        message.num_torques = len(torques)
        message.joint_torque = list(map(float, torques))
        return message

    @staticmethod
    def ReadCommandTorque(message: lcmt_iiwa_command) -> np.ndarray:
        return np.asarray(message.joint_torque, float)
