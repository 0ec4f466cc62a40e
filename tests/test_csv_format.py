"""model.csv_format writes exactly what Python's "%.<p>g" writes, number by number (the reference is Python's own
correctly rounded formatting, not this code)."""

from __future__ import annotations

import numpy as np
import pytest

from model.csv_format import format_rows


def python_rows(table: np.ndarray, digits: int) -> bytes:
    return "".join(",".join(f"%.{digits}g" % x for x in row) + "\n" for row in table.tolist()).encode()


EDGES = [0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 1.5, 2.5, 0.125, 9.9999995, 9.99999949, 99999995.0, 0.00012345675, 1234567.5,
         12345675.0, 1e-5, 1e-4, 9.9999999e-5, 1e7, 9999999.5, 999999.95, 0.00099999995, np.nan, np.inf, -np.inf,
         5e-324, 2.2250738585072014e-308, 1e300, -1.7976931348623157e308, 1e16, 123456789012.0, 1e22, 1e23, 0.3, 2.0 / 3.0]


def table_of(rng) -> np.ndarray:
    values = np.concatenate([
        rng.standard_normal(20_000) * 10.0 ** rng.integers(-15, 16, 20_000),  # every magnitude and sign
        rng.integers(-10**9, 10**9, 4_000).astype(float),  # integers: exact ties at the rounding digit
        np.round(rng.uniform(-100, 100, 4_000), 3),  # values typed with few decimals
        np.arange(4_000) * 0.001,  # a time column
        np.array(EDGES * 7),
    ])
    return values[: values.size // 6 * 6].reshape(-1, 6)


@pytest.mark.parametrize("digits", [1, 2, 6, 7, 9, 12, 15])
def test_same_bytes_as_python_percent_g(digits):
    table = table_of(np.random.default_rng(digits))
    assert format_rows(table, digits) == python_rows(table, digits)


def test_ties_and_powers_of_ten_at_seven_digits():
    # exact decimal ties (half-even in Python) and the carry into the next power of ten
    table = np.array([[1234567.5, 1234568.5, 9999999.5, 0.5, 99.999995, 1e-5, 1e6, 1e7]])
    assert format_rows(table, 7) == python_rows(table, 7)
    assert format_rows(np.array([[2.5, 3.5]]), 1) == b"2,4\n"


def test_shape_and_digits_are_checked():
    with pytest.raises(ValueError, match="digits must be in"):
        format_rows(np.zeros((2, 2)), 16)
    with pytest.raises(ValueError, match="2-D"):
        format_rows(np.zeros(3))
    assert format_rows(np.zeros((0, 3))) == b""
