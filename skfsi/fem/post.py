"""Derived quantities of a fluid solution: surface traction, nodal load, stream function."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from skfem import BilinearForm, ElementTriP2, LinearForm, asm
from skfem.helpers import dot, grad

from skfsi.fem import forms
from skfsi.fem.axisym import radius
from skfsi.fem.spaces import facet_basis, interface_nodes
from skfsi.linalg import factorize
from skfsi.mesh.tube import AXIS_FLUID, INTERFACE

__all__ = ["SurfaceField", "interface_geometry", "interface_projection",
           "nodal_load", "nodal_load_of", "sphere_data",
           "recovered_traction", "stream_function", "surface_vector"]


def nodal_load(result, V: float | None = None) -> np.ndarray:
    """Consistent nodal load of the fluid on the particle (per radian, no ``2 pi``) for the
    rigid-sphere flow at velocity ``V`` (default ``V0``); see :func:`nodal_load_of`.

    Parameters
    ----------
    result
        The rigid sphere (:func:`skfsi.rigid_sphere`).
    V
        The sphere's velocity (``None``: ``result.V0``).
    """
    return nodal_load_of(result.operator, result.state(V))


def nodal_load_of(op, x: np.ndarray) -> np.ndarray:
    """Consistent nodal load of the fluid state ``x`` on the particle.

    ``l_i = -R_i(v, p)`` at the interface velocity dofs, the negative momentum residual
    (the fluid's outward normal points into the particle), zero elsewhere: the load of
    the leading-order solid problem. ``2 pi sum_{i, z} l_i`` is the drag ``F_z``.

    Parameters
    ----------
    op
        The rigid-sphere operator of the state.
    x
        The fluid state, stacked ``(v, p)``.
    """
    spaces = op.spaces
    res = op.residual(x)[: spaces.nu]
    load = np.zeros(spaces.nu)
    dofs = spaces.velocity_dofs(INTERFACE)
    load[dofs] = -res[dofs]
    return load


@dataclass(frozen=True)
class SurfaceField:
    """Values at the interface nodes, with quadratic interpolation in ``theta`` per facet.

    ``theta`` increases from 0 (front, ``+z``) to ``pi`` (rear); ``values`` maps names to
    nodal arrays, also reachable as attributes.

    Attributes
    ----------
    theta
        The interface nodes' polar angles.
    values
        Name to nodal array.
    """

    theta: np.ndarray
    values: dict

    def __getattr__(self, name):
        try:
            return self.values[name]
        except KeyError:
            raise AttributeError(name) from None

    def at(self, name: str, theta) -> np.ndarray:
        """Value of ``name`` at the angles ``theta`` (in ``[0, pi]``)."""
        theta = np.asarray(theta, dtype=float)
        if np.any((theta < 0) | (theta > np.pi)):
            raise ValueError("theta must lie in [0, pi]")
        t = self.theta
        k = np.clip(np.searchsorted(t[::2], theta) - 1, 0, len(t) // 2 - 1)
        i0, i1, i2 = 2 * k, 2 * k + 1, 2 * k + 2
        t0, t1, t2 = t[i0], t[i1], t[i2]
        y = self.values[name]
        return (y[i0] * (theta - t1) * (theta - t2) / ((t0 - t1) * (t0 - t2))
                + y[i1] * (theta - t0) * (theta - t2) / ((t1 - t0) * (t1 - t2))
                + y[i2] * (theta - t0) * (theta - t1) / ((t2 - t0) * (t2 - t1)))


def surface_vector(spaces, vector: np.ndarray, names=("r", "theta")) -> SurfaceField:
    """Spherical components of a P2 vector field at the interface nodes.

    ``names`` label the components along ``e_R`` and ``e_theta``; the cylindrical ones are
    stored as ``z`` and ``rho``.

    Parameters
    ----------
    spaces
        The mixed spaces.
    vector
        A P2 vector dof vector (velocity or displacement).
    names
        The labels of the ``e_R`` and ``e_theta`` components.
    """
    zd, rd, theta = interface_nodes(spaces.u, spaces.tube)
    vz, vr = vector[zd], vector[rd]
    c, s = np.cos(theta), np.sin(theta)
    return SurfaceField(theta, {names[0]: vz * c + vr * s, names[1]: -vz * s + vr * c,
                                "z": vz, "rho": vr})


def interface_geometry(alpha: float, surface: SurfaceField) -> dict:
    """Principal stretches and curvature of the deformed interface ``X + u`` from its
    displacement at the interface nodes (``surface`` with cylindrical parts ``z``, ``rho``).

    Meridional stretch ``|dx/dtheta| / alpha``, hoop stretch ``r / R`` (off the axis), the
    meridian's curvature ``|x' x x''| / |x'|^3`` (``1 / alpha`` undeformed), by differences
    over the ordered nodes. Returns the smallest principal stretch and its ``theta``
    (degrees) and the largest and smallest curvature over ``alpha``'s. (Whether the surface
    creases depends on both stretches: :class:`skfsi.fsi.onsets.SurfaceStretches`.)

    Parameters
    ----------
    alpha
        The undeformed radius.
    surface
        The displacement at the interface nodes (:func:`surface_vector`).
    """
    th = surface.theta
    z = alpha * np.cos(th) + surface.values["z"]
    r = alpha * np.sin(th) + surface.values["rho"]
    dz, dr = np.gradient(z, th), np.gradient(r, th)
    ddz, ddr = np.gradient(dz, th), np.gradient(dr, th)
    meridional = np.hypot(dz, dr) / alpha
    off_axis = np.sin(th) > 1e-6
    hoop = np.where(off_axis, r / np.where(off_axis, alpha * np.sin(th), 1.0), meridional)
    stretch = np.minimum(meridional, hoop)
    k = int(np.argmin(stretch))
    kappa = np.abs(dz * ddr - dr * ddz) / np.hypot(dz, dr) ** 3 * alpha
    return {"min_stretch": float(stretch[k]), "min_stretch_theta_deg": float(np.degrees(th[k])),
            "max_curvature": float(kappa.max()), "min_curvature": float(kappa.min())}


def sphere_data(spaces, g_r: np.ndarray, g_theta: np.ndarray) -> np.ndarray:
    """Stacked Dirichlet data of a fluid problem: spherical components ``(g_r, g_theta)`` at
    the interface nodes (:func:`interface_nodes` order), zero elsewhere and no radial
    velocity on the axis.

    Parameters
    ----------
    spaces
        The mixed spaces.
    g_r, g_theta
        The data's spherical components at the interface nodes.
    """
    zd, rd, theta = interface_nodes(spaces.u, spaces.tube)
    c, s = np.cos(theta), np.sin(theta)
    data = np.zeros(spaces.N)
    data[zd] = g_r * c - g_theta * s
    data[rd] = g_r * s + g_theta * c
    data[spaces.velocity_dofs(AXIS_FLUID, "r")] = 0.0
    return data


def recovered_traction(result, V: float | None = None) -> SurfaceField:
    """Traction ``sigma_f e_r`` of the fluid on the sphere, recovered from the nodal load.

    Solves ``M t = l`` on the interface dofs, ``M_ij = int_interface phi_i . phi_j r ds``:
    the traction whose work against every interface test function equals the reaction,
    which inherits the accuracy of the reaction drag. Components ``sigma_rr``,
    ``sigma_rtheta`` (spherical) and ``z``, ``rho`` (cylindrical).

    Parameters
    ----------
    result
        The rigid sphere.
    V
        The sphere's velocity (``None``: ``result.V0``).
    """
    spaces = result.spaces
    dofs = spaces.velocity_dofs(INTERFACE)
    t = np.zeros(spaces.nu)
    t[dofs] = interface_projection(spaces, nodal_load(result, V)[dofs])
    return surface_vector(spaces, t, names=("sigma_rr", "sigma_rtheta"))


def interface_projection(spaces, b: np.ndarray) -> np.ndarray:
    """Solve ``M y = b`` with the interface mass matrix ``int phi_i . phi_j r ds``.

    Parameters
    ----------
    spaces
        The mixed spaces.
    b
        A vector of the velocity space's dofs (its interface entries are used).
    """
    dofs = spaces.velocity_dofs(INTERFACE)
    M = asm(forms.mass, facet_basis(spaces.tube, INTERFACE))
    return factorize(M[dofs][:, dofs])(b)


@BilinearForm
def _laplace(u, v, w):
    return dot(grad(u), grad(v))


@LinearForm
def _curl_rhs(v, w):
    # grad psi = (r u_r, -r u_z)
    r = radius(w)
    u = w["vel"]
    return r * u[1] * grad(v)[0] - r * u[0] * grad(v)[1]


def stream_function(spaces, velocity: np.ndarray) -> tuple:
    """Stokes stream function ``psi`` with ``v_z = -psi_r / r``, ``v_r = psi_z / r``.

    The least-squares fit ``min int |grad psi - (r v_r, -r v_z)|^2 dA`` over P2 with
    ``psi = 0`` on the axis, for a velocity dof vector in any frame. Returns the scalar P2
    basis on the fluid and the dof vector.

    Parameters
    ----------
    spaces
        The mixed spaces.
    velocity
        A velocity dof vector.
    """
    basis = spaces.u.with_element(ElementTriP2())
    A = asm(_laplace, basis)
    b = asm(_curl_rhs, basis, vel=spaces.u.interpolate(velocity))
    axis = basis.get_dofs(spaces.tube.facets(AXIS_FLUID)).all()
    free = np.setdiff1d(np.unique(basis.element_dofs), axis)
    psi = np.zeros(basis.N)
    psi[free] = factorize(A[free][:, free])(b[free])
    return basis, psi
