"""The paper's analytic model as pure numpy functions: LIPM, the arm-force push, the next step.

Equation numbers refer to ``shared/paper/arm-force-collision-avoidance.md`` as corrected in
``shared/paper/NOTES.md``. Positions are horizontal COG positions in the support frame (origin at
the stance ankle, x forward), in metres; velocities in m/s; masses in kg; stiffnesses in N/m;
forces in N; times in s, measured from the start of the segment a function describes.

Every argument broadcasts as a numpy array: scalars give numpy scalars, arrays give arrays.
Physically invalid input (a non-positive COG height or mass, a negative stiffness or time, NaN
or infinity anywhere, ...) raises a ``ValueError`` that names the argument.
"""

from __future__ import annotations

import numpy as np

G = 9.81
"""Default gravitational acceleration, m/s^2."""

# Argument name -> (predicate on a float array, what the predicate demands). An argument not
# listed only has to be finite; a function can tighten a rule for one call (see _validated).
_RULES = {
    "finite": (lambda a: np.ones(a.shape, dtype=bool), "finite"),
    "positive": (lambda a: a > 0, "> 0"),
    "nonnegative": (lambda a: a >= 0, ">= 0"),
    "nonzero": (lambda a: a != 0, "nonzero"),
}
_RULE_OF_ARGUMENT = {
    "z_b": "positive",
    "m": "positive",
    "g": "positive",
    "l1": "positive",
    "l2": "positive",
    "z_tip": "positive",
    "k": "nonnegative",
    "t": "nonnegative",
    "l_rest": "nonnegative",
    "l_r": "nonnegative",
    "f_max": "nonnegative",
    "tau_max": "nonnegative",
}


def _validated(rules: dict[str, str] | None = None, **values) -> tuple[np.ndarray, ...]:
    """The arguments as float arrays, in order, after checking each against its rule.

    ``rules`` overrides the rule of some arguments for one call (e.g. ``{"x_c": "nonzero"}``).
    """
    out = []
    for name, value in values.items():
        array = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(array)):
            raise ValueError(f"{name} must be finite (no NaN or infinity), got {value!r}")
        rule = (rules or {}).get(name, _RULE_OF_ARGUMENT.get(name, "finite"))
        predicate, demand = _RULES[rule]
        if not np.all(predicate(array)):
            raise ValueError(f"{name} must be {demand}, got {value!r}")
        out.append(array)
    return tuple(out)


def _flow_basis(s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, S, D) with C'' = s C, C(0)=1, C'(0)=0; S = integral of C; D = integral of S.

    For s > 0 these are cosh(w t), sinh(w t)/w and (cosh(w t) - 1)/w^2 with w = sqrt(s); for
    s < 0 the cos/sin counterparts; for s = 0 they are 1, t and t^2/2. S and D are written with
    sinh(r)/r-type ratios, which stay accurate as r -> 0, so there is no cancellation near s = 0
    and the three regimes join continuously.
    """
    z = s * t**2
    root = np.sqrt(np.abs(z))
    safe_root = np.where(root > 0, root, 1.0)
    hyperbolic = z >= 0
    c = np.where(hyperbolic, np.cosh(root), np.cos(root))
    shc = np.where(root > 0, np.where(hyperbolic, np.sinh(safe_root), np.sin(safe_root)) / safe_root, 1.0)
    half = 0.5 * safe_root
    shc_half = np.where(root > 0, np.where(hyperbolic, np.sinh(half), np.sin(half)) / half, 1.0)
    return c, t * shc, 0.5 * t**2 * shc_half**2


def _affine_flow(x0, v0, t, s, a) -> tuple[np.ndarray, np.ndarray]:
    """State at time t of x'' = s x + a from (x0, v0): the common form of eqs. 11-12, 22-23, 31-32."""
    c, sh, d = _flow_basis(s, t)
    return x0 * c + v0 * sh + a * d, s * x0 * sh + v0 * c + a * sh


def _affine_energy(x, v, s, a) -> np.ndarray:
    """The conserved energy v^2/2 - s x^2/2 - a x of x'' = s x + a (eqs. 13 and 24)."""
    return 0.5 * v**2 - 0.5 * s * x**2 - a * x


def lipm_state(x0, v0, t, z_b, g=G) -> tuple[np.ndarray, np.ndarray]:
    """COG position and velocity of the linear inverted pendulum after time t (eqs. 11-12).

    ``x_b(t) = x0 cosh(w t) + v0/w sinh(w t)``, ``w = sqrt(g / z_b)``, from (x0, v0) at t = 0.
    """
    x0, v0, t, z_b, g = _validated(x0=x0, v0=v0, t=t, z_b=z_b, g=g)
    return _affine_flow(x0, v0, t, g / z_b, 0.0)


def orbital_energy(x, v, z_b, g=G) -> np.ndarray:
    """LIPM orbital energy per unit mass ``E = v^2/2 - g/(2 z_b) x^2`` (eq. 13), in J/kg.

    Constant along a LIPM trajectory. For a COG behind the ankle (x < 0) moving forward, E > 0
    means it passes over the ankle and E < 0 that it stops and falls back before reaching it.
    """
    x, v, z_b, g = _validated(x=x, v=v, z_b=z_b, g=g)
    return _affine_energy(x, v, g / z_b, 0.0)
