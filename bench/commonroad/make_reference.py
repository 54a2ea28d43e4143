#!/usr/bin/env python3
"""Reference logs of the CommonRoad multi-body vehicle model, parameter set 3 (VW Vanagon).

Runs ``vehicle_dynamics_mb`` (the 29-state multi-body model of the PyPI package
``commonroad-vehicle-models``) with ``parameters_vehicle3()`` through step, sine and
band-limited random steering at 10, 20 and 30 m/s and writes, relative to the repository root,

    crates/vehicle/tests/data/commonroad/vehicle3/<manoeuvre>_<vx>.csv
    crates/vehicle/tests/data/commonroad/vehicle3/params.toml
    crates/vehicle/tests/data/commonroad/vehicle3/README.md

and, with ``--variant symmetric``, the steps of the same model with the tyre shift and
camber-offset coefficients set to zero to crates/vehicle/tests/data/commonroad/vehicle3_symmetric/.

It installs nothing; see bench/commonroad/README.md:

    python3 -m venv .venv-commonroad
    .venv-commonroad/bin/pip install -r bench/commonroad/requirements.txt
    .venv-commonroad/bin/python bench/commonroad/make_reference.py
    .venv-commonroad/bin/python bench/commonroad/make_reference.py --variant symmetric

The model's inputs are the steering velocity u1 [rad/s] and the longitudinal acceleration
u2 [m/s^2]. The steering velocity is the analytic derivative of the desired road-wheel angle plus a
proportional correction K_DELTA*(delta_des - delta) that removes integration drift; the speed is held
by a PI controller u2 = KP_V*(vx_ref - vx) + KI_V*integral(vx_ref - vx). Both are applied inside the
right-hand side (continuous time), so the integrator sees no zero-order hold.
"""

import argparse
import math
import pathlib
import sys
from importlib import metadata

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from vehiclemodels.init_mb import init_mb
from vehiclemodels.parameters_vehicle3 import parameters_vehicle3
from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb

import manoeuvres as mv
import readme
import variants
import writers

# MB state indices (0-based); see the package's vehicle_dynamics_mb.py and writers.IX.
IX_DELTA, IX_VX, IX_YAW_RATE, IX_VY = 2, 3, 5, 10
N_MB = 29
SAE = -1.0  # an ISO 8855 lateral quantity (y left) times SAE is the model's (y right)

K_DELTA = 20.0  # [1/s] steering-angle drift correction
KP_V = 2.0  # [1/s] speed controller, proportional
KI_V = 1.0  # [1/s^2] speed controller, integral (closed loop s^2 + 2 s + 1: double pole at -1)

METHOD = "LSODA"
RTOL = 1e-9
ATOL = 1e-10
MAX_STEP = 0.01  # [s] never step over a 100 Hz sample (keeps the input edges resolved)
DT = 0.01  # [s] output sample interval

REPO = pathlib.Path(__file__).resolve().parents[2]
OUT = REPO / "crates" / "vehicle" / "tests" / "data" / "commonroad" / "vehicle3"


def rhs_factory(p, steer, vx_ref):
    """The MB right-hand side augmented with the speed controller's integral state (index 29)."""

    def rhs(t, x):
        # The MB model uses SAE axes (y right, z down): its steering angle is minus the ISO one.
        d_des, dd_des = SAE * steer.angle(t), SAE * steer.rate(t)
        u1 = dd_des + K_DELTA * (d_des - x[IX_DELTA])
        err = vx_ref - x[IX_VX]
        u2 = KP_V * err + KI_V * x[N_MB]
        f = vehicle_dynamics_mb(list(x[:N_MB]), [u1, u2], p)
        return f + [err]

    return rhs


