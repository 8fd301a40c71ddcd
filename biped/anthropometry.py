"""Anthropometric reference data: segment lengths and masses as fractions of the whole body.

Two classic tables are kept side by side, because they disagree by more than the tolerance a
test would use on either alone (the thigh's mass fraction is 10.0 % in Winter and 14.2 % in de
Leva):

- D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., 2009, Table 4.1
  (after Dempster 1955): lengths as fractions of body height H, masses of body mass M.
- P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
  *J. Biomech.* 29(9), 1996, Table 4 (male): masses as fractions of M. Lengths are given there
  between other landmarks, so only Winter's lengths are used.

Also the subject ranges that :class:`biped.model.HumanModel` accepts.
"""

from __future__ import annotations

from dataclasses import dataclass

from common.checks import check_in_range

__all__ = [
    "HEIGHT_RANGE_M",
    "MASS_RANGE_KG",
    "SEGMENT_LENGTH_FRACTIONS",
    "SEGMENT_MASS_FRACTIONS",
    "SegmentNorm",
    "check_subject",
]

HEIGHT_RANGE_M: tuple[float, float] = (1.2, 2.2)
"""Standing heights [m] a subject may have: children under 1.2 m walk with other proportions."""

MASS_RANGE_KG: tuple[float, float] = (30.0, 150.0)
"""Body masses [kg] a subject may have."""


@dataclass(frozen=True)
class SegmentNorm:
    """A normative value of one segment, from one or two tables.

    Attributes:
        name: Segment name (``"thigh"``, ``"shank"``, ``"foot"``, ``"ankle_height"``).
        winter: Winter's fraction (of height H for lengths, of mass M for masses) [-].
        de_leva: de Leva's fraction, or ``None`` where that table has no comparable value [-].
    """

    name: str
    winter: float
    de_leva: float | None = None

    def references(self) -> tuple[float, ...]:
        """The tabulated fractions available for this segment [-]."""
        return (self.winter,) if self.de_leva is None else (self.winter, self.de_leva)

    def relative_error(self, value: float) -> float:
        """The smallest relative deviation of ``value`` from any of the tables [-]."""
        return min(abs(value - ref) / ref for ref in self.references())


SEGMENT_LENGTH_FRACTIONS: dict[str, SegmentNorm] = {
    # Hip (greater trochanter) to knee: 0.530 H - 0.285 H.
    "thigh": SegmentNorm("thigh", winter=0.245),
    # Knee to ankle (lateral malleolus): 0.285 H - 0.039 H.
    "shank": SegmentNorm("shank", winter=0.246),
    # Ankle to floor.
    "ankle_height": SegmentNorm("ankle_height", winter=0.039),
    # Heel to toe tip.
    "foot": SegmentNorm("foot", winter=0.152),
}
"""Segment lengths as fractions of standing height H [-] (Winter 2009, Fig. 4.1)."""

SEGMENT_MASS_FRACTIONS: dict[str, SegmentNorm] = {
    "thigh": SegmentNorm("thigh", winter=0.100, de_leva=0.1416),
    "shank": SegmentNorm("shank", winter=0.0465, de_leva=0.0433),
    "foot": SegmentNorm("foot", winter=0.0145, de_leva=0.0137),
}
"""Segment masses as fractions of body mass M [-] (Winter 2009 Table 4.1; de Leva 1996 Table 4)."""


def check_subject(height_m: float, mass_kg: float) -> None:
    """Raise ``ValueError`` unless the subject's height and mass are in their valid ranges.

    Args:
        height_m: Standing height, sole to top of the head [m].
        mass_kg: Body mass [kg].

    Raises:
        ValueError: Naming the offending quantity, its value and the valid range.
    """
    check_in_range("height", height_m, *HEIGHT_RANGE_M, "m")
    check_in_range("mass", mass_kg, *MASS_RANGE_KG, "kg")
