#!/usr/bin/env python3
"""Benchmark the lpvev built-in SDP solver against Clarabel (Rust, same
binary), CVXPY + Clarabel and CVXOPT on SDPA files.

Subcommands
-----------
gen-lmi DIR
    Write the synthetic bounded-real-lemma LMIs brl_n10.dat-s and
    brl_n20.dat-s to DIR (the same instances as the criterion bench
    crates/sdp/benches/sdplib.rs builds: same SplitMix64 stream).
cvxpy FILE / cvxopt FILE
    Worker: parse FILE, solve it, print one JSON line (run in a fresh
    process so that the driver can time the whole process).
run --lpvev BIN [--repeats N] [--out FILE] FILE...
    Driver: for every repeat, for every file, run the four methods one
    after the other (interleaved, so that drift of the machine's speed hits
    every method alike) and print a markdown table of per-problem medians.

Every solver gets the same tolerances: relative and absolute gap 1e-8,
feasibility 1e-8; Clarabel (both) with chordal decomposition off.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

TOL = 1e-8

# --------------------------------------------------------------------------
# SDPA sparse format
# --------------------------------------------------------------------------


def read_sdpa(path):
    """Parse an SDPA sparse file: returns (c, blocks, entries) where blocks
    are signed sizes and entries are (matrix, block, row, col, value),
    0-based block/row/col, upper or lower triangle as written."""
    with open(path) as f:
        lines = f.read().splitlines()
    seps = str.maketrans({ch: " " for ch in "{}(),"})
    i = 0
    while lines[i].lstrip().startswith(('"', "*")) or not lines[i].strip():
        i += 1
    header = []

    def numbers_of(line):
        out = []
        for tok in line.translate(seps).split():
            try:
                out.append(float(tok))
            except ValueError:
                break
        return out

    m = int(numbers_of(lines[i])[0])
    i += 1
    nblocks = int(numbers_of(lines[i])[0])
    i += 1
    while len(header) < nblocks + m:
        header.extend(numbers_of(lines[i]))
        i += 1
    blocks = [int(v) for v in header[:nblocks]]
    c = header[nblocks:nblocks + m]
    entries = []
    for line in lines[i:]:
        tok = line.translate(seps).split()
        if len(tok) < 5:
            continue
        entries.append((int(tok[0]), int(tok[1]) - 1, int(tok[2]) - 1,
                        int(tok[3]) - 1, float(tok[4])))
    return c, blocks, entries


def assemble(c, blocks, entries):
    """Per block k: the dense-column sparse matrix A_k (n_k² × m, column i is
    vec Fᵢ of block k, full symmetric, column-major) and vec F₀ of block k;
    diagonal blocks give n_k × m and n_k."""
    import numpy as np
    import scipy.sparse as sp

    m = len(c)
    rows = [[] for _ in blocks]
    cols = [[] for _ in blocks]
    vals = [[] for _ in blocks]
    f0 = [np.zeros(abs(b) ** 2 if b > 0 else -b) for b in blocks]
    for mat, k, r, s, v in entries:
        n = blocks[k]
        if n > 0:
            idx = [r + s * n] if r == s else [r + s * n, s + r * n]
        else:
            idx = [r]
        for p in idx:
            if mat == 0:
                f0[k][p] += v
            else:
                rows[k].append(p)
                cols[k].append(mat - 1)
                vals[k].append(v)
    a = []
    for k, b in enumerate(blocks):
        size = b * b if b > 0 else -b
        a.append(sp.csc_matrix((vals[k], (rows[k], cols[k])), shape=(size, m)))
    return a, f0


def write_sdpa(path, c, blocks, entries, comment):
    with open(path, "w") as f:
        f.write(f'"{comment}\n{len(c)}\n{len(blocks)}\n')
        f.write(" ".join(str(b) for b in blocks) + "\n")
        f.write(" ".join(repr(v) for v in c) + "\n")
        for mat, k, r, s, v in entries:
            f.write(f"{mat} {k + 1} {r + 1} {s + 1} {v!r}\n")


# --------------------------------------------------------------------------
# Synthetic bounded-real-lemma LMI (mirror of crates/sdp/benches/sdplib.rs)
# --------------------------------------------------------------------------

BRL_SIZES = [(10, 2, 2, 4), (20, 10, 10, 4)]
BRL_SEED = 2024
MASK = (1 << 64) - 1


class SplitMix64:
    def __init__(self, seed):
        self.state = seed & MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next_u64() >> 11) * (2.0 / float(1 << 53)) - 1.0

    def matrix(self, rows, cols):
        return [[self.uniform() for _ in range(cols)] for _ in range(rows)]


def bounded_real_lmi(n, nw, nz, vertices, seed):
    """Minimise γ s.t. P ⪰ 0 and, at each vertex,
    [AᵀP+PA, PB, Cᵀ; BᵀP, −γI, Dᵀ; C, D, −γI] ⪯ 0, in SDPA form
    (variables γ, then p_ij for i ≤ j row by row; F = −LMI)."""
    rng = SplitMix64(seed)
    order = n + nw + nz
    m = 1 + n * (n + 1) // 2
    blocks = [order] * vertices + [n]
    c = [0.0] * m
    c[0] = 1.0
    acc = {}

    def add(mat, blk, i, j, v):
        if v != 0.0 and i <= j:
            key = (mat, blk, i, j)
            acc[key] = acc.get(key, 0.0) + v

    for v in range(vertices):
        k = rng.matrix(n, n)
        g = rng.matrix(n, n)
        b = rng.matrix(n, nw)
        cz = rng.matrix(nz, n)
        d = rng.matrix(nz, nw)
        a = [[0.5 * (k[i][j] - k[j][i])
              - sum(g[i][l] * g[j][l] for l in range(n)) / n
              - (0.5 if i == j else 0.0) for j in range(n)] for i in range(n)]
        for r in range(nz):
            for col in range(n):
                add(0, v, col, n + nw + r, cz[r][col])
            for col in range(nw):
                add(0, v, n + col, n + nw + r, 0.1 * d[r][col])
        for i in range(n, order):
            add(1, v, i, i, 1.0)
        var = 2
        for i in range(n):
            for j in range(i, n):
                def e(r, s):
                    return 1.0 if (r == i and s == j) or (r == j and s == i) else 0.0
                div = 2.0 if i == j else 1.0
                for r in range(n):
                    for s in range(r, n):
                        val = sum(a[l][r] * e(l, s) + e(r, l) * a[l][s] for l in (i, j)) / div
                        add(var, v, r, s, -val)
                    for s in range(nw):
                        val = sum(e(r, l) * b[l][s] for l in (i, j)) / div
                        add(var, v, r, n + s, -val)
                var += 1
    var = 2
    for i in range(n):
        for j in range(i, n):
            add(var, vertices, i, j, 1.0)
            var += 1
    entries = [(mat, blk, i, j, val) for (mat, blk, i, j), val in sorted(acc.items()) if val != 0.0]
    return c, blocks, entries


def gen_lmi(outdir):
    os.makedirs(outdir, exist_ok=True)
    paths = []
    for n, nw, nz, vertices in BRL_SIZES:
        c, blocks, entries = bounded_real_lmi(n, nw, nz, vertices, BRL_SEED)
        path = os.path.join(outdir, f"brl_n{n}.dat-s")
        write_sdpa(path, c, blocks, entries,
                   f"bounded real lemma, n={n}, nw={nw}, nz={nz}, {vertices} vertices, seed {BRL_SEED}")
        paths.append(path)
    return paths


# --------------------------------------------------------------------------
# Workers
# --------------------------------------------------------------------------


def worker_cvxpy(path):
    t0 = time.perf_counter()
    import warnings

    import cvxpy as cp
    import numpy as np

    warnings.filterwarnings("ignore")
    t_import = time.perf_counter()
    c, blocks, entries = read_sdpa(path)
    a, f0 = assemble(c, blocks, entries)
    t_parse = time.perf_counter()
    x = cp.Variable(len(c))
    cons = []
    for k, b in enumerate(blocks):
        if b > 0:
            # Σᵢ xᵢ Fᵢ − F₀ with sparse Fᵢ: CVXPY keeps sparse constants
            # sparse (a reshaped A x makes it build dense tensors: 9 GB on arch0).
            ak = a[k].tocsc()
            terms = [x[i] * ak[:, i].reshape((b, b), order="F").tocsc()
                     for i in range(len(c)) if ak.indptr[i + 1] > ak.indptr[i]]
            cons.append(cp.sum(terms) - f0[k].reshape((b, b), order="F") >> 0)
        else:
            cons.append(a[k] @ x - f0[k] >= 0)
    prob = cp.Problem(cp.Minimize(np.array(c) @ x), cons)
    t_build = time.perf_counter()
    prob.solve(solver=cp.CLARABEL, verbose=False, tol_gap_abs=TOL, tol_gap_rel=TOL,
               tol_feas=TOL, tol_infeas_abs=TOL, tol_infeas_rel=TOL,
               chordal_decomposition_enable=False)
    t_end = time.perf_counter()
    stats = prob.solver_stats
    print(json.dumps({
        "status": prob.status,
        "objective": float(prob.value) if prob.value is not None and abs(prob.value) < float("inf") else None,
        "iterations": stats.num_iters,
        "solver_seconds": stats.solve_time,
        "in_process_seconds": t_end - t_import,
        "import_seconds": t_import - t0,
        "parse_seconds": t_parse - t_import,
        "build_seconds": t_build - t_parse,
        "solve_call_seconds": t_end - t_build,
    }))


def worker_cvxopt(path):
    import numpy as np
    from cvxopt import matrix, solvers, spmatrix

    c, blocks, entries = read_sdpa(path)
    a, f0 = assemble(c, blocks, entries)

    def cvx_sparse(mat):
        coo = mat.tocoo()
        return spmatrix(coo.data.tolist(), coo.row.tolist(), coo.col.tolist(), mat.shape)

    # cvxopt: h − G x ⪰ 0, so G = −[vec Fᵢ], h = −F₀.
    gs, hs, gl, hl = [], [], [], []
    for k, b in enumerate(blocks):
        if b > 0:
            gs.append(cvx_sparse(-a[k]))
            hs.append(matrix(-f0[k].reshape((b, b), order="F")))
        else:
            gl.append(-a[k].toarray())
            hl.append(-f0[k])
    kw = {}
    if gl:
        import scipy.sparse as sp
        kw["Gl"] = cvx_sparse(sp.csc_matrix(np.vstack(gl)))
        kw["hl"] = matrix(np.concatenate(hl))
    solvers.options.update({"show_progress": False, "abstol": TOL, "reltol": TOL,
                            "feastol": TOL, "maxiters": 100})
    t0 = time.perf_counter()
    sol = solvers.sdp(matrix(np.array(c, dtype=float)), Gs=gs, hs=hs, **kw)
    t1 = time.perf_counter()
    print(json.dumps({
        "status": sol["status"],
        "objective": sol["primal objective"],
        "iterations": sol["iterations"],
        "solver_seconds": t1 - t0,
    }))


# --------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------


def timed(cmd, timeout):
    """Runs cmd; returns (wall seconds of the whole process, parsed JSON of
    its last stdout line or None, error text or None)."""
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, None, f"timeout after {timeout} s"
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        tail = (p.stderr.strip().splitlines() or ["(no stderr)"])[-1]
        return wall, None, f"exit {p.returncode}: {tail[:120]}"
    try:
        return wall, json.loads(p.stdout.strip().splitlines()[-1]), None
    except (ValueError, IndexError):
        return wall, None, "unparsable output"


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def ms(v):
    """Seconds as milliseconds with three significant figures or so."""
    if v is None:
        return "—"
    v *= 1000.0
    return f"{v:.0f}" if v >= 100 else f"{v:.1f}" if v >= 10 else f"{v:.2f}"


def short_error(err):
    """'exit 1: cvxpy.error.SolverError: Solver ...' -> 'exit 1: SolverError'."""
    parts = err.split(":")
    if len(parts) < 2:
        return err
    return f"{parts[0]}: {parts[1].strip().split('.')[-1]}"


def ratio(a, b):
    if a is None or b in (None, 0):
        return "—"
    r = a / b
    return f"{r:.2f}" if r < 10 else f"{r:.1f}" if r < 100 else f"{r:.0f}"


METHODS = ["builtin", "clarabel", "cvxpy", "cvxopt"]


def run(args):
    here = os.path.abspath(__file__)
    py = sys.executable
    commands = {
        "builtin": lambda f: [args.lpvev, "sdp", f, "--json", "--backend", "builtin"],
        "clarabel": lambda f: [args.lpvev, "sdp", f, "--json", "--backend", "clarabel"],
        "cvxpy": lambda f: [py, here, "cvxpy", f],
        "cvxopt": lambda f: [py, here, "cvxopt", f],
    }
    names = [os.path.basename(f).replace(".dat-s", "") for f in args.files]
    res = {(n, meth): [] for n in names for meth in METHODS}
    errors = {}
    for rep in range(args.repeats):
        for name, f in zip(names, args.files):
            for meth in METHODS:
                if meth in args.skip or f"{name}:{meth}" in args.skip_on:
                    continue
                wall, out, err = timed(commands[meth](f), args.timeout)
                if err:
                    errors.setdefault((name, meth), err)
                res[(name, meth)].append((wall, out))
                print(f"[{rep + 1}/{args.repeats}] {name:>9} {meth:>8}: "
                      f"{'—' if wall is None else f'{wall:.3f}'} s {'' if out is None else out.get('status')} {err or ''}",
                      file=sys.stderr, flush=True)

    def med(name, meth, key):
        return median([o.get(key) if o else None for _, o in res[(name, meth)]])

    def med_wall(name, meth):
        return median([w if o else None for w, o in res[(name, meth)]])

    def last(name, meth, key):
        outs = [o for _, o in res[(name, meth)] if o]
        return outs[-1].get(key) if outs else None

    cols = ["b", "c", "pe", "pi", "ps", "o", "be"]
    rows = {}
    for name in names:
        rows[name] = dict(zip(cols, [
            med(name, "builtin", "solve_seconds"),
            med(name, "clarabel", "solve_seconds"),
            med_wall(name, "cvxpy"),
            med(name, "cvxpy", "in_process_seconds"),
            med(name, "cvxpy", "solver_seconds"),
            med(name, "cvxopt", "solver_seconds"),
            med_wall(name, "builtin"),
        ]))

    def iters(name, meth):
        v = med(name, meth, "iterations")
        return "—" if v is None else f"{v:g}"

    lines = []
    lines.append("Times are medians in milliseconds; ratios are ratios of medians "
                 "(> 1: the other method is slower than the built-in solver).")
    lines.append("")
    lines.append("| problem | builtin it | builtin solve | Clarabel it | Clarabel solve "
                 "| Clarabel/builtin | CVXPY+Clarabel process | CVXPY in-process "
                 "| CVXPY solver | CVXPY/builtin process | CVXPY solver/builtin solve "
                 "| CVXOPT solve | CVXOPT/builtin | builtin process |")
    lines.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in names:
        r = rows[name]
        lines.append(
            f"| {name} | {iters(name, 'builtin')} | {ms(r['b'])} "
            f"| {iters(name, 'clarabel')} | {ms(r['c'])} | {ratio(r['c'], r['b'])} "
            f"| {ms(r['pe'])} | {ms(r['pi'])} | {ms(r['ps'])} | {ratio(r['pe'], r['be'])} "
            f"| {ratio(r['ps'], r['b'])} | {ms(r['o'])} | {ratio(r['o'], r['b'])} | {ms(r['be'])} |")
    measured = [c for c in cols if any(rows[n][c] is not None for n in names)]
    common = [n for n in names if all(rows[n][c] is not None for c in measured)]
    tot = {c: sum(rows[n][c] for n in common) if common else None for c in measured}
    for c in cols:
        tot.setdefault(c, None)
    lines.append(
        f"| **total ({len(common)} of {len(names)})** | | {ms(tot['b'])} | | {ms(tot['c'])} "
        f"| {ratio(tot['c'], tot['b'])} | {ms(tot['pe'])} | {ms(tot['pi'])} | {ms(tot['ps'])} "
        f"| {ratio(tot['pe'], tot['be'])} | {ratio(tot['ps'], tot['b'])} | {ms(tot['o'])} "
        f"| {ratio(tot['o'], tot['b'])} | {ms(tot['be'])} |")
    left_out = [n for n in names if n not in common]
    lines.append("")
    lines.append(f"Totals are sums of medians over the {len(common)} problems on which every "
                 "method measured returned"
                 + (f" (left out: {', '.join(left_out)})." if left_out else "."))
    lines.append("")
    lines.append("Status and objective (last run) per method:")
    lines.append("")
    lines.append("| problem | builtin | Clarabel (Rust) | CVXPY + Clarabel | CVXOPT |")
    lines.append("|---|---|---|---|---|")
    for name in names:
        cells = []
        for meth in METHODS:
            st = last(name, meth, "status")
            obj = last(name, meth, "objective")
            if st is None:
                skipped = meth in args.skip or f"{name}:{meth}" in args.skip_on
                cells.append(short_error(errors.get((name, meth), "skipped" if skipped else "—")))
            else:
                cells.append(f"{st} {obj:.8g}" if isinstance(obj, (int, float)) else str(st))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    table = "\n".join(lines)
    print(table)
    if args.out:
        with open(args.out, "w") as f:
            f.write(table + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gen-lmi")
    g.add_argument("dir")
    for name in ("cvxpy", "cvxopt"):
        w = sub.add_parser(name)
        w.add_argument("file")
    r = sub.add_parser("run")
    r.add_argument("--lpvev", required=True, help="path of the lpvev binary (built with --features clarabel)")
    r.add_argument("--repeats", type=int, default=5)
    r.add_argument("--timeout", type=float, default=600.0, help="seconds per single run")
    r.add_argument("--skip", action="append", default=[], choices=METHODS)
    r.add_argument("--skip-on", action="append", default=[], metavar="PROBLEM:METHOD",
                   help="do not run METHOD on PROBLEM (e.g. arch0:clarabel)")
    r.add_argument("--out")
    r.add_argument("files", nargs="+")
    args = ap.parse_args()
    if args.cmd == "gen-lmi":
        for p in gen_lmi(args.dir):
            print(p)
    elif args.cmd == "cvxpy":
        worker_cvxpy(args.file)
    elif args.cmd == "cvxopt":
        worker_cvxopt(args.file)
    else:
        if args.repeats < 1:
            ap.error("--repeats must be at least 1")
        run(args)


if __name__ == "__main__":
    main()
