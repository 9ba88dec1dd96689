"""The switching facet selector: structure, Algorithm 3.2.3 by hand, dwell, anti-chattering,
and the damped-motion experiments (cube, sphere of 1200 and 12000 facets, push)."""

import dataclasses as dc

import numpy as np
import pytest

import polystab_drake as ps
from polystab_drake.factory import BuildPolytopeStabilization
from polystab_drake.scenarios import PointTarget
from polystab_drake.systems import selector as selector_module
from polystab_drake.systems.disturbance import EndEffectorForce
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE, UnpackFacet
from polystab_drake.systems.selector import ChooseOnRidge, FacetSelector

CUBE = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
EPSILON = 0.01


def Facet(normal) -> int:
    """The cube's facet with this outward normal."""
    return int(np.argmax(CUBE.normals @ np.asarray(normal, dtype=float)))


TOP, PLUS_X, MINUS_X = Facet([0, 0, 1]), Facet([1, 0, 0]), Facet([-1, 0, 0])


def Ridge(y, ydot, facets, **kwargs):
    return ChooseOnRidge(
        CUBE.normals, CUBE.offsets, CUBE.tangent_bases, sorted(facets), y, ydot, **kwargs
    )


@pytest.fixture(scope="module")
def cube_selector():
    return FacetSelector(CUBE, period=0.01, dwell_time=0.15, epsilon=EPSILON)


def Load(diagrams_dir, name, **changes):
    scenario = ps.LoadScenario(filename=diagrams_dir / f"{name}.yaml")
    return dc.replace(scenario, **changes)


# -- structure --------------------------------------------------------------------------------
def test_structure(cube_selector):
    assert cube_selector.num_input_ports() == 1 and cube_selector.num_output_ports() == 2
    assert cube_selector.get_switch_count_output_port().size() == 1
    assert cube_selector.get_end_effector_state_input_port().size() == 6
    assert cube_selector.get_facet_output_port().size() == FACET_SIGNAL_SIZE
    context = cube_selector.CreateDefaultContext()
    assert context.num_discrete_state_groups() == 1
    assert context.get_discrete_state(0).size() == selector_module.SELECTOR_STATE_SIZE == 3
    assert context.num_continuous_states() == 0 and context.num_abstract_states() == 0
    # The output depends on the state only: no feedthrough from end_effector_state.
    assert not cube_selector.HasDirectFeedthrough(0, 0)


def test_built_through_the_factory_without_algebraic_loop(diagrams_dir):
    built = BuildPolytopeStabilization(Load(diagrams_dir, "cube_damped"))  # Build() checks loops
    selector = built.subsystem("facet_selector")
    assert isinstance(selector, FacetSelector)
    assert selector.period == 0.01 and selector.dwell_time == 0.15 and selector.epsilon == 0.01
    context = built.diagram.CreateDefaultContext()
    built.plant.SetPositions(
        built.plant.GetMyMutableContextFromRoot(context),
        built.resolved_scenario.initial_positions,
    )
    built.diagram.ExecuteInitializationEvents(context)
    # Starts 3 cm above the top facet: the closest-point facet.
    facet = UnpackFacet(built.diagram.GetOutputPort("facet").Eval(context))
    assert facet.index == TOP
    np.testing.assert_allclose(facet.normal, [0, 0, 1])


def test_simulating_twice_gives_the_same_switches(diagrams_dir):
    scenario = Load(diagrams_dir, "cube_damped")
    first, second = (ps.simulate(scenario, duration=1.0) for _ in range(2))
    assert first.switches == second.switches and len(first.switches) >= 1
    np.testing.assert_array_equal(first.end_effector, second.end_effector)


# -- Algorithm 3.2.3 on the cube, by hand -----------------------------------------------------
def test_single_facet_is_taken():
    assert Ridge([0.15, 0.15, 0.2], [0.3, -0.2, 0.0], [TOP]).facet == TOP


def test_heading_over_the_ridge_switches_to_the_facet_ahead():
    # On the top, 5 mm before the +x ridge, sliding towards it: a_x ydot = 0.3 > 0, not
    # restricted. Transversal scores: top ||(0, 0)|| = 0, +x ||(-0.005, 0.3)||: the largest
    # (and the only facet left through) is +x.
    choice = Ridge([0.195, 0.15, 0.2], [0.3, 0.0, 0.0], [TOP, PLUS_X])
    assert not choice.restricted and choice.facet == PLUS_X
    order = np.argsort([TOP, PLUS_X])
    np.testing.assert_allclose(choice.scores[order], [0.0, np.hypot(0.005, 0.3)], atol=1e-12)
    # The printed score ||(Q_j ydot, xi1_j)|| is 0.3 on the top and 0.005 on +x: it keeps the
    # top and lets the point fly off the ridge.
    assert (
        Ridge([0.195, 0.15, 0.2], [0.3, 0, 0], [TOP, PLUS_X], ridge_score="printed").facet == TOP
    )


