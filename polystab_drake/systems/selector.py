"""The switching facet selector: thesis Algorithms 3.2.1 and 3.2.3, Lemma 3.2.2.

Every `period` seconds the selector decides which facet the feedback linearization
stabilizes, from the end-effector state (y, ydot) in the task frame:

1. Dwell (Algorithm 3.2.1): no switch within ``dwell_time`` (t_d) of the last one.
2. Far from the surface (every coarse distance |a_i y + b_i| > ``epsilon``): the facet that
   holds the closest point of P (geometry method "exact", or thesis B.1.1 "projection" /
   B.2.1 "qp", from the scenario).
3. Near the surface (Algorithm 3.2.3): J = the facets within ``epsilon`` (point-to-facet
   distance). If ydot is restricted to P (Lemma 3.2.2: a_j ydot <= 0 for all j in J) the
   facet with the smallest transversal state ||(a_j ydot, a_j y + b_j)||, else the largest
   among the facets ydot leaves through; ties to the lowest index. (If J is empty, close
   to a facet's plane but not to its polygon, the closest-point rule of 2 applies.)

The ridge score. The thesis prints the score as ||(Q_j ydot, a_j y + b_j)|| but its text
(section 3.2.2) chooses "the facet where the transversal states are the smallest / largest",
and only the transversal states (xi1, xi2) = (a_j y + b_j, a_j ydot) make the rule work: a
point on the top of a cube sliding towards the side's ridge has transversal states ~0 on the
top and (-s, |ydot|) on the side, so "largest" switches to the side it is heading for, and a
point sliding off the ridge onto the top keeps the top ("smallest"). With the printed
Q_j ydot both cases pick the wrong facet (the tangential speed is largest on the facet being
left). In the unrestricted case the "largest" is taken over the facets that ydot leaves
through (a_j ydot > 0): a facet the point is moving away from (a_j ydot < 0) has a large
transversal state too, but its plane is behind the motion; choosing it (which the printed
max over all of J does) sends the point back where it came from (measured in
cube_damped_push: a switch back to the side facet one dwell after the push lifted the point
onto the top). ``ridge_score="transversal"`` (default) uses (xi2_j, xi1_j) with that
restriction; ``"printed"`` the formula as printed, max over all of J, for comparison.

Anti-chattering rule (hysteresis). The dwell time only limits the switching rate: a point
parked on a ridge has near-equal scores on both facets and, without more, switches at every
dwell period. The selector therefore keeps its current facet c unless the candidate is
better by a margin:

- near (c in J): switch to the candidate k only if its score beats c's by more than
  ``hysteresis`` (h): s_k < s_c - h in the restricted case, s_k > s_c + h otherwise;
- the velocity test of Lemma 3.2.2 is decisive only beyond ``hysteresis_speed`` (v_h):
  ydot leaves through facet j if a_j ydot > v_h, or if y is already outside j's plane by
  more than h (slow creep off a ridge, which light damping lets run for centimetres, and
  rest beyond it are still corrected); so a point at rest on or near a ridge, where
  velocities are tiny and of random sign, takes the "smallest" branch and keeps its facet;
- far: keep c while its distance is within h of the closest facet's (ties on a ridge seen
  from outside keep the current facet).

Settling on the surface. The hysteresis also holds a point that comes to rest just past a
ridge on the extension of its facet's plane, off the surface by up to h (measured: 0.26 mm on
the 1200-facet sphere). So when the motion is slow (|ydot| < v_h), once the dwell has passed
and the rule above keeps the facet, the selector checks the closest point c of P
(`Polytope.nearest_facet`): if y is outside P by more than ``settle_tolerance`` and the current
facet does not hold c (a_c c + b_c < -settle_tolerance), it switches to the facet that does,
whose plane the point then settles on. Where the current facet holds c (a point held just
past a ridge whose planes meet at 90 degrees or less, as the cube's: c is on the ridge, held
by both facets) it keeps the facet, so a point parked on an edge still does not chatter.

With h > 0 a point parked on a ridge, whose scores converge together, stops switching after
its transient: the count is bounded, not proportional to the parking time (measured on the
cube, held by a target 0.5 mm beyond a ridge: 2 switches in 15 s, against 73 with
h = v_h = 0, which switches the hysteresis off and leaves the rule above). A tangential
target farther than h outside P makes the facets' controllers disagree; the selector then
alternates (at most once per dwell) and holds the point within about that distance.

Cost. Every geometric question goes to the polytope's facet index (`Polytope.locator`, the
compiled `FacetLocator`): the update first asks it for J, the facets within epsilon of y (one
pass over its facet tree, O(log M + |J|)); if the current facet c is in J (the common case
while sliding along the surface), d_min <= epsilon for sure, the coarse test is skipped, and
Algorithm 3.2.3 with the hysteresis rule runs on J, J and the rule in one compiled call
(`NearFacetChoiceOnIndex`).
Otherwise J comes from the index from scratch and, when it is empty (every facet farther
than epsilon: Algorithm 3.2.1's coarse test would have sent the point to the same place, or
found a plane but no polygon within epsilon), the index's nearest facets decide
(`_LocateNearestFacets`); when it is not, the same compiled rule decides on it
(`NearFacetChoice`; `ChooseOnRidge` is that rule without hysteresis, for tests and plots).
With the thesis's distance methods ("projection", "qp") the O(M) coarse test of Algorithm
3.2.1 screens first, as printed.

Non-convex parts. On a `MeshPart` (a CAD mesh with concave ridges, or an open surface) J
comes from the part's triangle tree and the rule first looks at the facets of J that rise in
front of the current one (across a concave ridge): one that y approaches or has passed into
is taken before the ridge, the plane the straight motion crosses first; the rest of J goes
to the rule above (`_MeshSelectFacet`, `_kernels.RisingChoice`; derived and measured in
docs/nonconvex.md). Convex parts never take this path.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem

from polystab_drake.geometry.locator import TIE_TOLERANCE
from polystab_drake.geometry.mesh_part import MeshPart
from polystab_drake.geometry.polytope import METHODS as DISTANCE_METHODS
from polystab_drake.parameters import RIDGE_SCORES
from polystab_drake.systems._kernels import (
    NearFacetChoice,
    NearFacetChoiceOnIndex,
    RidgeRule,
    RisingChoice,
)
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE, PackPolytopeFacets

# Discrete state layout.
FACET_INDEX = 0
LAST_SWITCH_TIME = 1
SWITCH_COUNT = 2
SELECTOR_STATE_SIZE = 3

# An update that keeps the facet reports "did nothing": the simulator then leaves the context
# alone (applying an unrestricted update invalidates every cached value of the diagram,
# so the feedback linearization's outputs were computed twice per step).
_DID_NOTHING = EventStatus.DidNothing()
_SUCCEEDED = EventStatus.Succeeded()

# "No switch yet": far enough in the past that the dwell test always passes.
NEVER = -1e9
# Settling on the surface (module docstring): off P by more than this, the selector moves to
# the facet holding the closest point when the current one does not hold it (m).
SETTLE_TOLERANCE = 1e-5


def RidgeNeighbours(part) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(start (M + 1,), facet, concave) of a `MeshPart`'s ridges by facet: facet c's
    neighbours are facet[start[c]:start[c + 1]], concave where the ridge is (the tables of
    `_kernels.RisingChoice`)."""
    pairs = np.asarray(part.ridge_facets, dtype=np.int64).reshape(-1, 2)
    concave = ~np.asarray(part.ridge_convex, dtype=bool)
    both = np.concatenate([pairs, pairs[:, ::-1]])
    flags = np.concatenate([concave, concave])
    order = np.lexsort((both[:, 1], both[:, 0]))
    start = np.searchsorted(both[order, 0], np.arange(part.num_facets + 1)).astype(np.int64)
    return start, np.ascontiguousarray(both[order, 1]), np.ascontiguousarray(flags[order])


