"""The tool axis held along a target direction: two more feedback-linearized outputs.

A tool axis `axis` (a unit vector in the end-effector frame E) is held along a target
direction d (task frame). Three targets (`ToolTarget`):

* `FacetNormalTarget`: the selected facet's inward normal -a (it jumps at a switch);
* `SmoothedNormalTarget`: the inward normal of the polytope smoothed over a length L: the
  normalized gradient of the soft maximum of the facet planes

      phi(y) = L log sum_i exp((a_i . y + b_i) / L),   d_0 = -grad phi / |grad phi|,

  a C-infinity field; on a facet, farther than s from its ridges, it is that facet's normal to
  within ~exp(-s / L) rad, so it turns from one normal to the next across a band ~ 4 L wide
  around a ridge, and on a finely faceted part (the 12000-facet sphere) it is the normal
  averaged over the nearby facets (the weights are a von Mises-Fisher kernel on a sphere);
* `FixedDirectionTarget`: a constant direction (a vertical drill, a camera).

Facet and smoothed targets may lean by `tilt` (rad) towards `h`, a task-frame direction
projected onto the plane normal to d_0 (spray guns, milling leads). With

    b_1 = (h x d_0) / |h x d_0|,   e = d_0 x b_1,   d = cos(tilt) d_0 + sin(tilt) e,
    b_2 = d x b_1,

(b_1, b_2) is an orthonormal basis of the plane normal to d (h also fixes the angles' frame;
it must not come near d_0: `ToolTargetError`). `TransportedNormalTarget` instead carries the
frame with the target by parallel transport (h normal to d, kept by `FacetNormalBlend`), so
no fixed direction is ever met: b_1 = h x d, b_2 = h. The two outputs and the
law that holds them: `tool_axis_task` (docs/arms.md, "The tool axis"). Everything here is
in the task frame.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from polystab_drake.geometry.vectors import Cross
from polystab_drake.systems._kernels import SoftMaxPlaneMoments, ToolFrame
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE

ORIENTATION_STATE_SIZE = 4
"""(theta_1, theta_2, theta_1', theta_2')."""

MIN_HELPER_SINE = np.sin(np.radians(15.0))
"""|h x d_0| below this: the angles' frame is too close to singular (`ToolTargetError`)."""

_NOT_STARTED = -1e300
"""t_s of a blend that has not started (or has long finished)."""

_SOFTMAX_CUTOFF = 40.0
"""Planes more than 40 L below the maximum get weight < 4e-18 and are left out."""


class ToolTargetError(RuntimeError):
    """The tool target cannot be formed (a helper direction along the target, a smoothed
    normal that vanishes)."""


class TargetDirection(NamedTuple):
    """d_0 (task frame, unit) and its time derivatives: d_0' = `rate`, d_0'' = `linear` yddot
    + `constant` (a moving target depends on the end-effector acceleration)."""

    direction: np.ndarray  # (3,)
    rate: np.ndarray  # (3,)
    linear: np.ndarray  # (3, 3)
    constant: np.ndarray  # (3,)


def CrossRows(a, rows) -> np.ndarray:
    """a x r_k for each row r_k of `rows` (K, 3)."""
    return np.array([Cross(a, row) for row in rows])


def HelperDirection(direction) -> np.ndarray:
    """The task-frame axis to fix the angles' frame for a target `direction`: z if the target
    is more than 45 degrees from it (most parts' sides and fronts), else y, else x."""
    direction = np.abs(np.asarray(direction, dtype=float))
    for axis in (2, 1, 0):
        if direction[axis] < np.cos(np.pi / 4):
            return np.eye(3)[axis]
    return np.eye(3)[int(np.argmin(direction))]  # unreachable for a unit direction


