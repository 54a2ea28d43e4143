"""Desired road-wheel steering angles delta_des(t) and their analytic rates for make_reference.py.

Every steer starts at T0 = 2 s (two seconds of straight running while the suspension settles
from the init_mb state) and keeps its rate below the cap, a fraction of the model's own steering-velocity
limit p.steering.v_max (0.4 rad/s for parameter set 3), so that the package's
steering_constraints never clips the input.
"""

import math

import numpy as np

T0 = 2.0  # [s] start of every steer input (after the init_mb heave/pitch settling)
RATE_FRACTION = 0.95  # cap = RATE_FRACTION * p.steering.v_max
RANDOM_SEED = 20261224
RANDOM_F_MAX = 2.0  # [Hz] upper band edge of the random steer
RANDOM_DF = 0.05  # [Hz] line spacing of the random multisine
RANDOM_TAPER = 1.0  # [s] raised-cosine fade-in of the random steer


def rate_cap(p):
    """The steering-rate cap [rad/s] used by every steer."""
    return RATE_FRACTION * p.steering.v_max


class Step:
    """Linear ramp from 0 at T0 to `amp` over max(0.15 s, amp/cap), then held; 10 s run."""


    duration = 10.0

    def __init__(self, name, amp, cap):
        self.name, self.amp, self.t0 = name, amp, T0
        self.ramp = max(0.15, abs(amp) / cap)

    def angle(self, t):
        """delta_des(t) [rad]."""
        u = min(max((t - self.t0) / self.ramp, 0.0), 1.0)
        return self.amp * u

    def rate(self, t):
        """d delta_des / dt [rad/s]."""
        return self.amp / self.ramp if self.t0 <= t < self.t0 + self.ramp else 0.0

    def breaks(self):
        """Times where the rate jumps (the integrator restarts there)."""
        return [self.t0, self.t0 + self.ramp]

    def describe(self):
        """One line for the README."""
        return (f"ramp 0 -> {self.amp:.6g} rad, linear over {self.ramp:.4g} s from t = {self.t0:g} s,"
                f" then held")


class Straight:
    """Zero steer for 8 s: shows what the model does with no input (its straight-running motion)."""

    duration = 8.0

    def __init__(self, name):
        self.name, self.amp, self.t0 = name, 0.0, T0

    def angle(self, t):
        """delta_des(t) [rad]."""
        del t
        return 0.0

    def rate(self, t):
        """d delta_des / dt [rad/s]."""
        del t
        return 0.0

    def breaks(self):
        """No break points."""
        return []

    def describe(self):
        """One line for the README."""
        return "zero steer"


class Sine:
    """delta_des = amp*sin(2*pi*freq*(t - T0)) for t >= T0; 10 s run."""

    duration = 10.0

    def __init__(self, name, amp, freq, cap):
        self.name, self.amp, self.freq, self.t0 = name, amp, freq, T0
        del cap

    @staticmethod
    def amp_limit(freq, cap):
        """The largest amplitude whose peak rate stays at the cap."""
        return cap / (2.0 * math.pi * freq)

    def angle(self, t):
        """delta_des(t) [rad]."""
        return self.amp * math.sin(2 * math.pi * self.freq * (t - self.t0)) if t >= self.t0 else 0.0

    def rate(self, t):
        """d delta_des / dt [rad/s]."""
        w = 2 * math.pi * self.freq
        return self.amp * w * math.cos(w * (t - self.t0)) if t >= self.t0 else 0.0

    def breaks(self):
        """Times where the rate jumps."""
        return [self.t0]

    def describe(self):
        """One line for the README."""
        return f"{self.amp:.6g} rad * sin(2 pi {self.freq:g} Hz (t - {self.t0:g} s)) for t >= {self.t0:g} s"


class Random:
    """Band-limited random steer: a multisine of lines k*DF, k = 1..F_MAX/DF, equal amplitudes,
    phases uniform on [0, 2 pi) from numpy default_rng(RANDOM_SEED), normalised so that its
    largest magnitude on [T0, duration] is 1, times amp, faded in by a raised cosine over
    RANDOM_TAPER s from T0; 14 s run."""

    duration = 14.0

    def __init__(self, name, amp, cap):
        self.name, self.amp, self.t0, self.cap = name, amp, T0, cap
        rng = np.random.default_rng(RANDOM_SEED)
        n = int(round(RANDOM_F_MAX / RANDOM_DF))
        self.freqs = RANDOM_DF * np.arange(1, n + 1)
        self.phases = rng.uniform(0.0, 2 * math.pi, n)
        grid = np.linspace(self.t0, self.duration, 20001)
        self.norm = 1.0
        self.norm = float(np.max(np.abs([self._raw(t) for t in grid])))

    def _raw(self, t):
        w = 2 * math.pi * self.freqs
        return float(np.sum(np.sin(w * (t - self.t0) + self.phases))) / self.norm

    def _raw_rate(self, t):
        w = 2 * math.pi * self.freqs
        return float(np.sum(w * np.cos(w * (t - self.t0) + self.phases))) / self.norm

    def _window(self, t):
        u = (t - self.t0) / RANDOM_TAPER
        if u <= 0:
            return 0.0, 0.0
        if u >= 1:
            return 1.0, 0.0
        return 0.5 * (1 - math.cos(math.pi * u)), 0.5 * math.pi / RANDOM_TAPER * math.sin(math.pi * u)

    def angle(self, t):
        """delta_des(t) [rad]."""
        w, _ = self._window(t)
        return self.amp * w * self._raw(t) if w > 0 else 0.0

    def rate(self, t):
        """d delta_des / dt [rad/s]."""
        w, dw = self._window(t)
        return self.amp * (dw * self._raw(t) + w * self._raw_rate(t)) if w > 0 else 0.0

    def amp_limit(self):
        """The largest amplitude whose peak rate stays at the cap."""
        grid = np.linspace(self.t0, self.duration, 20001)
        one = Random(self.name, 1.0, self.cap)
        return self.cap / max(abs(one.rate(t)) for t in grid)

    def breaks(self):
        """Times where the input's smoothness changes."""
        return [self.t0, self.t0 + RANDOM_TAPER]

    def describe(self):
        """One line for the README."""
        return (f"{self.amp:.6g} rad * fade-in * multisine ({len(self.freqs)} lines, {RANDOM_DF:g}"
                f"-{RANDOM_F_MAX:g} Hz, seed {RANDOM_SEED}) from t = {self.t0:g} s")
