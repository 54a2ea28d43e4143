#!/usr/bin/env bash
# Benchmark the built-in SDP solver against Clarabel (Rust, same binary),
# CVXPY + Clarabel and CVXOPT on the SDPLIB subset and on synthetic
# bounded-real-lemma LMIs; prints a markdown table of per-problem medians.
#
#   bench/run.sh [REPEATS] [PROBLEM ...]
#
# REPEATS defaults to 5; PROBLEM names default to the whole SDPLIB subset
# plus brl_n10 and brl_n20.  Needs libopenblas-dev and libgfortran-12-dev
# (for the clarabel feature) and the Python packages of
# bench/requirements.txt.  The table is also written to
# $RESULTS (default target/bench-results.md).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
repeats="${1:-5}"
shift || true

target="${CARGO_TARGET_DIR:-$root/target}"
cargo build --release -p lpvev --features clarabel --manifest-path "$root/Cargo.toml"
lpvev="$target/release/lpvev"

python="${PYTHON:-python3}"
"$python" -c "import cvxpy, clarabel, cvxopt, numpy, scipy" || {
    echo "missing Python packages: pip install -r bench/requirements.txt" >&2
    exit 1
}

lmi_dir="$(mktemp -d)"
trap 'rm -rf "$lmi_dir"' EXIT
"$python" "$here/compare.py" gen-lmi "$lmi_dir" >/dev/null

sdplib="$root/crates/sdp/tests/data/sdplib"
default=(truss1 truss3 truss4 hinf1 hinf2 hinf3 hinf4 hinf5 hinf6 hinf7 hinf8 hinf9
    control1 control2 theta1 mcp100 qap5 arch0 infp1 infp2 infd1 infd2 brl_n10 brl_n20)
names=("$@")
[ ${#names[@]} -gt 0 ] || names=("${default[@]}")
files=()
for n in "${names[@]}"; do
    if [ -f "$sdplib/$n.dat-s" ]; then
        files+=("$sdplib/$n.dat-s")
    elif [ -f "$lmi_dir/$n.dat-s" ]; then
        files+=("$lmi_dir/$n.dat-s")
    else
        echo "unknown problem $n" >&2
        exit 1
    fi
done

# Clarabel without chordal decomposition (Rust and CVXPY alike) did not finish
# arch0 in 300 s and peaked at 8.7 GB on the 161 x 161 block: not repeated here.
"$python" "$here/compare.py" run --lpvev "$lpvev" --repeats "$repeats" \
    --skip-on arch0:clarabel --skip-on arch0:cvxpy \
    ${COMPARE_ARGS:-} --out "${RESULTS:-$target/bench-results.md}" "${files[@]}"
