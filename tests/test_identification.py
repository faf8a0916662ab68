"""The obstacle identification and the give-way rule, against push histories integrated from the
obstacles' physics here (not from the module).

The histories. The robot walks on as before the contact: periodic LIPM walking (COG height 0.6 m,
1 s steps of 0.1 m, so 0.1 m/s on average, the nominal speed), the contact at a random phase of
the step. It pushes through its arms, a spring of k_arm = 150 N/m (f_max over the hand's 0.1 m
reach) from the COG to the hand, the push clipped to [0, f_max]: f = clip(k_arm (x_r - x), 0, f_max),
with x_r the COG's travel since contact and x the hand's, which stays on the obstacle:

- wall: x = 0 (the push ramps up with the COG's travel);
- board: a 2 kg plate on a spring k, damped at 20 % of critical: m x'' = f - c x' - k x;
- viscous box (massless): c x' = f;
- sliding box (massless, quasi-static): stuck while the push is below F0 = mu m g; sliding, the
  push stays F0, so x = x_r - F0 / k_arm.

Board and viscous box are integrated by RK4 at 2 ms, every seed at once. The robot senses at
50 Hz the push with the residue of its tare (uniform in +-0.2 N) and white noise of 0.5 N std, the
hand's travel with noise of 0.1 mm and its speed with noise of 2 mm/s.
"""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

from lipm_push_env.control import identification as ident
from lipm_push_env.control.identification import (
    GIVE_WAY,
    HOLD,
    UNDECIDED,
    IdentificationParams,
    ObstacleIdentifier,
    decide,
    identify,
)
from lipm_push_env.envs.outcomes import EITHER, MUST_STOP, MUST_WALK_ON, requirement

G = 9.81
COG_HEIGHT_M, STEP_S, STRIDE_M = 0.6, 1.0, 0.1
V_NOM_M_S = STRIDE_M / STEP_S
K_ARM_N_PER_M, F_MAX_N = 150.0, 15.0
RATE_HZ, DURATION_S, DT_S = 50.0, 1.5, 0.002
NOISE_N, TARE_RESIDUE_N, TRAVEL_NOISE_M, SPEED_NOISE_M_S = 0.5, 0.2, 1e-4, 0.002
PLATE_KG, PLATE_DAMPING_RATIO = 2.0, 0.2
LIMIT_N = 0.8 * F_MAX_N
SEEDS = 40
P = IdentificationParams()


def _cog(u):
    """COG travel of periodic LIPM walking at time ``u`` from the start of a step, and its speed."""
    w = math.sqrt(G / COG_HEIGHT_M)
    steps, tau = np.divmod(u, STEP_S)
    a = 0.5 * STRIDE_M / math.sinh(0.5 * w * STEP_S)
    return steps * STRIDE_M + a * np.sinh(w * (tau - 0.5 * STEP_S)) + 0.5 * STRIDE_M, a * w * np.cosh(w * (tau - 0.5 * STEP_S))


def _robot(t, phase):
    """The COG's travel since the contact at ``phase`` into a step, and its speed, at time ``t``."""
    x, v = _cog(phase + t)
    return x - _cog(phase)[0], v


def _push(t, x, phase):
    return np.clip(K_ARM_N_PER_M * (_robot(t, phase)[0] - x), 0.0, F_MAX_N)


def _rk4(rhs, y0, every):
    """Integrate ``y' = rhs(t, y)`` from 0 to DURATION_S at DT_S; the states every ``every`` steps."""
    y, out = np.array(y0, dtype=float), [np.array(y0, dtype=float)]
    steps = round(DURATION_S / DT_S)
    for i in range(steps):
        t = i * DT_S
        k1 = rhs(t, y)
        k2 = rhs(t + DT_S / 2, y + DT_S / 2 * k1)
        k3 = rhs(t + DT_S / 2, y + DT_S / 2 * k2)
        k4 = rhs(t + DT_S, y + DT_S * k3)
        y = y + DT_S / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if (i + 1) % every == 0:
            out.append(y)
    return np.array(out)


