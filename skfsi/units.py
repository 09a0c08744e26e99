"""Physical units in and out: an experiment's quantities to ``(alpha, eps, f)`` and back.

Scalings (docs/model.md): lengths on the tube radius ``rho0``, velocities on the centre-line
Poiseuille speed ``U_c``, stresses on ``mu_f U_c / rho0``, the body-force density on
``mu_f U_c / rho0^2``. Hence ``alpha = a0 / rho0``, ``eps = mu_f U_c / (mu_s rho0)`` and
``f = b rho0^2 / (mu_f U_c)`` for an axial force density ``b`` (``Delta rho g``, or an
applied force over the particle's volume). The drive fixes ``U_c``: a flow rate ``Q``
(``U_c = 2 Q / (pi rho0^2)``), the mean speed (``U_c`` is twice it), the centre-line speed,
or the pressure gradient ``G = -dp/dz`` (``U_c = G rho0^2 / (4 mu_f)``). Without a flow the
body force sets the speed scale, ``U_c = b rho0^2 / mu_f`` (so ``f = 1``; the paper's
sedimentation scaling), and the dimensionless problem has no Poiseuille drive.

Quantities are given as :mod:`pint` quantities or strings (``"50um"``, ``"1 mPa*s"``,
``"1 uL/min"``); each is checked for its dimension and sign, with a one-line
``ValueError`` naming the quantity. Axial quantities (drive, force, ``g``) are positive
along the flow; a negative ``g`` is gravity against it.
"""

from __future__ import annotations

import functools
import math
import pickle
from dataclasses import dataclass

import pint

from skfsi.checks import check_alpha

__all__ = ["PhysicalProblem", "consistency", "physical", "poiseuille_speed", "quantity",
           "registry", "temperature"]


#: pint's application registry, a proxy pint fills on first use (:func:`registry` first
#: fills it from pint's definition cache).
ureg = pint.get_application_registry()


@functools.cache
def registry():
    """pint's application registry, ready to use. On the first call, if nothing has used
    it yet (pint builds it lazily), it is made with pint's own definition cache
    (``cache_folder=':auto:'``, in the user's cache folder): the same units, built from the
    parsed definitions in 0.03 s instead of parsing them in 0.4 s, the largest part of a
    warm ``skfsi fit``. A registry already in use is left alone (quantities made with it
    would not mix with another's); without a usable cache the default registry is built.
    Commands that read no units never build one."""
    if isinstance(ureg.get(), pint.registry.LazyRegistry):
        try:
            pint.set_application_registry(pint.UnitRegistry(cache_folder=":auto:"))
        except (OSError, EOFError, ValueError, pickle.UnpicklingError):
            pass
    return ureg

#: Standard gravity along the flow (a tube held vertical, flow downward).
G_EARTH = "9.80665 m/s^2"

#: The dimension each named input must have.
DIMENSIONS = {
    "tube radius": "[length]", "particle radius": "[length]", "channel width": "[length]",
    "viscosity": "[mass] / [length] / [time]", "shear modulus": "[mass] / [length] / [time]**2",
    "Young's modulus": "[mass] / [length] / [time]**2",
    "flow rate": "[length]**3 / [time]", "mean speed": "[length] / [time]",
    "centre-line speed": "[length] / [time]",
    "pressure gradient": "[mass] / [length]**2 / [time]**2",
    "density difference": "[mass] / [length]**3", "g": "[length] / [time]**2",
    "force": "[mass] * [length] / [time]**2",
}


def poiseuille_speed(flow_rate: float, tube_radius: float) -> float:
    """Poiseuille's centre-line speed ``U_c = 2 Q / (pi rho0^2)`` of the flow rate ``Q``
    (SI units).

    Examples
    --------
    >>> round(poiseuille_speed(1e-9 / 60, 10e-6), 6)     # 1 uL/min in a 10 um tube, m/s
    0.106103
    """
    return 2 * flow_rate / (math.pi * tube_radius**2)


