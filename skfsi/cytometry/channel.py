"""An RT-DC channel in SI units and its equivalent cylinder."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skfsi.rheology import Medium, centre_line_speed
from skfsi.units import physical, poiseuille_speed, quantity

__all__ = ["EQUIVALENT_RADIUS", "Channel", "from_metadata", "make_channel"]


#: Radius of the cylinder equivalent to a square channel, in half-widths.
EQUIVALENT_RADIUS = 1.094


@dataclass(frozen=True)
class Channel:
    """A channel in SI units: ``width`` (m), ``flow_rate`` (m³/s), ``viscosity`` (Pa s),
    ``shape`` ``'square'`` or ``'tube'``, and the medium when it is a power law.

    Attributes
    ----------
    width
        The channel's width (m): a square's side, or a tube's diameter.
    flow_rate
        The flow rate (m³/s).
    viscosity
        The medium's viscosity (Pa s), or a power law's consistency ``K`` (Pa s^n).
    shape
        ``'square'`` (the equivalent cylinder of radius ``1.094 width / 2``) or ``'tube'``.
    medium
        The :class:`skfsi.rheology.Medium` (its consistency is ``viscosity``), or ``None``:
        a Newtonian medium given by its viscosity.
    """

    width: float
    flow_rate: float
    viscosity: float
    shape: str = "square"
    medium: Medium | None = None

    def __post_init__(self):
        if self.medium is not None and self.medium.consistency != self.viscosity:
            raise ValueError("Channel: the viscosity is the medium's consistency")

    @property
    def flow_index(self) -> float:
        """The medium's power-law index ``n`` (1: Newtonian)."""
        return 1.0 if self.medium is None else self.medium.flow_index

    @property
    def radius(self) -> float:
        """The (equivalent) tube radius ``rho0`` in metres."""
        return self.width / 2 * (EQUIVALENT_RADIUS if self.shape == "square" else 1.0)

    @property
    def speed_scale(self) -> float:
        """``U_c = 2 Q / (pi rho0^2)`` (m/s; :func:`skfsi.units.poiseuille_speed`); in a
        power law ``Q (3n + 1) / ((n + 1) pi rho0^2)``
        (:func:`skfsi.rheology.centre_line_speed`)."""
        if self.flow_index == 1:
            return poiseuille_speed(self.flow_rate, self.radius)
        return centre_line_speed(self.flow_rate, self.radius, self.flow_index)

    def youngs_modulus(self, eps):
        """``E = 3 mu_f U_c / (eps rho0)`` in Pa; in a power law ``3 K (U_c / rho0)^n /
        eps`` (the viscosity scale ``K (U_c / rho0)^(n-1)``)."""
        if self.flow_index == 1:
            return 3 * self.viscosity * self.speed_scale / (np.asarray(eps, float) * self.radius)
        return 3 * self.viscosity * (self.speed_scale / self.radius) ** self.flow_index / (
            np.asarray(eps, float))

    def area_um2(self, area):
        """A dimensionless area (tube radii squared) in µm²."""
        return np.asarray(area, float) * (self.radius * 1e6) ** 2

    def problem(self, particle_radius, youngs_modulus):
        """The :class:`skfsi.units.PhysicalProblem` of a particle (radius and modulus as
        quantities) in this channel."""
        return physical(f"{self.radius} m", particle_radius, f"{self.viscosity} Pa*s",
                        youngs_modulus=youngs_modulus, flow_rate=f"{self.flow_rate} m^3/s")

    def describe(self) -> str:
        """The channel in words, as every output states it: ``'20 µm square channel
        (equivalent radius 10.94 µm), 0.04 µL/s, 15 mPa s'``."""
        kind = (f"square channel (equivalent radius {self.radius * 1e6:.4g} µm)"
                if self.shape == "square" else "tube")
        m = self.medium
        fluid = (f"{self.viscosity * 1e3:.4g} mPa s" if m is None else
                 f"{m.name}, K = {m.consistency:.4g} Pa s^n, n = {m.flow_index:.4g}"
                 + ("" if m.temperature is None else
                    f" ({m.temperature:g} degC, {m.model})"))
        return f"{self.width * 1e6:.4g} µm {kind}, {self.flow_rate * 1e9:.4g} µL/s, {fluid}"

    def medium_summary(self) -> dict:
        """The medium as every result's JSON states it: ``name``, ``flow_index``,
        ``consistency`` (Pa s^n; the viscosity in Pa s when Newtonian), ``temperature``
        (degC, NaN when not given), ``model``."""
        if self.medium is not None:
            return self.medium.as_dict()
        return Medium("Newtonian", 1.0, self.viscosity).as_dict()

    def metadata(self) -> dict:
        """``dclab``'s metadata keys of the channel."""
        meta = {"channel_width": self.width * 1e6, "channel_width_unit": "um",
                "flow_rate": self.flow_rate * 1e9, "flow_rate_unit": "uL/s",
                "fluid_viscosity": self.viscosity * 1e3, "fluid_viscosity_unit": "mPa s",
                "channel_shape": self.shape}
        if self.medium is not None:
            m = self.medium
            meta |= {"fluid_viscosity": self.effective_viscosity() * 1e3,
                     "fluid_consistency_coefficient": m.consistency,
                     "fluid_consistency_coefficient_unit": "Pa s^n",
                     "fluid_flow_behaviour_index": m.flow_index, "medium": m.as_dict()}
        return meta

    def effective_viscosity(self) -> float:
        """The medium's viscosity ``K g^(n-1)`` (Pa s) at dclab's wall shear rate of a square
        channel, ``g = 8 Q / W^3 (0.6671 + 0.2121 / n)`` (``shear_rate_square_channel``):
        the number dclab states a power-law table by (``fluid_viscosity``; 6.06 mPa s for
        HE-2D-FEM-22's setting, which states 6.0) and scales tables with; the viscosity
        itself when Newtonian."""
        if self.medium is None:
            return self.viscosity
        n = self.medium.flow_index
        rate = 8 * self.flow_rate / self.width**3 * (0.6671 + 0.2121 / n)
        return self.medium.viscosity(rate)