class ToolTarget:
    """A target direction for the tool axis, with the tilt and the helper direction h."""

    moving = False
    """Whether the target moves with the end-effector (its derivatives are not zero)."""

    def __init__(self, tilt: float = 0.0, helper=None):
        self.tilt = float(tilt)
        self.helper = None if helper is None else _Unit(helper, "the helper direction")

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        raise NotImplementedError

    signal_size = 0
    """The size of the target's own input signal (0: it reads the facet signal)."""

    def StartDirection(self, y, facet_signal=None) -> np.ndarray:
        """d at y at rest (task frame), on the facet of `facet_signal` (for the per-facet
        targets); h, if not given, is first set by `HelperDirection` from d_0 there."""
        direction = self.StartTargetDirection(np.asarray(y, dtype=float), facet_signal)
        if self.helper is None:
            self.helper = HelperDirection(direction.direction)
        return self.Frame(direction)[0]

    def StartTargetDirection(self, y, facet_signal) -> TargetDirection:
        return self.Direction(y, np.zeros(3), self.RestSignal(facet_signal))

    def RestSignal(self, facet_signal) -> np.ndarray:
        """The target's input signal when it rests on the facet of `facet_signal`."""
        return facet_signal

    def TargetFrame(self, target: TargetDirection, signal, t: float):
        """(d, c, c', c'') of `Frame` for the direction `target` the target's `signal` gave at
        time t (a transported frame also reads its helper from the signal)."""
        return self.Frame(target)

    def Frame(self, target: TargetDirection):
        """(d, c, c', c'') with c = (c_1, c_2) (2, 3), c' (2, 3) and c'' (2, 3, K): c''[k][:, 0]
        at yddot = 0 and, for a target moving with the end-effector (`moving`, K = 4),
        c''[k][:, 1 + j] at yddot = e_j (c'' is affine in yddot); K = 1 otherwise."""
        d0, d0_dot = target.direction, target.rate
        d0_ddot = target.constant.reshape(3, 1)
        if self.moving:
            d0_ddot = np.column_stack([target.constant, target.constant[:, None] + target.linear])
        sine = float(np.linalg.norm(Cross(self.helper, d0)))
        if sine < MIN_HELPER_SINE:
            raise ToolTargetError(
                f"the tool target {np.round(d0, 4).tolist()} came within "
                f"{np.degrees(np.arcsin(min(sine, 1.0))):.1f} degrees of the helper direction "
                f"{self.helper.tolist()} that fixes the angles' frame (tilt_towards): give "
                f"tool_orientation.tilt_towards a direction far from the targets, or "
                f"tool_orientation.angles_frame: transported"
            )
        return ToolFrame(d0, d0_dot, d0_ddot, self.helper, self.tilt)


def _Unit(vector, what: str) -> np.ndarray:
    vector = np.asarray(vector, dtype=float).reshape(3)
    norm = float(np.linalg.norm(vector))
    if not np.isfinite(norm) or norm < 1e-9:
        raise ValueError(f"{what} must be a non-zero finite 3-vector, got {vector.tolist()}")
    return vector / norm


_ZERO_3x3 = np.zeros((3, 3))
_STILL = (np.zeros(3), _ZERO_3x3, np.zeros(3))


class FacetNormalTarget(ToolTarget):
    """The selected facet's inward normal (the facet signal's a, negated)."""

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        return TargetDirection(-np.asarray(signal[1:4], dtype=float), *_STILL)


class FixedDirectionTarget(ToolTarget):
    """A constant task-frame direction."""

    def __init__(self, direction, helper=None):
        self.direction = _Unit(direction, "the target direction")
        super().__init__(0.0, HelperDirection(self.direction) if helper is None else helper)

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        return TargetDirection(self.direction, *_STILL)


BLEND_SIGNAL_SIZE = 8
"""(d_s, d_j, t_s, T_b): a blend from d_s to d_j starting at t_s over T_b seconds."""


def _Quintic(tau: float) -> tuple[float, float, float]:
    """sigma(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 and its first two derivatives: 0 to 1 with
    zero rate and acceleration at both ends."""
    return (
        tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2),
        30.0 * tau**2 * (1.0 - tau) ** 2,
        60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
    )