def quantity(name: str, value) -> pint.Quantity:
    """``value`` as a quantity of the dimension :data:`DIMENSIONS` gives ``name``;
    ``ValueError`` otherwise, naming it.

    Parameters
    ----------
    name
        A key of :data:`DIMENSIONS` (``"tube radius"``, ``"viscosity"``, ...).
    value
        A pint quantity, or a string pint parses (``"50um"``).

    Examples
    --------
    >>> quantity("viscosity", "1 mPa*s").to("Pa*s").magnitude
    0.001
    """
    try:
        q = registry().Quantity(value) if isinstance(value, str) else value
    except (pint.errors.PintError, ValueError, TypeError, AttributeError) as err:
        raise ValueError(f"{name}: cannot read {value!r} as a quantity ({err})") from None
    if not isinstance(q, pint.Quantity):
        raise ValueError(f"{name} needs units (for example '50 um', '1 mPa*s'), got {value!r}")
    if not q.check(DIMENSIONS[name]):
        raise ValueError(f"{name} must have the dimension {DIMENSIONS[name]}, got {q:~P} "
                         f"({q.dimensionality})")
    if not math.isfinite(q.to_base_units().magnitude):
        raise ValueError(f"{name} must be finite, got {q:~P}")
    return q


def temperature(value) -> float:
    """A temperature in degrees Celsius: a number (degC), or a quantity or string with its
    unit (``"23degC"``, ``"23 °C"``, ``"296.15 K"``, ``"73.4 degF"``); a one-line
    ``ValueError`` otherwise.

    Parameters
    ----------
    value
        The temperature.

    Examples
    --------
    >>> temperature("23degC"), round(temperature("296.15 K"), 6)
    (23.0, 23.0)
    """
    import re

    ureg_ = registry()
    try:
        if isinstance(value, (int, float)):
            q = ureg_.Quantity(float(value), "degC")
        elif isinstance(value, str):
            m = re.fullmatch(r"\s*([-+]?[0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(.*?)\s*", value)
            if m is None:
                raise ValueError("not a number with a unit")
            q = ureg_.Quantity(float(m[1]), m[2].replace("°C", "degC") or "degC")
        else:
            q = value
        t = float(q.to("degC").magnitude)
    except (pint.errors.PintError, ValueError, TypeError, AttributeError) as err:
        raise ValueError(f"temperature: cannot read {value!r} as a temperature ({err})") from None
    if not math.isfinite(t):
        raise ValueError(f"temperature must be finite, got {value!r}")
    return t


def consistency(value, flow_index: float) -> float:
    """A power law's consistency ``K`` in Pa s^n from a quantity or string with its unit
    (``"0.4057 Pa*s**0.6039"``; ``Pa*s`` when ``n = 1``), checked against ``n``: a one-line
    ``ValueError`` otherwise.

    Parameters
    ----------
    value
        The consistency.
    flow_index
        ``n``.

    Examples
    --------
    >>> consistency("0.4057 Pa*s**0.6039", 0.6039)
    0.4057
    """
    unit = f"Pa*s**{flow_index:g}"
    try:
        q = registry().Quantity(value) if isinstance(value, str) else value
        K = float(q.to(unit).magnitude)
    except (pint.errors.PintError, ValueError, TypeError, AttributeError) as err:
        raise ValueError(f"consistency: cannot read {value!r} as a quantity in {unit} "
                         f"({err})") from None
    if not (math.isfinite(K) and K > 0):
        raise ValueError(f"consistency must be positive and finite, got {value!r}")
    return K


def _si(name: str, value, positive: bool = True) -> float:
    x = float(quantity(name, value).to_base_units().magnitude)
    if positive and x <= 0:
        raise ValueError(f"{name} must be positive, got {value}")
    return x


