#!/usr/bin/env python3
"""An independent reference for SSHI on a resistor (electrode load "sshi_ac").

The electrode's circuit alone under a prescribed drive, in units of the electrode's
capacitance: V = Q - a Theta(t), Theta = sin(omega t); Q' = -V / tau - j, and while the
switch is closed j' = Omega^2 V - 2 zeta Omega j (the loop whose half damped period is the
on-time t_sw and whose decay over it is gamma). The switch closes at each extremum of
Theta and opens when j rings back to zero. Printed: the resistor's mean power against
the closed form of the instantaneous inversion (tests/test_switched_interfaces.cpp,
sshi_ac_power), for on-times T/80 to T/640, and the observed order of their consecutive
differences. Needs numpy and scipy:  /usr/bin/python3 scripts/sshi_ac_reference.py
"""
import numpy as np
from scipy.integrate import solve_ivp

OMEGA, AMP = 1.0, 1.0  # the drive a Theta = AMP sin(OMEGA t)
RTOL, ATOL = 1e-11, 1e-14


def closed_form(tau, gamma):
    """The instantaneous inversion at the drive's extrema (the test's derivation)."""
    i0, wt = AMP * OMEGA, OMEGA * tau
    b = i0 * tau / (1 + wt**2)
    e = np.exp(-np.pi / wt)
    x = b * wt * (1 + e) / (1 - gamma * e)
    d = gamma * x + b * wt
    return (OMEGA / (np.pi * tau)) * (b**2 * (1 + wt**2) * np.pi / (2 * OMEGA) + d**2 * tau * (1 - e**2) / 2)


def resolved_power(tau, gamma, t_sw, periods=40, window=10):
    """The resistor's mean power over the last `window` periods with on-time t_sw."""
    alpha = -np.log(gamma) / np.pi
    zeta = alpha / np.sqrt(1 + alpha**2)
    big = (np.pi / t_sw) / np.sqrt(1 - zeta**2)

    def drive(t):
        return AMP * np.sin(OMEGA * t)

    def open_rates(t, y):  # (Q, j, resistor's energy)
        v = y[0] - drive(t)
        return [-v / tau, 0.0, v * v / tau]

    def closed_rates(t, y):
        v = y[0] - drive(t)
        return [-v / tau - y[1], big * big * v - 2 * zeta * big * y[1], v * v / tau]

    t, y, marks = 0.0, np.zeros(3), []
    half = np.pi / OMEGA
    k = 0
    while (k + 0.5) * half < periods * 2 * np.pi / OMEGA:
        t_next = (k + 0.5) * half  # an extremum of Theta
        y = solve_ivp(open_rates, (t, t_next), y, method="DOP853", rtol=RTOL, atol=ATOL).y[:, -1]
        t = t_next
        marks.append((t, y[2]))
        sign = np.sign(y[0] - drive(t))

        def current_zero(tt, yy, t0=t, s=sign):
            return s * yy[1] if tt > t0 + 1e-3 * t_sw else 1.0
        current_zero.terminal, current_zero.direction = True, -1
        y[1] = 0.0
        sol = solve_ivp(closed_rates, (t, t + 3 * t_sw), y, method="DOP853", rtol=RTOL, atol=ATOL,
                        events=current_zero)
        t, y = sol.t[-1], sol.y[:, -1].copy()
        y[1] = 0.0
        k += 1
    (t0, e0), (t1, e1) = marks[-1 - 2 * window], marks[-1]
    return (e1 - e0) / (t1 - t0)


def main():
    tau, gamma = 2.0, 0.5
    ref = closed_form(tau, gamma)
    period = 2 * np.pi / OMEGA
    print(f"gamma {gamma}, omega tau {OMEGA * tau}: closed form {ref:.8g}")
    off = []
    for n in (80, 160, 320, 640):
        off.append(resolved_power(tau, gamma, period / n) / ref - 1)
        print(f"  on-time T/{n}: {off[-1] * 100:+.4f}% off the closed form")
    for k in range(2, len(off)):
        order = np.log2((off[k - 2] - off[k - 1]) / (off[k - 1] - off[k]))
        print(f"  observed order T/{80 << (k - 1)} -> T/{80 << k}: {order:.3f}")
    print(f"  Richardson limit 2 P(T/640) - P(T/320): {(2 * off[-1] - off[-2]) * 100:+.4f}% off the closed form")


if __name__ == "__main__":
    main()