class RidgeChoice(NamedTuple):
    """The outcome of Algorithm 3.2.3 on the facets J."""

    facet: int
    restricted: bool  # Lemma 3.2.2 (with the speed threshold)
    scores: np.ndarray  # score of each facet of J, in J's order


def ChooseOnRidge(
    normals: np.ndarray,
    offsets: np.ndarray,
    tangent_bases: np.ndarray,
    facets,
    y,
    ydot,
    *,
    restricted_speed: float = 0.0,
    plane_margin: float | None = None,
    ridge_score: str = "transversal",
) -> RidgeChoice:
    """Algorithm 3.2.3 on the facets J (`facets`, ascending) without hysteresis: the
    compiled rule the selector runs (`_kernels.RidgeRule`), for tests and plots.

    ydot leaves through facet j if a_j ydot > `restricted_speed`, or (with `plane_margin`)
    if y is outside j's plane by more than `plane_margin`; ydot is restricted to P (Lemma
    3.2.2) if it leaves through no facet of J (`restricted_speed` 0 and no margin is the
    lemma exactly); then the smallest score wins, else the largest (with
    ``ridge_score="transversal"``, the largest among the facets ydot leaves through); ties
    (`TIE_TOLERANCE`) go to the lowest index.
    """
    facets = np.ascontiguousarray(facets, dtype=np.int64)
    if len(facets) == 0:
        raise ValueError("ChooseOnRidge needs at least one facet")
    slot, restricted, scores = RidgeRule(
        np.ascontiguousarray(y, dtype=float),
        np.ascontiguousarray(ydot, dtype=float),
        facets,
        float(restricted_speed),
        np.inf if plane_margin is None else float(plane_margin),
        ridge_score == "printed",
        np.ascontiguousarray(normals, dtype=float),
        np.ascontiguousarray(offsets, dtype=float),
        np.ascontiguousarray(tangent_bases, dtype=float),
    )
    return RidgeChoice(int(facets[slot]), bool(restricted), scores)