@dataclass(frozen=True)
class PhysicalProblem:
    """An experiment in SI units and its dimensionless parameters (:func:`physical`).

    Attributes
    ----------
    tube_radius, particle_radius
        ``rho0`` and ``a0`` (m).
    viscosity, shear_modulus
        ``mu_f`` (Pa s) and ``mu_s`` (Pa); in a power-law medium ``viscosity`` is its scale
        ``K (U_c / rho0)^(n-1)``.
    speed_scale
        ``U_c`` (m/s): the centre-line Poiseuille speed, or with no flow the body force's.
    poiseuille
        1 with a flow, 0 without.
    force_density
        The axial body force per unit volume (N/m^3).
    medium
        The power-law :class:`skfsi.rheology.Medium`, or ``None``: Newtonian.
    """

    tube_radius: float
    particle_radius: float
    viscosity: float
    shear_modulus: float
    speed_scale: float
    poiseuille: float
    force_density: float = 0.0
    medium: object = None

    @property
    def law(self):
        """The medium's law in tube units (:func:`skfsi.rheology.law_of`; ``None``:
        Newtonian)."""
        from skfsi.rheology import law_of

        return law_of(self.medium)

    @property
    def alpha(self) -> float:
        return self.particle_radius / self.tube_radius

    @property
    def eps(self) -> float:
        """``mu_f U_c / (mu_s rho0)``."""
        return self.viscosity * self.speed_scale / (self.shear_modulus * self.tube_radius)

    @property
    def f(self) -> float:
        """``b rho0^2 / (mu_f U_c)``."""
        return self.force_density * self.tube_radius**2 / (self.viscosity * self.speed_scale)

    def velocity(self, V: float) -> float:
        """A dimensionless velocity in m/s."""
        return V * self.speed_scale

    def length(self, x):
        """A dimensionless length (a displacement ``eps u0``, say) in metres."""
        return x * self.tube_radius

    def area(self, a):
        """A dimensionless area (tube radii squared) in square metres."""
        return a * self.tube_radius**2

    def stress(self, s):
        """A dimensionless stress in Pa."""
        return s * self.viscosity * self.speed_scale / self.tube_radius

    def summary(self) -> dict:
        return {"alpha": self.alpha, "eps": self.eps, "f": self.f,
                "poiseuille": self.poiseuille, "speed_scale_m_per_s": self.speed_scale,
                "tube_radius_m": self.tube_radius, "particle_radius_m": self.particle_radius,
                "viscosity_Pa_s": self.viscosity, "shear_modulus_Pa": self.shear_modulus,
                "force_density_N_per_m3": self.force_density,
                **({} if self.medium is None else {"medium": self.medium.as_dict()})}


