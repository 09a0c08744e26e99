"""The carrier fluid: generalized Newtonian viscosity laws in tube units, the power-law
Poiseuille flow in closed form, and the media of deformability cytometry by name, with
dclab's viscosity models.

A generalized Newtonian fluid has the stress ``2 eta(g) D(u)`` with ``g = sqrt(2 D:D)``
the shear rate's magnitude. For the power law ``eta = K g^(n-1)`` the scales are the
tube radius ``rho0``, the undisturbed flow's centre-line speed ``U_c`` and the viscosity
``K (U_c / rho0)^(n-1)`` in place of ``mu_f``, so that in tube units ``eta(g) = g^(n-1)``
and the elasticity parameter is ``K (U_c / rho0)^n / mu_s``; ``n = 1`` is the Newtonian
problem of the rest of the package. Reversing the flow leaves ``g`` and with it ``eta``
unchanged.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from skfsi.checks import check_field

__all__ = ["INDEX_STEPS", "MC_PBS", "MEDIA", "MODELS", "Medium", "Newtonian", "PowerLaw",
           "centre_line_speed", "flow_rate", "index_path", "law_of", "medium",
           "poiseuille_profile", "pressure_gradient"]


@dataclass(frozen=True)
class Newtonian:
    """The Newtonian fluid, ``eta = 1`` in tube units (the viscosity scale ``mu``).

    Attributes
    ----------
    flow_index
        ``n = 1``, always (another value is refused).
    """

    flow_index: float = 1.0

    def __post_init__(self):
        if self.flow_index != 1.0:
            raise ValueError(f"Newtonian.flow_index is 1, got {self.flow_index!r}")

    def viscosity(self, g2):
        """``eta`` at the squared shear rate ``g2`` (an array)."""
        return np.ones_like(np.asarray(g2, float))

    def dviscosity(self, g2):
        """``d eta / d g2``."""
        return np.zeros_like(np.asarray(g2, float))


@dataclass(frozen=True)
class PowerLaw:
    """The power law in tube units, regularised where the shear rate vanishes:
    ``eta(g) = (g^2 + delta^2)^((n - 1) / 2)``, so that ``eta = g^(n-1) (1 + O(delta^2 /
    g^2))`` where ``g >> delta`` and stays finite at ``g = 0`` (on the axis, at the
    particle's stagnation points), with the exact derivative
    ``d eta / d g2 = (n - 1) / 2 (g^2 + delta^2)^((n - 3) / 2)``.

    Attributes
    ----------
    flow_index
        ``n`` in (0, 2): shear-thinning below 1.
    delta
        The regularisation, a shear rate in ``U / R``.
    """

    flow_index: float
    delta: float = 1e-3

    def __post_init__(self):
        check_field(self, "flow_index", 0.0, 2.0, open_low=True, open_high=True)
        check_field(self, "delta", 0.0, open_low=True)

    def viscosity(self, g2):
        """``eta`` at the squared shear rate ``g2`` (an array)."""
        return (np.asarray(g2, float) + self.delta**2) ** ((self.flow_index - 1) / 2)

    def dviscosity(self, g2):
        """``d eta / d g2``."""
        n = self.flow_index
        return (n - 1) / 2 * (np.asarray(g2, float) + self.delta**2) ** ((n - 3) / 2)


def _n(n: float) -> float:
    n = float(n)
    if not (math.isfinite(n) and 0 < n < 2):
        raise ValueError(f"the flow index n must lie in (0, 2), got {n!r}")
    return n


def poiseuille_profile(n: float, r):
    """The power-law Poiseuille flow in the tube, ``u(r) = 1 - r^((n + 1) / n)`` (tube
    units: centre-line speed 1 at ``r = 0``, 0 at the wall ``r = 1``): the axial momentum
    balance ``(1/r) d(r s)/dr = dp/dz`` with the shear stress ``s = eta |du/dr|``, which is
    ``|du/dr|^n``.

    Parameters
    ----------
    n
        The flow index, in (0, 2).
    r
        Radii in tube radii (an array).
    """
    n = _n(n)
    return 1.0 - np.asarray(r, float) ** ((n + 1) / n)


def flow_rate(n: float) -> float:
    """``Q = 2 pi int_0^1 u r dr = pi (n + 1) / (3 n + 1)`` in tube units (``pi / 2`` at
    ``n = 1``).

    Parameters
    ----------
    n
        The flow index, in (0, 2).
    """
    n = _n(n)
    return math.pi * (n + 1) / (3 * n + 1)


def pressure_gradient(n: float) -> float:
    """The pressure gradient ``dp/dz`` of :func:`poiseuille_profile`, ``-2 ((n + 1) / n)^n``
    in tube units: twice the wall shear stress ``g_w^n``, ``g_w = (n + 1) / n`` (``-4`` at
    ``n = 1``).

    Parameters
    ----------
    n
        The flow index, in (0, 2).
    """
    n = _n(n)
    return -2.0 * ((n + 1) / n) ** n


def centre_line_speed(flow_rate: float, tube_radius: float, n: float = 1.0) -> float:
    """The power-law Poiseuille flow's centre-line speed ``U_c``, ``Q (3 n + 1) / ((n + 1) pi
    rho0^2)`` for the volume flow rate ``Q`` in a tube of radius ``rho0`` (SI units;
    ``2 Q / (pi rho0^2)`` at ``n = 1``).

    Parameters
    ----------
    flow_rate
        ``Q`` in m^3/s.
    tube_radius
        ``rho0`` in m.
    n
        The flow index, in (0, 2).
    """
    n = _n(n)
    return flow_rate * (3 * n + 1) / ((n + 1) * math.pi * tube_radius**2)


@dataclass(frozen=True)
class Medium:
    """A carrier fluid as an experimenter names it, and its power law.

    Attributes
    ----------
    name
        As given (``'0.59% MC-PBS'``, ``'water'``, ...), or ``'power law'``,
        ``'Newtonian'``.
    flow_index
        ``n`` (1: Newtonian).
    consistency
        ``K`` in Pa s^n (the viscosity in Pa s when ``n = 1``).
    temperature
        In degrees Celsius, or ``None`` when the medium was given by ``K`` and ``n``.
    model
        The viscosity model (:data:`MODELS`), or ``''``.
    """

    name: str
    flow_index: float
    consistency: float
    temperature: float | None = None
    model: str = ""

    def __post_init__(self):
        _n(self.flow_index)
        check_field(self, "consistency", 0.0, open_low=True)

    def viscosity(self, shear_rate: float) -> float:
        """``K g^(n - 1)`` in Pa s at the shear rate ``g`` in 1/s."""
        return self.consistency * shear_rate ** (self.flow_index - 1)

    def law(self, delta: float = 1e-3):
        """The law in tube units: :class:`Newtonian` or :class:`PowerLaw` (``delta``)."""
        return Newtonian() if self.flow_index == 1 else PowerLaw(self.flow_index, delta)

    def as_dict(self) -> dict:
        """``name``, ``flow_index``, ``consistency`` (Pa s^n), ``temperature`` (degC),
        ``model``: the ``medium`` of a result's JSON."""
        return asdict(self)