def test_sliding_onto_a_facet_keeps_it():
    # Same point, sliding away from the ridge: a_x ydot = -0.3, a_top ydot = 0: restricted;
    # the smallest transversal score is the top's (0 against ||(-0.005, -0.3)||).
    choice = Ridge([0.195, 0.15, 0.2], [-0.3, 0.0, 0.0], [TOP, PLUS_X])
    assert choice.restricted and choice.facet == TOP
    printed = Ridge([0.195, 0.15, 0.2], [-0.3, 0, 0], [TOP, PLUS_X], ridge_score="printed")
    assert printed.facet == PLUS_X  # the printed score picks the facet being left


def test_ties_go_to_the_lowest_index():
    on_ridge = [0.2, 0.15, 0.2]
    # At rest on the ridge: restricted, both scores 0.
    assert Ridge(on_ridge, [0, 0, 0], [TOP, PLUS_X]).facet == min(TOP, PLUS_X)
    # Leaving diagonally at 45 degrees: both left through with equal scores.
    choice = Ridge(on_ridge, [0.1, 0.0, 0.1], [TOP, PLUS_X])
    assert not choice.restricted and choice.facet == min(TOP, PLUS_X)
    # Tilted towards +z: the top's score is larger.
    assert Ridge(on_ridge, [0.1, 0.0, 0.2], [TOP, PLUS_X]).facet == TOP


def test_restricted_speed_threshold():
    # A creeping outward speed below the threshold counts as restricted (Lemma 3.2.2 with v_h).
    slow = [0.001, 0.0, 0.0]
    assert not Ridge([0.2, 0.15, 0.2], slow, [TOP, PLUS_X]).restricted
    assert Ridge([0.2, 0.15, 0.2], slow, [TOP, PLUS_X], restricted_speed=0.005).restricted


# -- Algorithm 3.2.1 with hysteresis ------------------------------------------------------------
def test_far_from_the_surface_takes_the_closest_point_facet(cube_selector):
    assert cube_selector.SelectFacet([0.15, 0.15, 0.25], [0, 0, 0], None) == TOP
    assert cube_selector.SelectFacet([0.05, 0.15, 0.15], [0, 0, 0], TOP) == MINUS_X
    # Beyond the +x top ridge both facets hold the closest point; the most violated plane
    # wins (+x by 4 cm against the top's 3 cm), an exact tie goes to the lowest index.
    assert cube_selector.SelectFacet([0.24, 0.15, 0.23], [0, 0, 0], None) == PLUS_X
    assert cube_selector.SelectFacet([0.23, 0.15, 0.23], [0, 0, 0], None) == min(TOP, PLUS_X)


def test_hysteresis_keeps_the_current_facet_on_a_ridge(cube_selector):
    on_ridge, creeping = [0.2, 0.15, 0.2], [0.001, 0.0, 0.0]
    assert cube_selector.SelectFacet(on_ridge, creeping, TOP) == TOP
    assert cube_selector.SelectFacet(on_ridge, creeping, PLUS_X) == PLUS_X
    thesis = FacetSelector(CUBE, period=0.01, epsilon=EPSILON, hysteresis=0, hysteresis_speed=0)
    assert thesis.SelectFacet(on_ridge, creeping, TOP) == PLUS_X
    # Resting 3 mm beyond the ridge on the top's plane (outside +x by more than h): corrected.
    assert cube_selector.SelectFacet([0.203, 0.15, 0.2], [0, 0, 0], TOP) == PLUS_X


def test_near_search_is_local(cube_selector):
    sphere = ps.Polytope.sphere([0, 0, 0], 0.05, 12000)
    selector = FacetSelector(sphere, period=0.01, epsilon=EPSILON)
    y = 0.05 * np.array([0.6, 0.0, 0.8])
    current = int(sphere.nearest_facets(y)[0])
    near, distances = selector._LocalFacetsWithin(y, current)
    reference = np.flatnonzero(selector.FacetDistances(y, np.arange(sphere.num_facets)) <= EPSILON)
    np.testing.assert_array_equal(near, reference)
    assert np.all(distances <= EPSILON) and len(near) < 0.05 * sphere.num_facets


# -- dwell and the damped cube (fig. 5.14) ------------------------------------------------------
@pytest.fixture(scope="module")
def cube_damped(diagrams_dir):
    return ps.simulate(Load(diagrams_dir, "cube_damped"))


