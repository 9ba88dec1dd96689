"""The tool axis's angles in a frame carried with the target by parallel transport
(``angles_frame: transported``): no fixed helper direction, so every facet of any part; the
law stays exactly linear in the two angles (systems/tool_orientation.py, docs/arms.md)."""

import dataclasses as dc
import itertools

import numpy as np
import pytest
from test_arms import needs_arms

import polystab_drake as ps
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.tool_axis_task import ToolAxisTask
from polystab_drake.systems.tool_orientation import (
    BlendDirection,
    FacetNormalBlend,
    StartHelper,
    TransportedHelper,
    TransportedNormalTarget,
)

CUBE = ps.Polytope.box(np.full(3, 0.1), np.full(3, 0.2))
NORMALS = [tuple(n) for n in np.round(CUBE.normals).astype(int).tolist()]
ADJACENT = [(a, b) for a, b in itertools.permutations(NORMALS, 2) if np.dot(a, b) == 0]


def _FiniteDifferences(f, h):
    """(f'(0), f''(0)) by central differences."""
    plus, zero, minus = f(h), f(0.0), f(-h)
    return (plus - minus) / (2 * h), (plus - 2 * zero + minus) / h**2


def _Signal(d_s, d_j, t_s=0.0, duration=0.5):
    d_s, d_j = -np.asarray(d_s, float), -np.asarray(d_j, float)  # the inward normals
    return np.concatenate([d_s, d_j, [t_s, duration], StartHelper(d_s)])


@pytest.mark.parametrize("d_s, d_j", ADJACENT)
def test_the_transported_frame_turns_with_its_blend_and_its_derivatives_are_exact(d_s, d_j):
    """Over every ridge of the cube (all 24 ordered pairs of adjacent facets): h stays a unit
    vector normal to d, parallel (h' along d: no spin within the plane normal to d), and
    c, c', c'' of the frame match central differences."""
    signal = _Signal(d_s, d_j)
    target = TransportedNormalTarget()
    for t in (0.0, 0.1, 0.25, 0.4, 0.5, 0.7):
        d = BlendDirection(signal[:8], t).direction
        h, h_dot, _ = TransportedHelper(signal, t)
        assert abs(h @ h - 1) < 1e-14 and abs(h @ d) < 1e-14
        # parallel transport: h' along d only (no turn of h within the plane normal to d)
        assert np.linalg.norm(np.cross(h_dot, d)) < 1e-12
        _, c, c_dot, c_ddot = target.TargetFrame(
            target.Direction(None, None, signal, t), signal, t
        )
        np.testing.assert_allclose(c @ c.T, np.eye(2), atol=1e-14)
        np.testing.assert_allclose(c @ d, 0.0, atol=1e-14)
        if 0.0 < t < 0.5:
            rate, acceleration = _FiniteDifferences(
                lambda s, t=t: target.TargetFrame(
                    target.Direction(None, None, signal, t + s), signal, t + s
                )[1],
                1e-5,
            )
            np.testing.assert_allclose(c_dot, rate, atol=1e-7)
            np.testing.assert_allclose(c_ddot[:, :, 0], acceleration, atol=2e-3)


def test_the_blend_carries_the_frame_through_every_facet_without_a_jump():
    """FacetNormalBlend with transport, driven over all six facets (a switch mid-blend too):
    at each update the frame where the target is carries into the next turn (no jump), and
    it never degenerates (|h| = 1, h . d = 0) whatever the facets' directions."""
    facet = {n: i for i, n in enumerate(NORMALS)}
    blend = FacetNormalBlend(0.01, 0.5, transport=True)
    context = blend.CreateDefaultContext()
    port = blend.get_facet_input_port()
    output = blend.get_blend_output_port()
    sequence = [(0, 0, 1), (1, 0, 0), (0, 0, -1), (0, 1, 0), (-1, 0, 0), (0, -1, 0), (0, 0, 1)]
    times = [0.0, 1.0, 1.2, 2.0, 3.0, 3.3, 4.0]  # switches at 1.2 and 3.3 are mid-blend
    port.FixValue(context, PackPolytopeFacet(CUBE, facet[sequence[0]]))
    for normal, t in zip(sequence, times, strict=True):
        context.SetTime(t)
        before = TransportedHelper(output.Eval(context), t)[0]
        port.FixValue(context, PackPolytopeFacet(CUBE, facet[normal]))
        blend.ExecuteForcedEvents(context)
        signal = output.Eval(context)
        np.testing.assert_allclose(TransportedHelper(signal, t)[0], before, atol=1e-14)
        for s in np.linspace(t, t + 0.6, 13):
            d = BlendDirection(signal[:8], s).direction
            h = TransportedHelper(signal, s)[0]
            assert abs(h @ h - 1) < 1e-14 and abs(h @ d) < 1e-14
    np.testing.assert_allclose(BlendDirection(signal[:8], 9.0).direction, [0, 0, -1], atol=1e-15)


