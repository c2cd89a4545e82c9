#!/usr/bin/env python3
"""Writes trig_reference.txt: correctly rounded sin and cos of chosen doubles.

The reference for tests/trig.rs (the batched sin/cos of appell::trig). Each data line is
`x sin(x) cos(x)` as the hexadecimal bit patterns of three IEEE doubles; sin and cos are
evaluated with mpmath at 256 bits and rounded once to the nearest double (exact rational
arithmetic, ties to even; a value within 2^-200 relative of a rounding midpoint is rejected).
Points: zeros, subnormals and tiny arguments, the reduction boundaries (multiples of pi/4),
the doubles nearest to k pi/2 for the k <= 2^20 / (pi/2) that come closest (the hardest
reductions), doubles around 1e5, the fast-range bound 2^20, and random arguments
(fixed seed). Run: `python3 trig_reference.py > trig_reference.txt` (mpmath 1.3).
"""
import math
import random
import struct
import sys
from fractions import Fraction

from mpmath import mp, mpf

mp.prec = 256
PREC = 256


def bits(d):
    return struct.unpack('>Q', struct.pack('>d', d))[0]


def from_bits(b):
    return struct.unpack('>d', struct.pack('>Q', b))[0]


def next_up(d, n=1):
    """The double n steps above d in the ordered representation."""
    b = bits(d)
    key = b if b < 1 << 63 else -(b - (1 << 63))
    key += n
    return from_bits(key if key >= 0 else (-key) | (1 << 63)) if key != 0 else 0.0


def round_double(v):
    """v (an mpf) rounded to the nearest double, refusing near-midpoint cases."""
    man, exp = mp.frexp(v)  # v = man * 2^exp, 0.5 <= |man| < 1
    f = Fraction(int(mp.ldexp(man, PREC))) * Fraction(2) ** (exp - PREC)
    d = float(f)  # CPython rounds int / int correctly, subnormals included
    if d != 0.0 and math.isfinite(d):
        lo, hi = Fraction(next_up(d, -1)), Fraction(next_up(d, 1))
        for mid in ((lo + Fraction(d)) / 2, (hi + Fraction(d)) / 2):
            assert abs(f - mid) > abs(f) * Fraction(2) ** -200, "near a midpoint"
    return d


def exact(x):
    return mpf(Fraction(x).numerator) / Fraction(x).denominator


def nearest(v):
    return round_double(v)


points = [0.0, -0.0, 5e-324, -5e-324, 1e-320, -2.2250738585072014e-308 / 3,
          2.2250738585072014e-308, -2.2250738585072014e-308, 1e-300, -1e-200, 1e-20,
          2.0 ** -27, -(2.0 ** -27), next_up(2.0 ** -26, -1), 2.0 ** -26, 1.5e-8, -3e-5,
          1e-3, 0.1, -0.5, 1.0, 2.0, -3.0]
# Reduction boundaries: the doubles at and around n pi/4.
for n in range(-24, 25):
    d = nearest(n * mp.pi / 4)
    points += [next_up(d, s) for s in (-2, -1, 0, 1, 2)]
# The hardest reductions of the fast range: the doubles nearest to k pi/2 with the
# smallest |x - k pi/2|, found in fixed point (2^-200 units).
half_pi = int(mp.floor(mp.pi / 2 * mpf(2) ** 200))
best = []
kmax = int(2.0 ** 20 / (math.pi / 2))
for k in range(1, kmax + 1):
    v = k * half_pi
    e = v.bit_length() - 1 - 200  # 2^e <= k pi/2 < 2^(e+1)
    shift = 200 - 52 + e
    m = (v + (1 << (shift - 1))) >> shift
    res = abs(v - (m << shift))
    best.append((res, k))
best.sort()
sys.stderr.write(f'smallest |x - k pi/2|: 2^{math.log2(best[0][0]) - 200:.1f} (k = {best[0][1]})\n')
for _, k in best[:60]:
    d = nearest(k * mp.pi / 2)
    points += [d, -d, next_up(d, 1)]
# Around 1e5: the neighbours of 1e5 and of the multiples of pi/4 near it, and random.
rng = random.Random(20261212)
points += [next_up(1e5, s) for s in range(-3, 4)]
for n in range(127320, 127328):
    d = nearest(n * mp.pi / 4)
    points += [d, next_up(d, 1), next_up(d, -1)]
points += [1e5 + rng.uniform(-10.0, 10.0) for _ in range(20)]
# The fast range ends at 2^20: both sides.
points += [2.0 ** 20, next_up(2.0 ** 20, -1), next_up(2.0 ** 20, 1), -(2.0 ** 20)]
# Random: uniform on [-10, 10] and log-uniform magnitudes up to 2^20.
points += [rng.uniform(-10.0, 10.0) for _ in range(60)]
points += [rng.choice((-1.0, 1.0)) * 2.0 ** rng.uniform(-30.0, 20.0) for _ in range(60)]

print('# x sin(x) cos(x): IEEE double bit patterns (hex); sin, cos correctly rounded.')
print('# Made by trig_reference.py (mpmath, 256 bits); see its docstring.')
seen = set()
for x in points:
    if bits(x) in seen:
        continue
    seen.add(bits(x))
    xm = exact(x)
    s, c = round_double(mp.sin(xm)), round_double(mp.cos(xm))
    if x == 0.0:
        s = x  # sin(-0) = -0: the sign of zero is lost in exact arithmetic
    print(f'{bits(x):016x} {bits(s):016x} {bits(c):016x}')
