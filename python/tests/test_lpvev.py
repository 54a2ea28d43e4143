"""The Python package against the command line it wraps (the same γ*, the
same design file bytes, the same runs and messages), against published
optima and hand-derived norms, and against python-control's own analysis
of the systems it returns."""

import json
import math
import tomllib

import numpy as np
import pytest

import lpvev


def cli_design(cli, spec, out):
    p = cli("design", spec, "-o", out, "--json", "--quiet")
    return json.loads(p.stdout)


@pytest.mark.parametrize(
    "spec",
    ["ch1_observer.toml", "ch1_state_feedback.toml", "ch5_output_feedback.toml"],
)
def test_gamma_and_design_file_equal_the_command_line(root, cli, tmp_path, spec):
    path = root / "examples" / spec
    d = lpvev.design(path)
    out = tmp_path / "cli.json"
    summary = cli_design(cli, path, out)
    assert d.gamma == summary["gamma"]  # exactly: the same code and the same bits
    assert d.certified is True and summary["certified"] is True
    assert d.recipe == summary["recipe"]
    d.save(tmp_path / "py.json")
    assert (tmp_path / "py.json").read_bytes() == out.read_bytes()
    loaded = lpvev.load(out)
    assert loaded.gamma == d.gamma and loaded.json == d.json


def test_a_dict_spec_is_the_file_it_stands_for(root):
    path = root / "examples" / "ch1_observer.toml"
    with open(path, "rb") as f:
        spec = tomllib.load(f)
    assert lpvev.design(spec).json == lpvev.design(path).json


def test_vertex_gains_and_scheduling(root):
    d = lpvev.design(root / "examples" / "ch1_observer.toml")
    s = d.scheduling
    assert s["v_min_mps"] < s["v_max_mps"]
    gains = d.vertex_gains
    assert len(gains) == len(d.to_dict()["vertices"]) >= 2
    for g in gains:
        assert isinstance(g, np.ndarray) and g.shape == (2, 1)  # L_j: 2 states, the yaw rate
        assert np.all(np.isfinite(g))


def sigma_max(sys, w):
    a, b, c, d = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    n = a.shape[0]
    return max(
        np.linalg.svd(c @ np.linalg.solve(1j * x * np.eye(n) - a, b) + d, compute_uv=False)[0] for x in w
    )


@pytest.mark.parametrize(
    "spec, band",
    [
        ("ch1_observer.toml", None),
        ("ch1_state_feedback.toml", None),
        ("ch2_sliding_mode_observer.toml", None),
        # γ* bounds the peak over the band [0, ω̄] of these two: 0.4 Hz, 0.5 Hz.
        ("ch3_finite_frequency_observer.toml", 0.8 * np.pi),
        ("ch4_fault_detector.toml", np.pi),
        ("ch5_output_feedback.toml", None),
        ("ch7_input_constrained.toml", None),
    ],
)
def test_to_control_is_a_loop_bounded_by_gamma(root, spec, band):
    # python-control's poles and a dense σ̄ sweep (independent of lpvev's
    # Hamiltonian bisection) against γ*, and the design's own tightness.
    control = pytest.importorskip("control")
    d = lpvev.design(root / "examples" / spec)
    s = d.scheduling
    if band is None:
        w = np.concatenate(([0.0], np.logspace(-2, 4, 600)))
    else:
        w = np.linspace(0.0, band, 2001)
    peaks = []
    for vx in np.linspace(s["v_min_mps"], s["v_max_mps"], 9):
        sys = d.to_control(vx)
        assert isinstance(sys, control.StateSpace)
        assert np.all(np.real(control.poles(sys)) < 0)
        peaks.append(sigma_max(sys, w))
    assert max(peaks) <= d.gamma * (1 + 1e-6)
    # γ*/peak on this coarse grid is at least the design's ratio over 401 speeds.
    ratio = d.summary["gamma_over_true_peak"]
    assert d.gamma / max(peaks) >= ratio * (1 - 1e-3)
    # ... and the loop is the one that sweep measured (a zero or wrong
    # system would give another ratio): the grid includes both ends.
    assert d.gamma / max(peaks) <= ratio * 1.02, (d.gamma / max(peaks), ratio)
    with pytest.raises(lpvev.InputError, match="outside the design's scheduling range"):
        d.to_control(s["v_max_mps"] + 1.0)
    f = d.frozen_loop(s["v_min_mps"])
    assert f["what"] and f["gamma"] == d.gamma and f["vx"] == s["v_min_mps"]
    assert len(f["states"]) == f["a"].shape[0] and len(f["inputs"]) == f["b"].shape[1]
    np.testing.assert_array_equal(f["b"], d.frozen(s["v_min_mps"])[1])
    a, b, c, dd = d.frozen(s["v_min_mps"])
    np.testing.assert_array_equal(a, d.to_control(s["v_min_mps"]).A)