def motion(kind: str, values: np.ndarray, phases: np.ndarray):
    """The true push, hand travel and speed (each samples x seeds) of one obstacle kind, the
    obstacle's parameter per seed (wall: unused; board: k; viscous: c; sliding: F0)."""
    every = round(1.0 / (RATE_HZ * DT_S))
    t = np.arange(round(DURATION_S * RATE_HZ) + 1)[:, None] / RATE_HZ
    if kind == "board":
        k, m = values, PLATE_KG
        c = 2 * PLATE_DAMPING_RATIO * np.sqrt(k * m)
        y = _rk4(lambda s, y: np.array([y[1], (_push(s, y[0], phases) - c * y[1] - k * y[0]) / m]),
                 np.zeros((2, values.size)), every)
        x, v = y[:, 0], y[:, 1]
    elif kind == "viscous":
        x = _rk4(lambda s, y: _push(s, y, phases) / values, np.zeros(values.size), every)
        v = _push(t, x, phases) / values
    else:
        x_r, v_r = _robot(t, phases)
        moves = (kind == "sliding") & (values < F_MAX_N)
        x = np.where(moves, np.maximum(x_r - values / K_ARM_N_PER_M, 0.0), 0.0)
        v = np.where(x > 0.0, v_r, 0.0)
    return _push(t, x, phases), x, v


def histories(kind: str, values, seed: int = 0):
    """Sensed histories (force, travel, speed; samples x seeds), and the true ones."""
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng([seed, len(kind)])
    phases = rng.uniform(0.0, STEP_S, values.size)
    f, x, v = motion(kind, values, phases)
    sensed = (
        f + rng.uniform(-TARE_RESIDUE_N, TARE_RESIDUE_N, values.size) + rng.normal(0.0, NOISE_N, f.shape),
        x + rng.normal(0.0, TRAVEL_NOISE_M, x.shape),
        v + rng.normal(0.0, SPEED_NOISE_M_S, v.shape),
    )
    return sensed, (f, x, v)


def run(f, d, v, params=P, v_nom=V_NOM_M_S):
    """Feed one history sample by sample: the first decision that is not undecided (or the last
    decision), the time it came, and the identification at the end."""
    identifier = ObstacleIdentifier(params)
    first, first_t = None, math.nan
    for i, sample in enumerate(zip(f, d, v)):
        identifier.add(*sample)
        decision = identifier.decision(NOISE_N, F_MAX_N, v_nom)
        if first is None and decision.action != UNDECIDED:
            first, first_t = decision, i / RATE_HZ
    return first or decision, first_t, identifier.fit()


def _expected(kind: str, value: float, v_nom: float = V_NOM_M_S) -> str | None:
    """The action the task demands (outcomes.requirement), None where either counts; for a viscous
    box, the walk-on at ``v_nom``: give way while c v_nom is within the reserve (decide's rule)."""
    if kind == "viscous":
        push = value * v_nom
        return GIVE_WAY if push <= LIMIT_N else (HOLD if push >= F_MAX_N else None)
    mu = 0.5
    demand = requirement(kind, value / (mu * G), mu, F_MAX_N)
    return {MUST_WALK_ON: GIVE_WAY, MUST_STOP: HOLD, EITHER: None}[demand]


CLEAR = {
    "wall": (0.0, 0.0, "wall"),
    "board": (300.0, 3000.0, "board"),
    "viscous": (5.0, 100.0, "viscous"),
    "heavy viscous": (160.0, 200.0, "viscous"),
    "light box": (1.0, 9.0, "sliding"),
    "heavy box": (16.0, 30.0, "wall"),
}
"""Cases far from the boundaries: (lowest, highest parameter, the kind they show by the end)."""


def _kind(case: str) -> str:
    return {"heavy viscous": "viscous", "light box": "sliding", "heavy box": "sliding"}.get(case, case)


class Runs(NamedTuple):
    values: np.ndarray
    decisions: list
    times: list
    fits: list
    sensed: tuple
    true: tuple


@pytest.fixture(scope="module")
def clear_runs() -> dict[str, Runs]:
    """Every clear case over SEEDS seeds: the first decisions, their times, the final fits."""
    runs = {}
    for case, (low, high, _) in CLEAR.items():
        values = np.random.default_rng(len(case)).uniform(low, high, SEEDS)
        sensed, true = histories(_kind(case), values, seed=len(case))
        decisions, times, fits = zip(*(run(*(x[:, i] for x in sensed)) for i in range(SEEDS)))
        runs[case] = Runs(values, list(decisions), list(times), list(fits), sensed, true)
    return runs