def physical(tube_radius, particle_radius, viscosity=None, shear_modulus=None,
             youngs_modulus=None, flow_rate=None, mean_speed=None, centreline_speed=None,
             pressure_gradient=None, density_difference=None, g=G_EARTH,
             force=None, medium=None) -> PhysicalProblem:
    """The :class:`PhysicalProblem` of an experiment (module doc for the scalings).

    One modulus (shear, or Young's ``E = 3 mu_s`` of the incompressible solid); at most one
    drive (flow rate, mean or centre-line speed, pressure gradient); an optional body force,
    as a density difference (times ``g``) or an applied force on the particle, not both.
    Without a drive the body force is required (the particle sediments in fluid at rest).

    Each quantity is a :mod:`pint` quantity or a string pint reads (``"10um"``,
    ``"1 mPa*s"``), checked for its dimension and sign (:func:`quantity`).

    Parameters
    ----------
    tube_radius, particle_radius
        The tube's radius ``rho0`` and the undeformed particle's ``a0`` (lengths).
    viscosity
        The fluid's dynamic viscosity ``mu_f``.
    shear_modulus, youngs_modulus
        The particle's modulus: one of ``mu_s`` and ``E = 3 mu_s``.
    flow_rate, mean_speed, centreline_speed, pressure_gradient
        The drive, at most one: the flow rate ``Q``, the mean or the centre-line speed of
        the Poiseuille flow, or ``G = -dp/dz``.
    density_difference, g
        A body force as the particle's density excess over the fluid's times ``g``
        (default standard gravity along the flow; negative: against it).
    force
        A body force as the axial force applied to the particle (spread over its volume).
    medium
        Instead of ``viscosity``: the medium (:class:`skfsi.rheology.Medium`, e.g.
        :func:`skfsi.rheology.medium`); a power law ``K g^(n-1)`` sets ``U_c`` by its own
        Poiseuille flow (``Q (3n + 1) / ((n + 1) pi rho0^2)``, the mean speed times ``(3n +
        1) / (n + 1)``, ``rho0 (G rho0 / 2K)^(1/n) n / (n + 1)``; without a flow ``rho0 (b
        rho0 / K)^(1/n)``) and the viscosity scale ``K (U_c / rho0)^(n-1)``; ``n = 1`` is
        the Newtonian viscosity ``K``.
    """
    rho0 = _si("tube radius", tube_radius)
    a0 = _si("particle radius", particle_radius)
    if a0 >= rho0:
        raise ValueError(f"the particle (radius {particle_radius}) must be narrower than the "
                         f"tube (radius {tube_radius})")
    check_alpha(a0 / rho0)
    if (viscosity is None) == (medium is None):
        raise ValueError("give the fluid's viscosity or its medium (one of them)")
    if medium is not None and medium.flow_index == 1:
        viscosity, medium = f"{medium.consistency} Pa*s", None
    n = 1.0 if medium is None else medium.flow_index
    mu_f = medium.consistency if medium is not None else _si("viscosity", viscosity)
    if (shear_modulus is None) == (youngs_modulus is None):
        raise ValueError("give one of shear modulus and Young's modulus")
    mu_s = (_si("shear modulus", shear_modulus) if shear_modulus is not None
            else _si("Young's modulus", youngs_modulus) / 3.0)
    drives = {k: v for k, v in (("flow rate", flow_rate), ("mean speed", mean_speed),
                                ("centre-line speed", centreline_speed),
                                ("pressure gradient", pressure_gradient)) if v is not None}
    if len(drives) > 1:
        raise ValueError(f"give at most one drive, got {', '.join(drives)}")
    if density_difference is not None and force is not None:
        raise ValueError("give the body force as a density difference or as a force, not both")
    b = 0.0
    if density_difference is not None:
        b = _si("density difference", density_difference, positive=False) * _si(
            "g", g, positive=False)
    elif force is not None:
        b = _si("force", force, positive=False) / (4.0 / 3.0 * math.pi * a0**3)
    if not drives:
        if b == 0.0:
            raise ValueError("give a drive (flow rate, mean or centre-line speed, pressure "
                             "gradient) or a nonzero body force")
        if n != 1:
            U_c = rho0 * (abs(b) * rho0 / mu_f) ** (1 / n)
            return PhysicalProblem(rho0, a0, mu_f * (U_c / rho0) ** (n - 1), mu_s, U_c, 0.0,
                                   b, medium)
        return PhysicalProblem(rho0, a0, mu_f, mu_s, abs(b) * rho0**2 / mu_f, 0.0, b)
    (name, value), = drives.items()
    x = _si(name, value)
    if n != 1:
        from skfsi.rheology import centre_line_speed

        U_c = {"flow rate": centre_line_speed(x, rho0, n),
               "mean speed": x * (3 * n + 1) / (n + 1), "centre-line speed": x,
               "pressure gradient": rho0 * (x * rho0 / (2 * mu_f)) ** (1 / n) * n / (n + 1)
               }[name]
        return PhysicalProblem(rho0, a0, mu_f * (U_c / rho0) ** (n - 1), mu_s, U_c, 1.0, b,
                               medium)
    U_c = {"flow rate": poiseuille_speed(x, rho0), "mean speed": 2 * x,
           "centre-line speed": x, "pressure gradient": x * rho0**2 / (4 * mu_f)}[name]
    return PhysicalProblem(rho0, a0, mu_f, mu_s, U_c, 1.0, b)
