"""The walking plan against numerical integration, finite differences and the support interval."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lipm_push_env.control.gait import (
    FEET,
    ConstantForceSegment,
    LipmSegment,
    MovingZmpSegment,
    PushSegment,
    WalkPlan,
    quintic_coefficients,
    swing_lift_coefficients,
)
from lipm_push_env.core.params import GaitParams
from zmp_oracle import support_interval, zmp_margin

G = 9.81
SOLE = 0.270
PAPER = GaitParams()
GRID = [(0.05, 0.6), (0.05, 1.2), (0.15, 0.6), (0.15, 1.2), (0.1, 0.9)]
FD_H = 1e-5


def _plan(stride=0.1, period=1.0, n_steps=20, **kwargs):
    return WalkPlan(GaitParams(stride_m=stride, step_period_s=period), n_steps, **kwargs)


def _times(plan, dt=0.002, after=1.0):
    return np.arange(0.0, plan.end_time_s + after, dt)


def _boundaries(plan):
    """Every time where the plan changes phase: the start's shift, each step's ends, the stop."""
    shift_start = plan.gait.stand_time_s - plan.gait.start_shift_s
    return sorted({0.0, shift_start, *(t for s in plan.steps for t in (s.t_start_s, s.t_end_s)), plan.end_time_s})


def _away_from(times, boundaries, gap):
    return np.min(np.abs(times[:, None] - np.asarray(boundaries)[None, :]), axis=1) > gap


def _integrate(rhs, y0, duration):
    return solve_ivp(rhs, (0.0, duration), y0, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]


# --- polynomials ---------------------------------------------------------------------------


def test_quintic_meets_its_end_states():
    rng = np.random.default_rng(0)
    for _ in range(20):
        start, end, duration = rng.normal(size=3), rng.normal(size=3), rng.uniform(0.1, 2.0)
        c = np.array(quintic_coefficients(tuple(start), tuple(end), duration)) / duration ** np.arange(6)
        for tau, expected in ((0.0, start), (duration, end)):
            got = [np.polynomial.polynomial.polyval(tau, np.polynomial.polynomial.polyder(c, k)) for k in range(3)]
            assert got == pytest.approx(expected, abs=1e-9)


def test_swing_lift_peaks_at_its_height_and_is_flat_at_the_ends():
    c = np.array(swing_lift_coefficients(0.03))
    u = np.linspace(0.0, 1.0, 2001)
    lift = np.polynomial.polynomial.polyval(u, c)
    assert lift.max() == pytest.approx(0.03, rel=1e-12) and u[np.argmax(lift)] == pytest.approx(0.5)
    assert lift.min() >= 0.0
    for k in range(3):
        d = np.polynomial.polynomial.polyder(c, k) if k else c
        assert np.polynomial.polynomial.polyval([0.0, 1.0], d) == pytest.approx([0.0, 0.0], abs=1e-12)


# --- COG segments against numerical integration --------------------------------------------


SEGMENTS = [
    ("lipm", LipmSegment(-0.05, 0.22, 0.55), lambda x: G / 0.55 * x),
    ("push hyperbolic", PushSegment(0.01, 0.2, 0.55, 150.0, 35.6), lambda x: G / 0.55 * x - 150.0 / 35.6 * (x - 0.01)),
    ("push parabolic", PushSegment(0.01, 0.2, 0.55, 35.6 * G / 0.55, 35.6), lambda x: G / 0.55 * (0.01)),
    (
        "push harmonic",
        PushSegment(-0.02, 0.25, 0.55, 1500.0, 35.6),
        lambda x: G / 0.55 * x - 1500.0 / 35.6 * (x + 0.02),
    ),
    (
        "push, anchor apart (eq. 27)",
        PushSegment(-0.04, 0.2, 0.55, 150.0, 35.6, x_spring=-0.09),
        lambda x: G / 0.55 * x - 150.0 / 35.6 * (x + 0.09),
    ),
    ("constant force", ConstantForceSegment(0.01, 0.2, 0.55, 5.0, 35.6), lambda x: G / 0.55 * x - 5.0 / 35.6),
]


@pytest.mark.parametrize(("name", "segment", "acceleration"), SEGMENTS, ids=[s[0] for s in SEGMENTS])
def test_segments_follow_their_ode(name, segment, acceleration):
    x0, v0, a0 = segment.state(0.0)
    assert a0 == pytest.approx(acceleration(x0), abs=1e-12)
    for tau in (0.3, 1.0):
        expected = _integrate(lambda t, y: [y[1], acceleration(y[0])], [x0, v0], tau)
        x, v, a = segment.state(tau)
        assert (x, v) == pytest.approx(tuple(expected), abs=1e-9)
        assert a == pytest.approx(acceleration(x), abs=1e-9)


def test_moving_zmp_segment_follows_the_lipm_about_its_zmp():
    coefficients = [0.01, -0.02, 0.3, -0.5, 0.2]
    segment = MovingZmpSegment(0.02, -0.05, 0.6, coefficients)
    w2 = G / 0.6
    zmp = lambda t: np.polynomial.polynomial.polyval(t, coefficients)  # noqa: E731
    expected = _integrate(lambda t, y: [y[1], w2 * (y[0] - zmp(t))], [0.02, -0.05], 0.8)
    x, v, a = segment.state(0.8)
    assert (x, v) == pytest.approx(tuple(expected), abs=1e-9)
    assert a == pytest.approx(w2 * (x - zmp(0.8)), abs=1e-12)
    assert segment.state(0.0)[:2] == pytest.approx((0.02, -0.05), abs=1e-15)


# --- the plan of the paper's gait and of the grid ------------------------------------------


@pytest.fixture(scope="module")
def paper_plan():
    return WalkPlan(PAPER, 20)


@pytest.fixture(scope="module")
def paper_samples(paper_plan):
    return paper_plan.sample(_times(paper_plan))


def test_timeline_of_the_paper_gait(paper_plan):
    steps = paper_plan.steps
    assert [s.kind for s in steps] == ["walk"] * 20 + ["stop"]
    assert steps[0].t_start_s == pytest.approx(2.0) and steps[0].stance == "left" and steps[0].swing == "right"
    for before, after in zip(steps, steps[1:]):
        assert after.t_start_s == pytest.approx(before.t_end_s)
        assert after.stance == before.swing and after.stance_x == before.landing_x and after.lift_x == before.stance_x
    assert paper_plan.end_time_s == pytest.approx(2.0 + 21 * 1.0)


def test_cog_acceleration_is_the_lipm_about_the_planned_zmp_everywhere(paper_plan, paper_samples):
    s = paper_samples
    assert np.max(np.abs(s.cog_a - G / PAPER.cog_height_m * (s.cog_x - s.zmp_x))) < 1e-6


def test_cog_rates_match_finite_differences(paper_plan):
    t = _times(paper_plan, dt=0.0037)
    t = t[_away_from(t, _boundaries(paper_plan), 2 * FD_H)]
    mid, ahead, behind = (paper_plan.sample(t + d) for d in (0.0, FD_H, -FD_H))
    assert np.max(np.abs((ahead.cog_x - behind.cog_x) / (2 * FD_H) - mid.cog_v)) < 1e-6
    assert np.max(np.abs((ahead.cog_v - behind.cog_v) / (2 * FD_H) - mid.cog_a)) < 1e-5


def test_each_phase_of_the_cog_plan_matches_numerical_integration(paper_plan):
    """Integrate x'' = g/z_b (x - zmp(t)) across each phase from the plan's own start state."""
    w2 = G / PAPER.cog_height_m
    edges = _boundaries(paper_plan)
    for t0, t1 in zip(edges, edges[1:]):
        start = paper_plan.sample(t0)

        def rhs(tau, y, t0=t0):
            return [y[1], w2 * (y[0] - paper_plan.sample(t0 + tau).zmp_x)]

        expected = _integrate(rhs, [start.cog_x, start.cog_v], (t1 - t0) * (1 - 1e-12))
        end = paper_plan.sample(t1 - 1e-9)
        assert (end.cog_x, end.cog_v) == pytest.approx(tuple(expected), abs=1e-7)