def simulate(p, steer, vx_ref, method=METHOD, rtol=RTOL, atol=ATOL):
    """Integrates one run piecewise between the steer's break points; returns (t, X, ay)."""
    x0 = np.array(init_mb([0.0, 0.0, 0.0, vx_ref, 0.0, 0.0, 0.0], p) + [0.0])
    rhs = rhs_factory(p, steer, vx_ref)
    n = int(round(steer.duration / DT))
    t_all = np.arange(n + 1) * DT
    edges = sorted({0.0, steer.duration, *[b for b in steer.breaks() if 0 < b < steer.duration]})
    x = np.empty((n + 1, len(x0)))
    for t_a, t_b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(rhs, (t_a, t_b), x0, method=method, rtol=rtol, atol=atol,
                        max_step=MAX_STEP, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"{steer.name} at {vx_ref} m/s: {sol.message}")
        pick = (t_all >= t_a - 1e-12) & (t_all <= t_b + 1e-12)
        x[pick] = sol.sol(t_all[pick]).T
        x0 = sol.y[:, -1]
    x[0] = np.array(init_mb([0.0, 0.0, 0.0, vx_ref, 0.0, 0.0, 0.0], p) + [0.0])
    # Lateral acceleration of the sprung mass in the yaw-aligned body frame, dvy/dt + r*vx, with
    # the model's own derivative dvy/dt; returned in ISO 8855 sign (positive left).
    ay = SAE * np.array([rhs(ti, xi)[IX_VY] + xi[IX_YAW_RATE] * xi[IX_VX]
                         for ti, xi in zip(t_all, x)])
    return t_all, x, ay


def steady_ay(t, ay, window=1.5):
    """Mean of ay over the last `window` seconds."""
    return float(np.mean(ay[t >= t[-1] - window]))


def peak_ay(t, ay, t_from):
    """Largest |ay| after t_from."""
    return float(np.max(np.abs(ay[t >= t_from])))


def calibrate(p, make, vx, target, measure, amp0):
    """Secant iteration on the steer amplitude until `measure` of ay hits `target` (within 1 %)."""
    amp = amp0
    hist = []
    for _ in range(6):
        steer = make(amp)
        t, x, ay = simulate(p, steer, vx, rtol=1e-7, atol=1e-9)
        val = measure(steer, t, ay)
        hist.append((amp, val))
        if abs(val / target - 1.0) < 0.01:
            break
        if len(hist) >= 2 and hist[-1][1] != hist[-2][1]:
            (a1, v1), (a2, v2) = hist[-2], hist[-1]
            amp = a2 + (target - v2) * (a2 - a1) / (v2 - v1)
        else:
            amp = amp * target / val
    return amp


def bicycle_guess(p, vx, ay):
    """Kinematic first guess of the steady road-wheel angle for a lateral acceleration ay."""
    return (p.a + p.b) * ay / vx**2


def sine_amplitude(steer, t, ay):
    """Amplitude of the ay component at the steer frequency after the first two periods
    (least-squares fit of offset, sine and cosine): robust to the model's sway."""
    pick = t >= steer.t0 + 2.0 / steer.freq
    w = 2 * math.pi * steer.freq * (t[pick] - steer.t0)
    basis = np.column_stack([np.ones_like(w), np.sin(w), np.cos(w)])
    coef, *_ = np.linalg.lstsq(basis, ay[pick], rcond=None)
    return float(math.hypot(coef[1], coef[2]))


# Every manoeuvre: stem -> (speeds, kind, target ay [m/s^2]).
MANOEUVRES = {
    "straight": ([20.0], "straight", 0.0),
    "step_ay2": ([10.0, 20.0, 30.0], "step", 2.0),
    "step_ay5": ([20.0], "step", 5.5),
    "sine_0p5hz": ([10.0, 20.0, 30.0], 0.5, 2.0),
    "sine_1p5hz": ([10.0, 20.0, 30.0], 1.5, 2.0),
    "random": ([10.0, 20.0, 30.0], "random", 2.0),
}


def make_run(p, quick, stem, vx):
    """One (stem, vx, steer) with its amplitude found by `calibrate` (or the first guess)."""
    speeds, kind, a_t = MANOEUVRES[stem]
    cap = mv.rate_cap(p)
    guess = bicycle_guess(p, vx, a_t)
    if kind == "straight":
        return stem, vx, mv.Straight(stem)
    if kind == "step":
        make = lambda amp: mv.Step(stem, amp, cap)
        amp = guess if quick else calibrate(
            p, make, vx, a_t, lambda s, t, ay: steady_ay(t, ay), guess)
        return stem, vx, make(amp)
    if kind == "random":
        make = lambda amp: mv.Random(stem, amp, cap)
        amp = guess if quick else calibrate(
            p, make, vx, a_t, lambda s, t, ay: peak_ay(t, ay, s.t0), guess)
        return stem, vx, make(min(amp, make(amp).amp_limit()))
    limit = mv.Sine.amp_limit(kind, cap)
    make = lambda amp: mv.Sine(stem, amp, kind, cap)
    amp = min(guess, limit) if quick else min(limit, calibrate(
        p, make, vx, a_t, sine_amplitude, min(guess, limit)))
    return stem, vx, make(amp)


