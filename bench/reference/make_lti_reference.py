#!/usr/bin/env python3
"""Reference H-infinity and H2 norms from python-control for lpvev-lpv tests.

Generates random stable continuous-time state-space systems with a fixed
numpy seed and writes their matrices and norms to
crates/lpv/tests/data/lti_reference.json (relative to the repository root).

    python3 -m pip install control numpy scipy slycot   # slycot optional
    python3 bench/reference/make_lti_reference.py

H-infinity: control.linfnorm (SLICOT AB13DD when slycot is installed, which
implements the Bruinsma-Steinbuch iteration) and control.norm(sys, 'inf').
H2: control.norm(sys, 2) (a Lyapunov solve).
Riccati: scipy.linalg.solve_continuous_are(A, B, I, I).
"""

import json
import pathlib

import control
import numpy as np
import scipy.linalg

SEED = 20240611
COUNT = 20


def random_stable(rng, n, m, p):
    """A random stable (A, B, C, D): a random A shifted left of the axis."""
    a = rng.standard_normal((n, n))
    shift = np.max(np.linalg.eigvals(a).real)
    a = a - (shift + rng.uniform(0.05, 1.5)) * np.eye(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    d = rng.standard_normal((p, m)) if rng.uniform() < 0.6 else np.zeros((p, m))
    return a, b, c, d


def main():
    rng = np.random.default_rng(SEED)
    cases = []
    for k in range(COUNT):
        n = int(rng.integers(1, 9))
        m = int(rng.integers(1, 4))
        p = int(rng.integers(1, 4))
        a, b, c, d = random_stable(rng, n, m, p)
        sys = control.ss(a, b, c, d)
        gpeak, fpeak = control.linfnorm(sys, tol=1e-10)
        hinf = control.norm(sys, "inf")
        # H2 is finite only for strictly proper systems.
        h2 = control.norm(control.ss(a, b, c, np.zeros((p, m))), 2)
        # LQR Riccati AᵀX + XA − XBR⁻¹BᵀX + Q = 0 with Q = I, R = I.
        care_x = scipy.linalg.solve_continuous_are(a, b, np.eye(n), np.eye(m))
        cases.append(
            {
                "name": f"random_{k:02}",
                "a": a.tolist(),
                "b": b.tolist(),
                "c": c.tolist(),
                "d": d.tolist(),
                "hinf": float(gpeak),
                # JSON has no infinity: a peak at ω = ∞ (σ̄(D)) is null.
                "hinf_peak_frequency": float(fpeak) if np.isfinite(fpeak) else None,
                "hinf_norm_inf": float(hinf),
                "h2_strictly_proper": float(h2),
                "care_identity_weights": care_x.tolist(),
            }
        )
    out = {
        "schema": "cases[k]: a, b, c, d (row-major lists), hinf = linfnorm(tol=1e-10), hinf_norm_inf = norm(sys, 'inf'), h2_strictly_proper, care_identity_weights = X of AᵀX + XA − XBBᵀX + I = 0",
        "generator": "bench/reference/make_lti_reference.py",
        "python_control_version": control.__version__,
        "numpy_version": np.__version__,
        "seed": SEED,
        "note": "h2_strictly_proper is the H2 norm of (A, B, C, 0)",
        "cases": cases,
    }
    root = pathlib.Path(__file__).resolve().parents[2]
    path = root / "crates" / "lpv" / "tests" / "data" / "lti_reference.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1, allow_nan=False) + "\n")
    print(f"wrote {len(cases)} cases to {path.relative_to(root)}")


if __name__ == "__main__":
    main()