def test_cog_position_and_velocity_are_continuous_at_every_phase_change(paper_plan):
    for t in _boundaries(paper_plan)[1:]:
        before, after = paper_plan.sample(t - 1e-10), paper_plan.sample(t)
        assert after.cog_x == pytest.approx(before.cog_x, abs=1e-9)
        assert after.cog_v == pytest.approx(before.cog_v, abs=1e-8)


def test_the_zmp_only_jumps_at_the_support_exchange(paper_plan):
    for t in _boundaries(paper_plan)[1:]:
        before, after = paper_plan.sample(t - 1e-10), paper_plan.sample(t)
        if "double" in (before.support, after.support):
            assert after.zmp_x == pytest.approx(before.zmp_x, abs=1e-9)
        else:  # the exchange from one stance ankle to the other
            assert after.support != before.support
            assert before.zmp_x == pytest.approx(before.stance_x) and after.zmp_x == pytest.approx(after.stance_x)


@pytest.mark.parametrize(("stride", "period"), [(0.1, 1.0), *GRID])
def test_walking_steps_follow_the_periodic_orbit(stride, period):
    plan = _plan(stride, period)
    w = math.sqrt(G / PAPER.cog_height_m)
    v_orbit = stride / 2 * w / math.tanh(w * period / 2)  # symmetry of eqs. 11-12 about the ankle
    assert plan.orbit_velocity_m_s == pytest.approx(v_orbit, rel=1e-12)
    for step in plan.steps[1:20]:
        start, end = plan.sample(step.t_start_s), plan.sample(step.t_end_s - 1e-10)
        assert start.cog_x - step.stance_x == pytest.approx(-stride / 2, abs=1e-9)
        assert end.cog_x - step.stance_x == pytest.approx(stride / 2, abs=1e-9)
        assert start.cog_v == pytest.approx(v_orbit, abs=1e-9) and end.cog_v == pytest.approx(v_orbit, abs=1e-8)
        if step.index < 19:  # the last walking step lands where the stop begins instead
            assert step.landing_x - step.stance_x == pytest.approx(stride, abs=1e-9)
    first = plan.steps[0]
    assert plan.sample(first.t_end_s - 1e-10).cog_v == pytest.approx(v_orbit, abs=1e-8)


