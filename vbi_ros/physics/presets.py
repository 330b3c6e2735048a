"""The seed paper's three bridges as ready-made :class:`~vbi_ros.physics.beam.Beam` objects.

``get_beam(name)`` builds one; ``PRESETS`` maps every name to its builder; ``ASSUMPTIONS``
lists, per name, what the seed does not say and was chosen here; ``SEED_FREQUENCIES`` holds
the seed's Tables 2 and 4 (rad/s) for comparison (docs/presets.md has the numbers side by side).
"""
from __future__ import annotations

from vbi_ros.errors import InputError
from vbi_ros.physics.beam import Beam, HaunchPiece, UniformPiece
from vbi_ros.physics.crack import Crack

__all__ = ["EX1", "EX2", "EX3", "ONE", "THREE", "PRESETS", "ASSUMPTIONS", "SEED_FREQUENCIES",
           "get_beam", "intact_name"]

# ---- Example 1: simply supported steel beam (seed section 3.1) ----------------------------
EX1 = dict(length=50.0, E=2.1e11, rho=7860.0, width=0.5, height=1.0, crack_depth=0.5)
# ---- Example 2: three equal spans, stepped EI (seed section 3.2, after Yin et al.) -------
EX2 = dict(spans=(20.0, 20.0, 20.0), EI_side=1.96e9, EI_centre=3.92e9, mass=1000.0,
           height=1.0, crack_depth=0.5)
# ---- Example 3: three-span continuous concrete bridge, parabolic haunches (section 3.3) --
EX3 = dict(spans=(35.0, 50.0, 35.0), E=3e10, rho=2400.0, width=7.5, h_min=2.0, h_max=4.5,
           crack_depth=0.5, crack_depth_shallow=0.25)

_COMMON = ("cracks are open (non-breathing) massless rotational springs, flexibility "
           "lambda = 5.346 h f(depth/h) with the seed's Dimarogonas polynomial (1.862, -126); "
           "the seed's crack width (0.2 mm) does not enter this model",)
_POSITIONS = ("'1/4, 1/2, 3/4 span' read as fractions of the whole bridge length",)


def _ex1(cracks):
    p = UniformPiece.rectangular(EX1["length"], EX1["E"], EX1["rho"], EX1["width"],
                                 EX1["height"])
    L = EX1["length"]
    return Beam([p], [0.0, L], [Crack(f * L, depth=EX1["crack_depth"]) for f in cracks])


def _ex2(cracks):
    s1, s2, s3 = EX2["spans"]
    h = EX2["height"]
    pieces = [UniformPiece(s1, EX2["EI_side"], EX2["mass"], section_height=h),
              UniformPiece(s2, EX2["EI_centre"], EX2["mass"], section_height=h),
              UniformPiece(s3, EX2["EI_side"], EX2["mass"], section_height=h)]
    L = s1 + s2 + s3
    return Beam(pieces, [0.0, s1, s1 + s2, L],
                [Crack(f * L, depth=EX2["crack_depth"]) for f in cracks])


def _ex3(cracks, depth=None):
    s1, s2, s3 = EX3["spans"]
    E, rho, b, lo, hi = EX3["E"], EX3["rho"], EX3["width"], EX3["h_min"], EX3["h_max"]
    pieces = [HaunchPiece(s1, E, rho, b, lo, hi),          # abutment 2.0 m -> pier 4.5 m
              HaunchPiece(s2 / 2, E, rho, b, hi, lo),      # pier 4.5 m -> mid-span 2.0 m
              HaunchPiece(s2 / 2, E, rho, b, lo, hi),      # mid-span 2.0 m -> pier 4.5 m
              HaunchPiece(s3, E, rho, b, hi, lo)]          # pier 4.5 m -> abutment 2.0 m
    L = s1 + s2 + s3
    d = EX3["crack_depth"] if depth is None else depth
    return Beam(pieces, [0.0, s1, s1 + s2, L], [Crack(f * L, depth=d) for f in cracks])


ONE = (0.5,)
THREE = (0.25, 0.5, 0.75)