def test_cube_damped_slides_over_facets_and_stops_on_the_surface(cube_damped):
    log = cube_damped
    assert len(set(log.facet.tolist())) >= 3
    assert log.switch_count == len(log.switches) >= 3
    speed = np.linalg.norm(log.end_effector_velocity[-1])
    assert speed < 1e-3, f"still moving at {speed * 1e3:.2f} mm/s"
    assert log.distance_to_surface()[-1] < 1e-3


def test_dwell_time_is_respected(cube_damped):
    gaps = np.diff(cube_damped.switch_times)
    assert np.all(gaps >= cube_damped.scenario.selection.dwell_time - 1e-9), gaps.min()
    for time, before, after in cube_damped.switches:
        assert before != after and time > 0


# -- parked on a ridge --------------------------------------------------------------------------
def ParkedOnRidge(
    diagrams_dir,
    target=None,
    on_ridge=False,
    sampled_data_linearization=True,
    duration=5.0,
    **selection,
):
    """5 s at rest on, or held by a PointTarget at, the cube's +x top ridge."""
    scenario = Load(
        diagrams_dir,
        "cube_damped",
        sampled_data_linearization=sampled_data_linearization,
        # At rest on the ridge (0.2, 0.15, 0.2), or on the top facet 3 cm from it.
        initial_positions=[0.0, 0.4773, 1.7837, 0.0] if on_ridge else [0.0, 0.3985, 1.9013, 0.0],
        initial_end_effector_velocity=[0.0, 0.0, 0.0],
    )
    if target is not None:
        scenario = dc.replace(scenario, tangential=PointTarget(target=target, kp=1.0, kd=2.0))
    scenario = dc.replace(scenario, selection=dc.replace(scenario.selection, **selection))
    return ps.simulate(scenario, duration=duration)


def test_parked_on_a_ridge_switches_a_bounded_number_of_times(diagrams_dir):
    thesis = dict(hysteresis=0.0, hysteresis_speed=0.0)
    # Started at rest on the ridge: no switch (the thesis's rule: 2, from rounding).
    assert ParkedOnRidge(diagrams_dir, on_ridge=True).switch_count == 0
    # Held at the ridge by a target on it: two switches in the approach, then none.
    held = ParkedOnRidge(diagrams_dir, [0.2, 0.15, 0.2])
    assert held.switch_count <= 2 and held.distance_to_surface().max() < EPSILON
    # A target 0.5 mm beyond the ridge (closer than h): the thesis's rule switches at every
    # dwell period once the point settles (6 in 5 s, 73 in 15 s); with hysteresis it switches
    # twice on the way and never after (2 in 15 s too).
    beyond = [0.2005, 0.15, 0.2005]
    held = ParkedOnRidge(diagrams_dir, beyond)
    assert held.switch_count <= 2 and held.switch_times.max() < 3.5
    assert held.distance_to_surface().max() < EPSILON
    # The thesis's rule chatters: measured with the torque held from the model terms at the
    # sample (the law before the sampled-data linearization), where the rest state's tiny
    # velocities have random sign from the first second on ...
    chattering = ParkedOnRidge(diagrams_dir, beyond, sampled_data_linearization=False, **thesis)
    assert chattering.switch_count >= 5 and chattering.switch_times.max() > 4.5
    # ... and with the default (mid-period) law, whose rest is quieter, from 5 s on (62
    # switches in 15 s against 73).
    chattering = ParkedOnRidge(diagrams_dir, beyond, duration=15.0, **thesis)
    assert chattering.switch_count >= 5 and chattering.switch_times.max() > 14.5


# -- sphere (example 4.3.1) ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["sphere_damped_1200", "sphere_damped_12000"])
def test_sphere_damped_comes_to_rest_on_the_surface(diagrams_dir, name):
    log = ps.simulate(Load(diagrams_dir, name))
    assert log.polytope.num_facets == int(name.rsplit("_", 1)[1])
    assert log.switch_count >= 5
    assert log.distance_to_surface()[-1] < 1e-3
    assert np.linalg.norm(log.end_effector_velocity[-1]) < 1e-3


def test_sphere_scenarios_share_the_controller(diagrams_dir):
    coarse, fine = (Load(diagrams_dir, n) for n in ["sphere_damped_1200", "sphere_damped_12000"])
    for field in ["transversal", "tangential", "redundant", "selection", "initial_positions"]:
        assert getattr(coarse, field) == getattr(fine, field), field


