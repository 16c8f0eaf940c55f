"""``repr`` of a float, compiled: the shortest decimal that reads back to the same double (Ryu).

The results CSV writes every number as Python's ``repr`` does; formatting them one by one
through ``repr`` costs more than solving the images.  :func:`_k_repr` writes the same bytes
from compiled code: Ulf Adams' Ryū (PLDI 2018, "Ryū: fast float-to-string conversion",
the ``d2s`` general path) finds the shortest digit string in the rounding interval of the double
(the one closest to it, ties to even — what David Gay's ``dtoa`` mode 0, behind ``repr``,
returns), and the layout is ``repr``'s: fixed notation for decimal exponents −4 < e ≤ 16
(``0.0001``, ``1234.5``, ``1e+16`` above), ``.0`` after integers, ``e-05`` / ``e+16`` with at least
two exponent digits.  A test compares it with ``repr`` on millions of doubles.

Plain Python over numpy scalars until :func:`formatter` compiles it (numba, through
:mod:`.jit_cache`); the 128-bit products Ryū needs are built from 32-bit halves (numba has no
128-bit integers), every quantity kept unsigned (numba turns mixed signed/unsigned arithmetic
into floating point).
"""

from __future__ import annotations

import numpy as np

_U = np.uint64
_MASK32 = _U(0xFFFFFFFF)
_POW5_INV_BITCOUNT = 125
_POW5_BITCOUNT = 125


def _pow5bits(e):
    return ((e * 1217359) >> 19) + 1


def _tables():
    """Ryū's tables, exactly, from Python integers: ⌊2^(k)/5^q⌋ + 1 (q < 342) and 5^i in its top
    125 bits (i < 326), each as (low, high) 64-bit halves."""
    inv = np.zeros((342, 2), dtype=np.uint64)
    for q in range(342):
        pow5 = 5**q
        j = pow5.bit_length() - 1 + _POW5_INV_BITCOUNT
        v = (1 << j) // pow5 + 1
        inv[q] = (v & 0xFFFFFFFFFFFFFFFF, v >> 64)
    pos = np.zeros((326, 2), dtype=np.uint64)
    for i in range(326):
        pow5 = 5**i
        shift = pow5.bit_length() - _POW5_BITCOUNT
        v = pow5 >> shift if shift >= 0 else pow5 << -shift
        pos[i] = (v & 0xFFFFFFFFFFFFFFFF, v >> 64)
    return inv, pos


POW5_INV_SPLIT, POW5_SPLIT = _tables()
# 10^k, k < 20, as unsigned integers (exact)
POW10_U = np.array([10**k for k in range(20)], dtype=np.uint64)
# "00" … "99": the digits of 0 ≤ r < 100 at DIGIT_PAIRS[2r], DIGIT_PAIRS[2r + 1]
DIGIT_PAIRS = np.frombuffer(b"".join(b"%02d" % r for r in range(100)), dtype=np.uint8).copy()


def _k_umul128_hi(a, b):
    """The high 64 bits and the low 64 bits of the 128-bit product a·b (uint64 operands)."""
    a_lo, a_hi = a & _MASK32, a >> _U(32)
    b_lo, b_hi = b & _MASK32, b >> _U(32)
    b00, b01, b10, b11 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    mid1 = b10 + (b00 >> _U(32))
    mid2 = b01 + (mid1 & _MASK32)
    hi = b11 + (mid1 >> _U(32)) + (mid2 >> _U(32))
    lo = (mid2 << _U(32)) | (b00 & _MASK32)
    return hi, lo


def _k_mul_shift(m, lo, hi, j):
    """⌊m·(hi·2⁶⁴ + lo) / 2^j⌋ for m < 2⁵⁵ and 64 ≤ j < 128 (Ryū's mulShift64)."""
    h1, l1 = _k_umul128_hi(m, hi)
    h0, _ = _k_umul128_hi(m, lo)
    s = h0 + l1
    if s < h0:
        h1 += _U(1)
    d = _U(j - 64)
    if d == _U(0):
        return s
    return (h1 << (_U(64) - d)) | (s >> d)


def _k_pow5_factor(v):
    c = 0
    while v > _U(0):
        q = v // _U(5)
        if v - _U(5) * q != _U(0):
            break
        v = q
        c += 1
    return c


