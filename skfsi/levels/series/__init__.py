"""Semi-analytic leading-order flow: sphere modes and Fourier-Bessel wall reflections.

The method of the paper (its Section 4.1 and Appendix A), independent of the finite-element
code: numpy and scipy only. Viscosity 1, tube radius 1, sphere radius ``a = alpha``; the
flow is even in ``z``, so only even Gegenbauer indices ``n = 2, 4, ..., 2N`` appear.

This subpackage keeps the paper's series notation, which differs from the package's
(docs/model.md, "Notation"): ``rho`` is the distance from the axis (the package's ``r``),
``r`` the spherical radius (``R``), ``mu = cos theta``, ``lam`` the axial wavenumber
(``k``), ``J_n`` the Gegenbauer functions (``G_n``), ``I1``, ``K0``, ... the modified Bessel
functions, ``R`` and ``S`` below operators.

Representation (stream function, ``u_rho = psi_z / rho``, ``u_z = -psi_rho / rho``):

- sphere modes ``psi_s = sum_n [b_n (r/a)^(1-n) + d_n (r/a)^(3-n)] J_n(mu)``, ``mu = cos theta``,
  ``J_n = (P_{n-2} - P_n) / (2n - 1)``; only ``d_2`` carries force, ``F_z = 4 pi d_2 / a``;
- wall reflections ``psi_c = int_0^inf [P rho I1(lam rho) + Q rho^2 I2(lam rho)] cos(lam z) dlam``,
  with ``P, Q`` cancelling the sphere modes' no-slip data at ``rho = 1`` (each mode's wall data
  is analytic in ``lam`` through ``K0``, ``K1``);
- Poiseuille background ``psi_P = -r^2 J_2 + (2/5) r^4 (J_2 - J_4)``.

With ``R`` the map from sphere coefficients to the sphere data of their wall reflection and
``S`` the sphere solve, ``T = -S R`` and ``s1 = S(target - background)``. The paper's method
of reflections sums ``s = s1 + T s1 + T^2 s1 + ...``; the direct solve ``(I - T) s = s1``
is its exact limit for the same truncation.
"""

from skfsi.levels.series.fields import SeriesField, field, surface_traction
from skfsi.levels.series.solid import SeriesSolid, series_solid
from skfsi.levels.series.system import (
    LAMBDA_OCTAVES,
    LAMBDA_POINTS,
    SeriesResult,
    SeriesSystem,
    TruncationWarning,
    build_system,
    direct,
    factors_from,
    gegenbauer,
    initial_modes,
    lambda_quadrature,
    reflections,
    unbounded,
    wall_data,
)

__all__ = ["LAMBDA_OCTAVES", "LAMBDA_POINTS", "SeriesField", "SeriesResult", "SeriesSolid",
           "SeriesSystem", "TruncationWarning", "build_system", "direct", "factors_from",
           "field", "gegenbauer", "initial_modes", "lambda_quadrature", "reflections",
           "series_solid", "surface_traction", "unbounded", "wall_data"]