# -- the push (fig. 5.28) -----------------------------------------------------------------------
def test_push_switches_facet_and_the_surface_is_regained(diagrams_dir):
    scenario = Load(diagrams_dir, "cube_damped_push")
    log = ps.simulate(scenario)
    force = scenario.external_force
    during = [s for s in log.switches if force.start <= s[0] <= force.end + 0.5]
    assert during, f"no switch caused by the push: {log.switches}"
    distance = log.distance_to_surface()
    after = log.time >= force.end
    # Measured: a 4.2 mm peak at 2.18 s, below 1 mm from about 3.6 s, 0.48 mm at most from
    # 2 s after the push on.
    assert distance[log.time >= force.end + 2.0].max() < 1e-3
    assert distance[after].max() < EPSILON


def test_end_effector_force_is_applied_only_in_its_interval(diagrams_dir):
    scenario = Load(diagrams_dir, "cube_damped_push")
    built = BuildPolytopeStabilization(scenario)
    push = built.subsystem("external_force")
    assert isinstance(push, EndEffectorForce)
    context = push.CreateDefaultContext()
    port = push.get_spatial_forces_output_port()
    for t, expected in [(1.99, 0), (2.0, 1), (2.1, 1), (2.12, 0)]:
        context.SetTime(t)
        assert len(port.Eval(context)) == expected, t
    context.SetTime(2.05)
    (applied,) = port.Eval(context)
    np.testing.assert_allclose(applied.F_Bq_W.translational(), [0, 0, 0.5])


# -- validation ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "yaml, field",
    [
        ("selection: {epsilon: 0.0}", "selection.epsilon"),
        ("selection: {epsilon: -0.01}", "selection.epsilon"),
        ("selection: {dwell_time: 0.0}", "selection.dwell_time"),
        ("selection: {dwell_time: 0.005}", "selection.dwell_time"),  # shorter than 0.01 s
        ("selection: {period: -0.01}", "selection.period"),
        ("selection: {period: 0.2, dwell_time: 0.15}", "selection.dwell_time"),
        ("selection: {hysteresis: -1.0}", "selection.hysteresis"),
        ("selection: {distance_method: closest}", "selection.distance_method"),
        ("external_force: {force: [0, 0], start: 0, end: 1}", "external_force.force"),
        ("external_force: {force: [0, 0, 1], start: 2, end: 1}", "external_force"),
    ],
)
def test_bad_selection_names_the_field(diagrams_dir, yaml, field):
    with pytest.raises(ps.ScenarioError, match=field.replace(".", r"\.")):
        ps.LoadScenario(filename=diagrams_dir / "cube_damped.yaml", data=yaml)


@pytest.mark.parametrize("tolerance", [1e-12, 1e-3, 1e-2])
def test_fast_global_query_matches_the_geometry(tolerance):
    """The locator + ball query returns exactly the geometry's set of near-nearest facets."""
    polytope = ps.Polytope.sphere([0.15, 0.15, 0.15], 0.05, 1200)
    selector = FacetSelector(polytope, period=0.01)
    rng = np.random.default_rng(11)
    for _ in range(60):
        direction = rng.normal(size=3)
        y = 0.15 + direction / np.linalg.norm(direction) * rng.uniform(0.0, 0.12)
        fast = selector._LocateNearestFacets(y, tolerance)
        reference = np.asarray(polytope.nearest_facets(y, tolerance=tolerance))
        np.testing.assert_array_equal(fast, reference)


def test_facet_tables_match_the_polytope():
    """The selector's precomputed signals and edge tables agree with the geometry."""
    from polystab_drake.systems.facet_signal import PackPolytopeFacet

    polytope = ps.Polytope.from_vertices(np.random.default_rng(5).normal(size=(40, 3)))
    selector = FacetSelector(polytope, period=0.01)
    for i in range(polytope.num_facets):
        np.testing.assert_array_equal(selector._signals[i], PackPolytopeFacet(polytope, i))
    box = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    y = np.array([0.25, 0.26, 0.15])  # outside, nearest to the +x/+y ridge
    expected = [np.linalg.norm(y - _ClosestOnBoxFace(box, i, y)) for i in range(6)]
    np.testing.assert_allclose(
        FacetSelector(box, period=0.01).FacetDistances(y, np.arange(6)), expected, atol=1e-12
    )


def _ClosestOnBoxFace(box, i, y):
    """The closest point of face i of an axis-aligned box to y: clamp into the face."""
    lower, upper = box.vertices.min(axis=0), box.vertices.max(axis=0)
    point = np.clip(y, lower, upper)
    axis = int(np.argmax(np.abs(box.normals[i])))
    point[axis] = upper[axis] if box.normals[i][axis] > 0 else lower[axis]
    return point
