"""The identification's models for v3's kinds: each kind's push, taken by the rig's pusher moving
at an excited speed (a steady walk plus a swing of the speed, as a robot would excite it to tell
a damper from Coulomb friction), is fitted by ``identify``'s ``"full"`` model with the
coefficients of the kind's closed form, and the kind's declared ``model_family`` is among the
fits that hold. The kinds' mechanisms are cases of ``f = k d + c v + F0``: the identification
needs no new family for them, only the speed's excitation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lipm_push_env.control.identification import identify
from lipm_push_env.sim.obstacles import (
    Door,
    DoorParams,
    PaddedWall,
    PaddedWallParams,
    Person,
    PersonParams,
    StickingBox,
    StickingBoxParams,
)
from lipm_push_env.sim.obstacles.rig import PUSHER_GAP_M, Rig
from lipm_push_env.sim.obstacles.unit import HAND_RADIUS_M

CONTROL_S = 0.02
"""The robot's control period: the rate the push is sampled at [s]."""
WALK_M_S = 0.03
"""The steady part of the hand's speed [m/s]."""
SWING_M_S, SWING_HZ = 0.02, 1.5
"""The speed's excitation: a sinusoid of this amplitude and frequency on top of the walk."""
G = 9.81


def excited_push(unit, seconds: float, swing_hz: float = SWING_HZ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(push, travel past the touch, speed) sampled every control period while the pusher is
    driven at ``WALK_M_S + SWING_M_S sin(2 pi f t)`` from touching the face; travel and speed are
    the driven path's (the stiff servo follows it within a millimetre): smooth, as the identification
    assumes (noise on the speed would attenuate c and let k stand in for it)."""
    rig = Rig(unit, face_x_m=1.0)
    touch = 1.0 - HAND_RADIUS_M
    w = 2.0 * math.pi * swing_hz
    path = lambda t: touch + WALK_M_S * t + SWING_M_S / w * (1.0 - math.cos(w * t))  # noqa: E731
    rig.data.qpos[rig.pusher_qpos] = PUSHER_GAP_M  # start at the touch
    rec = rig.run(seconds, target=path)
    every = round(CONTROL_S / rig.model.opt.timestep)
    t = rec["time_s"][every - 1 :: every]
    travel = np.array([path(x) for x in t]) - touch
    return rec["push_n"][every - 1 :: every], travel, WALK_M_S + SWING_M_S * np.sin(w * t)


def full_fit(force, travel, speed, skip: int = 10):
    """The ``"full"`` fit and the names of every fit identify keeps, past the first samples (the touch's transient)."""
    found = identify(force[skip:], travel[skip:], speed[skip:])
    fits = {m.name: m for m in found.models}
    return fits["full"], set(fits)


def test_a_padded_wall_is_a_spring_and_damper():
    p = PaddedWallParams(stiffness_n_per_m=800.0, damping_n_s_per_m=40.0, travel_m=0.04, face_mass_kg=0.2)
    full, names = full_fit(*excited_push(PaddedWall(p), 1.0))
    # MuJoCo's soft contact sits in series with the pad (1/k_fit = 1/k + 1/k_contact): the hand's
    # travel includes its few millimetres of penetration, so the fit is a little softer than the pad.
    assert 0.85 * 800.0 < full.k_n_per_m < 800.0
    assert 0.5 * 40.0 < full.c_n_s_per_m < 1.5 * 40.0  # the damping seen through the soft contact, the least sure term
    assert abs(full.f0_n) < 0.3
    assert PaddedWall.model_family in names


def test_a_person_holding_their_ground_is_a_spring_and_damper_until_they_move():
    p = PersonParams(behaviour="hold", stiffness_n_per_m=1500.0, damping_n_s_per_m=150.0, mass_kg=30.0)
    # A slow swing: the body's 30 kg, which no model holds, biases k by -m w^2 (3% at 0.2 Hz).
    full, names = full_fit(*excited_push(Person(p), 5.0, swing_hz=0.2))
    assert full.k_n_per_m == pytest.approx(1500.0, rel=0.1)
    assert 0.5 * 150.0 < full.c_n_s_per_m < 1.5 * 150.0
    assert Person.model_family in names


def test_a_sliding_sticking_box_is_its_kinetic_friction():
    p = StickingBoxParams(mass_kg=4.0, kinetic_friction=0.2, static_friction=0.3)
    force, travel, speed = excited_push(StickingBox(p), 2.0)
    full, names = full_fit(force, travel, speed, skip=25)  # past the break-away at mu_s m g
    assert full.f0_n == pytest.approx(0.2 * 4.0 * G, rel=0.1)  # plus the box's inertia, m a, unmodelled
    assert StickingBox.model_family in names


def test_a_door_near_shut_is_its_preload_and_closer_through_the_lever_arm():
    """Near shut, theta ~ d / r: the push is ``tau_0 / r + (k / r^2) d + (c_open / r^2) v``."""
    r = 0.6
    p = DoorParams(lever_arm_m=r, panel_mass_kg=15.0, closer_preload_nm=3.0, closer_stiffness_nm_per_rad=4.0,
                   opening_damping_nm_s_per_rad=2.0)
    full, names = full_fit(*excited_push(Door(p), 1.0))
    assert full.f0_n == pytest.approx(3.0 / r, rel=0.1)
    assert full.k_n_per_m == pytest.approx(4.0 / r**2, rel=0.3)
    assert Door.model_family in names
