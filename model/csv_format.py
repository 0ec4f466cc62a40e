"""CSV text of a float table, exactly as Python's ``"%.<p>g" % x`` writes each number, but compiled.

Formatting 120,001 rows × 29 columns with Python's ``%`` takes ~0.75 s (the
dashboard's traces download); this kernel writes the same bytes in a small
fraction of that.  Each number is split into a ``p``-digit decimal significand
and an exponent by floating-point scaling.  That is exact except within a
hair of a rounding tie, where the scaled value's error could decide the
rounding: those (rare) numbers are re-done with Python's correctly rounded
``%e`` formatting, so the output is byte-for-byte what ``%`` gives.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["format_rows"]

#: Kinds of a number in the split (``_split``).
_FINITE, _ZERO, _NAN, _INF, _UNSURE = 0, 1, 2, 3, 4
#: The scaled value's relative error bound (a few ulps: the power of ten and the product), twice over.
_RELATIVE_ERROR = 1e-15


@numba.njit(cache=True, nogil=True)
def _split(table, precision, significand, exponent, kind):  # pragma: no cover - compiled
    """Fill the decimal significand (``precision`` digits), exponent and kind of every number."""
    low = 10 ** (precision - 1)
    high = 10 ** precision
    margin = _RELATIVE_ERROR * high  # how near a rounding tie the scaled value may come before Python decides
    rows, cols = table.shape
    for i in range(rows):
        for j in range(cols):
            x = table[i, j]
            if x != x:
                kind[i, j] = _NAN
                continue
            a = abs(x)
            if a == math.inf:
                kind[i, j] = _INF
                continue
            if a == 0.0:
                kind[i, j] = _ZERO
                continue
            if a < 1e-290 or a > 1e290:  # the scale factor would over- or underflow
                kind[i, j] = _UNSURE
                continue
            e = int(math.floor(math.log10(a)))
            result = _UNSURE
            m = 0
            for _ in range(3):  # log10 may be off by one next to a power of ten
                shift = precision - 1 - e
                scaled = a * 10.0 ** shift if shift >= 0 else a / 10.0 ** (-shift)
                base = math.floor(scaled)
                fraction = scaled - base
                if abs(fraction - 0.5) < margin:
                    break
                m = int(base) + (1 if fraction > 0.5 else 0)
                if m >= high:  # rounds up to the next power of ten
                    if scaled >= high:
                        e += 1
                        continue
                    m //= 10
                    e += 1
                elif m < low:
                    e -= 1
                    continue
                result = _FINITE
                break
            kind[i, j] = result
            significand[i, j] = m
            exponent[i, j] = e


@numba.njit(cache=True, nogil=True)
def _write(table, precision, significand, exponent, kind, out):  # pragma: no cover - compiled
    """Write the rows as CSV into ``out``; returns the number of bytes written."""
    rows, cols = table.shape
    digits = np.empty(precision, np.int64)
    pos = 0
    for i in range(rows):
        for j in range(cols):
            if j:
                out[pos] = 44  # ,
                pos += 1
            x = table[i, j]
            k = kind[i, j]
            if k == _NAN:
                out[pos], out[pos + 1], out[pos + 2] = 110, 97, 110  # nan
                pos += 3
                continue
            if math.copysign(1.0, x) < 0.0:
                out[pos] = 45  # -
                pos += 1
            if k == _INF:
                out[pos], out[pos + 1], out[pos + 2] = 105, 110, 102  # inf
                pos += 3
                continue
            if k == _ZERO:
                out[pos] = 48
                pos += 1
                continue
            m = significand[i, j]
            e = exponent[i, j]
            for d in range(precision - 1, -1, -1):
                digits[d] = m % 10
                m //= 10
            kept = precision  # significant digits left once trailing zeros go
            while kept > 1 and digits[kept - 1] == 0:
                kept -= 1
            if -4 <= e < precision:  # fixed notation
                if e >= 0:
                    for d in range(e + 1):
                        out[pos] = 48 + digits[d]
                        pos += 1
                    if kept > e + 1:
                        out[pos] = 46  # .
                        pos += 1
                        for d in range(e + 1, kept):
                            out[pos] = 48 + digits[d]
                            pos += 1
                else:
                    out[pos], out[pos + 1] = 48, 46  # 0.
                    pos += 2
                    for _ in range(-e - 1):
                        out[pos] = 48
                        pos += 1
                    for d in range(kept):
                        out[pos] = 48 + digits[d]
                        pos += 1
            else:  # scientific notation, an exponent of at least two digits
                out[pos] = 48 + digits[0]
                pos += 1
                if kept > 1:
                    out[pos] = 46
                    pos += 1
                    for d in range(1, kept):
                        out[pos] = 48 + digits[d]
                        pos += 1
                out[pos] = 101  # e
                out[pos + 1] = 45 if e < 0 else 43
                pos += 2
                p = abs(e)
                if p >= 100:
                    out[pos] = 48 + p // 100
                    pos += 1
                out[pos], out[pos + 1] = 48 + (p // 10) % 10, 48 + p % 10
                pos += 2
        out[pos] = 10  # \n
        pos += 1
    return pos


def format_rows(table: np.ndarray, digits: int = 7) -> bytes:
    """CSV rows (comma-separated, one ``\\n`` per row) of a 2-D float table, each number as ``"%.<digits>g" % x``.

    Parameters
    ----------
    table : array_like, shape (rows, columns)
        The numbers; converted to float64.
    digits : int
        Significant digits, 1 to 15 (7 keeps float32 precision, 9 round-trips float32).

    Returns
    -------
    bytes
        ASCII text, byte-for-byte equal to ``"".join(",".join("%.<digits>g" % x for x in row) + "\\n" for row in table)``.
    """
    if not 1 <= int(digits) <= 15:  # beyond 15 digits a double's scaling error reaches the last digit
        raise ValueError(f"digits must be in [1, 15], got {digits}")
    digits = int(digits)
    table = np.ascontiguousarray(table, dtype=np.float64)
    if table.ndim != 2:
        raise ValueError(f"table must be 2-D (rows, columns), got shape {table.shape}")
    significand = np.empty(table.shape, np.int64)  # every cell's kind is set, and its split wherever it is read
    exponent = np.empty(table.shape, np.int32)
    kind = np.empty(table.shape, np.int8)
    _split(table, digits, significand, exponent, kind)
    for i, j in zip(*np.nonzero(kind == _UNSURE)):  # Python's correctly rounded split of the few near-ties
        mantissa, _, power = (f"%.{digits - 1}e" % abs(table[i, j])).partition("e")
        significand[i, j], exponent[i, j], kind[i, j] = int(mantissa.replace(".", "")), int(power), _FINITE
    out = np.empty(table.size * (digits + 9) + table.shape[0], np.uint8)
    return out[: _write(table, digits, significand, exponent, kind, out)].tobytes()
