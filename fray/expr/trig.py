"""sin and cos without libm calls, so numba/LLVM can vectorise the interpreters' loops.

libm's `sincos` was ~17-20% of a screw render's CPU, called once per lane (no SVML
here, so those loops stay scalar).  `sincos_near` is branch-free arithmetic only:

- Cody-Waite reduction: k = nearest integer to x * 2/pi (the 1.5 * 2**52 trick, no int
  conversion), r = ((x - k P1) - k P2) - k P3 with pi/2 = P1 + P2 + P3 + 5e-36, P1 and P2
  of 30 bits: k P1 and k P2 are exact for |k| < 2**23 and x - k P1 is exact (Sterbenz),
  so for |x| <= NEAR (k <= 2**22 * 2/pi) |r - true r| <= 2**-53 + 2**-90 (the roundings
  of the two last subtractions, |r| < 0.7854).
- sin r = r + r**3 S(r**2), cos r = 1 - r**2/2 + r**4 C(r**2), S and C of degree 5,
  interpolated at Chebyshev nodes in r**2 on [0, 0.7854**2] (exact rational solve on
  long-double targets; `tests/expr/test_trig.py` re-derives them): approximation errors
  1.3e-17 (sin) and 6.5e-19 (cos).
- the quadrant k mod 4 picks and negates sin r / cos r by exact arithmetic.

Error bound, absolute: ERR = 2**-51 (4.4e-16) >= reduction 1.1e-16 + approximation 1.3e-17
+ evaluation (last addition 2**-54, the tail's roundings ~3e-17, cos's 1 - r**2/2 2**-54)
~= 2.3e-16, with a margin of 2; measured max 2.05e-16 (tests/expr/test_trig.py, long-double
references near k pi/2, tiny and huge arguments).  `sincos` falls back to libm (< 1 ulp
<= 2**-53 <= ERR) above NEAR.  Interval ends widen outward by ERR.
"""

import math

import numba

__all__ = ["ERR", "NEAR", "sincos", "sincos_near"]

_h = float.fromhex
ERR = 2.0**-51  # |sincos(x) - (sin x, cos x)| bound, both parts, every finite x
NEAR = 2.0**22  # |x| up to which the reduction above is exact as stated

_TWO_OVER_PI = _h("0x1.45f306dc9c883p-1")
_ROUND = _h("0x1.8p52")  # (y + _ROUND) - _ROUND rounds y to the nearest integer, |y| < 2**51
_P1 = _h("0x1.921fb548p0")  # pi/2 = _P1 + _P2 + _P3 + 4.8e-36
_P2 = -_h("0x1.de973dc8p-31")
_P3 = -_h("0x1.9d9cceba3f91fp-62")
_S = (-_h("0x1.5555555555555p-3"), _h("0x1.1111111110bd4p-7"), -_h("0x1.a01a019e87cdap-13"),
      _h("0x1.71de3799f9865p-19"), -_h("0x1.ae600d9404ed0p-26"), _h("0x1.5e0bcfdd00cebp-33"))
_C = (_h("0x1.555555555554ep-5"), -_h("0x1.6c16c16c15455p-10"), _h("0x1.a01a019ce1b48p-16"),
      -_h("0x1.27e4f824d484cp-22"), _h("0x1.1ee9fc5b60156p-29"), -_h("0x1.8fb730b7f785cp-37"))
_S0, _S1, _S2, _S3, _S4, _S5 = _S
_C0, _C1, _C2, _C3, _C4, _C5 = _C


@numba.njit(cache=True, inline="always", error_model="numpy")
def sincos_near(x):
    """(sin x, cos x) within ERR for |x| <= NEAR; NaN for a non-finite x; branch-free."""
    k = (x * _TWO_OVER_PI + _ROUND) - _ROUND
    r = ((x - k * _P1) - k * _P2) - k * _P3
    z = r * r
    s = r + r * z * (_S0 + z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * _S5)))))
    c = (1.0 - 0.5 * z) + z * z * (_C0 + z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * _C5)))))
    q = k - 4.0 * math.floor(0.25 * k)  # k mod 4, exact
    # the quadrant by exact arithmetic, not selects (which LLVM makes branches in scalar
    # code: mispredicted, ~15 ns a lane): w * c + (1 - w) * s with w in {0, 1} is c or s
    h = math.floor(0.5 * q)  # q >= 2: sin negated
    w = q - 2.0 * h  # q odd: sin and cos swapped
    sv = (w * c + (1.0 - w) * s) * (1.0 - 2.0 * h)
    cv = (w * s + (1.0 - w) * c) * (1.0 - 2.0 * (h + w - 2.0 * h * w))  # q = 1 or 2: negated
    sv = x if x == 0.0 else sv  # sin(-0) = -0, as libm (the sums above make it +0)
    return sv, cv


@numba.njit(cache=True, inline="always", error_model="numpy")
def sincos(x):
    """(sin x, cos x) within ERR for every x: `sincos_near`, libm above NEAR."""
    if abs(x) <= NEAR:
        return sincos_near(x)
    return math.sin(x), math.cos(x)


@numba.njit(cache=True, inline="always", error_model="numpy")
def all_near(row, a, n):
    """Whether lanes 0..n-1 of register a all lie in |x| <= NEAR (NaN does not): then a
    loop over `sincos_near` alone, with no call in it, serves them."""
    for k in range(n):
        if not abs(row[a, k]) <= NEAR:
            return False
    return True
