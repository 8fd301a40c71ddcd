"""Anthropometric tables and subject ranges."""

from __future__ import annotations

import pytest

from biped.anthropometry import (
    SEGMENT_LENGTH_FRACTIONS,
    SEGMENT_MASS_FRACTIONS,
    SegmentNorm,
    check_subject,
)


def test_relative_error_takes_the_nearer_table() -> None:
    norm = SegmentNorm("thigh", winter=0.100, de_leva=0.1416)
    assert norm.relative_error(0.1416) == 0.0
    assert norm.relative_error(0.110) == pytest.approx(0.10)


def test_tables_hold_the_design_values() -> None:
    # DESIGN.md: thigh ≈ 0.245 H, shank ≈ 0.246 H, ankle ≈ 0.039 H, foot ≈ 0.152 H;
    # thigh 10–14 % of the mass, shank 4.3–4.8 %.
    assert [
        SEGMENT_LENGTH_FRACTIONS[n].winter for n in ("thigh", "shank", "ankle_height", "foot")
    ] == [
        0.245,
        0.246,
        0.039,
        0.152,
    ]
    assert all(0.10 <= f <= 0.142 for f in SEGMENT_MASS_FRACTIONS["thigh"].references())
    assert all(0.043 <= f <= 0.048 for f in SEGMENT_MASS_FRACTIONS["shank"].references())


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.2, 30.0), (2.2, 150.0), (1.75, 70.0)])
def test_check_subject_accepts_the_closed_ranges(height_m: float, mass_kg: float) -> None:
    check_subject(height_m, mass_kg)


def test_check_subject_message_names_value_and_range() -> None:
    with pytest.raises(ValueError, match=r"^mass must be in \[30, 150\] kg, got 12 kg$"):
        check_subject(1.75, 12.0)


def test_range_checks_share_one_message_format() -> None:
    from common.checks import check_in_range

    check_in_range("x", 1.0, 1.0, 2.0)
    with pytest.raises(ValueError, match=r"^x must be in \(1, 2\] m, got 1 m$"):
        check_in_range("x", 1.0, 1.0, 2.0, "m", open_low=True)
    with pytest.raises(ValueError, match="got nan"):
        check_in_range("x", float("nan"), 0.0, 2.0)
