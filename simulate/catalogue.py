"""Named bearings, and geometry given on the command line as ``key=value`` pairs."""

from __future__ import annotations

import difflib
import math
import re

from ..errors import InputError
from .geometry import BearingGeometry

PAPER_6305_K = 8.37536e9
"""Patil et al. (2010)'s load-deflection constant for the 6305, N/m^1.5."""

CATALOGUE: dict[str, BearingGeometry] = {
    # Patil et al. (2010), Table 1. Cr is 11.285 um (the paper's "mm" is a typo); K is the
    # paper's value, so the model reproduces its figures.
    "6305": BearingGeometry(
        n_balls=7, ball_diameter_m=11.274e-3, pitch_diameter_m=43.385e-3,
        inner_race_diameter_m=32.1e-3, outer_race_diameter_m=54.67e-3,
        radial_clearance_m=11.285e-6, load_deflection_constant=PAPER_6305_K, name="6305",
    ),
    # CWRU drive-end bearing, SKF 6205-2RS JEM (CWRU Bearing Data Center).
    "6205": BearingGeometry(
        n_balls=9, ball_diameter_m=7.94e-3, pitch_diameter_m=39.04e-3, name="6205",
    ),
    # CWRU fan-end bearing, SKF 6203-2RS JEM.
    "6203": BearingGeometry(
        n_balls=8, ball_diameter_m=6.746e-3, pitch_diameter_m=28.50e-3, name="6203",
    ),
    # IMS / NASA run-to-failure rig, Rexnord ZA-2115 (one row of the double-row bearing).
    "ZA-2115": BearingGeometry(
        n_balls=16, ball_diameter_m=8.407e-3, pitch_diameter_m=71.501e-3,
        contact_angle_rad=math.radians(15.17), name="ZA-2115",
    ),
    # XJTU-SY run-to-failure rig, LDK UER204 (Wang et al., IEEE Trans. Reliability 2020).
    "UER204": BearingGeometry(
        n_balls=8, ball_diameter_m=7.92e-3, pitch_diameter_m=34.55e-3, name="UER204",
    ),
    # University of Ottawa varying-speed rig, ER16K (Huang & Baddour, Data in Brief 2018).
    "ER16K": BearingGeometry(
        n_balls=9, ball_diameter_m=7.94e-3, pitch_diameter_m=38.52e-3, name="ER16K",
    ),
    # MFPT fault data sets: "NICE bearing", rollers 0.235 in, pitch 1.245 in, 8 elements, 0 deg.
    "MFPT-NICE": BearingGeometry(
        n_balls=8, ball_diameter_m=0.235 * 25.4e-3, pitch_diameter_m=1.245 * 25.4e-3, name="MFPT-NICE",
    ),
}

ALIASES: dict[str, str] = {
    "CWRU": "6205", "CWRU-DE": "6205", "CWRU-FE": "6203",
    # Paderborn (Lessmeier et al. 2016) gives 6.75 / 28.55 mm for its 6203: fault frequencies
    # within 0.2 % of the CWRU fan-end 6203, well inside the +-5 % line search.
    "PADERBORN": "6203",
    "IMS": "ZA-2115", "XJTU-SY": "UER204", "UOTTAWA": "ER16K", "MFPT": "MFPT-NICE",
}
"""Test rigs and other names for catalogue bearings (matched like the bearing names)."""

_MAKERS = frozenset({"SKF", "FAG", "INA", "SCHAEFFLER", "NSK", "NTN", "KOYO", "NACHI", "TIMKEN", "REXNORD",
                     "LDK", "NICE", "MB", "ZKL", "ZWZ", "HRB", "C&U"})
"""Manufacturer words dropped when matching a name ("SKF 6205-2RS JEM" is the 6205)."""
_SUFFIX = re.compile(r"(\d?(H?RS[1HLR]?|ZR?|ZZ|RZ|DDU?|LL[BHU]|VV)"
                     r"|C[0-5]?|JEMQ?|TN9|TNH|MA?|J|E|P[0-6]|NR?)+")
"""Seal, shield, clearance, cage and precision suffixes of a designation (2RS, ZZ, C3, JEM...)."""