class FacetSelector(LeafSystem):
    """Selects the facet to stabilize (Algorithm 3.2.1 with 3.2.3 near ridges).

    .. pydrake_system::

        name: FacetSelector
        input_ports:
        - end_effector_state
        output_ports:
        - facet
        - switch_count

    ``end_effector_state`` is (y, ydot) in the task frame (6). The discrete state is
    [facet, last_switch_time, switch_count]; it is set at initialization to the facet of
    the initial state (Algorithm 3.2.1 without dwell or hysteresis) and updated every
    `period` seconds. ``facet`` (the 11-number signal of `facet_signal`) depends on the
    discrete state only, so the loop selector -> feedback linearization -> selector is not
    algebraic. See the module docstring for the rule and its parameters.

    Args:
        polytope: the `Polytope` (task frame).
        period: update period (s), normally the control period.
        dwell_time: t_d (s), at least `period`.
        epsilon: the near-surface tolerance (m).
        hysteresis: margin h of the anti-chattering rule (m; m/s in the ridge score).
        hysteresis_speed: v_h (m/s): outward speeds up to this count as restricted.
        distance_method: "exact", "projection" (B.1.1) or "qp" (B.2.1), far from P.
        ridge_score: "transversal" (default) or "printed" (see the module docstring).
    """

    def __init__(
        self,
        polytope,
        *,
        period: float,
        dwell_time: float = 0.15,
        epsilon: float = 0.01,
        hysteresis: float = 0.001,
        hysteresis_speed: float = 0.005,
        distance_method: str = "exact",
        ridge_score: str = "transversal",
    ):
        super().__init__()
        if not period > 0:
            raise ValueError(f"selector period must be positive, got {period}")
        if not dwell_time >= period:
            raise ValueError(f"dwell_time {dwell_time} must be at least the period {period}")
        if not epsilon > 0:
            raise ValueError(f"epsilon must be positive, got {epsilon}")
        if not (hysteresis >= 0 and hysteresis_speed >= 0):
            raise ValueError(
                f"hysteresis and hysteresis_speed must be >= 0, got {hysteresis}, "
                f"{hysteresis_speed}"
            )
        if distance_method not in DISTANCE_METHODS:
            raise ValueError(f"distance_method must be one of {DISTANCE_METHODS}")
        if ridge_score not in RIDGE_SCORES:
            raise ValueError(f"ridge_score must be one of {RIDGE_SCORES}")
        self._polytope = polytope
        self.period = float(period)
        self.dwell_time = float(dwell_time)
        self.epsilon = float(epsilon)
        self.hysteresis = float(hysteresis)
        self.hysteresis_speed = float(hysteresis_speed)
        self.distance_method = distance_method
        self.ridge_score = ridge_score

        # Read-only tables (never written after construction).
        self._normals = np.ascontiguousarray(polytope.normals, dtype=float)
        self._offsets = np.ascontiguousarray(polytope.offsets, dtype=float)
        self._tangent_bases = np.ascontiguousarray(polytope.tangent_bases, dtype=float)
        # The compiled rule's parameters (`NearFacetChoice`, after y, ydot, current and J).
        printed = self.ridge_score == "printed"
        tables = (self._normals, self._offsets, self._tangent_bases)
        self._rule = (self.hysteresis, self.hysteresis_speed, printed, *tables)
        self._signals = PackPolytopeFacets(polytope)
        # A non-convex part (`MeshPart`) is answered by its triangle tree, with the concave
        # ridges' rule (`_MeshSelectFacet`); a convex one by its facet index.
        self._mesh = None
        self._into_tolerance = self.hysteresis / 10  # into a rising facet (docs/nonconvex.md)
        if not isinstance(polytope, MeshPart):
            self._BuildIndex(polytope)
        else:
            self._index = None
            centroids = np.ascontiguousarray(polytope.facet_centroids, dtype=float)
            self._mesh = (self._normals, self._offsets, centroids, *RidgeNeighbours(polytope))
            self._MeshSelectFacet(np.array(polytope.facet_centroids[0]), np.zeros(3), 0)

        self._end_effector_state_port = self.DeclareVectorInputPort("end_effector_state", 6)
        initial = np.array([0.0, NEVER, 0.0])
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclareInitializationUnrestrictedUpdateEvent(self._Initialize)
        self.DeclarePeriodicUnrestrictedUpdateEvent(self.period, 0.0, self._Update)
        self.DeclareForcedUnrestrictedUpdateEvent(self._Update)  # for benchmarks and tests
        self._facet_port = self.DeclareVectorOutputPort(
            "facet", FACET_SIGNAL_SIZE, self._CalcFacet, prerequisites_of_calc={self.xd_ticket()}
        )
        self._switch_count_port = self.DeclareVectorOutputPort(
            "switch_count",
            1,
            lambda context, output: output.SetAtIndex(0, self.GetSwitchCount(context)),
            prerequisites_of_calc={self.xd_ticket()},
        )

    def _BuildIndex(self, polytope) -> None:
        """The facet index, built now (diagram construction), not in the simulator's
        initialization event, which the run's wall time includes; a first query and a first
        near choice load the compiled kernels (10-20 ms each, with the argument types of a
        run: numba specializes on layout and writability)."""
        self._index = polytope.locator
        self._index_data = self._index.compiled_data
        centroid = np.array(polytope.facet_centroids[0])
        self._NearChoice(centroid, np.zeros(3), 0)
        self._RidgeChoice(centroid, np.zeros(3), np.zeros(1, dtype=np.int64), 0)
        polytope.nearest_facet(centroid)

    # -- events ------------------------------------------------------------------------------
    def _Initialize(self, context, state):
        y, ydot = self._ReadEndEffector(context)
        vector = state.get_mutable_discrete_state(self._state_index)
        vector.SetFromVector([self.SelectFacet(y, ydot, None), NEVER, 0.0])

    def _Update(self, context, state):
        current = context.get_discrete_state(self._state_index).value()
        facet, last_switch, count = int(current[FACET_INDEX]), current[1], current[2]
        t = context.get_time()
        # Algorithm 3.2.1, line 1 (with a rounding allowance so t_d = k periods is exact).
        if t - last_switch < self.dwell_time - 1e-9:
            return _DID_NOTHING
        y, ydot = self._ReadEndEffector(context)
        chosen = self.SelectFacet(y, ydot, facet)
        if chosen == facet and ydot @ ydot < self.hysteresis_speed**2:
            chosen = self._SettleOnSurface(y, facet)
        if chosen == facet:
            return _DID_NOTHING
        state.get_mutable_discrete_state(self._state_index).SetFromVector([chosen, t, count + 1])
        return _SUCCEEDED

    def _SettleOnSurface(self, y, current: int) -> int:
        """The facet holding the closest point of P if y is off P and `current` does not
        hold it, else `current` (see "Settling on the surface" in the module docstring)."""
        if self._mesh is not None:
            return self._MeshSettle(y, current)
        nearest, signed, closest = self._polytope.nearest_facet(y, current)
        if nearest == current or signed <= SETTLE_TOLERANCE:
            return current
        if self._normals[current] @ closest + self._offsets[current] >= -SETTLE_TOLERANCE:
            return current
        return int(nearest)

    def _MeshSettle(self, y, current: int) -> int:
        """`_SettleOnSurface` on a non-convex part: into the material by more than
        `SETTLE_TOLERANCE`, the facet rising in front of `current` that y is deepest
        behind; off the part by more than that, the facet holding the closest point whose
        plane y is farthest outside, when that is farther than the current facet's (a point
        at rest just past a convex ridge, held on the extension of its facet's plane: the
        other facet's plane brings it onto the ridge; with no tangential target beyond the
        ridge nothing pulls it back, so it does not chatter), else `current`."""
        _, signed, _ = self._polytope.nearest_facet(y)
        if signed < -SETTLE_TOLERANCE:  # into the material: the rising facet passed into
            near = self._polytope.facets_within(y, self.epsilon)
            chosen, _, _ = self._Rising(y, np.zeros(3), current, near, np.inf, SETTLE_TOLERANCE)
            return current if chosen < 0 else chosen
        if signed <= SETTLE_TOLERANCE:
            return current
        holding = self._polytope.facets_within(y, signed + SETTLE_TOLERANCE)
        heights = self._normals[holding] @ y + self._offsets[holding]
        best = int(np.argmax(heights))
        current_height = self._normals[current] @ y + self._offsets[current]
        if heights[best] - current_height <= SETTLE_TOLERANCE:
            return current
        return int(holding[best])

    def _ReadEndEffector(self, context):
        x = self._end_effector_state_port.Eval(context)
        return x[:3], x[3:]

    def _CalcFacet(self, context, output):
        facet = int(context.get_discrete_state(self._state_index).GetAtIndex(FACET_INDEX))
        output.SetFromVector(self._signals[facet])

    # -- the decision ------------------------------------------------------------------------
    def SelectFacet(self, y, ydot, current: int | None) -> int:
        """Algorithm 3.2.1 (lines 2-13; the dwell test is the update's) with hysteresis
        around `current` (None: no current facet, no hysteresis)."""
        y = np.ascontiguousarray(y, dtype=float)
        ydot = np.ascontiguousarray(ydot, dtype=float)
        if self._mesh is not None:
            return self._MeshSelectFacet(y, ydot, current)
        if current is not None:
            # The common case, near the surface around the current facet, compiled (the same
            # rule as below, which decides every other case).
            chosen = self._NearChoice(y, ydot, current)
            if chosen >= 0:
                return chosen
        if self.distance_method == "exact":
            # J from the facet index: the facets within epsilon (Algorithm 3.2.3), the same
            # set whether the current facet is among them or not. Empty when every facet is
            # farther than epsilon, which Algorithm 3.2.1's coarse test (some |a_i y + b_i|
            # <= epsilon, a lower bound) only screens for: both go to the closest point.
            near = self._index.facets_within(y, self.epsilon)
        else:
            local = self._LocalFacetsWithin(y, current) if current is not None else None
            if local is not None:
                # Near: the current facet is within epsilon, so d_min <= epsilon, J is local.
                near = local[0]
            else:
                # Coarse distances from xi1 (Algorithm 3.2.1, lines 2-4).
                if np.min(np.abs(self._normals @ y + self._offsets)) > self.epsilon:
                    return self._ClosestFacet(y, current)
                near = self._GlobalFacetsWithin(y, current)[0]
        if len(near) == 0:
            # Near a facet's plane but not its polygon: use the closest point after all.
            return self._ClosestFacet(y, current)
        return self._RidgeChoice(y, ydot, near, current)

    def _MeshSelectFacet(self, y, ydot, current: int | None) -> int:
        """`SelectFacet` on a non-convex part (docs/nonconvex.md, "Switching across a
        concave ridge"): J from the part's triangle tree; far (J empty), or with no current
        facet in J, the facet holding the closest point; near, first the facets of J that
        rise in front of the current facet c (`_kernels.RisingChoice`) and that y approaches
        (a_k ydot < -v_h) or has passed into (a_k y + b_k < -h / 10: into the material,
        which a tenth of the hysteresis excuses; at rest `_MeshSettle` allows only
        `SETTLE_TOLERANCE`): the plane the motion crosses first wins (one passed into, the
        deepest; else the least time to impact (a_k y + b_k) / -(a_k ydot); ties to the
        lowest index); else Algorithm 3.2.3 with hysteresis on J less the rising facets, as
        on a convex part."""
        if current is None:
            return int(self._polytope.nearest_facet(y)[0])
        near = self._polytope.facets_within(y, self.epsilon)
        chosen, keep, holds_current = self._Rising(y, ydot, current, near, self.hysteresis_speed)
        if not holds_current:  # J empty or without the current facet: the closest point's
            return int(self._polytope.nearest_facet(y)[0])
        if chosen >= 0:
            return chosen
        return self._RidgeChoice(y, ydot, near[keep.view(bool)], current)

    def _Rising(self, y, ydot, current: int, near, approach_speed: float, into=None):
        """`_kernels.RisingChoice` on J = `near` around `current` (into: the depth past a
        rising facet's plane that counts as entered; default a tenth of the hysteresis)."""
        into = self._into_tolerance if into is None else into
        chosen, keep, holds_current = RisingChoice(
            y, ydot, int(current), near, *self._mesh, float(approach_speed), float(into),
            SETTLE_TOLERANCE,
        )  # fmt: skip
        return int(chosen), keep, holds_current

    def _NearChoice(self, y, ydot, current: int) -> int:
        """`SelectFacet`'s near case in one compiled call (`NearFacetChoiceOnIndex`: J from
        the facet index, then Algorithm 3.2.3 with hysteresis); -1 when the current facet is
        farther than epsilon (not in J): then the general path."""
        return int(
            NearFacetChoiceOnIndex(
                y, ydot, int(current), self._index_data, self.epsilon, *self._rule
            )
        )

    def _RidgeChoice(self, y, ydot, near, current: int | None) -> int:
        """Algorithm 3.2.3 on J = `near` (not empty) with the hysteresis rule around
        `current` when J holds it (`NearFacetChoice`, the near case's kernel)."""
        near = np.ascontiguousarray(near, dtype=np.int64)
        facet = -1 if current is None else int(current)
        chosen, _ = NearFacetChoice(y, ydot, facet, near, *self._rule)
        return int(chosen)

    def _ClosestFacet(self, y, current: int | None) -> int:
        """The facet holding the closest point of P (Algorithm 3.2.1, line 7).

        Seen from outside P across a ridge (or vertex) several facets hold the closest
        point; the one whose plane is most violated (largest a_j y + b_j) wins, so the
        selector alternates between them and the point converges onto the ridge (always
        keeping one facet would let the point drift along that facet's plane). With
        hysteresis: facets within h of the closest distance count as tied, and `current`
        stays while its violation is within h of the largest.
        """
        tolerance = self.hysteresis if current is not None else TIE_TOLERANCE
        facets = self._LocateNearestFacets(y, max(tolerance, TIE_TOLERANCE), current)
        violations = self._normals[facets] @ y + self._offsets[facets]
        best = violations.max()
        winner = int(facets[np.flatnonzero(violations >= best - TIE_TOLERANCE)].min())
        if current is not None and current in facets:
            if violations[np.searchsorted(facets, current)] >= best - self.hysteresis:
                return current
        return winner

    def _LocateNearestFacets(self, y, tolerance: float, hint: int | None = None) -> np.ndarray:
        """The facets whose distance to y is within `tolerance` of the smallest (ascending):
        the one global geometry query.

        With the "exact" method the polytope's facet index answers it (microseconds, flat in
        the facet count; `hint`, the current facet, only makes it faster). The thesis's
        methods ("projection", B.1.1; "qp", B.2.1) scan every facet.
        """
        if self.distance_method != "exact":
            return np.asarray(
                self._polytope.nearest_facets(y, tolerance=tolerance, method=self.distance_method),
                dtype=int,
            )
        return self._index.nearest_facets(y, tolerance, -1 if hint is None else int(hint))

    def _GlobalFacetsWithin(self, y, hint: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """J, the facets within epsilon of y, and their distances (Algorithm 3.2.3's
        point-to-set distances); empty if every facet is farther."""
        if self.distance_method == "exact":
            facets = self._index.facets_within(y, self.epsilon)
            return facets, self.FacetDistances(y, facets)
        nearest = self._LocateNearestFacets(y, 0.0, hint)
        distance = float(self.FacetDistances(y, nearest[:1])[0])
        if distance > self.epsilon:
            return np.zeros(0, dtype=int), np.zeros(0)
        facets = self._LocateNearestFacets(y, self.epsilon - distance, int(nearest[0]))
        distances = self.FacetDistances(y, facets)
        keep = distances <= self.epsilon
        return facets[keep], distances[keep]

    def _LocalFacetsWithin(self, y, start: int) -> tuple[np.ndarray, np.ndarray] | None:
        """J, the facets within epsilon of y, and their distances; None if the current facet
        `start` is itself farther than epsilon (then the global test decides)."""
        if self.FacetDistances(y, [start])[0] > self.epsilon:
            return None
        facets = self._index.facets_within(np.asarray(y, dtype=float), self.epsilon)
        return facets, self.FacetDistances(y, facets)

    def FacetDistances(self, y, facets) -> np.ndarray:
        """Exact distance from y to each facet polygon of `facets` (the facet index's)."""
        return self._index.facet_distances(np.asarray(y, dtype=float), facets)[0]

    # -- context access ----------------------------------------------------------------------
    def get_end_effector_state_input_port(self):
        return self._end_effector_state_port

    def get_facet_output_port(self):
        return self._facet_port

    def get_switch_count_output_port(self):
        """The number of switches so far (1), for logging."""
        return self._switch_count_port

    def GetSelectedFacet(self, context) -> int:
        """The selected facet in this system's context."""
        return int(context.get_discrete_state(self._state_index).GetAtIndex(FACET_INDEX))

    def GetSwitchCount(self, context) -> int:
        return int(context.get_discrete_state(self._state_index).GetAtIndex(SWITCH_COUNT))

    def GetLastSwitchTime(self, context) -> float:
        return float(context.get_discrete_state(self._state_index).GetAtIndex(LAST_SWITCH_TIME))
