"""Deformability cytometry (RT-DC): channels, look-up tables and the moduli of events."""

from skfsi.cytometry.tables import (
    EQUIVALENT_RADIUS,
    LUT_SECOND_STRAIN,
    Channel,
    LookupTable,
    LutGrid,
    ModulusResult,
    default_table,
    emodulus,
    lut,
    make_channel,
    read_table,
)

__all__ = ["Channel", "LookupTable", "LutGrid", "ModulusResult", "default_table", "emodulus", "lut",
           "make_channel", "read_table", "EQUIVALENT_RADIUS", "LUT_SECOND_STRAIN"]
