"""Derived quantities of a fluid solution: surface traction, nodal load, stream function."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import BilinearForm, ElementTriP2, LinearForm, asm
from skfem.helpers import dot, grad

from . import forms
from .axisym import radius, spherical_components
from .geometry import AXIS_FLUID, INTERFACE
from .linalg import factorize
from .spaces import facet_basis


def nodal_load(result, V: float | None = None) -> np.ndarray:
    """Consistent nodal load of the fluid on the particle (per radian, no ``2 pi``).

    ``l_i = -R_i(v, p)`` at the interface velocity dofs, the negative momentum residual
    (the fluid's outward normal points into the particle), zero elsewhere: the load of
    the leading-order solid problem. ``2 pi sum_{i, z} l_i`` is the drag ``F_z``.
    """
    spaces = result.spaces
    res = result.operator.residual(result.state(V))[: spaces.nu]
    load = np.zeros(spaces.nu)
    dofs = spaces.velocity_dofs(INTERFACE)
    load[dofs] = -res[dofs]
    return load


@dataclass(frozen=True)
class SurfaceTraction:
    """Traction ``t = sigma_f e_r`` of the fluid on the sphere at the interface nodes.

    Attributes
    ----------
    theta
        Polar angle of the nodes, increasing from 0 (front, ``+z``) to ``pi`` (rear).
    t_z, t_r
        Cylindrical components.
    sigma_rr, sigma_rtheta
        Spherical components ``e_r . sigma e_r`` and ``e_theta . sigma e_r``.
    """

    theta: np.ndarray
    t_z: np.ndarray
    t_r: np.ndarray
    sigma_rr: np.ndarray
    sigma_rtheta: np.ndarray

    def __call__(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """``(sigma_rr, sigma_rtheta)`` at ``theta``, quadratic on each surface facet."""
        theta = np.asarray(theta, dtype=float)
        if np.any((theta < 0) | (theta > np.pi)):
            raise ValueError("theta must lie in [0, pi]")
        k = np.clip(np.searchsorted(self.theta[::2], theta) - 1, 0, len(self.theta) // 2 - 1)
        i0, i1, i2 = 2 * k, 2 * k + 1, 2 * k + 2
        t0, t1, t2 = self.theta[i0], self.theta[i1], self.theta[i2]
        w0 = (theta - t1) * (theta - t2) / ((t0 - t1) * (t0 - t2))
        w1 = (theta - t0) * (theta - t2) / ((t1 - t0) * (t1 - t2))
        w2 = (theta - t0) * (theta - t1) / ((t2 - t0) * (t2 - t1))
        return tuple(w0 * y[i0] + w1 * y[i1] + w2 * y[i2]
                     for y in (self.sigma_rr, self.sigma_rtheta))


def surface_traction(result, V: float | None = None) -> SurfaceTraction:
    """Traction on the sphere recovered from the consistent nodal load.

    Solves ``M t = l`` on the interface dofs, ``M_ij = int_interface phi_i . phi_j r ds``:
    the traction whose work against every interface test function equals the reaction,
    which inherits the accuracy of the reaction drag.
    """
    spaces = result.spaces
    fb = facet_basis(spaces.tube, INTERFACE)
    M = asm(forms.mass, fb)
    dofs = spaces.velocity_dofs(INTERFACE)
    t = np.zeros(spaces.nu)
    t[dofs] = factorize(M[dofs][:, dofs])(nodal_load(result, V)[dofs])
    zd = spaces.velocity_dofs(INTERFACE, "z")
    rd = spaces.velocity_dofs(INTERFACE, "r")
    z, r = spaces.u.doflocs[:, zd]
    theta = np.arctan2(r, z)
    order = np.argsort(theta)
    # z and r dofs of a node are listed in the same node order by scikit-fem
    tz, tr = t[zd][order], t[rd][order]
    srr, srt = spherical_components(tz, tr, z[order], r[order])
    return SurfaceTraction(theta[order], tz, tr, srr, srt)


@BilinearForm
def _laplace(u, v, w):
    return dot(grad(u), grad(v))


@LinearForm
def _curl_rhs(v, w):
    # grad psi = (r u_r, -r u_z)
    r = radius(w)
    u = w["vel"]
    return r * u[1] * grad(v)[0] - r * u[0] * grad(v)[1]


def stream_function(result, frame: str = "lab", V: float | None = None) -> tuple:
    """Stokes stream function ``psi`` with ``v_z = -psi_r / r``, ``v_r = psi_z / r``.

    The least-squares fit ``min int |grad psi - (r v_r, -r v_z)|^2 dA`` over P2 with
    ``psi = 0`` on the axis. In the particle frame ``psi + V r^2 / 2``. Returns the scalar
    P2 basis on the fluid and the dof vector.
    """
    spaces = result.spaces
    V = result.V0 if V is None else V
    basis = spaces.u.with_element(ElementTriP2())
    vel = spaces.u.interpolate(result.velocity("lab", V))
    A = asm(_laplace, basis)
    b = asm(_curl_rhs, basis, vel=vel)
    axis = basis.get_dofs(spaces.tube.facets(AXIS_FLUID)).all()
    free = np.setdiff1d(np.unique(basis.element_dofs), axis)
    psi = np.zeros(basis.N)
    psi[free] = factorize(A[free][:, free])(b[free])
    if frame == "particle":
        psi[np.unique(basis.element_dofs)] += 0.5 * V * basis.doflocs[1, np.unique(
            basis.element_dofs)] ** 2
    elif frame != "lab":
        raise ValueError(f"frame must be 'lab' or 'particle', got {frame!r}")
    return basis, psi