def BlendDirection(signal, t: float) -> TargetDirection:
    """The blended target at time t: the great-circle turn from d_s to d_j by the angle
    phi sigma((t - t_s) / T_b) (`_Quintic`), so d_0' and d_0'' are continuous and bounded:
    peak rate 1.875 phi / T_b, peak acceleration 5.77 phi / T_b^2."""
    signal = np.asarray(signal, dtype=float)
    d_s, d_j = signal[:3], signal[3:6]
    t_s, duration = float(signal[6]), float(signal[7])
    tau = (t - t_s) / duration if duration > 0 else 1.0
    cosine = min(1.0, max(-1.0, float(d_s @ d_j)))
    if tau >= 1.0 or cosine > 1.0 - 1e-15:
        return TargetDirection(d_j.copy(), *_STILL)
    if tau <= 0.0:
        return TargetDirection(d_s.copy(), *_STILL)
    w = d_j - cosine * d_s
    norm = math.sqrt(float(w @ w))
    if norm < 1e-9:
        raise ToolTargetError(
            f"cannot blend the tool target between opposite directions {d_s.tolist()} and "
            f"{d_j.tolist()}"
        )
    w /= norm
    phi = math.acos(cosine)
    sigma, sigma_dot, sigma_ddot = _Quintic(tau)
    angle, rate, acceleration = (
        phi * sigma,
        phi * sigma_dot / duration,
        phi * sigma_ddot / duration**2,
    )
    cos, sin = math.cos(angle), math.sin(angle)
    d = cos * d_s + sin * w
    e = cos * w - sin * d_s
    return TargetDirection(d, rate * e, _ZERO_3x3, acceleration * e - rate**2 * d)


def RestingBlend(facet_signal, duration: float = 1.0) -> np.ndarray:
    """The blend signal of a target at rest on the facet of `facet_signal` (no blend
    started: d_s = d_j = its inward normal)."""
    normal = -np.asarray(facet_signal[1:4], dtype=float)
    return np.concatenate([normal, normal, [_NOT_STARTED, duration]])


class BlendedNormalTarget(ToolTarget):
    """The selected facet's inward normal, reached after each switch by a smooth turn of
    `FacetNormalBlend`'s (its signal is this target's input)."""

    signal_size = BLEND_SIGNAL_SIZE

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        return BlendDirection(signal, t)

    def RestSignal(self, facet_signal) -> np.ndarray:
        return RestingBlend(facet_signal)


class FacetNormalBlend(LeafSystem):
    """The blended target of a per-facet tool target, as a signal.

    .. pydrake_system::

        name: FacetNormalBlend
        input_ports:
        - facet
        output_ports:
        - blend

    Input ``facet`` (the facet signal), output ``blend`` (`BLEND_SIGNAL_SIZE`): every
    `period` seconds, if the facet changed, a new blend from the current target to the new
    facet's inward normal over `blend_time` seconds starts (a switch during a blend starts
    from where that blend is, so the target never jumps).

    State (d_s, d_j, t_s, T_b, facet); until its first update it passes the input facet's
    normal through (so it needs no initialization order against the selector).

    With `transport`, the state and the output also carry h_s, the angles' frame at d_s
    (`TRANSPORT_SIGNAL_SIZE` outputs): the frame is carried with the target by parallel
    transport (each blend's great-circle rotation applied to it, `TransportedHelper`), so it
    never meets a fixed direction."""

    def __init__(self, period: float, blend_time: float, transport: bool = False):
        super().__init__()
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"the blend's update period must be > 0 s, got {period}")
        if not (np.isfinite(blend_time) and blend_time >= 0):
            raise ValueError(f"the blend time must be >= 0 s, got {blend_time}")
        self.blend_time = float(blend_time)
        self.transport = bool(transport)
        self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
        initial = np.concatenate([np.zeros(6), [_NOT_STARTED, self.blend_time, -1.0]])
        if self.transport:
            initial = np.concatenate([initial, np.zeros(3)])
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicUnrestrictedUpdateEvent(float(period), 0.0, self._Update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Update)
        size = TRANSPORT_SIGNAL_SIZE if self.transport else BLEND_SIGNAL_SIZE
        self._blend_port = self.DeclareVectorOutputPort("blend", size, self._Calc)

    def _Resting(self, facet) -> np.ndarray:
        if self.transport:
            return RestingTransport(facet, self.blend_time)
        return RestingBlend(facet, self.blend_time)

    def _Calc(self, context, output):
        x = context.get_discrete_state(self._state_index).value()
        if x[8] < 0:  # before the first update: the input facet's normal, at rest
            output.SetFromVector(self._Resting(self._facet_port.Eval(context)))
        elif self.transport:
            output.SetFromVector(np.concatenate([x[:8], x[9:12]]))
        else:
            output.SetFromVector(x[:8])

    def _Update(self, context, state):
        x = context.get_discrete_state(self._state_index).value()
        facet = self._facet_port.Eval(context)
        if x[8] >= 0 and int(facet[0]) == int(x[8]):
            return EventStatus.DidNothing()
        if x[8] < 0:
            rest = self._Resting(facet)
            new = np.concatenate([rest[:8], [facet[0]], rest[8:]])
        else:
            t = context.get_time()
            now = BlendDirection(x[:8], t).direction
            normal = -np.asarray(facet[1:4], dtype=float)
            new = np.concatenate([now, normal, [t, self.blend_time, facet[0]]])
            if self.transport:  # the frame where the target is now, carried into the next turn
                new = np.concatenate(
                    [new, TransportedHelper(np.concatenate([x[:8], x[9:12]]), t)[0]]
                )
        state.get_mutable_discrete_state(self._state_index).SetFromVector(new)
        return EventStatus.Succeeded()

    def get_facet_input_port(self):
        return self._facet_port

    def get_blend_output_port(self):
        return self._blend_port