#: The methylcellulose buffers (MC-PBS) by their names and dclab's aliases.
MC_PBS = {"0.49% MC-PBS": ("0.49% mc-pbs", "0.5% mc-pbs", "0.50% mc-pbs", "cellcarrier"),
          "0.59% MC-PBS": ("0.59% mc-pbs", "0.6% mc-pbs", "0.60% mc-pbs", "cellcarrier b",
                           "cellcarrierb"),
          "0.83% MC-PBS": ("0.83% mc-pbs", "0.8% mc-pbs", "0.80% mc-pbs")}
#: Every medium known by name.
MEDIA = (*MC_PBS, "water")
#: The MC-PBS viscosity models and the temperatures (degC) each holds for: Büyükurgancı et
#: al. 2022 (Reichel et al. 2023's constants), Herold 2017 (0.49 and 0.59 % only); water by
#: Kestin et al. 1978.
MODELS = {"buyukurganci-2022": (22.0, 37.0), "herold-2017": (18.0, 26.0),
          "kestin-1978": (0.0, 40.0)}

#: Büyükurgancı et al. 2022: ``K = a exp(lambda / T)`` Pa s^n, ``n = alpha T + beta`` (``T``
#: in kelvin), ``alpha = 0.00223``, ``lambda = 3379.7`` K, and ``(a, beta)`` per buffer.
_BUYUKURGANCI = {"0.49% MC-PBS": (2.30e-6, -0.0056), "0.59% MC-PBS": (5.70e-6, -0.0744),
                 "0.83% MC-PBS": (16.52e-6, -0.1455)}
