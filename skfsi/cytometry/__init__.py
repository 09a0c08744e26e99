"""Deformability cytometry (RT-DC): channels, look-up tables and the moduli of events.

A cell or bead flowing through an RT-DC channel is this package's problem: a free
particle on the axis of a tube in Poiseuille flow (no body force: the densities match).
The square channel of width ``w`` is replaced by its equivalent cylinder of radius
``rho0 = 1.094 w / 2`` (:data:`EQUIVALENT_RADIUS`; Mietke et al., Biophys. J. 109, 2023, 2015,
supplement S3), as the published tables do; a true tube has ``rho0 = w / 2``. With the flow
rate ``Q``, ``U_c = 2 Q / (pi rho0^2)``, and a particle of Young's modulus ``E`` (shear
modulus ``mu_s = E / 3``, incompressible) and radius ``a0`` in a medium of viscosity
``mu_f``:

``alpha = a0 / rho0``,  ``eps = mu_f U_c / (mu_s rho0) = 3 mu_f U_c / (E rho0)``.

A look-up table (:func:`lut`) is the contour's ``area_cvx`` and ``deformation_cvx``
(:mod:`skfsi.contour`; RT-DC's ``area_um`` and ``deform``) over a grid of ``(alpha, eps)``,
each point from the cheapest adequate level: the second order while the leading-order
strain ``eps max|u0| / alpha`` is at most :data:`LUT_SECOND_STRAIN` (about 0.1 % in
``E``), the nonlinear ALE beyond (one march per ``alpha``, :mod:`skfsi.sweep`). A point the
march did not reach, or past the surface's crease onset (where the smooth state is only
metastable), is flagged and left out of the table. The model has no scale of its own, so
a table serves any channel, flow rate and viscosity: areas scale with ``rho0^2`` and
moduli with ``mu_f Q / rho0^3`` (:meth:`LookupTable.scaled`; the same rule as ``dclab``'s
``scale_linear``).

Tables are written in ``dclab``'s text format (:meth:`LookupTable.write`: the metadata block,
the columns ``area_um [um^2]``, ``deform``, ``emodulus [kPa]``, then the dimensionless
``alpha``, ``eps``, ``V``), so ``dclab.features.emodulus.get_emodulus(lut_data=path)`` reads
them, and :func:`read_table` reads ``dclab``'s own tables.
"""

from skfsi.cytometry.build import LutGrid, default_table, lut
from skfsi.cytometry.channel import EQUIVALENT_RADIUS, Channel, make_channel
from skfsi.cytometry.modulus import ModulusResult, emodulus
from skfsi.cytometry.table import LUT_SECOND_STRAIN, LookupTable, read_table

__all__ = ["EQUIVALENT_RADIUS", "LUT_SECOND_STRAIN", "Channel", "LookupTable", "LutGrid",
           "ModulusResult", "default_table", "emodulus", "lut", "make_channel", "read_table"]
