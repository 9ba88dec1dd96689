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
acceleration and the model terms (`systems/task_kinematics.py`) are computed once per step,
whatever the facet.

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

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem, ValueProducer

from polystab_drake.systems._kernels import (
    CommandedAccelerations,
    FacetCoordinates,
    FeedbackTorque,
    MidPeriodState,
    MidPeriodTorque,
)
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE
from polystab_drake.systems.null_space_torque import NullSpaceTorqueLaw
from polystab_drake.systems.task_kinematics import (
    DecouplingMatrix,
    TaskKinematics,
    TaskKinematicsCalculator,
)
from polystab_drake.systems.tool_axis_task import ToolAxisTask
from polystab_drake.systems.tool_orientation import ORIENTATION_STATE_SIZE


class SingularConfigurationError(RuntimeError):
    """The decoupling matrix of the feedback linearization lost rank."""


class TransverseFeedbackLinearization(NullSpaceTorqueLaw, LeafSystem):
    """Coordinates (xi, eta, zeta) of the selected facet, and the torques of eq. (3.15).

    .. pydrake_system::

        name: TransverseFeedbackLinearization
        input_ports:
        - arm_state
        - facet
        - transversal_command
        - tangential_command
        - redundant_command
        - disturbance_estimate (with constraints and disturbance_input)
        - orientation_command (with tool_axis)
        - tool_target_signal (with tool_axis and a target of its own signal, a blend)
        output_ports:
        - transversal_state
        - tangential_state
        - redundant_state
        - end_effector_state
        - torque
        - active_constraints (with constraints)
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
        constraints: a `ConstrainedAccelerations` (systems/constrained_torque.py): the
            joint, velocity and torque limits kept by one QP per step whose tasks are the
            channels in priority order (needs `null_space`); adds the
            ``active_constraints`` output (active rows of each kind). None: today's law.
        disturbance_input: with `constraints`, a ``disturbance_estimate`` input (N,
            generalized forces, a disturbance observer's estimate at the sample): the solve
            keeps the limits for the torque M qdd + h - estimate that the observer's
            correction makes of its command, and the torque output is that corrected torque
            (docs/observer.md, "With constraints").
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
        constraints=None,
        disturbance_input: bool = False,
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
        self._X_TW = (X_WT if X_WT is not None else RigidTransform()).inverse()
        self._tool = self._tool_target_signal_port = None
        if tool_axis is not None:
            if not null_space or num_v < 5:
                raise ValueError(
                    "holding a tool axis (2 more outputs) needs the null-space redundancy and "
                    f"at least 5 joints; the arm has {num_v}"
                )
            self._tool = ToolAxisTask(
                plant,
                end_effector_frame,
                p_FE,
                tool_axis,
                self._X_TW,
                tool_target,
                tool_time_offset,
            )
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
        self._kinematics = TaskKinematicsCalculator(plant, end_effector_frame, p_FE, self._X_TW)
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
        self._constraints = constraints
        if constraints is not None and not null_space:
            raise ValueError("the constrained torque solve needs the null-space redundancy")
        if disturbance_input and constraints is None:
            raise ValueError("the disturbance input is the constrained solve's (constraints)")
        self._disturbance_port = (
            self.DeclareVectorInputPort("disturbance_estimate", num_v)
            if disturbance_input
            else None
        )
        if constraints is None:
            self._torque_port = self.DeclareVectorOutputPort(
                "torque",
                num_v,
                self._CalcNullSpaceTorque if null_space else self._CalcTorque,
            )
        else:
            self._constrained_cache = self.DeclareCacheEntry(
                description="constrained torque and active limits",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make((np.zeros(num_v), np.zeros(3))),
                    calc=self._CalcConstrainedCache,
                ),
            )
            self._torque_port = self.DeclareVectorOutputPort(
                "torque",
                num_v,
                lambda context, output: output.SetFromVector(
                    self._constrained_cache.Eval(context)[0]
                ),
                {self._constrained_cache.ticket()},
            )
            self._active_constraints_port = self.DeclareVectorOutputPort(
                "active_constraints",
                3,
                lambda context, output: output.SetFromVector(
                    self._constrained_cache.Eval(context)[1]
                ),
                {self._constrained_cache.ticket()},
            )
        if self._tool is not None:
            # The tool axis against the facet's target (systems/tool_orientation.py).
            self._orientation_command_port = self.DeclareVectorInputPort("orientation_command", 2)
            prerequisites = {self._kinematics_cache.ticket(), self._facet_port.ticket()}
            if self._tool.target.signal_size > 0:  # a target with its own signal (a blend)
                self._tool_target_signal_port = self.DeclareVectorInputPort(
                    "tool_target_signal", self._tool.target.signal_size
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
            zeros = (np.zeros(FACET_SIGNAL_SIZE), np.zeros(1), np.zeros(2), np.zeros(num_r))
            arguments = self._LawArguments(kinematics, zeros)
            FeedbackTorque(*arguments, kinematics.mass_matrix, kinematics.bias, kinematics.gravity)
            CommandedAccelerations(*arguments)
            at_rest = MidPeriodState(np.zeros(num_q + num_v), np.zeros(num_v), 0.0)
            self._MidPeriodTorque(plant_context.Clone(), at_rest, zeros)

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
    def _LawArguments(self, kin, commands) -> tuple:
        """(J, S, facet signal, v_transversal, v_tangential, Jdot v, v_redundant) from
        `commands` = (facet signal, v_transversal, v_tangential, v_redundant): the compiled
        `FeedbackTorque` solves [a; Q] (J qdd + Jdot v) = (v_transversal, v_tangential),
        S qdd = v_redundant for the torque (with M, C v and tau_g after them; it also returns
        D = [J; S], det D and ||D||_F for the rank check), `CommandedAccelerations` for qdd."""
        facet, transversal, tangential, redundant = commands
        jdv = kin.jacobian_dot_times_v
        return (kin.jacobian, self._selector, facet, transversal, tangential, jdv, redundant)

    def _MidPeriodTorque(self, plant_context, middle, commands):
        """The law from the model terms at the state `middle` (docs/sampled_data.md, eqs.
        (S3), (S4)); `plant_context` a scratch context."""
        terms = self._kinematics.CalcWorldDynamicsTerms(plant_context, middle)  # J, Jdot v in W
        return MidPeriodTorque(
            self._R_TW, terms[0], terms[1][:, 0], self._selector, *commands, *terms[2:]
        )

    def _CalcTorque(self, context, output):
        holder = self._kinematics_cache.Eval(context)
        kin = holder[1]
        commands = (
            self._facet_port.Eval(context),
            self._transversal_command_port.Eval(context),
            self._tangential_command_port.Eval(context),
            self._redundant_command_port.Eval(context),
        )
        period = self._sampling_period
        if period == 0:
            torque, _, decoupling, determinant, frobenius = FeedbackTorque(
                *self._LawArguments(kin, commands), kin.mass_matrix, kin.bias, kin.gravity
            )
            self._CheckRank(decoupling, context, kin, determinant, frobenius)
            output.SetFromVector(torque)
            return
        # Sampled data: the same law at the state predicted for mid-period under the
        # accelerations commanded at the sample; holder[2] is this context's scratch plant
        # context, holder[3] the arm state.
        accelerations, decoupling, determinant, frobenius = CommandedAccelerations(
            *self._LawArguments(kin, commands)
        )
        self._CheckRank(decoupling, context, kin, determinant, frobenius)
        middle = MidPeriodState(holder[3], accelerations, period)
        output.SetFromVector(self._MidPeriodTorque(holder[2], middle, commands))

    def _ToolAxisTerms(self, context, plant_context, delay: float = 0.0):
        """The tool axis terms at the plant context's state and the context's time + delay."""
        port = self._tool_target_signal_port
        signal = (self._facet_port if port is None else port).Eval(context)
        return self._tool.Terms(plant_context, signal, context.get_time(), delay)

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

    def _CheckRank(self, matrix, context, kin, determinant=None, frobenius=None):
        """Raises SingularConfigurationError if the smallest singular value of `matrix` (the
        decoupling matrix D = [J; S], given with det D and ||D||_F; else the null-space
        task's Jacobian) is below the bound. sigma_min >= |det D| / sigma_max^(n-1) and
        sigma_max <= ||D||_F: the cheap bound clears almost every step; the SVD runs only
        when it cannot."""
        if determinant is not None:
            n = matrix.shape[0]
            if abs(determinant) >= self._min_singular_value * frobenius ** (n - 1):
                return
        smallest = np.linalg.svd(matrix, compute_uv=False)[-1]
        what = "the task Jacobian" if determinant is None else "the decoupling matrix [J; S]"
        if smallest < self._min_singular_value:
            raise SingularConfigurationError(
                f"at t = {context.get_time():.4f} s {what} is singular: smallest singular "
                f"value {smallest:.3e} < {self._min_singular_value:.1e} at "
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

    def get_disturbance_estimate_input_port(self):
        """The observer's estimate the constrained solve keeps the limits with, or None
        (without ``disturbance_input``)."""
        return self._disturbance_port

    def get_active_constraints_output_port(self):
        """The active limit rows of each kind (`CONSTRAINT_KINDS`), or None without
        constraints."""
        return self._active_constraints_port if self._constraints is not None else None

    def get_tool_target_signal_input_port(self):
        """The tool target's own signal (a `FacetNormalBlend`'s), or None."""
        return self._tool_target_signal_port

    def has_tool_axis(self) -> bool:
        """Whether the tool axis is held (the orientation ports exist)."""
        return self._tool is not None