#: Herold 2017: ``K = K0 (T / T0)^-0.866`` Pa s^n at the fixed ``n``; ``(K0, T0, n)``.
_HEROLD = {"0.49% MC-PBS": (0.179, 23.2, 0.677), "0.59% MC-PBS": (0.360, 23.6, 0.634)}


def _canonical(name: str) -> str:
    key = name.strip().lower()
    for canon, aliases in MC_PBS.items():
        if key in aliases:
            return canon
    if key == "water":
        return "water"
    raise ValueError(f"unknown medium {name!r}: one of {MEDIA} (or an alias dclab knows, "
                     f"e.g. 'CellCarrier B'), or give the consistency and flow index")


def medium(name: str, temperature: float, model: str = "buyukurganci-2022") -> Medium:
    """The medium ``name`` at ``temperature`` (degrees Celsius) by ``model``
    (:data:`MODELS`; water always by Kestin et al. 1978, Newtonian): its flow index and
    consistency, as dclab's ``get_viscosity`` computes them.

    Parameters
    ----------
    name
        One of :data:`MEDIA` or an alias.
    temperature
        In degrees Celsius, within the model's range (else a one-line ``ValueError``).
    model
        ``'buyukurganci-2022'`` (default) or ``'herold-2017'`` for MC-PBS.
    """
    canon = _canonical(name)
    if canon == "water":
        model = "kestin-1978"
    elif model not in ("buyukurganci-2022", "herold-2017"):
        raise ValueError(f"unknown viscosity model {model!r} for {canon}: "
                         f"'buyukurganci-2022' or 'herold-2017'")
    T = float(temperature)
    low, high = MODELS[model]
    if not low <= T <= high:
        raise ValueError(f"the {model} model holds from {low:g} to {high:g} degC, got "
                         f"{temperature!r} degC")
    if model == "kestin-1978":
        d = 20 - T
        right = d / (T + 96) * (1.2364 - 1.37e-3 * d + 5.7e-6 * d**2)
        return Medium(canon, 1.0, 1.002e-3 * 10**right, T, model)
    if model == "herold-2017":
        if canon not in _HEROLD:
            raise ValueError(f"the herold-2017 model has no {canon}: use buyukurganci-2022")
        K0, T0, n = _HEROLD[canon]
        return Medium(canon, n, K0 * (T / T0) ** -0.866, T, model)
    a, beta = _BUYUKURGANCI[canon]
    kelvin = T + 273.15
    return Medium(canon, 0.00223 * kelvin + beta, a * math.exp(3379.7 / kelvin), T, model)


#: The flow indices a nonlinear solve passes on its way from the Newtonian fluid to a
#: power law of smaller index (those above the target's): Newton from rest fails for
#: ``n <= 0.6`` (the ALE's stiff start on the ``h = 0.16`` mesh), and from the state of the
#: index before it converges in a few steps.
INDEX_STEPS = (0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3)


def index_path(n: float) -> tuple[float, ...]:
    """The flow indices from the Newtonian ``1`` to ``n``: ``1``, those of
    :data:`INDEX_STEPS` above ``n``, then ``n`` (``(1,)`` at ``n = 1``; a shear-thickening
    ``n > 1`` is reached in one step).

    Parameters
    ----------
    n
        The target flow index, in (0, 2).
    """
    n = _n(n)
    return (1.0, *(m for m in INDEX_STEPS if m > n), *((n,) if n != 1 else ()))


def law_of(medium):
    """The viscosity law in tube units of ``medium``: ``None`` for a Newtonian fluid (a
    :class:`Newtonian`, a :class:`PowerLaw` or :class:`Medium` of index 1, or ``None``),
    else the :class:`PowerLaw` (a :class:`Medium`'s with the default regularisation).

    Parameters
    ----------
    medium
        ``None``, a :class:`Newtonian`, a :class:`PowerLaw` or a :class:`Medium`.

    Raises
    ------
    ValueError
        For anything else.
    """
    law = medium.law() if isinstance(medium, Medium) else medium
    if law is None or isinstance(law, Newtonian) or (
            isinstance(law, PowerLaw) and law.flow_index == 1):
        return None
    if not isinstance(law, PowerLaw):
        raise ValueError(f"medium must be a skfsi.rheology Newtonian, PowerLaw or Medium, got "
                         f"{medium!r}")
    return law
