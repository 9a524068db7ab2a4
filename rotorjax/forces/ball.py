"""Rolling-element (ball) bearing with radial clearance and Hertzian contact (Zheng et al. 2021 eq. 13 and 15).

Zheng et al. 2021 eq. (13a-e): with ``N_b`` rolling elements at angles

    theta_j = 2 pi (j - 1) / N_b + theta_cage,    theta_cage' = omega_cage,
    omega_cage = (omega_in r_in + omega_out r_out) / (r_in + r_out)      (13e)

the radial approach of element ``j`` is

    u_j = x cos(theta_j) + y sin(theta_j) - gamma                        (13c)

and the bearing force on the inner ring is

    f = -k_n sum_j u_j^xi H(u_j) (cos(theta_j), sin(theta_j)),  xi = 3/2  (13a, 13d)

(Hertz point contact; ``H`` is the Heaviside step). The paper writes the
clearance term as ``c/2`` with ``c`` called the radial clearance; here
``clearance`` is the gap ``gamma`` between each ball and its race when the
rings are concentric (half the diametral clearance), which is the usual form
(Harsha, J. Sound Vib. 2005; Sunnersjo 1978).

Differentiability: ``u H(u)`` is replaced by the smooth maximum
``s softplus(u / s)`` with a small width ``s`` (``smoothing``, default
10 nm), so the force has continuous derivatives for Newton iterations and
``jax.grad``; it differs from the sharp form by at most
``k_n (s ln 2)^xi`` per ball.

The cage angle is ``ratio * angle`` with ``angle`` the reference rotation
angle the engine integrates, so run-ups are exact. The ball passage makes
the bearing stiffness vary at ``N_b omega_cage`` (varying-compliance
vibration). With ``node2`` the element is the inter-shaft (intermediate)
bearing of eq. (15): ``d`` is then ``d_inner - d_outer`` (inner ring on
``node``'s shaft, outer ring on ``node2``'s) and the outer ring receives
``-f``.
"""
from __future__ import annotations

import math

import jax
import jax.numpy as jnp

from .._pytree import pytree_dataclass
from .._validate import check, nonnegative, positive, show
from .linear import ForceElement, check_node_fields, shaft_ratio

__all__ = ["BallBearing", "intershaft_ball_bearing"]


@pytree_dataclass(static=("node", "node2", "n_balls", "name"))
class BallBearing(ForceElement):
    """Ball bearing with radial clearance and Hertzian contact (module docstring).

    Parameters
    ----------
    node : int
        Node of the inner ring.
    n_balls : int
        Number of rolling elements ``N_b``.
    contact_stiffness : float
        Hertzian contact stiffness ``k_n`` [N / m^xi].
    clearance : float
        Radial gap per ball ``gamma`` [m] (>= 0).
    inner_radius, outer_radius : float
        Raceway radii ``r_in``, ``r_out`` [m] (they set the cage speed, eq. 13e).
    exponent : float
        Load-deflection exponent ``xi`` (3/2 for balls, 10/9 for rollers).
    damping : float
        Linear viscous damping of the bearing [N s/m] (not in eq. 13; default 0).
    smoothing : float
        Width ``s`` [m] of the smooth maximum (default 1e-8).
    cage_angle0 : float
        Cage angle at ``angle = 0`` [rad].
    node2 : int, optional
        Node of the outer ring (inter-shaft bearing, eq. 15); omitted: fixed outer ring.
    speed_ratio, speed_ratio2 : float, optional
        Inner / outer ring speed per unit reference speed; ``None`` takes them
        from the rotor's shaft speed ratios (outer ring 0 when fixed).
    name : str, optional
    """

    node: int
    n_balls: int
    contact_stiffness: object
    clearance: object
    inner_radius: object
    outer_radius: object
    exponent: object = 1.5
    damping: object = 0.0
    smoothing: object = 1e-8
    cage_angle0: object = 0.0
    node2: int = None
    speed_ratio: object = None
    speed_ratio2: object = None
    name: str = ""

    def __post_init__(self):
        check_node_fields("BallBearing", self.node, self.node2)
        if isinstance(self.n_balls, bool) or int(self.n_balls) != self.n_balls or self.n_balls < 1:
            raise ValueError(f"BallBearing.n_balls: must be a positive integer, got {self.n_balls!r}")
        object.__setattr__(self, "n_balls", int(self.n_balls))
        for f, rule in (("contact_stiffness", positive), ("clearance", nonnegative), ("inner_radius", positive),
                        ("outer_radius", positive), ("exponent", positive), ("damping", nonnegative),
                        ("smoothing", positive)):
            object.__setattr__(self, f, rule(f"BallBearing.{f}", getattr(self, f)))
        check("BallBearing.outer_radius", (self.outer_radius, self.inner_radius), lambda xp, ro, ri: ro > ri,
              f"must exceed inner_radius ({show(self.inner_radius)})")

    def cage_ratio(self):
        """Cage speed per unit reference speed (eq. 13e)."""
        ri, ro = self.inner_radius, self.outer_radius
        return (shaft_ratio(self.speed_ratio, 1.0) * ri + shaft_ratio(self.speed_ratio2, 0.0) * ro) / (ri + ro)

    def cage_speed(self, speed):
        """Cage speed ``omega_cage`` [rad/s] at reference speed ``speed`` (eq. 13e)."""
        return self.cage_ratio() * speed

    def varying_compliance_frequency(self, speed):
        """Ball-passage (varying-compliance) frequency ``N_b omega_cage`` [rad/s]."""
        return self.n_balls * self.cage_speed(speed)

    def ball_angles(self, speed, t, angle=None):
        """Angles ``theta_j`` of the rolling elements [rad] (eq. 13b)."""
        ang = speed * t if angle is None else angle
        j = jnp.arange(self.n_balls)
        return 2.0 * math.pi * j / self.n_balls + self.cage_ratio() * ang + self.cage_angle0

    def force(self, d, v, speed, t, angle=None):
        """Contact force on the inner ring [N] (eq. 13a / 15a)."""
        d = jnp.asarray(d)
        v = jnp.asarray(v)
        th = self.ball_angles(speed, t, angle)
        c, s = jnp.cos(th), jnp.sin(th)
        u = d[0] * c + d[1] * s - self.clearance                  # eq. 13c / 15b
        sw = self.smoothing
        up = sw * jax.nn.softplus(u / sw)                         # smooth max(u, 0)
        q = self.contact_stiffness * up ** self.exponent
        return -jnp.stack([jnp.sum(q * c), jnp.sum(q * s)]) - self.damping * v

    def length_scale(self):
        """Clearance (or the smoothing width when there is no clearance) [m]."""
        return jnp.maximum(self.clearance, self.smoothing)


def intershaft_ball_bearing(inner_node, outer_node, **params):
    """The inter-shaft (intermediate) ball bearing of Zheng et al. 2021 eq. (15).

    Inner ring on ``inner_node`` (its shaft's speed), outer ring on
    ``outer_node``; ``params`` as for :class:`BallBearing`.
    """
    return BallBearing(node=inner_node, node2=outer_node, **params)
