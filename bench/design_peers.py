#!/usr/bin/env python3
"""Every book example's `lpvev design`, end to end, and the same SDPs
solved by CVXPY + Clarabel.

    bench/design_peers.py [--repeats N] [--python PY] [EXAMPLE ...]

EXAMPLE names default to the book examples in `examples/` (ch1_observer,
ch1_state_feedback, ch2_…, ch7_…).  For every repeat, for every example:

1. `lpvev design examples/EXAMPLE.toml --json --dump-sdp DIR` runs once as
   a whole process: its wall time (process start-up included), the time
   the design spent inside lpvev's solver (`sdp.solver_seconds` of
   `--json`, `lpvev_lmi::record`), and the SDPs it solved, as the solver
   received them (DIR, SDPA files).
2. Each of those SDPA files is solved by CVXPY + Clarabel in a fresh
   Python process (`compare.py cvxpy`, the worker `bench/run.sh` uses:
   same tolerances 1e-8, chordal decomposition off), timed in process:
   the CVXPY model build and `solve` call (canonicalisation included), and
   Clarabel's own solve time.

Per example the table gives the medians over the repeats of: the design
end to end, lpvev's solver time within it, the sum over its SDPs of
CVXPY + Clarabel (build + solve) and of Clarabel's solve alone, and the
ratios against lpvev's solver time (> 1: lpvev faster).  Objectives are
compared too (the largest relative difference of cᵀx over the SDPs whose
both statuses are optimal), so that the two solved the same problems.

Python imports and process start-up are not counted on the CVXPY side;
they are on lpvev's end-to-end side, which is the whole command a user
runs.  Needs the packages of bench/requirements.txt.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

BOOK = [
    "ch1_observer",
    "ch1_state_feedback",
    "ch2_sliding_mode_observer",
    "ch3_finite_frequency_observer",
    "ch4_fault_detector",
    "ch5_output_feedback",
    "ch6_delayed_feedback",
    "ch7_input_constrained",
]


def run_json(cmd, env=None, may_fail=False):
    out = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if out.returncode != 0:
        if may_fail:
            return None
        sys.exit(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--python", default=os.environ.get("PYTHON", sys.executable))
    ap.add_argument("examples", nargs="*", default=BOOK)
    args = ap.parse_args()

    subprocess.run(["cargo", "build", "--release", "-p", "lpvev", "--manifest-path",
                    os.path.join(ROOT, "Cargo.toml")], check=True)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    lpvev = os.path.join(target, "release", "lpvev")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")

    rows = {e: dict(wall=[], solver=[], cvxpy=[], clarabel=[], solves=None, objective=0.0,
                    statuses=set()) for e in args.examples}
    with tempfile.TemporaryDirectory(prefix="lpvev-design-peers-") as work:
        for rep in range(args.repeats):
            for ex in args.examples:
                spec = os.path.join(ROOT, "examples", f"{ex}.toml")
                dump = os.path.join(work, f"{ex}-{rep}")
                design = os.path.join(work, f"{ex}-{rep}.json")
                t0 = time.perf_counter()
                summary = run_json([lpvev, "design", spec, "-o", design, "--json", "--quiet",
                                    "--dump-sdp", dump], env=env)
                wall = time.perf_counter() - t0
                r = rows[ex]
                r["wall"].append(wall)
                r["solver"].append(summary["sdp"]["solver_seconds"])
                index = json.load(open(os.path.join(dump, "solves.json")))
                r["solves"] = len(index)
                cvx = clar = 0.0
                for item in index:
                    w = run_json([args.python, os.path.join(HERE, "compare.py"), "cvxpy",
                                  os.path.join(dump, item["file"])], env=env, may_fail=True)
                    if w is None:
                        # CVXPY raises SolverError when Clarabel stops without
                        # a solution; counted, not timed.
                        r["statuses"].add(f"{item['status']}/solver_error")
                        r["failed"] = r.get("failed", 0) + 1
                        continue
                    cvx += w["build_seconds"] + w["solve_call_seconds"]
                    clar += w["solver_seconds"] or 0.0
                    r["statuses"].add(f"{item['status']}/{w['status']}")
                    a, b = item["primal_objective"], w["objective"]
                    if item["status"] == "optimal" and w["status"] == "optimal" and a is not None \
                            and b is not None:
                        r["objective"] = max(r["objective"],
                                             abs(a - b) / max(1.0, abs(a), abs(b)))
                r["cvxpy"].append(cvx)
                r["clarabel"].append(clar)
                print(f"repeat {rep + 1}: {ex}: design {wall:.3f} s, lpvev solver "
                      f"{r['solver'][-1]:.3f} s, CVXPY+Clarabel {cvx:.3f} s "
                      f"(Clarabel {clar:.3f} s), {len(index)} SDPs", file=sys.stderr)

    med = statistics.median
    print(f"repeats: {args.repeats}; medians over the repeats, seconds")
    print("| example | SDPs | `lpvev design` end to end | lpvev solver | CVXPY + Clarabel "
          "(build + solve) | Clarabel solve alone | CVXPY+Clarabel / lpvev solver | "
          "Clarabel / lpvev solver | max rel. diff. of cᵀx | statuses (lpvev/CVXPY) |")
    failed = any(rows[e].get("failed") for e in args.examples)
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for ex in args.examples:
        r = rows[ex]
        s, c, k = med(r["solver"]), med(r["cvxpy"]), med(r["clarabel"])
        print(f"| {ex} | {r['solves']} | {med(r['wall']):.3f} | {s:.3f} | {c:.3f} | {k:.3f} | "
              f"{c / s:.1f} | {k / s:.1f} | {r['objective']:.1e} | "
              f"{', '.join(sorted(r['statuses']))} |")
    if failed:
        print("\nCVXPY + Clarabel sums leave out the SDPs on which Clarabel failed "
              "(`solver_error`: CVXPY's SolverError), per repeat: "
              + ", ".join(f"{e} {rows[e]['failed'] // args.repeats}" for e in args.examples
                          if rows[e].get("failed")))


if __name__ == "__main__":
    main()
