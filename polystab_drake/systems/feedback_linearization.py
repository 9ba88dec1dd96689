"""Transverse feedback linearization of the arm on one facet (thesis section 3.1).

For the facet a y + b = 0 with tangent basis Q, the virtual output of eq. (3.14) splits the
end-effector dynamics into

- transversal states (xi1, xi2) = (a y + b, a ydot): distance to the facet's plane and its rate;
- tangential states (eta1, eta2) = (Q y, Q ydot): coordinates along the facet;
- redundant states (zeta) = (q_r, v_r): the joints the task does not fix (the thesis's wrist,
  phi(x) = (x4, x8) of section 5.1).

The feedback (3.15) makes, exactly, xi1'' = v_transversal, eta1'' = v_tangential and
q_r'' = v_redundant. Because [a; Q] is a rotation, the decoupling matrix [[a; Q] J; S] is
invertible exactly where D = [J; S] is, so the facet only rotates the commanded task
acceleration and the model terms are computed once per step, whatever the facet.

Sampled data. Behind a zero-order hold of period T the torque computed at a sample is applied
for the whole period while the state moves on; computed from the model terms at the sample,
its gravity and Coriolis compensation lags the state by T/2 on average, which acts like a
velocity feedback of gain (T/2) M^-1 d(tau_g - C v)/dq (a negative damping where gravity
destabilizes). With ``sampling_period`` T > 0 the torque uses the model terms at the state
predicted for the middle of the period, (q + v T/2 + qdd T^2/8, v + qdd T/2) with qdd the
accelerations commanded at the sample, so the task acceleration averaged over the period is
the commanded one to O(T^2) (docs/sampled_data.md derives it and measures the lag).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem, ValueProducer

from polystab_drake.systems._kernels import (
    CommandedAccelerations,
    FacetCoordinates,
    FeedbackTorque,
    MidPeriodState,
    MidPeriodTorque,
)
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE
from polystab_drake.systems.tool_orientation import (
    ORIENTATION_STATE_SIZE,
    CalcToolAxisTerms,
    FacetNormalTarget,
)


class SingularConfigurationError(RuntimeError):
    """The decoupling matrix of the feedback linearization lost rank."""


@dataclass
class TaskKinematics:
    """The model terms the feedback linearization needs, all in the task frame."""

    positions: np.ndarray  # q (N,)
    velocities: np.ndarray  # v (N,)
    end_effector: np.ndarray  # y = h(q) (3,)
    end_effector_velocity: np.ndarray  # ydot = J v (3,)
    jacobian: np.ndarray  # J (3, N)
    jacobian_dot_times_v: np.ndarray  # Jdot v (3,)
    mass_matrix: np.ndarray  # M(q) (N, N)
    bias: np.ndarray  # C(q, v) v, plus D v for joints with damping (N,)
    gravity: np.ndarray  # tau_g(q) (N,)


def CalcTaskKinematics(
    plant, plant_context, end_effector_frame, p_FE, X_TW: RigidTransform
) -> TaskKinematics:
    """Evaluates y, J, Jdot v, M, C v and tau_g at the plant context's state."""
    calculator = _TaskKinematicsCalculator(plant, end_effector_frame, p_FE, X_TW)
    return calculator.Calc(plant_context, plant.GetPositionsAndVelocities(plant_context))


