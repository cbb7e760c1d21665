"""The paper's twelve objects (O1-O12) with sizes, masses, inertias and
friction from stated material values.

The paper names the objects (hollow metal cube, ..., plastic bottle) but
gives no sizes or masses. Sizes here are hand-sized choices inside the
Allegro tripod grasp's reach (40-60 mm across); masses and inertias follow
from the densities and wall thicknesses below (a hollow object is a closed
shell of that wall); the fingertip friction coefficients are the
controller crate's nominal values per material
(``telehand.ObjectModel.friction_for``), which are estimates, not
measurements.

| material | density kg/m³ | source of the value |
|---|---|---|
| metal (aluminium) | 2700 | handbook value of Al |
| plastic (ABS / PP / PET) | 1050 / 900 / 1380 | handbook values |
| wood (pine) | 500 | typical softwood |
| cardboard | 700 | corrugated board, typical |
| rubber | 1100 | natural rubber |
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import telehand as th

DENSITY = {"aluminium": 2700.0, "abs": 1050.0, "pp": 900.0, "pet": 1380.0, "pine": 500.0, "cardboard": 700.0, "rubber": 1100.0}


@dataclass(frozen=True)
class SimObject:
    """One object. `size` is the cube's side, or the sphere's or cylinder's
    radius; `height` the cylinder's length; `wall` the shell thickness
    (None: solid)."""

    key: str
    name: str
    shape: str  # cube | cylinder | sphere
    material: str  # metal | plastic | wood | cardboard | rubber (friction class)
    substance: str  # key of DENSITY
    size: float
    height: float = 0.0
    wall: float | None = None

    @property
    def density(self) -> float:
        return DENSITY[self.substance]

    @property
    def friction(self) -> float:
        return th.ObjectModel.friction_for(self.material)

    def _solid(self, a: float, h: float) -> tuple[float, tuple[float, float, float]]:
        """Mass and principal inertia of the solid of half-size `a` (side/2
        or radius) and height `h` (cylinder) at the object's density."""
        rho = self.density
        if self.shape == "cube":
            s = 2 * a
            m = rho * s**3
            i = m * s * s / 6
            return m, (i, i, i)
        if self.shape == "sphere":
            m = rho * 4 / 3 * math.pi * a**3
            i = 0.4 * m * a * a
            return m, (i, i, i)
        m = rho * math.pi * a * a * h
        ix = m * (3 * a * a + h * h) / 12
        return m, (ix, ix, 0.5 * m * a * a)

    def mass_inertia(self) -> tuple[float, tuple[float, float, float]]:
        """Mass (kg) and principal inertia (kg m², object frame; a
        cylinder's axis is z)."""
        a = self.size / 2 if self.shape == "cube" else self.size
        m, i = self._solid(a, self.height)
        if self.wall is None:
            return m, i
        mi, ii = self._solid(a - self.wall, self.height - 2 * self.wall)
        return m - mi, (i[0] - ii[0], i[1] - ii[1], i[2] - ii[2])

    @property
    def mass(self) -> float:
        return self.mass_inertia()[0]

    def object_model(self, inset: float = 0.0) -> th.ObjectModel:
        """The controller's model of the object (shape, mass, μ), its
        surface moved in by `inset` (m): a grasp planned on it puts the
        fingertips `inset` inside the real surface, so the impedance
        squeezes the object (a grasp preload)."""
        if self.shape == "cube":
            return th.ObjectModel("cube", self.mass, self.friction, side=self.size - 2 * inset)
        if self.shape == "sphere":
            return th.ObjectModel("sphere", self.mass, self.friction, radius=self.size - inset)
        return th.ObjectModel("cylinder", self.mass, self.friction, radius=self.size - inset, height=self.height - 2 * inset)

    def describe(self) -> str:
        if self.shape == "cube":
            dims = f"{self.size * 1e3:.0f} mm"
        elif self.shape == "sphere":
            dims = f"r {self.size * 1e3:.0f} mm"
        else:
            dims = f"r {self.size * 1e3:.0f} × {self.height * 1e3:.0f} mm"
        wall = f", wall {self.wall * 1e3:.1f} mm" if self.wall else ", solid"
        return f"{self.name} ({dims}{wall})"


#: O1-O12 in the paper's order.
OBJECTS: list[SimObject] = [
    SimObject("O1", "hollow metal cube", "cube", "metal", "aluminium", 0.050, wall=0.001),
    SimObject("O2", "hollow metal cylinder", "cylinder", "metal", "aluminium", 0.025, 0.070, wall=0.001),
    SimObject("O3", "hollow metal sphere", "sphere", "metal", "aluminium", 0.027, wall=0.001),
    SimObject("O4", "solid plastic cube", "cube", "plastic", "abs", 0.045),
    SimObject("O5", "hollow plastic cylinder", "cylinder", "plastic", "pp", 0.025, 0.080, wall=0.002),
    SimObject("O6", "solid plastic sphere", "sphere", "plastic", "abs", 0.025),
    SimObject("O7", "solid wooden cube", "cube", "wood", "pine", 0.050),
    SimObject("O8", "solid wooden cylinder", "cylinder", "wood", "pine", 0.022, 0.070),
    SimObject("O9", "solid wooden sphere", "sphere", "wood", "pine", 0.030),
    SimObject("O10", "hollow cardboard cube", "cube", "cardboard", "cardboard", 0.060, wall=0.0015),
    SimObject("O11", "rubber ball", "sphere", "rubber", "rubber", 0.025),
    SimObject("O12", "plastic bottle", "cylinder", "plastic", "pet", 0.030, 0.090, wall=0.0005),
]


def by_key(key: str) -> SimObject:
    """An object by its key ('O1'..'O12') or name."""
    for o in OBJECTS:
        if key in (o.key, o.name):
            return o
    raise KeyError(f"unknown object {key!r}: expected one of {[o.key for o in OBJECTS]}")