# key on the command line -> (field, factor to SI)
_GEOMETRY_KEYS: dict[str, tuple[str, float]] = {
    "balls": ("n_balls", 1.0),
    "d": ("ball_diameter_m", 1e-3),
    "D": ("pitch_diameter_m", 1e-3),
    "angle": ("contact_angle_rad", math.pi / 180),
    "Di": ("inner_race_diameter_m", 1e-3),
    "Do": ("outer_race_diameter_m", 1e-3),
    "Cr": ("radial_clearance_m", 1e-6),
    "fi": ("inner_groove_curvature", 1.0),
    "fo": ("outer_groove_curvature", 1.0),
}
MIN_PITCH_DIAMETER_M = 1e-3
"""Smallest pitch diameter accepted at the command line, m (miniature bearings are ~2 mm)."""
GEOMETRY_HELP = (
    "balls=Z,d=BALL_MM,D=PITCH_MM[,angle=DEG][,Di=MM,Do=MM][,Cr=UM][,fi=r/d,fo=r/d]"
)


def bearing_by_name(name: str, otherwise: str = f"or give --geometry {GEOMETRY_HELP}") -> BearingGeometry:
    """The catalogue bearing called ``name``, or the bearing of the test rig called ``name``.

    Case, spaces and dashes do not matter, nor a manufacturer's name, nor the seal, shield or
    clearance suffixes of a bearing designation, after a space or dash or (beginning with a
    letter) attached: "skf 6205-2RS JEM", "6205ZZ", "6205" and "CWRU" are the same bearing
    ("62052RS" is not read: 62052 with seals, or 6205-2RS?). An unknown name is refused with the
    nearest known one; ``otherwise`` says how else the caller may give a bearing.
    """
    known = {_squash(key): key for key in CATALOGUE} | {_squash(alias): key for alias, key in ALIASES.items()}
    words = [word for word in re.split(r"[\s\-_/,]+", name.upper()) if word and word not in _MAKERS]
    designation = words[0] if words and all(map(_SUFFIX.fullmatch, words[1:])) else ""
    attached = next((k for k in sorted(known, key=len, reverse=True)     # 6205ZZ, 6205LLU, not 62052RS
                     if designation.startswith(k) and designation[len(k):][:1].isalpha()
                     and _SUFFIX.fullmatch(designation[len(k):])), "")
    for attempt in (name, "".join(words), designation, attached):
        key = known.get(_squash(attempt))
        if key is not None:
            return CATALOGUE[key]
    near = difflib.get_close_matches(_squash(name), known, n=1)
    raise InputError(
        f"unknown bearing {name!r}{f' (did you mean {known[near[0]]}?)' if near else ''}; known: "
        f"{', '.join(CATALOGUE)}, or a rig: {', '.join(ALIASES)} ({otherwise})"
    )


def _squash(text: str) -> str:
    """Letters and digits only, upper case."""
    return re.sub(r"[^0-9A-Z]", "", text.upper())


def parse_geometry(text: str) -> BearingGeometry:
    """A geometry from ``"balls=9,d=7.94,D=39.04,angle=0"`` (mm, degrees, Cr in um)."""
    values: dict[str, float | int] = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or key not in _GEOMETRY_KEYS:
            raise InputError(f"bad geometry item {item!r}; expected {GEOMETRY_HELP}")
        field_name, factor = _GEOMETRY_KEYS[key]
        if field_name in values:
            raise InputError(f"geometry key {key!r} is given twice in {text!r}; give each once")
        try:
            number = float(raw)
        except ValueError:
            raise InputError(f"geometry value {item!r} is not a number") from None
        if not math.isfinite(number):
            raise InputError(f"geometry value {item!r} is not finite")
        if field_name == "n_balls":
            if number != int(number):
                raise InputError(f"number of balls must be an integer, got {raw}")
            values[field_name] = int(number)
        else:
            values[field_name] = number * factor
    missing = [k for k in ("balls", "d", "D") if _GEOMETRY_KEYS[k][0] not in values]
    if missing:
        raise InputError(f"geometry lacks {', '.join(missing)}; expected {GEOMETRY_HELP}")
    if values["pitch_diameter_m"] < MIN_PITCH_DIAMETER_M:
        raise InputError(f"D={values['pitch_diameter_m'] * 1e3:g} mm is smaller than any ball bearing's "
                         f"pitch diameter ({MIN_PITCH_DIAMETER_M * 1e3:g} mm or more); the geometry is in "
                         "mm: were the diameters given in metres?")
    return BearingGeometry(**values, name="custom")
