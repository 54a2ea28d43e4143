#!/usr/bin/env python3
"""The exported C step against the exported Rust step of the same design.

    bench/c_steps.py [--rounds N] [--cc CC] [--keep DIR]

For the book examples whose online block `lpvev export` writes as a whole
step in both languages (chapter 1's observer and state feedback, chapter
2's sliding-mode observer, chapter 6's delayed feedback, chapter 7's
yaw-moment law), the script designs the example, exports
`--c design.h --rust design.rs`, and builds two drivers that make the same
calls on the same 64 recorded-looking input samples (speed, steering,
yaw rate, states; literal numbers written into both drivers, so both read
bit-identical inputs):

* C: the header's weights and step, `cc -O2 -ffp-contract=off` (the flags
  under which the header reproduces `lpvev-rt` bit for bit);
* Rust: the module's `eta` and the `lpvev-rt` block it constructs, built
  by cargo in release mode against this repository's `crates/rt`.

Each driver times its step the way `crates/rt/benches/floor.rs` does:
400 batches of 2000 calls after a warm-up, the least and the median time
per call over the batches, in ns (the least batch is the one the other
tenants of a shared machine disturbed least).  Both drivers also print a
checksum of every output, and the script stops if the two differ: they
must have done the same work.  The rounds alternate C and Rust, so drift
of the machine's speed hits both; the table gives per block the median
over the rounds of each side's least time and the ratio C / Rust.

Chapter 4's detector and chapter 5's controller are not in the table: the
C header carries their constants and gains only (the state propagation
at the ECU's period is left to the target, and chapter 5's Rust step
discretises the frozen controller by a matrix exponential at every step),
so there is no common step to time.
"""

import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = 64


def run(cmd, **kw):
    out = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if out.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{out.stdout}\n{out.stderr}")
    return out.stdout


def inputs(v_min, v_max):
    """64 samples (vx, delta, r, beta): a slow speed sweep inside the
    design range and steering/yaw-rate waves, like a recorded drive."""
    rows = []
    for k in range(SAMPLES):
        vx = v_min + (v_max - v_min) * (0.5 + 0.45 * math.sin(0.1 * k))
        delta = 0.03 * math.sin(0.3 * k)
        r = 0.2 * math.sin(0.3 * k + 0.5)
        beta = 0.01 * math.sin(0.3 * k + 1.0)
        rows.append((vx, delta, r, beta))
    return rows


def c_array(name, values):
    return f"static const double {name}[{SAMPLES}] = {{{', '.join(repr(v) for v in values)}}};\n"


def rust_array(name, values):
    return f"const {name}: [f64; {SAMPLES}] = [{', '.join(repr(v) for v in values)}];\n"