def plan(p, quick, stems):
    """The runs of `stems`, in speed order."""
    runs = []
    for vx in [10.0, 20.0, 30.0]:
        for stem in stems:
            if vx in MANOEUVRES[stem][0]:
                runs.append(make_run(p, quick, stem, vx))
    return runs


def roll_facts(p, settled):
    """Parameters of set 3 that set the roll and pitch response, and what they add up to."""
    g = 9.81
    axle_susp = [p.K_sf * p.T_f**2 / 2 - p.K_tsf, p.K_sr * p.T_r**2 / 2 - p.K_tsr]
    axle_tyre = [p.K_zt * p.T_f**2 / 2, p.K_zt * p.T_r**2 / 2]
    series = [a * b / (a + b) for a, b in zip(axle_susp, axle_tyre)]
    arm = p.h_s - 0.5 * (p.h_raf + p.h_rar)
    grad = p.m_s * arm / (sum(series) - p.m_s * g * arm)
    damp = [p.K_sdf * p.T_f**2 / 2, p.K_sdr * p.T_r**2 / 2]
    return {"susp": axle_susp, "tyre": axle_tyre, "series": series, "arm": arm, "grad": grad,
            "damp": damp, "settled": settled}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the amplitude calibration")
    ap.add_argument("--only", default=None, help="run only the files whose stem contains this")
    ap.add_argument("--no-check", action="store_true",
                    help="skip re-running each file with DOP853 at rtol 1e-11")
    ap.add_argument("--variant", choices=sorted(variants.VARIANTS), default="published",
                    help="published: parameter set 3 as shipped; symmetric: its tyre shift and"
                    " camber-offset coefficients zeroed (written to vehicle3_symmetric/)")
    ap.add_argument("--all", action="store_true",
                    help="every manoeuvre, also for a variant that by default writes a subset")
    args = ap.parse_args()
    var = variants.VARIANTS[args.variant]
    p = var.apply(parameters_vehicle3())
    out = OUT.parent / var.folder
    out.mkdir(parents=True, exist_ok=True)
    runs = plan(p, args.quick, list(MANOEUVRES) if args.all else var.stems)
    table = []
    settled = None  # the state just before the first steer (the init_mb settling)
    for stem, vx, steer in runs:
        name = f"{stem}_{int(vx)}"
        if args.only and args.only not in name:
            continue
        t, x, ay = simulate(p, steer, vx)
        cols = writers.columns(t, x, ay, SAE)
        writers.write_csv(out / f"{name}.csv", cols)
        row = writers.summary(name, vx, steer, t, cols)
        if not args.no_check:
            t2, x2, ay2 = simulate(p, steer, vx, method="DOP853", rtol=1e-11, atol=1e-12)
            c2 = writers.columns(t2, x2, ay2, SAE)
            row["check"] = {k: float(np.max(np.abs(c2[k] - cols[k]))) for k in cols}
        table.append(row)
        if settled is None and steer.amp != 0.0:
            i0 = int(round(steer.t0 / DT)) - 1
            settled = {"t": float(t[i0]), "pitch": SAE * float(x[i0, 8]),
                       "z": float(x[i0, 11]), "zf": float(x[i0, 16]), "zr": float(x[i0, 21]),
                       "vx": vx}
        print(writers.summary_line(row), flush=True)
    versions = {
        "commonroad-vehicle-models": metadata.version("commonroad-vehicle-models"),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "python": sys.version.split()[0],
    }
    settings = {"method": METHOD, "rtol": RTOL, "atol": ATOL, "max_step": MAX_STEP, "dt": DT,
                "k_delta": K_DELTA, "kp_v": KP_V, "ki_v": KI_V, "cap": mv.rate_cap(p)}
    if args.no_check:
        check = "not run for this set"
    else:
        worst = {k: max(r["check"][k] for r in table) for k in table[0]["check"] if k != "t_s"}
        check = ("every file re-run with `DOP853`, rtol 1e-11, atol 1e-12: largest difference over"
                 " all files " + ", ".join(f"{k} {v:.1e}" for k, v in worst.items()))
    if not args.only:
        writers.write_params(out / "params.toml", p, versions, var)
        readme.write_readme(out / "README.md", table, versions, settings, check, var, p,
                            roll_facts(p, settled))


if __name__ == "__main__":
    main()