def _margins(plan, dt=0.002):
    """Planned ZMP margin against the soles the plan has in contact, sample by sample."""
    samples = plan.sample(_times(plan, dt=dt))
    margins = []
    for i in range(samples.t.size):
        soles = [samples.feet[f].x[i] for f in ("left", "right") if samples.feet[f].in_contact[i]]
        margins.append(zmp_margin(float(samples.zmp_x[i]), support_interval(soles, SOLE)))
    return np.array(margins)


def test_paper_gait_keeps_the_planned_zmp_two_centimetres_inside_the_sole(paper_plan):
    assert _margins(paper_plan).min() >= 0.02


@pytest.mark.parametrize(("stride", "period"), GRID)
def test_planned_zmp_stays_inside_the_support_over_the_grid(stride, period):
    assert _margins(_plan(stride, period), dt=0.005).min() > 0.0


def test_start_from_standing_moves_the_zmp_back_and_returns(paper_plan):
    shift_start = PAPER.stand_time_s - PAPER.start_shift_s
    still = paper_plan.sample(np.linspace(0.0, shift_start - 1e-9, 50))
    assert np.all(still.cog_x == 0.0) and np.all(still.cog_v == 0.0) and np.all(still.step_index == -1)
    shift = paper_plan.sample(np.linspace(shift_start, PAPER.stand_time_s - 1e-9, 200))
    assert np.all(shift.zmp_x <= 1e-15) and shift.zmp_x.min() == pytest.approx(-paper_plan.start_zmp_depth_m, rel=1e-3)
    assert np.all(shift.support == "double") and np.all(shift.cog_v >= 0.0)
    lift_off = paper_plan.sample(PAPER.stand_time_s)
    assert lift_off.zmp_x == pytest.approx(0.0, abs=1e-12) and lift_off.step_index == 0