class _TaskKinematicsCalculator:
    """`CalcTaskKinematics` for one plant, frame, point and task frame, with the constant
    parts (world frame, R_TW and p_TW as arrays) hoisted out of the per-step call: the five
    plant queries cost ~28 us together, and RigidTransform calls from Python added ~40 us
    more per step (tests/test_fast_paths.py checks it against Drake's other routes)."""

    def __init__(self, plant, end_effector_frame, p_FE, X_TW: RigidTransform):
        self.plant = plant
        self.frame = end_effector_frame
        self.p_FE = np.asarray(p_FE, dtype=float).reshape(3, 1)
        self.world = plant.world_frame()
        self.R_TW = np.array(X_TW.rotation().matrix())
        self.p_TW = np.array(X_TW.translation())
        self.num_q = plant.num_positions()
        # Joint damping of the model file (<dynamics damping>, D v opposing the motion) is
        # part of the plant's dynamics, so the linearization cancels it with C v.
        damping = np.zeros(plant.num_velocities())
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_velocities() > 0:
                start = joint.velocity_start()
                damping[start : start + joint.num_velocities()] = joint.default_damping_vector()
        self.damping = damping if np.any(damping) else None

    def _Bias(self, plant_context, v: np.ndarray) -> np.ndarray:
        """C(q, v) v, plus D v for joints with damping."""
        bias = self.plant.CalcBiasTerm(plant_context)
        return bias if self.damping is None else bias + self.damping * v

    def CalcWorldDynamicsTerms(self, plant_context, state: np.ndarray) -> tuple:
        """(J, Jdot v, M, C v, tau_g) at `state` as the plant gives them (J and Jdot v in
        world, Jdot v as (3, 1)): the terms of the torque, without the task-frame rotation
        and the TaskKinematics record (the mid-period torque's, once a step)."""
        plant, frame, world, p_FE = self.plant, self.frame, self.world, self.p_FE
        kV = JacobianWrtVariable.kV
        plant.SetPositionsAndVelocities(plant_context, state)
        return (
            plant.CalcJacobianTranslationalVelocity(plant_context, kV, frame, p_FE, world, world),
            plant.CalcBiasTranslationalAcceleration(plant_context, kV, frame, p_FE, world, world),
            plant.CalcMassMatrix(plant_context),
            self._Bias(plant_context, state[self.num_q :]),
            plant.CalcGravityGeneralizedForces(plant_context),
        )

    def Calc(self, plant_context, state: np.ndarray, dynamics: bool = True) -> TaskKinematics:
        """The record at `state`; with `dynamics` False without M, C v and tau_g (None, for
        `CompleteDynamics` to fill in when asked)."""
        plant, frame, world, p_FE, R_TW = self.plant, self.frame, self.world, self.p_FE, self.R_TW
        kV = JacobianWrtVariable.kV
        plant.SetPositionsAndVelocities(plant_context, state)
        p_WE = plant.CalcPointsPositions(plant_context, frame, p_FE, world)[:, 0]
        J = R_TW @ plant.CalcJacobianTranslationalVelocity(
            plant_context, kV, frame, p_FE, world, world
        )
        Jdv_W = plant.CalcBiasTranslationalAcceleration(
            plant_context, kV, frame, p_FE, world, world
        )[:, 0]
        v = state[self.num_q :]
        return TaskKinematics(
            positions=state[: self.num_q],
            velocities=v,
            end_effector=R_TW @ p_WE + self.p_TW,
            end_effector_velocity=J @ v,
            jacobian=J,
            jacobian_dot_times_v=R_TW @ Jdv_W,
            mass_matrix=plant.CalcMassMatrix(plant_context) if dynamics else None,
            bias=self._Bias(plant_context, v) if dynamics else None,
            gravity=plant.CalcGravityGeneralizedForces(plant_context) if dynamics else None,
        )

    def CompleteDynamics(self, plant_context, kinematics: TaskKinematics) -> None:
        """Fills in M, C v and tau_g of a record made by `Calc(..., dynamics=False)` from
        `plant_context`, still at the record's state."""
        if kinematics.mass_matrix is None:
            kinematics.mass_matrix = self.plant.CalcMassMatrix(plant_context)
            kinematics.bias = self._Bias(plant_context, kinematics.velocities)
            kinematics.gravity = self.plant.CalcGravityGeneralizedForces(plant_context)


def DecouplingMatrix(jacobian: np.ndarray, redundant_joints) -> np.ndarray:
    """D = [J; S]: the task Jacobian stacked on the rows selecting the redundant joints."""
    selector = np.zeros((len(redundant_joints), jacobian.shape[1]))
    selector[np.arange(len(redundant_joints)), list(redundant_joints)] = 1.0
    return np.vstack([jacobian, selector])


def NullSpaceAccelerations(
    jacobian: np.ndarray, mass_matrix: np.ndarray, task_acceleration: np.ndarray, posture
) -> np.ndarray:
    """qdd = J# (yddot - Jdot v) + (I - J# J) qdd_0, with J# = M^-1 J' (J M^-1 J')^-1 the
    dynamically consistent generalized inverse (Khatib): J qdd = `task_acceleration` exactly
    (J (I - J# J) = 0), and the posture acceleration qdd_0 acts only in the null space of J.

    Args:
        jacobian: J (3, N).
        mass_matrix: M (N, N).
        task_acceleration: yddot - Jdot v (3,).
        posture: qdd_0 (N,).
    """
    inverse_mass_jacobian_t = np.linalg.solve(mass_matrix, jacobian.T)  # M^-1 J'
    pseudo_inverse = inverse_mass_jacobian_t @ np.linalg.inv(jacobian @ inverse_mass_jacobian_t)
    posture = np.asarray(posture, dtype=float)
    return pseudo_inverse @ task_acceleration + posture - pseudo_inverse @ (jacobian @ posture)


