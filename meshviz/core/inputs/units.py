"""Units of length as files and parameter files write them, and what each is in metres.

One table for every reader: a bathymetry's elevation or depth (``units = "ft"``), a survey's
eastings and northings (``units = "km"``), a parameter file's lengths (``h_min = "3 nmi"``).
Spellings follow UDUNITS and CF (``m``, ``metre``, ``meters``, ``km``, ``ft``, ``feet``,
``US_survey_foot``, ``fathom``, ``nautical_mile``, ...), case-insensitive, with ``_`` or ``-``
for blanks. ``nm`` is *not* a nautical mile: UDUNITS reads it as a nanometre, so it is refused
rather than guessed (write ``nmi``). A bare ``mile`` is refused too: at sea it often means the
nautical mile, on land the statute mile (write ``nmi``, or ``mi`` / ``statute mile``).
"""

from __future__ import annotations

import re

__all__ = ["METRES_PER", "metres_per", "unit_phrase", "KNOWN", "hint"]

_FOOT = 0.3048
_US_FOOT = 1200.0 / 3937.0  # the US survey foot (still the unit of some State Plane grids)
#: Spelling (lower case, single blanks) -> metres per unit.
METRES_PER: dict[str, float] = {
    **dict.fromkeys(("m", "metre", "metres", "meter", "meters"), 1.0),
    **dict.fromkeys(("km", "kilometre", "kilometres", "kilometer", "kilometers"), 1e3),
    **dict.fromkeys(("dm", "decimetre", "decimetres", "decimeter", "decimeters"), 0.1),
    **dict.fromkeys(("cm", "centimetre", "centimetres", "centimeter", "centimeters"), 0.01),
    **dict.fromkeys(("mm", "millimetre", "millimetres", "millimeter", "millimeters"), 1e-3),
    **dict.fromkeys(("ft", "foot", "feet", "international foot", "international feet"), _FOOT),
    **dict.fromkeys(("us survey foot", "us survey feet", "survey foot", "survey feet", "ftus",
                     "us ft"), _US_FOOT),
    **dict.fromkeys(("yd", "yard", "yards"), 0.9144),
    **dict.fromkeys(("fathom", "fathoms", "fath"), 6 * _FOOT),
    **dict.fromkeys(("nmi", "nautical mile", "nautical miles", "international nautical mile"),
                    1852.0),
    **dict.fromkeys(("mi", "statute mile", "statute miles"), 1609.344),
}
#: The spellings a message lists as examples.
KNOWN = "m, km, cm, mm, ft, US survey foot, fathom, nmi (nautical mile), mi (statute mile)"


def unit_phrase(text: str) -> str:
    """``text`` lower case, ``_`` / ``-`` as blanks, blanks single, stripped."""
    return re.sub(r"\s+", " ", re.sub(r"[_\-]", " ", str(text).lower())).strip()


def metres_per(text: str) -> float | None:
    """Metres per unit of the units string ``text`` (a file's ``units`` attribute, or the unit
    written after a number), or None when it is not a length this table knows.

    The whole phrase is tried first ("US survey foot", "nautical miles"), then its first word
    ("metres above mean sea level", "m (positive up)").
    """
    phrase = unit_phrase(text)
    if phrase in METRES_PER:
        return METRES_PER[phrase]
    words = re.split(r"[\s(),;]+", phrase)
    first = next((w for w in words if w), "")
    return METRES_PER.get(first)


def hint(text: str) -> str:
    """A word on a unit that is refused because it is ambiguous ("" for others)."""
    phrase = unit_phrase(text)
    if phrase in ("nm", "nms"):
        return " (nm is a nanometre in UDUNITS: write nmi for nautical miles)"
    if phrase in ("mile", "miles"):
        return " (a mile is nautical at sea and statute on land: write nmi or mi)"
    return ""