def test_stop_brings_the_cog_to_rest_over_the_feet_together(paper_plan):
    end = paper_plan.end_time_s
    final = paper_plan.sample(np.linspace(end, end + 5.0, 50))
    feet_x = paper_plan.steps[-1].landing_x
    assert np.all(final.support == "double") and np.all(final.step_index == 20)
    for name in ("left", "right"):
        assert np.all(final.feet[name].x == feet_x) and np.all(final.feet[name].in_contact)
    assert np.max(np.abs(final.cog_x - feet_x)) < 1e-12 and np.max(np.abs(final.cog_v)) < 1e-12
    just_before = paper_plan.sample(end - 1e-9)
    assert just_before.cog_x == pytest.approx(feet_x, abs=1e-9) and just_before.cog_a == pytest.approx(0.0, abs=1e-7)
    last = paper_plan.steps[19]
    w = math.sqrt(G / PAPER.cog_height_m)
    arrival = paper_plan.sample(last.t_end_s)
    # The last landing makes the orbital energy (eq. 13) zero: the COG would stop right above it.
    assert 0.5 * arrival.cog_v**2 - 0.5 * w**2 * (arrival.cog_x - last.landing_x) ** 2 == pytest.approx(0.0, abs=1e-12)


def test_array_and_scalar_sampling_agree(paper_plan):
    t = np.array([0.3, 1.8, 2.0, 2.5, 7.77, 22.5, 23.0, 30.0])
    many = paper_plan.sample(t)
    for i, ti in enumerate(t):
        one = paper_plan.sample(float(ti))
        for field in ("cog_x", "cog_v", "cog_a", "zmp_x", "phase", "stance_x"):
            assert getattr(many, field)[i] == pytest.approx(getattr(one, field), abs=1e-15)
        assert many.support[i] == one.support and many.step_index[i] == one.step_index
        for name in ("left", "right"):
            fields = ("x", "z", "vx", "vz", "ax", "az", "in_contact")
            expected = tuple(getattr(one.feet[name], f) for f in fields)
            assert tuple(getattr(many.feet[name], f)[i] for f in fields) == pytest.approx(expected)


def test_first_swing_and_start_position_translate_and_mirror_the_plan(paper_plan):
    other = WalkPlan(PAPER, 20, x_start_m=1.5, first_swing="left")
    t = _times(paper_plan, dt=0.05)
    a, b = paper_plan.sample(t), other.sample(t)
    assert np.max(np.abs(b.cog_x - a.cog_x - 1.5)) < 1e-12 and np.max(np.abs(b.zmp_x - a.zmp_x - 1.5)) < 1e-12
    assert np.max(np.abs(b.feet["left"].x - a.feet["right"].x - 1.5)) < 1e-12
    assert other.steps[0].stance == "right"


def test_a_single_step_starts_and_stops():
    plan = WalkPlan(PAPER, 1)
    assert [s.kind for s in plan.steps] == ["walk", "stop"]
    assert plan.sample(plan.end_time_s).cog_x == pytest.approx(plan.steps[0].landing_x, abs=1e-12)
    assert _margins(plan).min() >= 0.02


def test_no_steps_is_standing():
    plan = WalkPlan(PAPER, 0, x_start_m=0.2)
    sample = plan.sample(100.0)
    assert plan.steps == () and sample.support == "double" and sample.cog_x == 0.2 and sample.cog_v == 0.0


# --- the swing foot ------------------------------------------------------------------------


def _swing_checks(plan, step, target_x):
    ankle = PAPER.ankle_height_m
    t = np.linspace(step.t_start_s, step.t_end_s - 1e-9, 801)
    foot = plan.sample(t).feet[step.swing]
    assert not np.any(foot.in_contact)
    assert foot.z.min() >= ankle - 1e-15
    assert foot.z.max() - ankle == pytest.approx(PAPER.swing_height_m, rel=1e-4)
    lift, land = plan.sample(step.t_start_s).feet[step.swing], plan.sample(step.t_end_s - 1e-12).feet[step.swing]
    for sample, x in ((lift, step.lift_x), (land, target_x)):
        assert (sample.x, sample.z) == pytest.approx((x, ankle), abs=1e-9)
        assert (sample.vx, sample.vz, sample.ax, sample.az) == pytest.approx((0, 0, 0, 0), abs=1e-8)
    after = plan.sample(step.t_end_s).feet[step.swing]
    assert after.in_contact and after.x == pytest.approx(target_x, abs=1e-12)


def _foot_rates_match_finite_differences(plan, t):
    mid, ahead, behind = (plan.sample(t + d) for d in (0.0, FD_H, -FD_H))
    for name in ("left", "right"):
        for pos, vel in (("x", "vx"), ("z", "vz"), ("vx", "ax"), ("vz", "az")):
            fd = (getattr(ahead.feet[name], pos) - getattr(behind.feet[name], pos)) / (2 * FD_H)
            assert np.max(np.abs(fd - getattr(mid.feet[name], vel))) < 1e-4, (name, pos)


