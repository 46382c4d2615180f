"""Perspective-correct interpolation along a span (thesis ``P1``-``P3``), derived and compiled.

A span AB at camera depths ``z_A, z_B``; ``u in [0, 1]`` the screen parameter, ``s`` the
object-space parameter of the same point, ``mu = z_B / z_A``. Since ``1/z`` is screen-linear,

    s(u) = u z_A / (z_B - u (z_B - z_A)) = u / (mu - u (mu - 1))          (P1, P2)

(``s(0) = 0``, ``s(1) = 1``, ``1/s - 1 = mu (1/u - 1)``).

``P1``: screen-linear intensities ``I_A + u dI`` differ from the correct ``I_A + s(u) dI`` by
``dI (u - s(u))``. ``d/du (u - s) = 1 - mu / (mu - u (mu - 1))^2 = 0`` at
``mu - u (mu - 1) = sqrt(mu)``, i.e. ``u* = sqrt(mu) / (sqrt(mu) + 1)``, where

    max (u - s) = (sqrt(mu) - 1) / (sqrt(mu) + 1)                        (derived)

(negative for ``mu < 1``: the magnitude is ``|sqrt(mu) - 1| / (sqrt(mu) + 1)``). The printed
form ``sqrt(mu) (sqrt(mu) - 1)^2 / (sqrt(mu) - 1) = sqrt(mu) (sqrt(mu) - 1)`` is garbled: it
exceeds 1 for ``mu > 2.62``, which no difference of weights in [0, 1] can.

``P2``: the printed factor ``u / (mu - u (1 - mu))`` is ``1 / (2 mu - 1)`` at ``u = 1``, not 1
(a sign typo); the factor that meets ``s(1) = 1`` is ``s(u)`` above, used here. Its
approximations, from stated conditions: quadratic ``q2(u) = u + 4 (s(1/2) - 1/2) u (1 - u)``
(exact at ``u = 0, 1/2, 1``; ``s(1/2) = 1 / (1 + mu)``), cubic ``q3`` the Lagrange cubic
through ``u = 0, 1/3, 2/3, 1``.

``P3``: with unit ``N_A, N_B`` at angle ``psi`` and ``N_k`` the unit vector of the plane
``(N_A, N_B)`` perpendicular to ``N_A``, ``N_u = (N_A sigma + N_k) / sqrt(1 + sigma^2)`` is a unit
vector for every ``sigma`` (``N_A . N_k = 0``); its angle from ``N_A`` is ``arccot(sigma)``.
The printed ``sigma = ctg psi + (ctg(u psi) - ctg psi) mu`` gives ``N_A`` at ``u = 0``, ``N_B`` at
``u = 1`` and screen-space slerp at ``mu = 1``; since ``ctg`` of the angle of a *chord* point
``N_A + t (N_B - N_A)`` is ``ctg psi + (1/t - 1) / sin psi``, and ``1/s - 1 = mu (1/u - 1)``, it is
the perspective transform of the chord parameter applied to the spherical angle. The exact
perspective-correct slerp has angle ``s(u) psi``; :func:`p3_sigma_exact` gives its
``sigma = ctg(s psi)``.
"""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def s_exact(u, mu):
    """Object-space parameter of screen parameter ``u`` (``mu = z_B/z_A``)."""
    return u / (mu - u * (mu - 1.0))


def s_printed(u, mu):
    """The factor as printed in the abstract (for the finding; wrong at ``u = 1``)."""
    return u / (mu - u * (1.0 - mu))


@numba.njit(cache=True, inline="always")
def s_quadratic(u, mu):
    """P2's quadratic approximation of ``s(u)``: ``u + 4 (s(1/2) - 1/2) u (1 - u)``,
    ``s(1/2) = 1 / (1 + mu)`` (exact at ``u = 0, 1/2, 1``)."""
    return u + 4.0 * (1.0 / (1.0 + mu) - 0.5) * u * (1.0 - u)


@numba.njit(cache=True, inline="always")
def s_cubic(u, mu):
    """Lagrange cubic through ``(0, 0), (1/3, s(1/3)), (2/3, s(2/3)), (1, 1)``."""
    a = s_exact(1.0 / 3.0, mu)
    b = s_exact(2.0 / 3.0, mu)
    # basis polynomials at nodes 1/3, 2/3, 1 (the node 0 has value 0)
    la = u * (u - 2.0 / 3.0) * (u - 1.0) / ((1.0 / 3.0) * (-1.0 / 3.0) * (-2.0 / 3.0))
    lb = u * (u - 1.0 / 3.0) * (u - 1.0) / ((2.0 / 3.0) * (1.0 / 3.0) * (-1.0 / 3.0))
    l1 = u * (u - 1.0 / 3.0) * (u - 2.0 / 3.0) / (1.0 * (2.0 / 3.0) * (1.0 / 3.0))
    return a * la + b * lb + l1


def p1_max_difference(mu):
    """Derived closed form of ``max_u (u - s(u))`` (per unit ``I_B - I_A``)."""
    r = np.sqrt(np.asarray(mu, float))
    return (r - 1.0) / (r + 1.0)


def p1_argmax(mu):
    """P1: the screen parameter ``u* = sqrt(mu) / (sqrt(mu) + 1)`` of the largest difference
    ``u - s(u)`` between screen-linear and perspective-correct interpolation."""
    r = np.sqrt(np.asarray(mu, float))
    return r / (r + 1.0)


def p1_printed(mu):
    """The printed form ``sqrt(mu) (sqrt(mu) - 1)^2 / (sqrt(mu) - 1)``."""
    r = np.sqrt(np.asarray(mu, float))
    with np.errstate(invalid="ignore", divide="ignore"):
        return r * (r - 1.0) ** 2 / (r - 1.0)


def p1_numerical_max(mu, samples: int = 200001):
    """Dense numerical ``max_u |u - s(u)|`` (signed value at the maximum)."""
    u = np.linspace(0.0, 1.0, samples)
    d = u - u / (mu - u * (mu - 1.0))
    i = int(np.argmax(np.abs(d)))
    return float(d[i]), float(u[i])


@numba.njit(cache=True, inline="always")
def p3_sigma(u, psi, mu):
    """The printed ``sigma = ctg psi + (ctg(u psi) - ctg psi) mu`` (``u > 0``)."""
    c = 1.0 / math.tan(psi)
    return c + (1.0 / math.tan(u * psi) - c) * mu


@numba.njit(cache=True, inline="always")
def p3_sigma_exact(u, psi, mu):
    """``ctg(s(u) psi)``: the exact perspective-correct slerp (``u > 0``)."""
    return 1.0 / math.tan(s_exact(u, mu) * psi)


@numba.njit(cache=True)
def p3_normal(na, nb, u, mu, exact):
    """``N_u = (N_A sigma + N_k) / sqrt(1 + sigma^2)`` for unit ``na, nb`` (arrays of 3)."""
    d = na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2]
    d = min(max(d, -1.0), 1.0)
    kx, ky, kz = nb[0] - d * na[0], nb[1] - d * na[1], nb[2] - d * na[2]
    kn = math.sqrt(kx * kx + ky * ky + kz * kz)
    if kn < 1e-12 or u <= 0.0:
        return na[0], na[1], na[2]
    kx, ky, kz = kx / kn, ky / kn, kz / kn
    psi = math.acos(d)
    sg = p3_sigma_exact(u, psi, mu) if exact else p3_sigma(u, psi, mu)
    inv = 1.0 / math.sqrt(1.0 + sg * sg)
    return (na[0] * sg + kx) * inv, (na[1] * sg + ky) * inv, (na[2] * sg + kz) * inv
