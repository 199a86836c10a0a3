"""Oil presets a case can name with ``&fluid oil = 'NAME'`` (fortran/scene/slick_oils.f90).

Source: producers' data sheets as listed in the Anton Paar Wiki, "Viscosity of crude oil":
kinematic viscosity at a stated temperature and API gravity; density is
141.5 / (API + 131.5) x 999.0 kg/m3. A case that also states ``oil_density`` or
``oil_viscosity`` keeps its own values.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Oil:
    name: str
    density: float    #: kg/m3
    viscosity: float  #: Pa s, dynamic
    note: str

    @property
    def api_gravity(self) -> float:
        """Degrees API, from the density."""
        return 141.5 / (self.density / 999.0) - 131.5


def presets() -> dict[str, Oil]:
    """Every preset by name, as the solver defines them."""
    from . import _slick

    api = _slick.slick_api
    found = {}
    for k in range(1, int(api.oil_preset_count()) + 1):
        name, density, viscosity, note = api.oil_preset(k)
        name = name.decode().strip()
        found[name] = Oil(name, float(density), float(viscosity), note.decode().strip())
    return found