def test_swing_foot_is_c2_with_its_lift_and_landing(paper_plan):
    for step in (paper_plan.steps[0], paper_plan.steps[7], paper_plan.steps[-1]):
        _swing_checks(paper_plan, step, step.landing_x)
    # Second differences across lift-off and touch-down too: the feet are C2 everywhere.
    _foot_rates_match_finite_differences(paper_plan, _times(paper_plan, dt=0.0031)[1:])


def _pose_is_the_sample(plan, times):
    """Every time: :meth:`WalkPlan.pose` holds :meth:`WalkPlan.sample`'s values, bit for bit."""
    for t in times:
        t = float(t)
        pose, sample = plan.pose(t), plan.sample(t)
        for field in ("t", "cog_x", "cog_v", "phase", "step_index", "support", "stance_x"):
            assert getattr(pose, field) == getattr(sample, field), (t, field)
        assert pose.feet == tuple((sample.feet[f].x, sample.feet[f].z, sample.feet[f].in_contact) for f in FEET), t


def test_pose_is_the_sample_without_the_rates_before_and_after_replans():
    plan = WalkPlan(PAPER, 6)
    _pose_is_the_sample(plan, np.arange(0.0, plan.end_time_s + 1.0, 0.01))
    assert plan.pose(3.0) is plan.pose(3.0)  # kept like the samples
    step = plan.steps[2]
    t_s = step.t_start_s + 0.4
    before = plan.pose(t_s + 0.1)
    plan.replan(t_s, _contact_segment(plan, t_s, k=150.0, m=35.6), step.stance_x + 0.07)
    after = plan.pose(t_s + 0.1)
    assert after is not before and after.cog_x != before.cog_x  # the replan dropped the kept poses
    _pose_is_the_sample(plan, np.arange(t_s - 0.2, plan.end_time_s + 1.0, 0.01))
    copy = plan.copy()
    _pose_is_the_sample(copy, np.arange(0.0, copy.end_time_s + 1.0, 0.05))
    with pytest.raises(ValueError, match="t must be >= 0"):
        plan.pose(-0.1)


# --- replanning ----------------------------------------------------------------------------


def _contact_segment(plan, t_s, **push):
    now = plan.sample(t_s)
    return PushSegment(now.cog_x - now.stance_x, now.cog_v, PAPER.cog_height_m, **push)


def test_replan_with_a_push_keeps_everything_continuous_and_lands_at_the_target():
    plan = WalkPlan(PAPER, 20)
    step = plan.steps[2]
    t_s = step.t_start_s + 0.55
    before = {t: plan.sample(t) for t in (t_s - 0.3, t_s - 1e-10)}
    target = step.stance_x + 0.077
    segment = _contact_segment(plan, t_s, k=150.0, m=35.6)
    plan.replan(t_s, segment, target)
    for t, sample in before.items():
        assert plan.sample(t).cog_x == sample.cog_x and plan.sample(t).feet[step.swing].x == sample.feet[step.swing].x
    old, new = before[t_s - 1e-10], plan.sample(t_s)
    assert (new.cog_x, new.cog_v) == pytest.approx((old.cog_x, old.cog_v), abs=1e-9)
    foot_old, foot_new = old.feet[step.swing], new.feet[step.swing]
    assert (foot_new.x, foot_new.vx, foot_new.ax) == pytest.approx((foot_old.x, foot_old.vx, foot_old.ax), abs=1e-8)
    # The rest of the step is eq. 19 with the spring, integrated independently.
    k_m = 150.0 / 35.6
    x_c = segment.x_c
    expected = _integrate(
        lambda t, y: [y[1], G / PAPER.cog_height_m * y[0] - k_m * (y[0] - x_c)], [x_c, new.cog_v], step.t_end_s - t_s
    )
    end = plan.sample(step.t_end_s - 1e-10)
    assert (end.cog_x - step.stance_x, end.cog_v) == pytest.approx(tuple(expected), abs=1e-8)
    replanned = plan.steps[2]
    assert replanned.landing_x == target and [s.kind for s in plan.steps] == ["walk"] * 3 + ["stop"]
    _swing_checks(plan, replanned, target)
    _foot_rates_match_finite_differences(plan, np.linspace(step.t_start_s, plan.end_time_s + 0.5, 701))
    final = plan.sample(plan.end_time_s + 1.0)
    assert final.cog_x == pytest.approx(target, abs=1e-12) and final.feet["left"].x == final.feet["right"].x == target
    assert final.step_index == 3