# Per block: the example, the speed range read from the module, the C call
# and the Rust call on sample `i` (vx, dl, r, b), each adding its outputs
# to `sum`.
CASES = {
    "ch1 observer (Euler, h = 1 ms)": dict(
        example="ch1_observer",
        c_state="double xhat[LPVEV_NX] = {0.0, 0.0}, eta[LPVEV_NV], nu[LPVEV_NY];",
        c_call="""
        double u[LPVEV_NU] = {100.0 * DL[i], DL[i]}, y[LPVEV_NY] = {R[i]};
        if (lpvev_weights(VX[i], eta) == 0 && lpvev_observer_step(xhat, eta, u, y, 1e-3, nu) == 0)
            sum += xhat[0] + xhat[1] + nu[0];""",
        rust_state="let mut obs = design::observer(1e-3).unwrap();",
        rust_call="""
        if let Ok(eta) = design::eta(VX[i]) {
            if let Ok(nu) = obs.step(&eta, &[100.0 * DL[i], DL[i]], &[R[i]]) {
                let x = obs.state();
                sum += x[0] + x[1] + nu[0];
            }
        }""",
    ),
    "ch2 sliding-mode observer (h = 1 ms)": dict(
        example="ch2_sliding_mode_observer",
        c_state="double xhat[LPVEV_NX] = {0.0, 0.0}, ey, kappa;",
        c_call="""
        if (lpvev_smo_update(xhat, VX[i], DL[i], R[i], 1e-3, &ey, &kappa) == 0)
            sum += xhat[0] + xhat[1] + ey + kappa;""",
        rust_state="let mut smo = design::observer(1e-3).unwrap();",
        rust_call="""
        if let Ok(eta) = design::eta(VX[i]) {
            if let Ok(s) = smo.step(&eta, &[DL[i]], &[R[i]]) {
                let x = smo.state();
                sum += x[0] + x[1] + s.innovation[0] + s.kappa;
            }
        }""",
    ),
    "ch1 state feedback": dict(
        example="ch1_state_feedback",
        c_state="double eta[LPVEV_NV], mz; int sat;",
        c_call="""
        double z[LPVEV_NX] = {B[i], R[i]};
        if (lpvev_weights(VX[i], eta) == 0 && lpvev_feedback_step(eta, z, -3000.0, 3000.0, &mz, &sat) == 0)
            sum += mz + sat;""",
        rust_state="let fb = design::feedback(3000.0).unwrap();",
        rust_call="""
        if let Ok(eta) = design::eta(VX[i]) {
            if let Ok(c) = fb.step(&eta, &[B[i], R[i]]) {
                sum += c.u[0] + f64::from(u8::from(c.saturated));
            }
        }""",
    ),
    "ch6 delayed feedback": dict(
        example="ch6_delayed_feedback",
        c_state="double delta; int sat;",
        c_call="""
        double x[LPVEV_NX] = {B[i], R[i], DL[i], 10.0 * B[i]};
        if (lpvev_feedback_step(x, &delta, &sat) == 0)
            sum += delta + sat;""",
        rust_state="let fb = design::feedback().unwrap();",
        rust_call="""
        if let Ok(c) = fb.step(&[1.0], &[B[i], R[i], DL[i], 10.0 * B[i]]) {
            sum += c.u[0] + f64::from(u8::from(c.saturated));
        }""",
    ),
    "ch7 yaw-moment law": dict(
        example="ch7_input_constrained",
        c_state="double mz; int sat;",
        c_call="""
        double xi[LPVEV_NX] = {R[i] - 0.1, B[i]};
        if (lpvev_yaw_moment(VX[i], xi, &mz, &sat) == 0)
            sum += mz + sat;""",
        rust_state="let fb = design::feedback().unwrap();",
        rust_call="""
        if let Ok(eta) = design::eta(VX[i]) {
            if let Ok(c) = fb.step(&eta, &[R[i] - 0.1, B[i]]) {
                sum += design::fade(VX[i]) * c.u[0] + f64::from(u8::from(c.saturated));
            }
        }""",
    ),
}

