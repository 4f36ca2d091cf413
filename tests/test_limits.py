"""The caps of ``petrigrasp.limits``, the same for every reader (README, "Limits of the input")."""

from __future__ import annotations

import pytest

from petrigrasp.limits import finite, integer


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("0", 0),
        ("-0005", -5),
        ("+7", 7),
        (" 12 ", 12),
        ("2147483647", 2**31 - 1),
        ("-2147483647", -(2**31 - 1)),
    ],
)
def test_integers_within_the_cap(text: str, value: int) -> None:
    assert integer(text, "weight") == value


@pytest.mark.parametrize("text", ["2147483648", "-2147483648", "9" * 19, "1" + "0" * 40])
def test_integers_beyond_the_cap_are_refused(text: str) -> None:
    with pytest.raises(ValueError, match=r"weight .* is too large \(at most 2147483647\)"):
        integer(text, "weight")


def test_a_number_of_thousands_of_digits_is_refused_by_its_length_and_shown_short() -> None:
    text = "7" * 100_000  # int() refuses beyond 4300 digits too, but with its own 142-character message
    with pytest.raises(ValueError, match="of 100000 digits") as info:
        integer(text, "marking")
    assert "of 100000 digits" in str(info.value)
    assert len(str(info.value)) < 100


def test_leading_zeros_do_not_count_as_digits() -> None:
    assert integer("0" * 50 + "42", "priority") == 42


@pytest.mark.parametrize("text", ["1e400", "-1.0e309", "inf", "nan"])
def test_non_finite_floats_are_refused(text: str) -> None:
    with pytest.raises(ValueError, match="out of range"):
        finite(text, "mass_kg")


def test_the_largest_float_is_finite() -> None:
    assert finite("1.7976931348623157e308", "x") == 1.7976931348623157e308