def test_replanned_plan_is_still_the_lipm_about_its_zmp_where_no_force_acts():
    plan = WalkPlan(PAPER, 20)
    t_s = plan.steps[1].t_start_s + 0.4
    plan.replan(t_s, _contact_segment(plan, t_s, k=0.0, m=35.6), plan.steps[1].stance_x + 0.1)
    s = plan.sample(_times(plan))
    assert np.max(np.abs(s.cog_a - G / PAPER.cog_height_m * (s.cog_x - s.zmp_x))) < 1e-6
    assert _margins(plan).min() > 0.02


def test_replan_twice_in_a_step_and_again_in_the_stop_step():
    plan = WalkPlan(PAPER, 20)
    step = plan.steps[3]
    for t_s, target in ((step.t_start_s + 0.3, step.stance_x + 0.09), (step.t_start_s + 0.6, step.stance_x + 0.08)):
        old = plan.sample(t_s - 1e-10)
        now = plan.sample(t_s)
        pushing = ConstantForceSegment(now.cog_x - now.stance_x, now.cog_v, PAPER.cog_height_m, 5.0, 35.6)
        plan.replan(t_s, pushing, target)
        new = plan.sample(t_s)
        assert (new.cog_x, new.cog_v) == pytest.approx((old.cog_x, old.cog_v), abs=1e-9)
        assert new.feet[step.swing].ax == pytest.approx(old.feet[step.swing].ax, abs=1e-7)
    _swing_checks(plan, plan.steps[3], step.stance_x + 0.08)
    stop = plan.steps[4]
    assert stop.kind == "stop" and stop.swing == step.stance
    # The stopping controller's second call: the step after contact lands beside the stance foot.
    t_s = stop.t_start_s
    plan.replan(t_s, _contact_segment(plan, t_s, k=150.0, m=35.6, x_spring=-0.05), stop.stance_x)
    assert [s.kind for s in plan.steps][3:] == ["walk", "walk"]
    end = plan.sample(plan.end_time_s - 1e-9)
    assert end.support == "double" and end.cog_x == pytest.approx(stop.stance_x, abs=1e-9)
    assert plan.sample(plan.end_time_s + 2.0).cog_v == 0.0


# --- invalid input -------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "words"),
    [
        (lambda: WalkPlan("paper", 3), "GaitParams"),
        (lambda: WalkPlan(PAPER, -1), "n_steps"),
        (lambda: WalkPlan(PAPER, 2.5), "n_steps"),
        (lambda: WalkPlan(PAPER, True), "n_steps"),
        (lambda: WalkPlan(PAPER, 3, first_swing="middle"), "first_swing"),
        (lambda: WalkPlan(PAPER, 3, x_start_m=math.nan), "x_start_m"),
        (lambda: WalkPlan(PAPER, 3).sample(-0.1), "t must be >= 0"),
        (lambda: WalkPlan(PAPER, 3).sample(math.nan), "t must be >= 0"),
        (lambda: WalkPlan(PAPER, 3).sample(math.inf), "finite"),
        (lambda: WalkPlan(PAPER, 3).sample(np.array([0.0, -1.0])), "t must be >= 0"),
        (lambda: WalkPlan(PAPER, 3).replan(1.0, LipmSegment(0.0, 0.0, 0.55), 0.1), "not inside a single-support step"),
        (lambda: WalkPlan(PAPER, 3).replan(math.inf, LipmSegment(0.0, 0.0, 0.55), 0.1), "t_s"),
        (lambda: WalkPlan(PAPER, 3).replan(2.5, LipmSegment(0.0, 0.0, 0.55), math.nan), "next_foot_x"),
        (lambda: WalkPlan(PAPER, 3).replan(2.5, object(), 0.1), "state"),
        (lambda: LipmSegment(0.0, 0.1, 0.0), "z_b"),
        (lambda: PushSegment(0.0, 0.1, 0.55, -1.0, 35.6), "k"),
        (lambda: PushSegment(0.0, 0.1, 0.55, 150.0, 0.0), "m"),
        (lambda: PushSegment(0.0, 0.1, 0.55, 150.0, 35.6, x_spring=math.nan), "x_spring"),
        (lambda: ConstantForceSegment(0.0, math.nan, 0.55, 5.0, 35.6), "v_v"),
        (lambda: MovingZmpSegment(0.0, 0.0, 0.55, [0.0, math.inf]), "zmp_coefficients"),
        (lambda: MovingZmpSegment(0.0, 0.0, 0.55, []), "zmp_coefficients"),
        (lambda: GaitParams(start_shift_s=2.5), "start_shift_s"),
        (lambda: GaitParams(step_period_s=0.0), "step_period_s"),
        (lambda: GaitParams(ankle_height_m=-0.01), "ankle_height_m"),
    ],
)
def test_invalid_input_raises(build, words):
    with pytest.raises(ValueError, match=words):
        build()


