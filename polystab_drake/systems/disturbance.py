"""A known-nothing disturbance: a force on the end-effector point (fig. 5.28's push)."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem


class EndEffectorForce(LeafSystem):
    """A constant force on the end-effector point during [start, end) (fig. 5.28's push).

    .. pydrake_system::

        name: EndEffectorForce
        output_ports:
        - spatial_forces

    ``spatial_forces`` is a ``list[ExternallyAppliedSpatialForce]`` for the plant's
    ``applied_spatial_force`` input: the force (given in the task frame, expressed in world
    here) at the end-effector frame's origin, on the body that frame is attached to; an
    empty list outside the interval. It depends on time only.

    Args:
        end_effector_frame: the plant frame whose origin is the end-effector point.
        force: the force (N), task frame.
        start, end: the interval (s).
        X_WT: the task frame in the world.
        end_effector_offset: the end-effector point in the frame (m).
    """

    def __init__(
        self,
        end_effector_frame,
        force,
        start: float,
        end: float,
        X_WT: RigidTransform,
        end_effector_offset=(0.0, 0.0, 0.0),
    ):
        super().__init__()
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = end_effector_frame.body().index()
        applied.p_BoBq_B = end_effector_frame.GetFixedPoseInBodyFrame().multiply(
            np.asarray(end_effector_offset, dtype=float)
        )
        force_W = X_WT.rotation().multiply(np.asarray(force, dtype=float))
        applied.F_Bq_W = SpatialForce(np.zeros(3), force_W)
        self._applied = applied
        self.start, self.end = float(start), float(end)
        self._forces_port = self.DeclareAbstractOutputPort(
            "spatial_forces",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._CalcForces,
            prerequisites_of_calc={self.time_ticket()},
        )

    def _CalcForces(self, context, output):
        active = self.start <= context.get_time() < self.end
        output.set_value([self._applied] if active else [])

    def get_spatial_forces_output_port(self):
        return self._forces_port