PRESETS = {
    "paper-ex1-intact": lambda: _ex1(()),
    "paper-ex1-1crack": lambda: _ex1(ONE),
    "paper-ex1-3cracks": lambda: _ex1(THREE),
    "paper-ex2-intact": lambda: _ex2(()),
    "paper-ex2-1crack": lambda: _ex2(ONE),
    "paper-ex2-3cracks": lambda: _ex2(THREE),
    "paper-ex3-intact": lambda: _ex3(()),
    "paper-ex3-1crack": lambda: _ex3(ONE),
    "paper-ex3-3cracks": lambda: _ex3(THREE),
    "paper-ex3-1crack-shallow": lambda: _ex3(ONE, EX3["crack_depth_shallow"]),
}

# (geometry assumptions, crack assumptions) per example
_EX1_A = (("solid steel rectangle b x h = 0.5 x 1.0 m: EI = E b h^3/12 = 8.75e9 N m^2, "
           "m = rho b h = 3930 kg/m; pinned at both ends (L = 50 m)",),
          ("crack depth 0.5 m (zeta = 0.5, lambda = 2.6909 m); one crack at L/2, "
           "three at L/4, L/2, 3L/4",))
_EX2_A = (("spans 20 + 20 + 20 m on four pins; EI = 1.96e9 N m^2 (side spans), 3.92e9 N m^2 "
           "(central span); m = 1000 kg/m throughout",
           "section height not given by the seed: h = 1.0 m assumed everywhere (as Example 1)"),
          ("a 0.5 m deep crack in the assumed 1.0 m section: zeta = 0.5, lambda = 2.6909 m",
           "one crack at x = 30 m (mid-bridge); three at x = 15, 30, 45 m") + _POSITIONS)
_EX3_A = (("layout not given by the seed (its Fig. 11 is missing): spans 35 + 50 + 35 m on "
           "four pins, chosen among plausible layouts as the one closest to the seed's intact "
           "Table 4 values (not tuned further)",
           "solid rectangle 7.5 m wide; height h = h0 (1 + beta x)^2 (the seed's "
           "K ~ (1+beta x)^6, m ~ (1+beta x)^2 parabola): 2.0 m at the abutments and at "
           "mid-centre-span, 4.5 m over the piers; E = 3e10 Pa, rho = 2400 kg/m^3"),
          ("crack depth 0.5 m; one crack at x = 60 m (mid-bridge, h = 2.0 m); three at "
           "x = 30, 60, 90 m (h = 4.08, 2.0, 4.08 m there)",) + _POSITIONS)

ASSUMPTIONS: dict[str, tuple[str, ...]] = {}
for _name in PRESETS:
    _geo, _crk = _EX1_A if "ex1" in _name else _EX2_A if "ex2" in _name else _EX3_A
    if "intact" in _name:
        ASSUMPTIONS[_name] = _geo
    elif _name.endswith("shallow"):
        ASSUMPTIONS[_name] = _geo + ("one 0.25 m deep crack at x = 60 m (the seed's small "
                                     "crack, Fig. 14)",) + _COMMON
    else:
        ASSUMPTIONS[_name] = _geo + _crk + _COMMON

#: the seed's first three natural frequencies (rad/s), Tables 2 and 4
SEED_FREQUENCIES = {
    "paper-ex2-intact": (38.86, 47.59, 75.32),
    "paper-ex2-1crack": (37.04, 47.51, 70.53),
    "paper-ex2-3cracks": (23.20, 43.02, 66.10),
    "paper-ex3-intact": (18.15, 29.94, 38.73),
    "paper-ex3-1crack": (17.42, 29.89, 36.35),
    "paper-ex3-3cracks": (16.20, 28.52, 34.10),
}


def get_beam(name: str) -> Beam:
    """The preset bridge ``name`` (one of :data:`PRESETS`)."""
    try:
        builder = PRESETS[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None
    beam = builder()
    beam.name = name
    return beam


def intact_name(name: str) -> str:
    """The intact counterpart of a preset name (``paper-ex2-3cracks`` -> ``paper-ex2-intact``)."""
    if name not in PRESETS:
        raise InputError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
    return name.split("-")[0] + "-" + name.split("-")[1] + "-intact"