def _k_shortest(bits):
    """(digits, exponent): x = digits · 10^exponent, the shortest such digits that round to the
    double x whose IEEE bits are ``bits`` (Ryū's d2d); x finite and non-zero, its sign ignored."""
    mant = bits & _U(0xFFFFFFFFFFFFF)
    expo = np.int64((bits >> _U(52)) & _U(0x7FF))
    if expo == 0:
        e2 = 1 - 1023 - 52 - 2
        m2 = mant
    else:
        e2 = expo - 1023 - 52 - 2
        m2 = (_U(1) << _U(52)) | mant
    even = (m2 & _U(1)) == _U(0)
    mv = _U(4) * m2
    mm_shift = _U(1) if (mant != _U(0) or expo <= 1) else _U(0)
    vm_trailing = False
    vr_trailing = False
    if e2 >= 0:
        q = ((e2 * 78913) >> 18) - (1 if e2 > 3 else 0)  # log10(2^e2)
        e10 = q
        k = _POW5_INV_BITCOUNT + _pow5bits(q) - 1
        i = -e2 + q + k
        lo, hi = POW5_INV_SPLIT[q, 0], POW5_INV_SPLIT[q, 1]
        vr = _k_mul_shift(_U(4) * m2, lo, hi, i)
        vp = _k_mul_shift(_U(4) * m2 + _U(2), lo, hi, i)
        vm = _k_mul_shift(_U(4) * m2 - _U(1) - mm_shift, lo, hi, i)
        if q <= 21:
            if mv % _U(5) == _U(0):
                vr_trailing = _k_pow5_factor(mv) >= q
            elif even:
                vm_trailing = _k_pow5_factor(mv - _U(1) - mm_shift) >= q
            elif _k_pow5_factor(mv + _U(2)) >= q:
                vp -= _U(1)
    else:
        q = ((-e2 * 732923) >> 20) - (1 if -e2 > 1 else 0)  # log10(5^-e2)
        e10 = q + e2
        i = -e2 - q
        k = _pow5bits(i) - _POW5_BITCOUNT
        j = q - k
        lo, hi = POW5_SPLIT[i, 0], POW5_SPLIT[i, 1]
        vr = _k_mul_shift(_U(4) * m2, lo, hi, j)
        vp = _k_mul_shift(_U(4) * m2 + _U(2), lo, hi, j)
        vm = _k_mul_shift(_U(4) * m2 - _U(1) - mm_shift, lo, hi, j)
        if q <= 1:
            vr_trailing = True
            if even:
                vm_trailing = mm_shift == _U(1)
            else:
                vp -= _U(1)
        elif q < 63:
            vr_trailing = (mv & ((_U(1) << _U(q)) - _U(1))) == _U(0)
    removed = 0
    last = _U(0)
    ten = _U(10)
    if vm_trailing or vr_trailing:
        while vp // ten > vm // ten:
            vm_trailing = vm_trailing and vm % ten == _U(0)
            vr_trailing = vr_trailing and last == _U(0)
            last = vr % ten
            vr //= ten
            vp //= ten
            vm //= ten
            removed += 1
        if vm_trailing:
            while vm % ten == _U(0):
                vr_trailing = vr_trailing and last == _U(0)
                last = vr % ten
                vr //= ten
                vp //= ten
                vm //= ten
                removed += 1
        if vr_trailing and last == _U(5) and vr % _U(2) == _U(0):
            last = _U(4)  # exactly halfway: round to even
        up = (vr == vm and (not even or not vm_trailing)) or last >= _U(5)
    else:
        up = False
        if vp // _U(100) > vm // _U(100):
            up = vr % _U(100) >= _U(50)
            vr //= _U(100)
            vp //= _U(100)
            vm //= _U(100)
            removed += 2
        while vp // ten > vm // ten:
            up = vr % ten >= _U(5)
            vr //= ten
            vp //= ten
            vm //= ten
            removed += 1
        up = up or vr == vm
    return vr + (_U(1) if up else _U(0)), e10 + removed


def _k_repr(x, bits, out, p):
    """Write ``repr(x)`` into ``out`` from byte p (``bits``: x's IEEE bits, ``x.view(uint64)``:
    numba has no scalar view); returns the position after it.  Non-finite x writes nothing."""
    if x != x or x == np.inf or x == -np.inf:
        return p
    if bits >> _U(63):
        out[p] = 45  # -
        p += 1
    if x == 0.0:
        out[p], out[p + 1], out[p + 2] = 48, 46, 48  # 0.0
        return p + 3
    digits, e = _k_shortest(bits)
    n = 17  # the digit count, down from a double's most (results have 15–17 digits: a step or two)
    while n > 1 and digits < POW10_U[n - 1]:
        n -= 1
    decpt = n + e  # the decimal point sits after decpt digits
    if -4 < decpt <= 16:
        if decpt <= 0:
            out[p], out[p + 1] = 48, 46  # 0.
            p += 2
            for _ in range(-decpt):
                out[p] = 48
                p += 1
            _k_put_digits(digits, n, out, p)
            return p + n
        if decpt >= n:
            _k_put_digits(digits, n, out, p)
            p += n
            for _ in range(decpt - n):
                out[p] = 48
                p += 1
            out[p], out[p + 1] = 46, 48  # .0
            return p + 2
        _k_put_digits(digits, n, out, p + 1)  # then the integer part one to the left
        for k in range(decpt):  # (results have few integer digits, many decimals)
            out[p + k] = out[p + k + 1]
        out[p + decpt] = 46
        return p + n + 1
    # scientific: d[.ddd]e±XX
    _k_put_digits(digits, n, out, p + 1)
    out[p] = out[p + 1]
    if n > 1:
        out[p + 1] = 46
        p += n + 1
    else:
        p += 1
    out[p] = 101  # e
    ex = decpt - 1
    out[p + 1] = 45 if ex < 0 else 43
    ex = -ex if ex < 0 else ex
    p += 2
    if ex >= 100:
        out[p] = 48 + ex // 100
        p += 1
        ex %= 100
    out[p], out[p + 1] = 48 + ex // 10, 48 + ex % 10
    return p + 2


def _k_put_digits(digits, n, out, p):
    """The n decimal digits of ``digits`` into out[p:p + n], two at a time (half the divisions);
    beyond eight digits the last eight and the rest are two independent chains of divisions."""
    d = digits
    k = n
    if n > 8:
        d = digits // _U(100000000)
        lo = digits - d * _U(100000000)
        for _ in range(4):
            q = lo // _U(100)
            r = np.int64(lo - q * _U(100)) * 2
            out[p + k - 2] = DIGIT_PAIRS[r]
            out[p + k - 1] = DIGIT_PAIRS[r + 1]
            lo = q
            k -= 2
    while k >= 2:
        q = d // _U(100)
        r = np.int64(d - q * _U(100)) * 2
        out[p + k - 2] = DIGIT_PAIRS[r]
        out[p + k - 1] = DIGIT_PAIRS[r + 1]
        d = q
        k -= 2
    if k == 1:
        out[p] = 48 + np.int64(d)