@pytest.mark.parametrize("case", CLEAR)
def test_clear_cases_are_decided_as_the_task_demands(clear_runs, case):
    runs = clear_runs[case]
    expected = [_expected(_kind(case), value) for value in runs.values]
    assert None not in expected, "a clear case has a value where either counts"
    right = [decision.action == want for decision, want in zip(runs.decisions, expected)]
    wrong = [(round(float(x), 2), d.action, d.reason) for x, d, ok in zip(runs.values, runs.decisions, right) if not ok]
    assert np.mean(right) >= 0.95, wrong
    # Decided early: mostly before the push would reach f_max against a wall (1 s of walking).
    assert np.nanmedian(runs.times) < 1.0


@pytest.mark.parametrize("case", CLEAR)
def test_clear_cases_are_identified_as_their_kind(clear_runs, case):
    kinds = [decide(fit, NOISE_N, F_MAX_N).kind for fit in clear_runs[case].fits]
    assert np.mean([kind == CLEAR[case][2] for kind in kinds]) >= 0.95, kinds


def _model(fit, name):
    return next(model for model in fit.models if model.name == name)


def test_a_sliding_box_s_friction_within_the_noise_and_the_tare_residue(clear_runs):
    runs = clear_runs["light box"]
    for value, fit in zip(runs.values, runs.fits):
        # The push while sliding is F0 exactly: the mean of n samples errs by the tare residue
        # plus the noise's mean.
        tolerance = TARE_RESIDUE_N + 4 * NOISE_N / math.sqrt(fit.fit_samples)
        assert _model(fit, "coulomb").f0_n == pytest.approx(value, abs=tolerance)


@pytest.mark.parametrize("case", ["viscous", "heavy viscous"])
def test_a_viscous_box_s_damping_within_the_noise_and_the_tare_residue(clear_runs, case):
    runs = clear_runs[case]
    for i, (value, fit) in enumerate(zip(runs.values, runs.fits)):
        v = runs.sensed[2][-fit.fit_samples:, i]
        # c = sum(v f) / sum(v^2): the residue b adds b sum(v) / sum(v^2), the noise sigma /
        # sqrt(sum(v^2)) per standard error, the speed's noise a fraction n s_v^2 / sum(v^2) less.
        sv2 = np.sum(v**2)
        tolerance = (TARE_RESIDUE_N * np.sum(np.abs(v)) + value * v.size * SPEED_NOISE_M_S**2) / sv2 + 4 * NOISE_N / math.sqrt(sv2)
        assert _model(fit, "damper").c_n_s_per_m == pytest.approx(value, abs=tolerance)


def test_a_board_s_stiffness_within_the_noise_the_tare_residue_and_the_plate_s_dynamics(clear_runs):
    runs = clear_runs["board"]
    f_true, x_true, _ = runs.true
    for i, (value, fit) in enumerate(zip(runs.values, runs.fits)):
        x, f = x_true[-fit.fit_samples:, i], f_true[-fit.fit_samples:, i]
        # k = sum(d f) / sum(d^2); of the push, f - k x is the plate's inertia and damping, which
        # the spring does not hold: it shifts k by sum(x (f - k x)) / sum(x^2).
        sx2 = np.sum(x**2)
        dynamics = abs(np.sum(x * (f - value * x))) / sx2
        tolerance = dynamics + TARE_RESIDUE_N * np.sum(np.abs(x)) / sx2 + 4 * NOISE_N / math.sqrt(sx2)
        assert _model(fit, "spring").k_n_per_m == pytest.approx(value, abs=tolerance)
        assert tolerance < 0.1 * value


def test_a_wall_is_held_once_the_average_push_is_clearly_past_the_reserve(clear_runs):
    f = clear_runs["wall"].sensed[0][:, 0]
    identifier = ObstacleIdentifier()
    average = f[0]
    for i, force in enumerate(f):
        identifier.add(force, 0.0, 0.0)
        average = average + (force - average) / P.average_samples if i else force
        decision = identifier.decision(NOISE_N, F_MAX_N)
        bound = average - P.confidence_z * NOISE_N * math.sqrt(1 / (2 * P.average_samples - 1))
        assert identifier.fit().models == ()
        assert decision.action == (HOLD if i + 1 >= P.min_samples and bound >= LIMIT_N else UNDECIDED), i
        assert decision.kind in ("wall", "unknown")
    assert decision.action == HOLD and decision.kind == "wall"


BOUNDARY = {"box near the reserve": ("sliding", 10.0, 16.0), "viscous box near the reserve": ("viscous", 100.0, 160.0)}