TRANSPORT_SIGNAL_SIZE = BLEND_SIGNAL_SIZE + 3
"""(d_s, d_j, t_s, T_b, h_s): a blend and the angles' frame h_s (unit, normal to d_s) at d_s."""


def StartHelper(direction) -> np.ndarray:
    """A unit vector normal to `direction`: the task-frame axis least along it, projected."""
    direction = np.asarray(direction, dtype=float)
    axis = np.eye(3)[int(np.argmin(np.abs(direction)))]
    h = axis - (axis @ direction) * direction
    return h / np.linalg.norm(h)


def RestingTransport(facet_signal, duration: float = 1.0) -> np.ndarray:
    """`RestingBlend` with the frame `StartHelper` of the facet's inward normal."""
    blend = RestingBlend(facet_signal, duration)
    return np.concatenate([blend, StartHelper(blend[:3])])


def _Rotate(vector, axis, cos: float, sin: float) -> np.ndarray:
    """Rodrigues: `vector` turned about the unit `axis` by the angle of (cos, sin)."""
    return cos * vector + sin * Cross(axis, vector) + (1.0 - cos) * (axis @ vector) * axis


def TransportedHelper(signal, t: float):
    """(h, h', h'') at time t: h_s carried along the blend of `signal` (`TRANSPORT_SIGNAL_SIZE`)
    by parallel transport. A blend turns d_s about the pole n = d_s x w of its great circle by
    the angle psi(t) = phi sigma(tau) (`BlendDirection`); parallel transport along a great
    circle is the same rotation, so h = R(n, psi) h_s stays a unit vector normal to d, with
    h' = psi' n x h and h'' = psi'' n x h + psi'^2 n x (n x h). After the blend, h is h_s
    turned by phi (still); before it, h_s."""
    signal = np.asarray(signal, dtype=float)
    d_s, d_j, h_s = signal[:3], signal[3:6], signal[8:11]
    t_s, duration = float(signal[6]), float(signal[7])
    tau = (t - t_s) / duration if duration > 0 else 1.0
    cosine = min(1.0, max(-1.0, float(d_s @ d_j)))
    zero = np.zeros(3)
    if tau <= 0.0 or cosine > 1.0 - 1e-15:
        return h_s.copy(), zero, zero
    w = d_j - cosine * d_s
    norm = math.sqrt(float(w @ w))
    if norm < 1e-9:  # opposite (a jump only): the half turn about h_s keeps h_s
        return h_s.copy(), zero, zero
    n = Cross(d_s, w / norm)
    phi = math.acos(cosine)
    if tau >= 1.0:
        return _Rotate(h_s, n, cosine, math.sin(phi)), zero, zero
    sigma, sigma_dot, sigma_ddot = _Quintic(tau)
    angle, rate, acceleration = (
        phi * sigma,
        phi * sigma_dot / duration,
        phi * sigma_ddot / duration**2,
    )
    h = _Rotate(h_s, n, math.cos(angle), math.sin(angle))
    n_h = Cross(n, h)
    return h, rate * n_h, acceleration * n_h + rate**2 * Cross(n, n_h)