def test_to_control_of_a_delayed_feedback_is_delay_free_at_its_design_speed(root):
    # γ* covers every delay τ ≤ τ_max, τ = 0 among them, at the design speed
    # (the middle of the range) only.
    control = pytest.importorskip("control")
    d = lpvev.design(root / "examples" / "ch6_delayed_feedback.toml")
    s = d.scheduling
    mid = 0.5 * (s["v_min_mps"] + s["v_max_mps"])
    sys = d.to_control(mid)
    assert np.all(np.real(control.poles(sys)) < 0)
    w = np.concatenate(([0.0], np.logspace(-2, 4, 600)))
    peak = sigma_max(sys, w)
    assert peak <= d.gamma * (1 + 1e-6)
    assert d.gamma / peak >= d.summary["gamma_over_true_peak"] * (1 - 1e-3)
    with pytest.raises(lpvev.InputError, match="design speed"):
        d.to_control(s["v_min_mps"])


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f if line.strip()]
    return header, np.array(rows)


def test_simulate_and_replay_equal_the_command_line(root, cli, tmp_path):
    design = tmp_path / "obs.json"
    cli_design(cli, root / "examples" / "ch1_observer.toml", design)
    scenario = root / "examples" / "scenario_sine.toml"
    cli("simulate", scenario, "--design", design, "-o", tmp_path / "sim", "--quiet")
    run = lpvev.simulate(scenario, design, as_frame=False)
    header, data = read_csv(tmp_path / "sim" / "trace.csv")
    assert run.columns == header
    np.testing.assert_allclose(run.data, data, rtol=1e-12, atol=1e-15)
    metrics = json.loads((tmp_path / "sim" / "metrics.json").read_text())
    assert run.metrics == metrics
    table, m = run
    assert set(table) == set(header) and m is run.metrics
    assert run["beta_hat_rad"].shape == (data.shape[0],)

    columns = root / "examples" / "replay_columns.toml"
    log = tmp_path / "sim" / "trace.csv"
    cli("replay", log, "--design", design, "--map", columns, "-o", tmp_path / "rp", "--quiet")
    rp = lpvev.replay(log, lpvev.load(design), columns, as_frame=False)
    header, data = read_csv(tmp_path / "rp" / "replay.csv")
    assert rp.columns == header
    np.testing.assert_allclose(rp.data, data, rtol=1e-12, atol=1e-15)
    assert rp.metrics == json.loads((tmp_path / "rp" / "metrics.json").read_text())
    with open(columns, "rb") as f:
        as_dict = lpvev.replay(log, design, tomllib.load(f), as_frame=False)
    np.testing.assert_array_equal(as_dict.data, rp.data)


def test_a_dataframe_when_pandas_is_installed(root, tmp_path):
    pd = pytest.importorskip("pandas")
    d = lpvev.design(root / "examples" / "ch1_observer.toml")
    run = lpvev.simulate(root / "examples" / "scenario_sine.toml", d)
    assert isinstance(run.table, pd.DataFrame)
    assert list(run.table.columns) == run.columns
    np.testing.assert_array_equal(run.table["t_s"].to_numpy(), run["t_s"])


def test_sdp_solve_reaches_the_published_optimum(root):
    r = lpvev.sdp.solve(root / "crates/sdp/tests/data/sdplib/truss1.dat-s")
    assert r["status"] == "optimal"
    assert math.isclose(r["objective"], -8.999996, rel_tol=1e-6)  # SDPLIB, 7 digits
    assert isinstance(r["x"], np.ndarray) and r["x"].size > 0
    with pytest.raises(lpvev.InputError, match="nope.dat-s"):
        lpvev.sdp.solve(root / "nope.dat-s")


