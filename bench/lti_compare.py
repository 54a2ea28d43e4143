#!/usr/bin/env python3
"""Side-by-side comparison of the LTI numerics of lpvev-lpv with
python-control (+ slycot) and SciPy on the same random stable systems.

    python3 bench/lti_compare.py [--rounds R] [--min-seconds S] [--out FILE]

Builds `cargo build --release -p lpvev-lpv --example lti_bench` first
(or pass --bin).  The systems are generated here with a fixed NumPy seed
(numpy.random.default_rng(20261213)) and written to a JSON file that the
Rust example reads, so both sides see bit-identical inputs.

Each round runs the Rust example once (all cases) and then the Python
operations on all cases; rounds are interleaved so that drift of the
machine's speed hits both sides alike.  Both sides time in-process (Rust:
std::time::Instant; Python: time.perf_counter), repeating each call until
MIN_SECONDS have elapsed and reporting the mean per call; interpreter and
process start-up are excluded.  BLAS threads are limited to 1 (faer
runs single-threaded here too).  The table gives per-case medians over the
rounds and the ratio python / lpvev (> 1: lpvev faster).

Python counterparts:
  hinf      control.linfnorm (slycot AB13DD), tol 1e-10
  h2        control.norm(sys, 2) (slycot if installed)
  lyap      scipy.linalg.solve_continuous_lyapunov(A, -B B^T)
  care      scipy.linalg.solve_continuous_are(A, B, C^T C + I, I)
  expm      scipy.linalg.expm(A h)
  c2d       control.sample_system(sys, h, 'zoh')
  freqresp  sys(1j * omega) on the grid (control.StateSpace.__call__)
Agreement: relative difference |x_r - x_p| / |x_p| (Frobenius norm for
matrices; for freqresp the max over the grid).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

# Single-threaded BLAS on the Python side, like faer without rayon on the
# Rust side; an oversubscribed multi-threaded OpenBLAS on a loaded 2-core
# machine made small SciPy calls up to 1000x slower in a first run.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg as sla  # noqa: E402
import control  # noqa: E402

SEED = 20261213
SIZES = [2, 4, 8, 16, 32]
IO = [(1, 1), (2, 2), (4, 3)]  # (m inputs, p outputs)
OPS = ["hinf", "h2", "lyap", "care", "expm", "c2d", "freqresp"]


def make_cases():
    rng = np.random.default_rng(SEED)
    cases = []
    for n in SIZES:
        for m, p in IO:
            a = rng.standard_normal((n, n)) / np.sqrt(n)
            shift = max(np.linalg.eigvals(a).real) + rng.uniform(0.1, 1.0)
            a = a - shift * np.eye(n)
            b = rng.standard_normal((n, m))
            c = rng.standard_normal((p, n))
            d = np.zeros((p, m))
            cases.append(
                {
                    "name": f"n{n}_m{m}_p{p}",
                    "A": a.tolist(),
                    "B": b.tolist(),
                    "C": c.tolist(),
                    "D": d.tolist(),
                    "h": 0.01,
                    "omega": np.logspace(-2, 3, 200).tolist(),
                }
            )
    return cases


def timed(min_seconds, f):
    out = f()
    calls = 0
    t0 = time.perf_counter()
    while True:
        f()
        calls += 1
        el = time.perf_counter() - t0
        if el >= min_seconds and calls >= 3:
            return out, el / calls


def run_python(case, min_seconds):
    a, b, c, d = (np.array(case[k]) for k in "ABCD")
    n, m = b.shape
    h = case["h"]
    omega = np.array(case["omega"])
    sys_ = control.ss(a, b, c, d)
    q = c.T @ c + np.eye(n)
    r = np.eye(m)
    res, sec = {}, {}
    res["hinf"], sec["hinf"] = timed(min_seconds, lambda: control.linfnorm(sys_)[0])
    res["h2"], sec["h2"] = timed(
        min_seconds, lambda: control.norm(sys_, 2, print_warning=False)
    )
    res["lyap"], sec["lyap"] = timed(
        min_seconds, lambda: sla.solve_continuous_lyapunov(a, -b @ b.T)
    )
    res["care"], sec["care"] = timed(
        min_seconds, lambda: sla.solve_continuous_are(a, b, q, r)
    )
    res["expm"], sec["expm"] = timed(min_seconds, lambda: sla.expm(a * h))
    sd, sec["c2d"] = timed(min_seconds, lambda: control.sample_system(sys_, h, "zoh"))
    res["c2d_A"], res["c2d_B"] = sd.A, sd.B
    g, sec["freqresp"] = timed(min_seconds, lambda: sys_(1j * omega))
    # squeeze=False semantics differ by version: normalise to (N, p, m)
    g = np.asarray(g).reshape(c.shape[0], b.shape[1], -1).transpose(2, 0, 1)
    res["freqresp"] = g
    return res, sec


def rel(x, y):
    x, y = np.asarray(x, dtype=complex), np.asarray(y, dtype=complex)
    return float(np.linalg.norm(x - y) / max(np.linalg.norm(y), 1e-300))


def agreement(rust, py):
    out = {}
    r = rust["results"]
    for k in ["hinf", "h2", "lyap", "care", "expm"]:
        out[k] = rel(r[k], py[k])
    out["c2d"] = max(rel(r["c2d_A"], py["c2d_A"]), rel(r["c2d_B"], py["c2d_B"]))
    g_r = np.array(r["freqresp_re"]) + 1j * np.array(r["freqresp_im"])
    out["freqresp"] = max(rel(g_r[k], py["freqresp"][k]) for k in range(g_r.shape[0]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--min-seconds", type=float, default=0.02)
    ap.add_argument("--bin", default=None, help="prebuilt lti_bench example")
    ap.add_argument("--out", default=None, help="also write the table here")
    args = ap.parse_args()

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    binary = args.bin
    if binary is None:
        subprocess.run(
            ["cargo", "build", "--release", "-p", "lpvev-lpv", "--example", "lti_bench"],
            cwd=root,
            check=True,
        )
        target = os.environ.get("CARGO_TARGET_DIR", os.path.join(root, "target"))
        binary = os.path.join(target, "release", "examples", "lti_bench")

    cases = make_cases()
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(cases, f)
        path = f.name
    t_rust = {c["name"]: {o: [] for o in OPS} for c in cases}
    t_py = {c["name"]: {o: [] for o in OPS} for c in cases}
    agree = {}
    try:
        for rnd in range(args.rounds):
            proc = subprocess.run(
                [binary, path, str(args.min_seconds)],
                check=True,
                capture_output=True,
                text=True,
            )
            rust = {x["name"]: x for x in json.loads(proc.stdout)}
            for case in cases:
                name = case["name"]
                py_res, py_sec = run_python(case, args.min_seconds)
                for o in OPS:
                    t_rust[name][o].append(rust[name]["seconds"][o])
                    t_py[name][o].append(py_sec[o])
                if rnd == 0:
                    agree[name] = agreement(rust[name], py_res)
            print(f"round {rnd + 1}/{args.rounds} done", file=sys.stderr)
    finally:
        os.unlink(path)

    lines = []
    lines.append(
        f"python-control {control.__version__}, slycot "
        f"{__import__('slycot').__version__}, SciPy {scipy.__version__}, "
        f"NumPy {np.__version__}; {args.rounds} interleaved rounds, "
        f"each call repeated for ≥ {args.min_seconds} s\n"
    )
    lines.append("Ratio python / lpvev of the median per-call time (> 1: lpvev faster):\n")
    lines.append("| case | " + " | ".join(OPS) + " |")
    lines.append("|---|" + "---:|" * len(OPS))
    ratios = {o: [] for o in OPS}
    for case in cases:
        name = case["name"]
        cells = []
        for o in OPS:
            ratio = statistics.median(t_py[name][o]) / statistics.median(t_rust[name][o])
            ratios[o].append(ratio)
            cells.append(f"{ratio:.2g}" if ratio < 10 else f"{ratio:.0f}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    geo = [float(np.exp(np.mean(np.log(ratios[o])))) for o in OPS]
    lines.append("| geometric mean | " + " | ".join(f"{g:.2g}" for g in geo) + " |")
    lines.append("")
    lines.append("Median lpvev time per call (µs), for scale only (noisy machine):\n")
    lines.append("| case | " + " | ".join(OPS) + " |")
    lines.append("|---|" + "---:|" * len(OPS))
    for case in cases:
        name = case["name"]
        cells = [f"{statistics.median(t_rust[name][o]) * 1e6:.3g}" for o in OPS]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("Relative difference lpvev vs python-control/SciPy:\n")
    lines.append("| case | " + " | ".join(OPS) + " |")
    lines.append("|---|" + "---:|" * len(OPS))
    worst = {o: 0.0 for o in OPS}
    for case in cases:
        name = case["name"]
        cells = []
        for o in OPS:
            worst[o] = max(worst[o], agree[name][o])
            cells.append(f"{agree[name][o]:.1e}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("| max | " + " | ".join(f"{worst[o]:.1e}" for o in OPS) + " |")
    bad = [o for o in OPS if worst[o] > 1e-6]
    lines.append("")
    lines.append(
        "All relative differences ≤ 1e-6."
        if not bad
        else "Relative difference > 1e-6 for: " + ", ".join(bad)
    )
    text = "\n".join(lines)
    print(text)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