C_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "design.h"
%(arrays)s
static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}
static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
int main(void) {
    %(state)s
    double sum = 0.0, per[400];
    unsigned i = 0;
    long n, b;
    /* warm-up; the checksum covers every call, the same calls as the Rust driver's */
    for (n = 0; n < 40000; ++n, i = (i + 1) & 63) {%(call)s
        __asm__ volatile("" : : "r"(&sum) : "memory");
    }
    for (b = 0; b < 400; ++b) {
        double t = now_ns();
        for (n = 0; n < 2000; ++n, i = (i + 1) & 63) {%(call)s
            __asm__ volatile("" : : "r"(&sum) : "memory");
        }
        per[b] = (now_ns() - t) / 2000.0;
    }
    qsort(per, 400, sizeof per[0], cmp);
    printf("%%.4f %%.4f %%.17g\n", per[0], per[200], sum);
    return 0;
}
"""

RUST_DRIVER = r"""
#![allow(dead_code, clippy::all)]
#[path = "../../%(example)s.rs"]
mod design;
use std::hint::black_box as bb;
// Inputs are read from the tables by a running index, as the C driver does.
use std::time::Instant;
%(arrays)s
fn main() {
    %(state)s
    let mut sum = 0.0f64;
    let mut i = 0usize;
    for _ in 0..40000 {%(call)s
        sum = bb(sum);
        i = (i + 1) & 63;
    }
    let mut per = [0.0f64; 400];
    for p in per.iter_mut() {
        let t = Instant::now();
        for _ in 0..2000 {%(call)s
            sum = bb(sum);
            i = (i + 1) & 63;
        }
        *p = t.elapsed().as_nanos() as f64 / 2000.0;
    }
    per.sort_by(f64::total_cmp);
    println!("{:.4} {:.4} {:?}", per[0], per[200], sum);
}
"""


def speed_range(module):
    vals = {}
    for line in open(module):
        for name in ("V_MIN", "V_MAX"):
            if line.startswith(f"pub const {name}: f64 = "):
                vals[name] = float(line.split("=")[1].strip().rstrip(";"))
    return vals["V_MIN"], vals["V_MAX"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--cc", default=os.environ.get("CC", "cc"))
    ap.add_argument("--keep", help="build in this directory and keep it")
    args = ap.parse_args()

    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    run(["cargo", "build", "--release", "-p", "lpvev", "--manifest-path",
         os.path.join(ROOT, "Cargo.toml")])
    lpvev = os.path.join(target, "release", "lpvev")
    work = args.keep or tempfile.mkdtemp(prefix="lpvev-c-steps-")
    os.makedirs(os.path.join(work, "src", "bin"), exist_ok=True)

    bins = []
    for n, (name, case) in enumerate(CASES.items()):
        ex = case["example"]
        design = os.path.join(work, f"{ex}.json")
        if not os.path.exists(design):
            run([lpvev, "design", os.path.join(ROOT, "examples", f"{ex}.toml"),
                 "-o", design, "--quiet"])
        header, module = os.path.join(work, f"{ex}.h"), os.path.join(work, f"{ex}.rs")
        for f in (header, module):
            if os.path.exists(f):
                os.remove(f)
        run([lpvev, "export", design, "--c", header, "--rust", module])
        v_min, v_max = speed_range(module)
        rows = inputs(v_min, v_max)
        cols = {k: [r[j] for r in rows] for j, k in enumerate(("VX", "DL", "R", "B"))}
        cdir = os.path.join(work, f"c{n}")
        os.makedirs(cdir, exist_ok=True)
        shutil.copy(header, os.path.join(cdir, "design.h"))
        with open(os.path.join(cdir, "driver.c"), "w") as f:
            f.write(C_DRIVER % dict(arrays="".join(c_array(k, v) for k, v in cols.items()),
                                    state=case["c_state"], call=case["c_call"]))
        cexe = os.path.join(cdir, "driver")
        run([args.cc, "-std=c99", "-O2", "-ffp-contract=off", "-o", cexe,
             os.path.join(cdir, "driver.c"), "-lm"])
        with open(os.path.join(work, "src", "bin", f"b{n}.rs"), "w") as f:
            f.write(RUST_DRIVER % dict(example=ex,
                                       arrays="".join(rust_array(k, v) for k, v in cols.items()),
                                       state=case["rust_state"], call=case["rust_call"]))
        bins.append((name, cexe, f"b{n}"))

    with open(os.path.join(work, "Cargo.toml"), "w") as f:
        rt = os.path.join(ROOT, "crates", "rt")
        f.write(f"""[package]
name = "lpvev-c-steps"
version = "0.0.0"
edition = "2021"
publish = false

[dependencies]
lpvev-rt = {{ path = "{rt}" }}

[profile.release]
debug = false

[workspace]
""")
    rust_target = os.path.join(work, "target")
    run(["cargo", "build", "--release", "--quiet", "--manifest-path",
         os.path.join(work, "Cargo.toml"), "--target-dir", rust_target])

    results = {name: {"c": [], "rust": []} for name, _, _ in bins}
    for _ in range(args.rounds):
        for name, cexe, rbin in bins:
            c = run([cexe]).split()
            r = run([os.path.join(rust_target, "release", rbin)]).split()
            if float(c[2]) != float(r[2]):
                sys.exit(f"{name}: the C and Rust checksums differ ({c[2]} vs {r[2]})")
            results[name]["c"].append(float(c[0]))
            results[name]["rust"].append(float(r[0]))

    print(f"rounds: {args.rounds}; per round and side the least of 400 batches of 2000 calls")
    print("| step | C, median of least [ns] | Rust, median of least [ns] | C / Rust | outputs |")
    print("|---|---:|---:|---:|---|")
    for name, _, _ in bins:
        c = statistics.median(results[name]["c"])
        r = statistics.median(results[name]["rust"])
        print(f"| {name} | {c:.1f} | {r:.1f} | {c / r:.2f} | identical |")
    if not args.keep:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
