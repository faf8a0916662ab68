"""An independent ZMP for the tests: from every foot contact's force, by ``mujoco.mj_contactForce``.

The product measures the ZMP once, in :meth:`lipm_push_env.sim.simulation.Simulation.measure`, from
the feet's contact sensors (MuJoCo's net force of each sole and the point it reduces the sole's
contacts to). This module computes it another way, from the contacts in ``data.contact`` one by
one, so that tests can check the product's ZMP, support interval and margin against it.

Sagittal plane only: x forward, z up, floor at z = 0. The ZMP is the point on the floor about
which the contact forces have no moment about the y axis; the support interval is the x extent
of the soles in contact (both soles in double support); the margin is the ZMP's distance to the
interval's nearest edge, negative outside it. The paper's walking is stable while the ZMP stays
inside the sole (its section 5, Fig. 12).

The three pure functions take plain numbers; :func:`read_zmp` gathers their input from a MuJoCo
``data.contact`` list with ``mujoco.mj_contactForce``; :func:`foot_geom_ids` names the robot's
sole geoms as it takes them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from lipm_push_env.robot.model import Biped


def zmp_x_from_contacts(points_x, points_z, forces) -> float:
    """ZMP on the floor from contact points and the forces acting on the robot there, m.

    With forces ``F_i`` (world frame, (n, 3), the floor pushing up is +z) at points ``(x_i, z_i)``,
    the moment about the y axis through ``(p, 0)`` is ``sum(z_i F_x,i - (x_i - p) F_z,i)``; it
    vanishes at ``p = sum(x_i F_z,i - z_i F_x,i) / sum(F_z,i)``. ``z_i`` is ~0 for floor
    contacts; it is kept so that tangential forces at slightly penetrating points are exact.
    """
    x = np.asarray(points_x, dtype=float)
    z = np.asarray(points_z, dtype=float)
    f = np.asarray(forces, dtype=float)
    if x.ndim != 1 or x.size == 0:
        raise ValueError(f"points_x must be a non-empty 1-D sequence, got shape {x.shape}")
    if z.shape != x.shape or f.shape != (x.size, 3):
        raise ValueError(
            f"points_z must have shape {x.shape} and forces ({x.size}, 3), got {z.shape} and {f.shape}"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z)) and np.all(np.isfinite(f))):
        raise ValueError("contact points and forces must be finite (no NaN or infinity)")
    total_normal = float(np.sum(f[:, 2]))
    if not total_normal > 0.0:
        raise ValueError(f"the total normal force must be > 0 for a ZMP to exist, got {total_normal!r} N")
    return _zmp_x(x.tolist(), z.tolist(), f[:, 0].tolist(), f[:, 2].tolist())


def _zmp_x(xs: list[float], zs: list[float], fxs: list[float], fzs: list[float]) -> float:
    """The ZMP of :func:`zmp_x_from_contacts`, for checked input with a positive total normal force."""
    return sum(x * fz - z * fx for x, z, fx, fz in zip(xs, zs, fxs, fzs)) / sum(fzs)


def support_interval(sole_centres_x, sole_length_m: float) -> tuple[float, float]:
    """(x_min, x_max) covered by the soles in contact, centred at ``sole_centres_x``, m.

    In the sagittal plane the support polygon of flat soles is the interval from the rear
    edge of the rearmost sole to the front edge of the foremost one.
    """
    centres = np.asarray(sole_centres_x, dtype=float).reshape(-1)
    if centres.size == 0:
        raise ValueError("sole_centres_x is empty: no sole is in contact, so there is no support interval")
    if not np.all(np.isfinite(centres)):
        raise ValueError(f"sole_centres_x must be finite, got {sole_centres_x!r}")
    _check_sole_length(sole_length_m)
    return _interval(centres.tolist(), sole_length_m)


def _check_sole_length(sole_length_m: float) -> None:
    if not (math.isfinite(sole_length_m) and sole_length_m > 0):
        raise ValueError(f"sole_length_m must be > 0, got {sole_length_m!r}")


def _interval(centres: list[float], sole_length_m: float) -> tuple[float, float]:
    half = 0.5 * sole_length_m
    return float(min(centres) - half), float(max(centres) + half)


def zmp_margin(zmp_x: float, interval: tuple[float, float]) -> float:
    """Distance from the ZMP to the nearest edge of the support interval; negative outside, m."""
    x_min, x_max = interval
    if not (math.isfinite(zmp_x) and math.isfinite(x_min) and math.isfinite(x_max)):
        raise ValueError(f"zmp_x and the interval must be finite, got {zmp_x!r} and {interval!r}")
    if x_min > x_max:
        raise ValueError(f"interval must have x_min <= x_max, got {interval!r}")
    return float(min(zmp_x - x_min, x_max - zmp_x))


@dataclass(frozen=True)
class ZmpReading:
    """What :func:`read_zmp` measured at one instant.

    With no foot in contact (the robot in the air, or fallen on another body part) there is no
    ZMP and no support: ``zmp_x`` and the interval are NaN and ``margin_m`` is ``-inf``, so a
    running minimum of the margin reports the event as the worst possible.
    """

    zmp_x: float
    support: tuple[float, float]
    margin_m: float
    in_contact: dict[str, bool]
    normal_force: dict[str, float]


def read_zmp(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    foot_geom_ids: Mapping[str, Sequence[int]],
    sole_length_m: float,
    sole_centres_x: Mapping[str, float] | None = None,
    min_normal_force_n: float = 0.0,
) -> ZmpReading:
    """ZMP, support interval and margin from the contacts of ``data`` (after a forward/step).

    Args:
        model, data: the MuJoCo model and its current data.
        foot_geom_ids: foot name -> ids of the geoms of that foot's sole. Contacts between one
            of these and any geom that is not a foot geom (the floor, in practice) count.
        sole_length_m: the sole's length along x.
        sole_centres_x: foot name -> world x of its sole's centre. By default the mean world x
            of the foot's listed geoms, which is the sole's centre for one box or for
            symmetrically placed contact points.
        min_normal_force_n: a foot is in contact when its total normal force exceeds this.

    Returns:
        A :class:`ZmpReading`; ``normal_force`` is each foot's total vertical force, N.
    """
    _check_sole_length(sole_length_m)
    if not (math.isfinite(min_normal_force_n) and min_normal_force_n >= 0):
        raise ValueError(f"min_normal_force_n must be >= 0, got {min_normal_force_n!r}")
    foot_of_geom: dict[int, str] = {}
    for name, ids in foot_geom_ids.items():
        if len(ids) == 0:
            raise ValueError(f"foot_geom_ids[{name!r}] is empty: each foot needs at least one sole geom")
        for geom in ids:
            if not 0 <= geom < model.ngeom:
                raise ValueError(f"foot_geom_ids[{name!r}] holds {geom}, outside the model's {model.ngeom} geoms")
            foot_of_geom[int(geom)] = name
    contacts = data.contact
    normal = dict.fromkeys(foot_geom_ids, 0.0)
    xs, zs, fxs, fzs = [], [], [], []
    local = np.zeros(6)
    frames, points = contacts.frame.tolist(), contacts.pos.tolist()
    for i, (g1, g2) in enumerate(zip(contacts.geom1.tolist(), contacts.geom2.tolist())):
        foot1, foot2 = foot_of_geom.get(g1), foot_of_geom.get(g2)
        if (foot1 is None) == (foot2 is None):
            continue
        mujoco.mj_contactForce(model, data, i, local)
        # geom1's force on geom2 in the contact frame (rows: the normal, two tangents); the force
        # on the foot flips when the foot is geom1.
        sign = -1.0 if foot1 is not None else 1.0
        fn, t1, t2 = local[:3].tolist()
        frame = frames[i]
        fz = sign * (fn * frame[2] + t1 * frame[5] + t2 * frame[8])
        fxs.append(sign * (fn * frame[0] + t1 * frame[3] + t2 * frame[6]))
        fzs.append(fz)
        xs.append(points[i][0])
        zs.append(points[i][2])
        normal[foot1 or foot2] += fz
    in_contact = {name: force > min_normal_force_n for name, force in normal.items()}
    touching = [name for name, flag in in_contact.items() if flag]
    if not touching or not sum(fzs) > 0.0:
        nan = float("nan")
        return ZmpReading(nan, (nan, nan), -math.inf, in_contact, normal)
    if sole_centres_x is None:
        xpos = data.geom_xpos
        centres = [sum(float(xpos[g, 0]) for g in ids) / len(ids) for ids in (foot_geom_ids[n] for n in touching)]
    else:
        centres = [sole_centres_x[name] for name in touching]
    interval = _interval(centres, sole_length_m)
    zmp = _zmp_x(xs, zs, fxs, fzs)
    return ZmpReading(zmp, interval, zmp_margin(zmp, interval), in_contact, normal)


def foot_geom_ids(biped: Biped) -> dict[str, list[int]]:
    """Foot name -> its sole geom ids, as :func:`read_zmp` takes them."""
    return {side: [geom] for side, geom in biped.sole_geoms.items()}