@needs_arms
def test_the_law_is_exactly_linear_on_the_panda_over_all_six_normals():
    """On the Panda, with no tilt_towards: theta'' = rows qdd + bias to finite-difference
    accuracy at rest on each of the six facets and while turning over each of the 24 ridge
    crossings (a helper direction would be singular on two of the facets)."""
    scenario = ps.LoadScenario(
        filename="panda_cube_path_normal",
        data="tool_orientation: !NormalToFacet {axis: [0, 0, 1], kp: 16.0, kd: 8.0, "
        "angles_frame: transported}\n",
    )
    built = ps.BuildPolytopeStabilization(scenario)
    plant = built.diagram.GetSubsystemByName("plant")
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName("panda_link8")
    X_TW = built.X_WT.inverse()
    task = ToolAxisTask(plant, frame, [0, 0, 0.1], [0, 0, 1], X_TW, TransportedNormalTarget())
    rng = np.random.default_rng(7)
    q0 = np.array(built.resolved_scenario.initial_positions)
    cases = [(n, n, 0.3) for n in NORMALS] + [(a, b, 0.2) for a, b in ADJACENT]
    for d_s, d_j, t in cases:
        signal = _Signal(d_s, d_j)
        v, a = rng.normal(size=7), rng.normal(size=7)

        def Angles(s, v=v, a=a, signal=signal, t=t):
            plant.SetPositions(context, q0 + v * s + 0.5 * a * s * s)
            plant.SetVelocities(context, v + a * s)
            return task.Terms(context, signal, t + s).angles

        rate, acceleration = _FiniteDifferences(Angles, 1e-4)
        plant.SetPositions(context, q0)
        plant.SetVelocities(context, v)
        terms = task.Terms(context, signal, t)
        assert np.all(np.isfinite(terms.rows))
        np.testing.assert_allclose(terms.rates, rate, rtol=1e-6, atol=1e-6)
        scale = max(1.0, np.abs(acceleration).max())
        np.testing.assert_allclose(terms.rows @ a + terms.bias, acceleration, atol=1e-5 * scale)


@needs_arms
def test_the_axis_follows_its_closed_form_through_a_switch_in_the_transported_frame():
    """As test_tool_orientation's: continuous control on the cube's meridian, the target
    turning 90 degrees in 0.5 s after the switch, the frame carried with it: both angles
    follow theta'' = -16 theta - 8 theta' to 1e-6 rad."""
    scenario = ps.LoadScenario(
        filename="panda_cube_path_normal",
        data="control_period: 0.0\nlog_period: 0.005\nsimulator: {integration_scheme: "
        "runge_kutta5, accuracy: 1.0e-10, max_step_size: 0.005}\n"
        "tool_orientation: !NormalToFacet {axis: [0, 0, 1], kp: 16.0, kd: 8.0, "
        "angles_frame: transported}\n",
    )
    log = ps.simulate(scenario, duration=2.0)
    t, angles = log.time, log.orientation_state
    assert len(log.switch_times) == 1
    for k in range(2):
        expected = np.exp(-4 * t) * (angles[0, k] + (angles[0, 2 + k] + 4 * angles[0, k]) * t)
        assert np.max(np.abs(angles[:, k] - expected)) < 1e-6
    assert log.resolved_scenario.tool_orientation.tilt_towards is None
    assert np.degrees(log.tool_angle_to_facet_normal[t > log.switch_times[0] + 0.5]).max() < 1e-3


@pytest.mark.parametrize(
    "data, message",
    [
        ("angles_frame: sideways", "angles_frame: must be one of"),
        ("angles_frame: transported, smoothing: 0.01", "angles_frame: transported needs"),
        ("angles_frame: transported, tilt_degrees: 10", "angles_frame: transported holds"),
    ],
)
def test_bad_angles_frames_are_named(data, message):
    from test_arms import PANDA
    from test_tool_orientation import ON_TOP

    with pytest.raises(ps.ScenarioError, match="tool_orientation." + message):
        ps.LoadScenario(data=ON_TOP + PANDA + "tool_orientation: !NormalToFacet {" + data + "}\n")


@needs_arms
def test_auto_keeps_the_helper_when_it_holds_and_records_the_choice():
    """angles_frame: auto on one facet: the helper picked at the start holds, so the resolved
    scenario says helper with the picked tilt_towards (today's behaviour, bit for bit); an
    explicit transported frame resolves to itself with no tilt_towards."""
    from test_arms import PANDA
    from test_tool_orientation import ON_TOP

    resolved = ps.ResolveScenario(
        ps.LoadScenario(data=ON_TOP + PANDA + "tool_orientation: !NormalToFacet {}\n")
    )
    assert resolved.tool_orientation.angles_frame == "helper"
    assert resolved.tool_orientation.tilt_towards is not None
    again = ps.ResolveScenario(
        dc.replace(
            resolved,
            tool_orientation=dc.replace(
                resolved.tool_orientation, angles_frame="transported", tilt_towards=None
            ),
        )
    )
    assert again.tool_orientation.angles_frame == "transported"
    assert again.tool_orientation.tilt_towards is None