def test_norm_of_hand_derived_systems():
    # 2/(s + 4): H∞ 0.5 at ω = 0, H2 = sqrt(4/8).
    r = lpvev.norm([[-4.0]], [[2.0]], [[1.0]], [[0.0]])
    assert math.isclose(r["hinf"], 0.5, rel_tol=1e-8)  # the bisection's tolerance
    assert math.isclose(r["h2"], math.sqrt(0.5), rel_tol=1e-12)
    assert r["stable"] and np.allclose(r["poles"], [-4.0])
    # ω₀² / (s² + 2ζω₀ s + ω₀²), ζ = 0.1: peak 1/(2ζ√(1−ζ²)) at ω₀√(1−2ζ²).
    z, w0 = 0.1, 3.0
    r = lpvev.norm([[0, 1], [-w0**2, -2 * z * w0]], [[0], [w0**2]], [[1, 0]], [[0]])
    assert math.isclose(r["hinf"], 1 / (2 * z * math.sqrt(1 - z * z)), rel_tol=1e-7)
    assert math.isclose(r["hinf_frequency"], w0 * math.sqrt(1 - 2 * z * z), rel_tol=1e-5)
    r = lpvev.norm([[1.0]], [[1.0]], [[1.0]], [[0.0]])
    assert r["stable"] is False and r["hinf"] is None


def test_errors_carry_the_command_line_message(root, cli, tmp_path):
    bad = tmp_path / "bad.toml"
    text = (root / "examples" / "ch1_observer.toml").read_text()
    bad.write_text(text.replace("[vehicle]", "[vehicle]\nmass_typo = 3", 1))
    p = cli("design", bad, "-o", tmp_path / "x.json", check=False)
    assert p.returncode == 2
    with pytest.raises(lpvev.InputError) as e:
        lpvev.design(bad)
    assert e.value.exit_code == 2
    assert p.stderr.strip() == f"error: {e.value}"
    assert "mass_typo" in str(e.value)
    with pytest.raises(lpvev.InputError, match=r"spec \(dict\)"):
        lpvev.design({"vehicle": {"preset": None}})
    assert issubclass(lpvev.InputError, lpvev.LpvevError)


def test_save_never_replaces_a_file_lpvev_did_not_write(root, tmp_path):
    d = lpvev.design(root / "examples" / "ch1_observer.toml")
    mine = tmp_path / "design.json"
    mine.write_text("my notes")
    with pytest.raises(lpvev.InputError, match="design.json"):
        d.save(mine)
    assert mine.read_text() == "my notes"
    d.save(tmp_path / "ok.json")
    d.save(tmp_path / "ok.json")  # its own file is replaced
    assert lpvev.load(tmp_path / "ok.json").gamma == d.gamma


def test_an_edited_design_file_is_refused(root, tmp_path):
    d = lpvev.design(root / "examples" / "ch1_observer.toml")
    f = tmp_path / "d.json"
    d.save(f)
    v = json.loads(f.read_text())
    v["gamma"] = v["gamma"] / 2
    f.write_text(json.dumps(v))
    with pytest.raises(lpvev.InputError, match="digest"):
        lpvev.load(f)


def test_the_readme_tutorial_runs(root, cli, tmp_path, monkeypatch):
    # The README's Python block as a user runs it from a checkout (its
    # replay reads the trace of the README's `lpvev simulate` line).
    text = (root / "README.md").read_text()
    block = text.split("## From Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    for name in ("examples", "crates"):
        (tmp_path / name).symlink_to(root / name)
    monkeypatch.chdir(tmp_path)
    cli("design", "examples/ch1_observer.toml", "-o", "cli.json", "--quiet")
    cli("simulate", "examples/scenario_sine.toml", "--design", "cli.json", "-o", "run_sim", "--quiet")
    pytest.importorskip("control")
    scope = {}
    exec(compile(block, "README.md (From Python)", "exec"), scope)
    assert scope["d"].certified and scope["rp"].data.shape[0] > 0
    assert (tmp_path / "design_observer.json").exists()


def test_the_type_stubs_match_the_compiled_module():
    # Every public name of lpvev._native (and of its Design class) is in
    # _native.pyi, and the stubs declare nothing the module lacks.
    import ast
    from pathlib import Path

    from lpvev import _native

    tree = ast.parse((Path(lpvev.__file__).parent / "_native.pyi").read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    top |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target]}
    public = {n for n in dir(_native) if not n.startswith("_")} | {"__version__"}
    assert top - {"_Run"} == public
    stub = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Design")
    methods = {n.name for n in stub.body if isinstance(n, ast.FunctionDef)}
    assert methods == {n for n in dir(_native.Design) if not n.startswith("_")}
    assert (Path(lpvev.__file__).parent / "py.typed").exists()