@pytest.mark.parametrize("case", BOUNDARY)
def test_near_the_boundary_nothing_the_task_forbids(case):
    kind, low, high = BOUNDARY[case]
    values = np.linspace(low, high, SEEDS)
    (f, d, v), _ = histories(kind, values, seed=7)
    forbidden = []
    for i, value in enumerate(values):
        action = run(f[:, i], d[:, i], v[:, i])[0].action
        # A walk-on where the obstacle needs f_max, or a stop where it needs at most the reserve.
        if action != UNDECIDED and _expected(kind, value) not in (None, action):
            forbidden.append((round(float(value), 2), action))
    assert len(forbidden) <= 0.05 * SEEDS, forbidden


def test_a_heavy_viscous_box_is_held_with_the_speed_a_walk_on_could_keep(clear_runs):
    runs = clear_runs["heavy viscous"]
    held = [(value, decision) for value, decision in zip(runs.values, runs.decisions) if decision.action == HOLD]
    assert len(held) >= 0.95 * SEEDS
    for value, decision in held:  # at v_nom the push c v_nom is past the reserve
        assert decision.speed_limit_m_s < V_NOM_M_S
        if decision.model == "damper":  # at the first decision, from a few samples
            assert decision.speed_limit_m_s == pytest.approx(LIMIT_N / value, rel=0.15)


def _steady(speed_m_s: float, force_n: float, samples: int = 40):
    """A box pushed at a constant speed with a constant push: v and 1 are proportional."""
    rng = np.random.default_rng(3)
    t = np.arange(samples) / RATE_HZ
    return force_n + rng.normal(0.0, NOISE_N, samples), 0.003 + speed_m_s * t, np.full(samples, speed_m_s)


@pytest.mark.parametrize("speed, action", [(V_NOM_M_S, GIVE_WAY), (0.03, UNDECIDED)])
def test_a_steady_speed_leaves_the_full_model_out_and_damper_and_coulomb_must_agree(speed, action):
    f, d, v = _steady(speed, 5.0)
    fit = identify(f, d, v)
    assert [model.name for model in fit.models] == ["spring", "damper", "coulomb"]
    damper, coulomb = _model(fit, "damper"), _model(fit, "coulomb")
    assert damper.rss_n2 == pytest.approx(coulomb.rss_n2)
    assert damper.c_n_s_per_m * speed == pytest.approx(coulomb.f0_n)
    # At v_nom both need the same push; at 0.03 m/s the damper needs 5 N * 0.1 / 0.03 = 17 N at v_nom.
    decision = decide(fit, NOISE_N, F_MAX_N)
    assert decision.action == action, decision.reason


def _fed(f, d, v, upto):
    identifier = ObstacleIdentifier()
    for sample in zip(f[:upto], d[:upto], v[:upto]):
        identifier.add(*sample)
    return identifier


def _assert_same_fit(a, b, rtol=1e-9):
    assert a.samples == b.samples and a.fit_samples == b.fit_samples
    np.testing.assert_allclose([a.travel_m, a.force_n, a.speed_m_s], [b.travel_m, b.force_n, b.speed_m_s], rtol=rtol)
    assert [(m.name, m.kind, m.columns) for m in a.models] == [(m.name, m.kind, m.columns) for m in b.models]
    for x, y in zip(a.models, b.models):
        np.testing.assert_allclose(x.coefficients, y.coefficients, rtol=rtol, err_msg=x.name)
        np.testing.assert_allclose(x.rss_n2, y.rss_n2, rtol=rtol, err_msg=x.name)
        np.testing.assert_allclose(x.inverse, y.inverse, rtol=rtol, atol=rtol * np.max(np.abs(y.inverse)), err_msg=x.name)


@pytest.mark.parametrize("kind, value", [("wall", 0.0), ("board", 800.0), ("viscous", 40.0), ("sliding", 6.0)])
def test_the_incremental_form_equals_the_batch_fit(kind, value):
    (f, d, v), _ = histories(kind, [value], seed=11)
    f, d, v = f[:, 0], d[:, 0], v[:, 0]
    identifier = ObstacleIdentifier()
    for n in range(f.size + 1):
        if n:
            identifier.add(f[n - 1], d[n - 1], v[n - 1])
        batch = identify(f[:n], d[:n], v[:n])
        _assert_same_fit(identifier.fit(), batch)
        a, b = identifier.decision(NOISE_N, F_MAX_N), decide(batch, NOISE_N, F_MAX_N)
        assert (a.action, a.kind, a.model) == (b.action, b.kind, b.model)
        np.testing.assert_allclose(a[4:], b[4:], rtol=1e-9)
    assert identifier.fit().models or kind == "wall"


