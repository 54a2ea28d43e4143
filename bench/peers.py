#!/usr/bin/env python3
"""The built-in SDP solver of lpvev against the native dense primal-dual
codes a specialist would pick: CSDP, SDPA and DSDP (Debian packages
`coinor-csdp`, `sdpa`, `dsdp`), one thread each, whole processes.

    bench/peers.py --lpvev BIN [--repeats N] [--out FILE] FILE...

For every repeat, for every file, the four solvers run one after the other
(interleaved, so that drift of the machine's speed hits them alike). Per
problem the table gives the median wall time of each process, its status
and objective in lpvev's convention, and the ratio peer / lpvev (> 1: the
peer is slower). Every solver is asked for the same accuracy: relative gap
and infeasibilities 1e-8 (CSDP's defaults; SDPA's epsilonStar and
epsilonDash through a parameter file; DSDP's -gaptol).

Conventions, mapped to lpvev's (the SDPA file's primal is min cᵀx with
Σ xᵢFᵢ − F₀ ⪰ 0, its dual max F₀•Y):

* CSDP prints the objective in the file's sign; exit 0 success, 1 "primal
  infeasible" (its primal is the file's dual: lpvev's dual_infeasible),
  2 "dual infeasible" (lpvev's primal_infeasible), 3 partial success
  (reduced accuracy).
* SDPA: `phase.value` pdOPT optimal, pdFEAS/pFEAS/dFEAS reduced accuracy,
  dUNBD or pINF_dFEAS primal infeasible, pUNBD or pFEAS_dINF dual
  infeasible; objValPrimal in the file's sign.
* DSDP maximises bᵀy, so its "DSDP Solution" is the negated objective;
  "Dual Infeasible" is lpvev's primal_infeasible, "Primal Infeasible"
  lpvev's dual_infeasible; "DSDP Converged." without either is optimal,
  another stop with a solution ("Terminated Due to Small Steps") reduced.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ONE_THREAD = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "GOTO_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "RAYON_NUM_THREADS": "1",
}

SDPA_PARAMS = """100      unsigned int maxIteration;
1.0E-8   double 0.0 < epsilonStar;
1.0E2    double 0.0 < lambdaStar;
2.0      double 1.0 < omegaStar;
-1.0E5   double lowerBound;
1.0E5    double upperBound;
0.1      double 0.0 <= betaStar <  1.0;
0.2      double 0.0 <= betaBar  <  1.0, betaStar <= betaBar;
0.9      double 0.0 < gammaStar  <  1.0;
1.0E-8   double 0.0 < epsilonDash;
%+8.3e   char*  xPrint   (default %+8.3e,   NOPRINT skips printout)
%+8.3e   char*  XPrint   (default %+8.3e,   NOPRINT skips printout)
%+8.3e   char*  YPrint   (default %+8.3e,   NOPRINT skips printout)
%+10.16e char*  infPrint (default %+10.16e, NOPRINT skips printout)
"""

METHODS = ["lpvev", "csdp", "sdpa", "dsdp"]


def parse_lpvev(p, _):
    if p.returncode != 0:
        return None, f"exit {p.returncode}"
    out = json.loads(p.stdout.strip().splitlines()[-1])
    status = out["status"]
    if status == "optimal" and out.get("reduced_accuracy"):
        status = "reduced"
    return (status, out.get("objective")), None


def parse_csdp(p, _):
    status = {0: "optimal", 1: "dual_infeasible", 2: "primal_infeasible", 3: "reduced"}.get(p.returncode)
    if status is None:
        return None, f"exit {p.returncode}"
    m = re.search(r"Primal objective value:\s*(\S+)", p.stdout)
    return (status, float(m.group(1)) if m else None), None


def parse_sdpa(p, out_path):
    try:
        text = open(out_path).read()
    except OSError:
        return None, f"exit {p.returncode}, no output file"
    m = re.search(r"phase\.value\s*=\s*(\S+)", text)
    if not m:
        return None, "no phase.value"
    phase = m.group(1)
    status = {
        "pdOPT": "optimal",
        "pdFEAS": "reduced",
        "pFEAS": "reduced",
        "dFEAS": "reduced",
        "dUNBD": "primal_infeasible",
        "pINF_dFEAS": "primal_infeasible",
        "pUNBD": "dual_infeasible",
        "pFEAS_dINF": "dual_infeasible",
    }.get(phase, f"sdpa:{phase}")
    m = re.search(r"objValPrimal\s*=\s*(\S+)", text)
    return (status, float(m.group(1)) if m else None), None


def parse_dsdp(p, _):
    text = p.stdout + p.stderr
    if "Dual Infeasible" in text:
        status = "primal_infeasible"
    elif "Primal Infeasible" in text:
        status = "dual_infeasible"
    elif "DSDP Converged." in text:
        status = "optimal"
    elif "DSDP Solution:" in text:
        # "DSDP Terminated Due to Small Steps" and the other early stops
        status = "reduced"
    else:
        return None, f"exit {p.returncode}, no solution"
    m = re.search(r"DSDP Solution:\s*(\S+)", text)
    return (status, -float(m.group(1)) if m else None), None


def commands(lpvev, f, work):
    sdpa_out = os.path.join(work, "sdpa.out")
    return {
        "lpvev": ([lpvev, "sdp", f, "--json"], None, parse_lpvev),
        "csdp": (["csdp", f], None, parse_csdp),
        "sdpa": (["sdpa", "-ds", f, "-o", sdpa_out, "-p", os.path.join(work, "param.sdpa")],
                 sdpa_out, parse_sdpa),
        "dsdp": (["dsdp5", f, "-gaptol", "1e-8"], None, parse_dsdp),
    }


def run_one(cmd, out_path, parse, timeout, env, cwd):
    if out_path and os.path.exists(out_path):
        os.remove(out_path)
    t0 = time.perf_counter()
    try:
        # In the scratch folder: DSDP writes a results file into its working directory.
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, cwd=cwd)
    except subprocess.TimeoutExpired:
        return None, None, f"timeout after {timeout} s"
    wall = time.perf_counter() - t0
    try:
        parsed, err = parse(p, out_path)
    except (ValueError, KeyError, IndexError) as e:
        return wall, None, f"unparsable output ({e})"
    return wall, parsed, err


def ms(v):
    if v is None:
        return "—"
    v *= 1000.0
    return f"{v:.0f}" if v >= 100 else f"{v:.1f}" if v >= 10 else f"{v:.2f}"


def ratio(a, b):
    if a is None or b in (None, 0):
        return "—"
    r = a / b
    return f"{r:.2f}" if r < 10 else f"{r:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lpvev", required=True, help="path of the lpvev binary")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--out")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    env = dict(os.environ, **ONE_THREAD)
    work = tempfile.mkdtemp(prefix="peers")
    args.files = [os.path.abspath(f) for f in args.files]
    args.lpvev = os.path.abspath(args.lpvev)
    with open(os.path.join(work, "param.sdpa"), "w") as f:
        f.write(SDPA_PARAMS)
    walls = {(f, m): [] for f in args.files for m in METHODS}
    results = {}
    errors = {}
    for rep in range(args.repeats + 1):  # the first round warms caches and is not counted
        for f in args.files:
            for m, (cmd, out_path, parse) in commands(args.lpvev, f, work).items():
                wall, parsed, err = run_one(cmd, out_path, parse, args.timeout, env, work)
                if err:
                    errors[(f, m)] = err
                    continue
                if rep > 0:
                    walls[(f, m)].append(wall)
                results[(f, m)] = parsed
        print(f"round {rep} done", file=sys.stderr)
    head = ("| problem | lpvev | CSDP | SDPA | DSDP | CSDP/lpvev | SDPA/lpvev | DSDP/lpvev "
            "| status lpvev / CSDP / SDPA / DSDP | objective lpvev / CSDP / SDPA / DSDP |")
    lines = [
        f"Medians of {args.repeats} interleaved runs (after one warm-up round), whole processes, "
        "milliseconds; ratios of medians (> 1: the peer is slower).",
        "",
        head,
        "|" + "---|" * 10,
    ]
    solved = ("optimal", "reduced")
    totals = {m: 0.0 for m in METHODS}
    counted = []
    for f in args.files:
        name = os.path.basename(f).removesuffix(".dat-s")
        med = {m: statistics.median(walls[(f, m)]) if walls[(f, m)] else None for m in METHODS}
        status = {m: (results.get((f, m)) or ("—",))[0] for m in METHODS}
        if all(med[m] is not None and status[m] in solved for m in METHODS):
            counted.append(name)
            for m in METHODS:
                totals[m] += med[m]
        stat = " / ".join(errors.get((f, m)) or status[m] for m in METHODS)
        objs = " / ".join(
            f"{results[(f, m)][1]:.7g}"
            if status[m] in solved and results[(f, m)][1] is not None else "—"
            for m in METHODS
        )
        lines.append(
            f"| {name} | {ms(med['lpvev'])} | {ms(med['csdp'])} | {ms(med['sdpa'])} | {ms(med['dsdp'])} "
            f"| {ratio(med['csdp'], med['lpvev'])} | {ratio(med['sdpa'], med['lpvev'])} "
            f"| {ratio(med['dsdp'], med['lpvev'])} | {stat} | {objs} |"
        )
    lines += [
        "",
        "Status `reduced`: the solver stopped short of its own accuracy test (lpvev's "
        "reduced-accuracy flag, CSDP's exit 3, SDPA's pdFEAS, a DSDP stop other than "
        "'Converged'); the objective is still shown.",
        "",
        f"Totals over the {len(counted)} problems every solver returned a solution for "
        f"({', '.join(counted)}): lpvev {ms(totals['lpvev'])}, CSDP {ms(totals['csdp'])} "
        f"({ratio(totals['csdp'], totals['lpvev'])}), SDPA {ms(totals['sdpa'])} "
        f"({ratio(totals['sdpa'], totals['lpvev'])}), DSDP {ms(totals['dsdp'])} "
        f"({ratio(totals['dsdp'], totals['lpvev'])}).",
    ]
    text = "\n".join(lines) + "\n"
    shutil.rmtree(work, ignore_errors=True)
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    main()