class TransverseFeedbackLinearization(LeafSystem):
    """Coordinates (xi, eta, zeta) of the selected facet, and the torques of eq. (3.15).

    .. pydrake_system::

        name: TransverseFeedbackLinearization
        input_ports:
        - arm_state
        - facet
        - transversal_command
        - tangential_command
        - redundant_command
        - orientation_command (with tool_axis)
        - tool_target_signal (with tool_axis and a target of its own signal, a blend)
        output_ports:
        - transversal_state
        - tangential_state
        - redundant_state
        - end_effector_state
        - torque
        - orientation_state (with tool_axis)
        - tool_axis (with tool_axis)
        - tool_target (with tool_axis)

    The state outputs depend on ``arm_state`` and ``facet`` only, so controllers that read them
    and write the commands form no algebraic loop. ``end_effector_state`` is (y, ydot) in the
    task frame. The system keeps a plant context of its own per diagram context (a cache
    entry), so cloned contexts simulate independently.

    Args:
        plant: the finalized arm plant (it is only read).
        end_effector_frame: the frame F of the end-effector point.
        X_WT: the task frame T (the frame the polytope is given in) in world.
        redundant_joints: velocity indices of the joints held by the redundant command;
            len = N - 3 (the thesis's wrist: [3] for N = 4). Unused with `null_space`.
        p_FE: the end-effector point in F.
        min_singular_value: below this smallest singular value of D the torque calculation
            stops the simulation with a SingularConfigurationError.
        null_space: instead of holding selected joints, resolve the redundancy in the null
            space of J (any N >= 3): ``redundant_state`` is then (q, v) of every joint and
            ``redundant_command`` a joint acceleration qdd_0 (N), applied through the
            dynamically consistent null-space projector, so it puts no acceleration on y
            (`NullSpaceAccelerations`); D is J and its rank is checked.
        sampling_period: the period T (s) of the zero-order hold the torque goes through;
            > 0 computes the held torque from the model terms at the predicted mid-period
            state (see the module docstring); 0 (continuous control, or the plain sampled
            law) at the sample's state.
        tool_axis: a tool axis (end-effector frame) to hold along `tool_target`'s direction
            (`systems/tool_orientation.py`): two more outputs, with the ``orientation_*``
            and ``tool_*`` ports; needs `null_space` and N >= 5.
        tool_target: a `ToolTarget` (default: the selected facet's inward normal).
        tool_time_offset: added to the time a time-dependent target is evaluated at (the
            period T when the state is predicted one period ahead).
    """

    def __init__(
        self,
        plant,
        end_effector_frame,
        X_WT: RigidTransform | None = None,
        redundant_joints=(3,),
        p_FE=(0.0, 0.0, 0.0),
        min_singular_value: float = 1e-3,
        null_space: bool = False,
        sampling_period: float = 0.0,
        tool_axis=None,
        tool_target=None,
        tool_time_offset: float = 0.0,
    ):
        super().__init__()
        num_q, num_v = plant.num_positions(), plant.num_velocities()
        if num_q != num_v:
            raise ValueError(
                f"the arm must have one position per velocity (revolute or prismatic joints); "
                f"it has {num_q} positions and {num_v} velocities"
            )
        if num_v < 3:
            raise ValueError(f"the 3D point task needs at least 3 joints; the arm has {num_v}")
        self._null_space = bool(null_space)
        self._tool_axis = None
        if tool_axis is not None:
            axis = np.asarray(tool_axis, dtype=float).reshape(3)
            if not null_space or num_v < 5:
                raise ValueError(
                    "holding a tool axis (2 more outputs) needs the null-space redundancy and "
                    f"at least 5 joints; the arm has {num_v}"
                )
            self._tool_axis = axis / np.linalg.norm(axis)
            self._tool_target = FacetNormalTarget() if tool_target is None else tool_target
            self._tool_time_offset = float(tool_time_offset)
            if self._tool_target.helper is None:
                self._tool_target.helper = np.array([0.0, 0.0, 1.0])
        self._redundant_joints = [] if null_space else [int(j) for j in redundant_joints]
        if not null_space and num_v - 3 != len(self._redundant_joints):
            raise ValueError(
                f"the arm has {num_v} joints, so the task (3 coordinates) leaves {num_v - 3} "
                f"redundant joints, but redundant_joints lists {len(self._redundant_joints)}"
            )
        if any(not 0 <= j < num_v for j in self._redundant_joints):
            raise ValueError(
                f"redundant_joints {self._redundant_joints} out of range 0..{num_v - 1}"
            )
        self._plant = plant
        self._frame = end_effector_frame
        self._p_FE = np.asarray(p_FE, dtype=float).reshape(3, 1)
        self._X_TW = (X_WT if X_WT is not None else RigidTransform()).inverse()
        self._kinematics = _TaskKinematicsCalculator(plant, end_effector_frame, p_FE, self._X_TW)
        self._R_TW = np.ascontiguousarray(self._kinematics.R_TW)
        self._min_singular_value = float(min_singular_value)
        if not (np.isfinite(sampling_period) and sampling_period >= 0):
            raise ValueError(f"sampling_period must be >= 0, got {sampling_period}")
        self._sampling_period = float(sampling_period)
        self._num_q, self._num_v = num_q, num_v
        num_r = num_v if null_space else len(self._redundant_joints)
        self._selector = DecouplingMatrix(np.zeros((3, num_v)), self._redundant_joints)[3:]

        self._arm_state_port = self.DeclareVectorInputPort("arm_state", num_q + num_v)
        self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
        self._transversal_command_port = self.DeclareVectorInputPort("transversal_command", 1)
        self._tangential_command_port = self.DeclareVectorInputPort("tangential_command", 2)
        self._redundant_command_port = self.DeclareVectorInputPort("redundant_command", num_r)

        plant_context = plant.CreateDefaultContext()
        self._kinematics_cache = self.DeclareCacheEntry(
            description="task kinematics",
            value_producer=ValueProducer(
                # [plant context, TaskKinematics, plant context for the mid-period state,
                # the arm state (a copy)]
                allocate=lambda: AbstractValue.Make(
                    [plant_context.Clone(), None, plant_context.Clone(), None]
                ),
                calc=self._CalcKinematics,
            ),
            prerequisites_of_calc={self._arm_state_port.ticket()},
        )
        state_prerequisites = {self._kinematics_cache.ticket(), self._facet_port.ticket()}
        # (xi1, xi2, eta1, eta2) of the selected facet, once a step for both outputs.
        self._coordinates_cache = self.DeclareCacheEntry(
            description="facet coordinates",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make(np.zeros(6)),
                calc=self._CalcCoordinates,
            ),
            prerequisites_of_calc=state_prerequisites,
        )
        state_prerequisites = {self._coordinates_cache.ticket()}
        held = np.arange(num_v) if null_space else np.asarray(self._redundant_joints, dtype=int)
        self._redundant_state_indices = np.concatenate([held, num_q + held]).astype(np.int64)
        self._transversal_state_port = self.DeclareVectorOutputPort(
            "transversal_state", 2, self._CalcTransversalState, state_prerequisites
        )
        self._tangential_state_port = self.DeclareVectorOutputPort(
            "tangential_state", 4, self._CalcTangentialState, state_prerequisites
        )
        self._redundant_state_port = self.DeclareVectorOutputPort(
            "redundant_state",
            2 * num_r,
            self._CalcRedundantState,
            {self._arm_state_port.ticket()},
        )
        self._end_effector_state_port = self.DeclareVectorOutputPort(
            "end_effector_state",
            6,
            self._CalcEndEffectorState,
            {self._kinematics_cache.ticket()},
        )
        self._torque_port = self.DeclareVectorOutputPort(
            "torque",
            num_v,
            self._CalcNullSpaceTorque if null_space else self._CalcTorque,
        )
        if self._tool_axis is not None:
            # The tool axis against the facet's target (systems/tool_orientation.py).
            self._orientation_command_port = self.DeclareVectorInputPort("orientation_command", 2)
            prerequisites = {self._kinematics_cache.ticket(), self._facet_port.ticket()}
            self._tool_target_signal_port = None
            if self._tool_target.signal_size > 0:  # a target with its own signal (a blend)
                self._tool_target_signal_port = self.DeclareVectorInputPort(
                    "tool_target_signal", self._tool_target.signal_size
                )
                prerequisites |= {self._tool_target_signal_port.ticket(), self.time_ticket()}
            self._tool_axis_cache = self.DeclareCacheEntry(
                description="tool axis terms",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make(None), calc=self._CalcToolAxisCache
                ),
                prerequisites_of_calc=prerequisites,
            )
            self._orientation_state_port = self.DeclareVectorOutputPort(
                "orientation_state",
                ORIENTATION_STATE_SIZE,
                self._CalcOrientationState,
                {self._tool_axis_cache.ticket()},
            )
            self._tool_axis_port = self.DeclareVectorOutputPort(
                "tool_axis", 3, self._CalcToolAxis, {self._tool_axis_cache.ticket()}
            )
            self._tool_target_port = self.DeclareVectorOutputPort(
                "tool_target", 3, self._CalcToolTarget, {self._tool_axis_cache.ticket()}
            )
        # Compile (or load from numba's cache) the torque kernel now, not in the first step,
        # with the argument types of a run (the plant's mass matrix is Fortran-ordered; numba
        # specializes on layout, and a load inside the run costs ~20 ms of its wall time).
        kinematics = self._kinematics.Calc(plant_context.Clone(), np.zeros(num_q + num_v))
        FacetCoordinates(
            kinematics.end_effector,
            kinematics.end_effector_velocity,
            np.zeros(FACET_SIGNAL_SIZE),
        )
        if not null_space:
            self._LoadTorqueKernels(kinematics, plant_context, num_r)

    def _LoadTorqueKernels(self, kinematics, plant_context, num_r):
        num_q, num_v = self._num_q, self._num_v
        FeedbackTorque(
            kinematics.jacobian,
            self._selector,
            np.zeros(FACET_SIGNAL_SIZE),
            np.zeros(1),
            np.zeros(2),
            kinematics.jacobian_dot_times_v,
            np.zeros(num_r),
            kinematics.mass_matrix,
            kinematics.bias,
            kinematics.gravity,
        )
        CommandedAccelerations(
            kinematics.jacobian,
            self._selector,
            np.zeros(FACET_SIGNAL_SIZE),
            np.zeros(1),
            np.zeros(2),
            kinematics.jacobian_dot_times_v,
            np.zeros(num_r),
        )
        terms = self._kinematics.CalcWorldDynamicsTerms(
            plant_context.Clone(), MidPeriodState(np.zeros(num_q + num_v), np.zeros(num_v), 0.0)
        )
        MidPeriodTorque(
            self._R_TW,
            terms[0],
            terms[1][:, 0],
            self._selector,
            np.zeros(FACET_SIGNAL_SIZE),
            np.zeros(1),
            np.zeros(2),
            np.zeros(num_r),
            *terms[2:],
        )

    # -- model terms -------------------------------------------------------------------------
    def _CalcKinematics(self, context, abstract_value):
        holder = abstract_value.get_mutable_value()
        # A copy: the cached TaskKinematics must not alias the input port's buffer.
        state = np.array(self._arm_state_port.Eval(context))
        # Sampled-data torque: the model terms at the sample are not needed (only at
        # mid-period); EvalTaskKinematics fills them in if asked.
        holder[1] = self._kinematics.Calc(holder[0], state, dynamics=self._sampling_period == 0)
        holder[3] = state

    def EvalTaskKinematics(self, context) -> TaskKinematics:
        """The cached model terms at this context's arm state."""
        holder = self._kinematics_cache.Eval(context)
        self._kinematics.CompleteDynamics(holder[0], holder[1])
        return holder[1]

    @property
    def sampling_period(self) -> float:
        """T of the sampled-data torque (0: model terms at the sample's state)."""
        return self._sampling_period

    # -- coordinates, eq. (3.6) --------------------------------------------------------------
    def _CalcCoordinates(self, context, abstract_value):
        kin = self._kinematics_cache.Eval(context)[1]  # the coordinates need no dynamics
        abstract_value.set_value(
            FacetCoordinates(
                kin.end_effector, kin.end_effector_velocity, self._facet_port.Eval(context)
            )
        )

    def _CalcTransversalState(self, context, output):
        output.SetFromVector(self._coordinates_cache.Eval(context)[:2])  # (xi1, xi2)

    def _CalcTangentialState(self, context, output):
        output.SetFromVector(self._coordinates_cache.Eval(context)[2:])  # (eta1, eta2)

    def _CalcRedundantState(self, context, output):
        # (q_r, v_r) by one precomputed index array into x = (q, v); all of x for null_space
        output.SetFromVector(self._arm_state_port.Eval(context)[self._redundant_state_indices])

    def _CalcEndEffectorState(self, context, output):
        kin = self._kinematics_cache.Eval(context)[1]
        output.SetFromVector(np.concatenate([kin.end_effector, kin.end_effector_velocity]))

    # -- feedback, eq. (3.15) ----------------------------------------------------------------
    def _CalcTorque(self, context, output):
        holder = self._kinematics_cache.Eval(context)
        kin = holder[1]
        facet = self._facet_port.Eval(context)
        transversal = self._transversal_command_port.Eval(context)
        tangential = self._tangential_command_port.Eval(context)
        redundant = self._redundant_command_port.Eval(context)
        period = self._sampling_period
        if period == 0:
            # [a; Q] (J qdd + Jdot v) = (v_transversal, v_tangential); S qdd = v_redundant, in
            # one compiled call (it also returns D = [J; S], det D and ||D||_F for the rank
            # check).
            torque, _, decoupling, determinant, frobenius = FeedbackTorque(
                kin.jacobian,
                self._selector,
                facet,
                transversal,
                tangential,
                kin.jacobian_dot_times_v,
                redundant,
                kin.mass_matrix,
                kin.bias,
                kin.gravity,
            )
            self._CheckRank(decoupling, context, kin, determinant, frobenius)
            output.SetFromVector(torque)
            return
        # Sampled data: the same law at the state predicted for mid-period under the
        # accelerations commanded at the sample (docs/sampled_data.md, eqs. (S3), (S4));
        # holder[2] is this context's scratch plant context, holder[3] the arm state.
        accelerations, decoupling, determinant, frobenius = CommandedAccelerations(
            kin.jacobian,
            self._selector,
            facet,
            transversal,
            tangential,
            kin.jacobian_dot_times_v,
            redundant,
        )
        self._CheckRank(decoupling, context, kin, determinant, frobenius)
        middle = MidPeriodState(holder[3], accelerations, period)
        jacobian, jacobian_dot_times_v, mass, bias, gravity = (
            self._kinematics.CalcWorldDynamicsTerms(holder[2], middle)
        )
        output.SetFromVector(
            MidPeriodTorque(
                self._R_TW,
                jacobian,
                jacobian_dot_times_v[:, 0],
                self._selector,
                facet,
                transversal,
                tangential,
                redundant,
                mass,
                bias,
                gravity,
            )
        )

    def _ToolAxisTerms(self, context, plant_context, delay: float = 0.0):
        """The tool axis terms at the plant context's state and the context's time + delay."""
        if self._tool_target_signal_port is None:
            signal = self._facet_port.Eval(context)
        else:
            signal = self._tool_target_signal_port.Eval(context)
        return CalcToolAxisTerms(
            self._plant,
            plant_context,
            self._frame,
            self._p_FE[:, 0],
            self._tool_axis,
            self._X_TW,
            signal,
            self._tool_target,
            context.get_time() + self._tool_time_offset + delay,
        )

    def _CalcToolAxisCache(self, context, abstract_value):
        holder = self._kinematics_cache.Eval(context)  # holder[0] is at the arm state
        abstract_value.set_value(self._ToolAxisTerms(context, holder[0]))

    def _CalcOrientationState(self, context, output):
        terms = self._tool_axis_cache.Eval(context)
        output.SetFromVector(np.concatenate([terms.angles, terms.rates]))

    def _CalcToolAxis(self, context, output):
        output.SetFromVector(self._tool_axis_cache.Eval(context).axis)

    def _CalcToolTarget(self, context, output):
        output.SetFromVector(self._tool_axis_cache.Eval(context).target)

    def _Task(self, jacobian, jacobian_dot_times_v, position_command, orientation):
        """(A, A qdd target): J over the tool axis rows, when the axis is held."""
        if orientation is None:
            return jacobian, position_command - jacobian_dot_times_v
        terms, command = orientation
        return (
            np.vstack([jacobian, terms.rows]),
            np.concatenate([position_command - jacobian_dot_times_v, command - terms.bias]),
        )

    def _CalcNullSpaceTorque(self, context, output):
        kin = self.EvalTaskKinematics(context)
        signal = self._facet_port.Eval(context)
        rotation = np.vstack([signal[1:4], signal[5:11].reshape(2, 3)])  # [a; Q]
        commands = np.concatenate(
            [
                self._transversal_command_port.Eval(context),
                self._tangential_command_port.Eval(context),
            ]
        )
        task_acceleration = rotation.T @ commands  # yddot* in the task frame
        posture = self._redundant_command_port.Eval(context)
        orientation = None
        if self._tool_axis is not None:
            orientation_command = self._orientation_command_port.Eval(context)
            orientation = (self._tool_axis_cache.Eval(context), orientation_command)
        task, target = self._Task(
            kin.jacobian, kin.jacobian_dot_times_v, task_acceleration, orientation
        )
        smallest = np.linalg.svd(task, compute_uv=False)[-1]
        if smallest < self._min_singular_value:
            raise SingularConfigurationError(
                f"at t = {context.get_time():.4f} s the task Jacobian is singular: smallest "
                f"singular value {smallest:.3e} < {self._min_singular_value:.1e} at "
                f"q = {np.round(kin.positions, 4).tolist()}"
            )
        accelerations = NullSpaceAccelerations(task, kin.mass_matrix, target, posture)
        if self._sampling_period == 0:
            output.SetFromVector(kin.mass_matrix @ accelerations + kin.bias - kin.gravity)
            return
        # Sampled data: the same law at the state predicted for mid-period under the
        # accelerations commanded at the sample (docs/sampled_data.md).
        holder = self._kinematics_cache.Eval(context)
        middle = MidPeriodState(holder[3], accelerations, self._sampling_period)
        jacobian_W, jacobian_dot_times_v_W, mass, bias, gravity = (
            self._kinematics.CalcWorldDynamicsTerms(holder[2], middle)
        )
        if orientation is not None:
            orientation = (
                self._ToolAxisTerms(context, holder[2], 0.5 * self._sampling_period),
                orientation[1],
            )
        task, target = self._Task(
            self._R_TW @ jacobian_W,
            self._R_TW @ jacobian_dot_times_v_W[:, 0],
            task_acceleration,
            orientation,
        )
        accelerations = NullSpaceAccelerations(task, mass, target, posture)
        output.SetFromVector(mass @ accelerations + bias - gravity)

    def _CheckRank(self, decoupling, context, kin, determinant, frobenius):
        # sigma_min >= |det D| / sigma_max^(n-1) and sigma_max <= ||D||_F: the cheap bound
        # clears almost every step; the SVD runs only when it cannot.
        n = decoupling.shape[0]
        if abs(determinant) >= self._min_singular_value * frobenius ** (n - 1):
            return
        smallest = np.linalg.svd(decoupling, compute_uv=False)[-1]
        if smallest < self._min_singular_value:
            raise SingularConfigurationError(
                f"at t = {context.get_time():.4f} s the decoupling matrix [J; S] is singular: "
                f"smallest singular value {smallest:.3e} < {self._min_singular_value:.1e} at "
                f"q = {np.round(kin.positions, 4).tolist()}"
            )

    # -- port handles ------------------------------------------------------------------------
    def get_arm_state_input_port(self):
        return self._arm_state_port

    def get_facet_input_port(self):
        return self._facet_port

    def get_transversal_command_input_port(self):
        return self._transversal_command_port

    def get_tangential_command_input_port(self):
        return self._tangential_command_port

    def get_redundant_command_input_port(self):
        return self._redundant_command_port

    def get_transversal_state_output_port(self):
        return self._transversal_state_port

    def get_tangential_state_output_port(self):
        return self._tangential_state_port

    def get_redundant_state_output_port(self):
        return self._redundant_state_port

    def get_end_effector_state_output_port(self):
        return self._end_effector_state_port

    def get_torque_output_port(self):
        return self._torque_port

    def get_tool_target_signal_input_port(self):
        """The tool target's own signal (a `FacetNormalBlend`'s), or None."""
        return self._tool_target_signal_port

    def has_tool_axis(self) -> bool:
        """Whether the tool axis is held (the orientation ports exist)."""
        return self._tool_axis is not None
