"""The F distribution's tail, for the demo's repeatability test (no SciPy in the project's venv).

f_sf(x, d1, d2) = P(F > x) for F ~ F(d1, d2), through the regularized incomplete beta function
I_x(a, b) (continued fraction, modified Lentz; Abramowitz & Stegun 26.5.8 and 26.6.2).
f_isf(p, d1, d2) = the x with f_sf(x) = p, by bisection on log x.
"""
import math


def _betacf(a, b, x):
    tiny, eps = 1e-300, 1e-15
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 500):
        m2 = 2 * m
        for aa in (m * (b - m) * x / ((qam + m2) * (a + m2)), -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + aa * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + aa / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < eps:
            break
    return h


def betainc(a, b, x):
    """I_x(a, b), the regularized incomplete beta function, 0 <= x <= 1."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    ln_front = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(ln_front) * _betacf(a, b, x) / a
    return 1.0 - math.exp(ln_front) * _betacf(b, a, 1.0 - x) / b


def f_sf(x, d1, d2):
    """P(F > x) for F ~ F(d1, d2)."""
    if x <= 0.0:
        return 1.0
    return betainc(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * x))


def f_isf(p, d1, d2):
    """The upper p-quantile of F(d1, d2)."""
    lo, hi = -20.0, 20.0  # log x
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f_sf(math.exp(mid), d1, d2) > p:
            lo = mid
        else:
            hi = mid
    return math.exp(0.5 * (lo + hi))