@pytest.mark.parametrize("new_end", [-0.4, +0.3], ids=["sooner", "later"])
def test_replan_moves_the_touch_down_and_keeps_the_feet_c2(new_end):
    plan = WalkPlan(PAPER, 20)
    step = plan.steps[3]
    t_s = step.t_start_s + 0.3
    old = plan.sample(t_s - 1e-10)
    end = step.t_end_s + new_end
    target = step.landing_x + 0.02
    plan.replan(t_s, LipmSegment(old.cog_x - step.stance_x, old.cog_v, PAPER.cog_height_m), target, end_time_s=end)
    replanned = plan.steps[3]
    assert replanned.t_end_s == pytest.approx(end) and replanned.landing_x == target
    new = plan.sample(t_s)
    foot_old, foot_new = old.feet[step.swing], new.feet[step.swing]
    assert (foot_new.x, foot_new.z, foot_new.vx, foot_new.vz, foot_new.ax, foot_new.az) == pytest.approx(
        (foot_old.x, foot_old.z, foot_old.vx, foot_old.vz, foot_old.ax, foot_old.az), abs=1e-8
    )
    t = np.linspace(t_s, end - 1e-9, 601)
    foot = plan.sample(t).feet[step.swing]
    assert foot.z.min() >= PAPER.ankle_height_m - 1e-12
    assert foot.z.max() - PAPER.ankle_height_m >= 0.8 * PAPER.swing_height_m  # it still clears the floor
    land = plan.sample(end - 1e-12).feet[step.swing]
    assert (land.x, land.z, land.vx, land.vz, land.ax, land.az) == pytest.approx(
        (target, PAPER.ankle_height_m, 0, 0, 0, 0), abs=1e-8
    )
    assert plan.sample(end + 1e-9).feet[step.swing].in_contact
    _foot_rates_match_finite_differences(plan, np.linspace(t_s + 0.001, end + 0.5, 501))


def test_replan_rejects_an_end_before_now():
    plan = WalkPlan(PAPER, 20)
    step = plan.steps[3]
    t_s = step.t_start_s + 0.3
    with pytest.raises(ValueError, match="end_time_s"):
        plan.replan(t_s, LipmSegment(0.0, 0.2, PAPER.cog_height_m), step.landing_x, end_time_s=t_s)


def test_the_moving_zmp_series_is_numpys_bit_for_bit():
    """MovingZmpSegment sums its particular solution in floats: the numbers numpy's arrays give."""
    rng = np.random.default_rng(3)
    for degree in range(0, 7):
        coefficients = rng.uniform(-1.0, 1.0, degree + 1)
        z_b, g = 0.45, 9.81
        series, term, scale = np.zeros(coefficients.size + 1), coefficients, 1.0
        while np.any(term != 0):  # the array recurrence, polyder twice per term
            series[: term.size] += scale * term
            term = np.polynomial.polynomial.polyder(term, 2) if term.size > 2 else term[:1] * 0
            scale *= z_b / g
        segment = MovingZmpSegment(0.01, 0.2, z_b, coefficients, g)
        assert np.array_equal(segment._particular, series)
        assert np.array_equal(segment._particular_rate, np.polynomial.polynomial.polyder(series) if series.size > 1 else series * 0)