class TransportedNormalTarget(ToolTarget):
    """The selected facet's inward normal, blended after each switch (`FacetNormalBlend`
    with `transport`, or jumping for a blend time of 0), with the angles' frame carried along
    by parallel transport instead of fixed by a helper direction: h (unit, normal to d) from
    the signal (`TransportedHelper`), b_1 = h x d, b_2 = d x b_1 = h, so

        theta_1 = h . u,   theta_2 = (d x h) . u,

    c = (h, d x h), c' = (h', d' x h + d x h'), c'' = (h'', d'' x h + 2 d' x h' + d x h'');
    the law stays exactly linear in the two angles (the frame's rate and acceleration enter
    the bias as the target's do). No tilt (a tilt needs a direction to lean towards)."""

    signal_size = TRANSPORT_SIGNAL_SIZE

    def __init__(self):
        super().__init__(0.0, None)

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        return BlendDirection(np.asarray(signal, dtype=float)[:BLEND_SIGNAL_SIZE], t)

    def RestSignal(self, facet_signal) -> np.ndarray:
        return RestingTransport(facet_signal)

    def StartDirection(self, y, facet_signal=None) -> np.ndarray:
        return self.StartTargetDirection(np.asarray(y, dtype=float), facet_signal).direction

    def TargetFrame(self, target: TargetDirection, signal, t: float):
        d, d_dot, d_ddot = target.direction, target.rate, target.constant
        h, h_dot, h_ddot = TransportedHelper(signal, t)
        c = np.array([h, Cross(d, h)])
        c_dot = np.array([h_dot, Cross(d_dot, h) + Cross(d, h_dot)])
        c_ddot = np.array(
            [h_ddot, Cross(d_ddot, h) + 2.0 * Cross(d_dot, h_dot) + Cross(d, h_ddot)]
        )
        return d, c, c_dot, c_ddot[:, :, None]


class SmoothedNormalTarget(ToolTarget):
    """The polytope's inward normal smoothed over `length` (m): -grad phi / |grad phi| of the
    soft maximum phi of the facet planes a_i . y + b_i <= 0 (the module docstring)."""

    moving = True

    def __init__(self, normals, offsets, length: float, tilt: float = 0.0, helper=None):
        if not (np.isfinite(length) and length > 0):
            raise ValueError(f"the smoothing length must be > 0 m, got {length}")
        self.normals = np.ascontiguousarray(normals, dtype=float)
        self.offsets = np.ascontiguousarray(offsets, dtype=float)
        self.length = float(length)
        super().__init__(tilt, helper)

    def _Moments(self, y, y_dot):
        """`SoftMaxPlaneMoments` at (y, ydot): (g, S, T, planes counted)."""
        return SoftMaxPlaneMoments(
            self.normals,
            self.offsets,
            np.ascontiguousarray(y, dtype=float),
            np.ascontiguousarray(y_dot, dtype=float),
            self.length,
            _SOFTMAX_CUTOFF,
        )

    def PlanesCounted(self, y) -> int:
        """How many planes the soft maximum counts at y (within 40 L of the top one)."""
        return int(self._Moments(y, np.zeros(3))[3])

    def Normal(self, y) -> np.ndarray:
        """The smoothed outward normal at y (task frame, unit)."""
        g = self._Moments(y, np.zeros(3))[0]
        return g / np.linalg.norm(g)

    def Direction(self, y, y_dot, signal, t: float = 0.0) -> TargetDirection:
        L = self.length
        y_dot = np.asarray(y_dot, dtype=float)
        # one compiled pass: g = sum w a, S = sum w a a^T, T = sum w a (a . ydot)^2
        g, S, T, _ = self._Moments(y, y_dot)
        g_v = g @ y_dot
        H = (S - np.outer(g, g)) / L  # Hessian of phi
        g_dot = H @ y_dot
        # sum w_i' a_i (a_i . ydot), w_i' = w_i (a_i . ydot - g . ydot) / L
        weighted = (T - g_v * (S @ y_dot)) / L
        H_dot_v = (weighted - g_dot * g_v - g * (g_dot @ y_dot)) / L
        # m = -g; m'' = -(H yddot + H_dot_v)
        r = float(np.linalg.norm(g))
        if r < 0.1:
            raise ToolTargetError(
                f"the smoothed normal vanishes at y = {np.round(y, 4).tolist()} (|grad phi| = "
                f"{r:.3f}): opposite facets weigh alike; the end-effector is deep inside a thin "
                f"part or the smoothing length is too large"
            )
        d0 = -g / r
        m_dot = -g_dot
        d0_dot = (m_dot - d0 * (d0 @ m_dot)) / r
        projector = np.eye(3) - np.outer(d0, d0)
        linear = -(projector @ H) / r
        constant = (-(projector @ H_dot_v) - 2.0 * (d0 @ m_dot) * d0_dot) / r - d0 * (
            d0_dot @ d0_dot
        )
        return TargetDirection(d0, d0_dot, linear, constant)