def make_channel(width, flow_rate, viscosity=None, shape: str = "square",
                 medium: Medium | None = None) -> Channel:
    """A :class:`Channel` from quantities with units (strings or pint quantities), each
    required and checked for its dimension and sign (a one-line ``ValueError`` otherwise).
    None has a default: ``E`` is proportional to the viscosity and to the flow rate, and
    scales as the width to the power -3.

    Parameters
    ----------
    width
        The channel's width (a square's side, a tube's diameter).
    flow_rate
        The flow rate.
    viscosity
        The medium's viscosity in the channel: a Newtonian medium's, or a shear-thinning
        buffer's effective viscosity at the channel's shear rate (for the methyl-cellulose
        buffers of RT-DC, ``dclab.features.emodulus.viscosity.get_viscosity``).
    shape
        ``'square'`` or ``'tube'``.
    medium
        Instead of ``viscosity``: the medium (:func:`skfsi.rheology.medium`, or a
        :class:`skfsi.rheology.Medium` of ``K`` and ``n``); a Newtonian one (water, or
        ``n = 1``) is its viscosity.
    """
    if shape not in ("square", "tube"):
        raise ValueError(f"the channel's shape must be 'square' or 'tube', got {shape!r}")
    if medium is not None:
        if viscosity is not None:
            raise ValueError("give the channel's viscosity or its medium, not both")
        if medium.flow_index == 1:
            viscosity, medium = f"{medium.consistency} Pa*s", None
    values = []
    for name, value in (("channel width", width), ("flow rate", flow_rate),
                        *((("viscosity", viscosity),) if medium is None else ())):
        if value is None:
            raise ValueError(f"the channel's {name} is required (a quantity with units)")
        x = float(quantity(name, value).to_base_units().magnitude)
        if x <= 0:
            raise ValueError(f"{name} must be positive, got {value}")
        values.append(x)
    if medium is not None:
        return Channel(*values, medium.consistency, shape=shape, medium=medium)
    return Channel(*values, shape=shape)


def from_metadata(meta: dict) -> Channel:
    """The :class:`Channel` of a table's metadata (dclab's keys and units)."""
    medium = meta.get("medium")
    medium = None if medium is None else Medium(**medium)
    return Channel(meta["channel_width"] * 1e-6, meta["flow_rate"] * 1e-9,
                   meta["fluid_viscosity"] * 1e-3 if medium is None else medium.consistency,
                   meta.get("channel_shape", "square"), medium)