def test_reset_forgets_every_sample():
    identifier = _fed(*_steady(0.1, 5.0), 30)
    assert identifier.fit().models
    identifier.reset()
    assert identifier.fit() == ObstacleIdentifier().fit()


@pytest.mark.parametrize("sample, name", [((math.nan, 0.01, 0.1), "force_n"), ((1.0, math.inf, 0.1), "travel_m"),
                                          ((1.0, 0.01, -math.inf), "speed_m_s")])
def test_a_non_finite_sample_is_refused_by_name_and_leaves_the_state(sample, name):
    identifier = _fed(*_steady(0.1, 5.0), 20)
    before = identifier.fit()
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        identifier.add(*sample)
    assert identifier.fit() == before
    f, d, v = (np.array([x]) for x in sample)
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        identify(f, d, v)


def test_histories_of_unequal_or_wrong_shape_are_refused():
    f, d, v = _steady(0.1, 5.0)
    with pytest.raises(ValueError, match="travel_m must be one-dimensional and as long as force_n"):
        identify(f, d[:-1], v)
    with pytest.raises(ValueError, match="speed_m_s must be one-dimensional"):
        identify(f, d, v[:, None])


@pytest.mark.parametrize("args, message", [
    ((-0.5, F_MAX_N, V_NOM_M_S), "noise_std_n must be > 0"),
    ((0.0, F_MAX_N, V_NOM_M_S), "noise_std_n must be > 0"),
    ((math.nan, F_MAX_N, V_NOM_M_S), "noise_std_n must be finite"),
    ((NOISE_N, 0.0, V_NOM_M_S), "f_max_n must be > 0"),
    ((NOISE_N, F_MAX_N, -0.1), "v_nom_m_s must be >= 0"),
])
def test_decide_refuses_bad_noise_f_max_and_speed(args, message):
    with pytest.raises(ValueError, match=message):
        decide(identify(*_steady(0.1, 5.0)), *args)


@pytest.mark.parametrize("samples", [0, 1, P.min_samples - 1])
def test_too_few_samples_are_undecided(samples):
    f, d, v = _steady(0.1, 5.0, samples)
    for fit in (identify(f, d, v), _fed(f, d, v, samples).fit()):
        assert fit.models == ()
        decision = decide(fit, NOISE_N, F_MAX_N)
        assert (decision.action, decision.kind, decision.model) == (UNDECIDED, "unknown", "")
        assert decision.reason.startswith(f"not enough data: {samples} samples since contact")
        assert math.isnan(decision.push_n)


def test_moving_with_too_few_samples_since_the_onset_is_undecided():
    f, d, v = _steady(0.1, 5.0, 30)
    d[:25] = 0.0  # the travel's onset at the 26th sample
    decision = decide(identify(f, d, v), NOISE_N, F_MAX_N)
    assert decision.action == UNDECIDED
    assert decision.reason == f"moving, 5 samples since the onset of travel, {P.min_samples} needed"


@pytest.mark.parametrize("change, message", [
    ({"min_samples": 3}, "IdentificationParams.min_samples must be >= 4"),
    ({"min_samples": 10.5}, "IdentificationParams.min_samples must be a whole number"),
    ({"confidence_z": 0.0}, "IdentificationParams.confidence_z must be > 0"),
    ({"give_way_fraction": 1.2}, "IdentificationParams.give_way_fraction must be <= 1"),
    ({"rcond": math.nan}, "IdentificationParams.rcond must be finite"),
])
def test_parameters_are_checked_at_construction(change, message):
    with pytest.raises(ValueError, match=message):
        IdentificationParams(**change)


def test_every_parameter_has_units_and_a_doc():
    for field in dataclasses.fields(IdentificationParams):
        assert field.metadata["doc"].endswith(("]", "(dimensionless)")), field.name


def test_the_module_imports_numpy_and_the_core_only():
    tree = ast.parse(Path(ident.__file__).read_text(encoding="utf-8"))
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    imported |= {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert imported == {"__future__", "dataclasses", "math", "typing", "numpy", "lipm_push_env.core.params"}
