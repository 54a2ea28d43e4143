#!/usr/bin/env python3
"""`lpvev export --fmu` checked with FMPy as the importing tool.

Usage: check_fmpy.py LPVEV_BINARY WORK_DIR

For every block an FMU covers (the observers of chapters 1, 2 and 3, the
chapter-1 observer and the chapter-2 sliding-mode observer of the yaw rate
and the lateral acceleration, an observer blended with the kinematics with
and without the roll-gravity correction, the chapter-4 fault detector, and
the controllers of chapters 1, 5, 6 and 7) it designs the example spec,
exports the FMU and asserts that `fmpy.validation.validate_fmu` finds no
problem.  For the observers it replays a recorded log with `lpvev replay`
and simulates the FMU on the same log with `fmpy.simulate_fmu` (inputs
held per sample: they are discrete), and asserts that every estimate
equals replay's to 1e-9 (a blend's `sideslip_observer` too, against
replay's `beta_observer_rad`); the detector's residual, J and alarm at the end
of each step equal replay's row of the step's start.  Exit status 0 when
everything holds.
"""

import os
import subprocess
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "..", ".."))
TOLERANCE = 1e-9
MAP = (
    '[time]\ncolumn = "t"\n[yaw_rate]\ncolumn = "r"\n[speed]\ncolumn = "v"\n'
    '[steering]\ncolumn = "d"\n'
)


def run(*args):
    out = subprocess.run(args, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({out.returncode}):\n{out.stderr}")
    return out.stdout


def spec(work, name, two_outputs):
    path = os.path.join(ROOT, "examples", name)
    if not two_outputs:
        return path
    lines = []
    for line in open(path).read().splitlines():
        # The sliding-mode observer of two outputs has exact weights.
        if line.startswith("k_min") or line.startswith("k_max"):
            continue
        lines.append(line)
        if line.startswith("kind = ") and "measurements" not in "".join(lines[:-1]):
            lines.append('measurements = ["yaw_rate", "lateral_acceleration"]')
    out = os.path.join(work, "two_outputs_" + name)
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    return out


def preset_spec(work, name):
    """The example `name` (no [vehicle] table) on the preset sedan."""
    out = os.path.join(work, "sedan_" + name)
    with open(out, "w") as f:
        f.write('[vehicle]\npreset = "sedan_c_class"\n')
        f.write(open(os.path.join(ROOT, "examples", name)).read())
    return out


def export(lpvev, work, tag, spec_path):
    design = os.path.join(work, tag + ".json")
    fmu = os.path.join(work, tag + ".fmu")
    run(lpvev, "design", spec_path, "-o", design, "--quiet")
    run(lpvev, "export", design, "--fmu", fmu, "--quiet")
    problems = validate_fmu(fmu)
    print(f"{tag}: validate_fmu: {len(problems)} problems {problems}")
    assert problems == [], problems
    return design, fmu


def drive(rows, dt):
    """A recorded drive every dt s: speed 2..45 m/s, steering, yaw rate, a_y, roll rate."""
    k = np.arange(rows)
    x = k / rows
    t = np.array([float(f"{v}") for v in k * dt])
    v = 2.0 + 43.0 * np.sin(np.pi * x) ** 2
    d = 0.04 * np.sin(7.1 * x) + 0.01 * np.cos(k // 9)
    r = 0.3 * np.sin(5.3 * x) + 0.02 * ((k // 13) % 3 - 1.0)
    ay = v * r + 0.2 * np.sin(31.0 * x)
    p = 0.004 * ay * np.cos(3.0 * x) + 0.01
    return t, r, v, d, ay, p


def observer(lpvev, work, tag, spec_path, two_outputs, blend=False, roll=False):
    design, fmu = export(lpvev, work, tag, spec_path)
    dt = 0.01
    t, r, v, d, ay, p = drive(600, dt)
    log = os.path.join(work, tag + "_log.csv")
    with open(log, "w") as f:
        f.write("t,r,v,d,ay,p\n")
        for row in zip(t, r, v, d, ay, p):
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    cmap = os.path.join(work, tag + "_map.toml")
    with open(cmap, "w") as f:
        f.write(MAP + ('[lateral_acceleration]\ncolumn = "ay"\n' if two_outputs else "")
                + ('[roll_rate]\ncolumn = "p"\n' if roll else ""))
    out = os.path.join(work, tag + "_run")
    run(lpvev, "replay", log, "--design", design, "--map", cmap, "-o", out, "--quiet")
    replay = np.genfromtxt(os.path.join(out, "replay.csv"), delimiter=",", names=True)

    fields = [("time", np.double), ("yaw_rate", np.double), ("speed", np.double),
              ("steering", np.double), ("yaw_moment", np.double)]
    values = [t, r, v, d, np.zeros_like(t)]
    if two_outputs:
        fields.append(("lateral_acceleration", np.double))
        values.append(ay)
    if roll:
        fields.append(("roll_rate", np.double))
        values.append(p)
    signals = np.array(list(zip(*values)), dtype=fields)
    pairs = [("sideslip_hat", "beta_hat_rad"), ("yaw_rate_hat", "r_hat_radps")]
    if blend:
        pairs.append(("sideslip_observer", "beta_observer_rad"))
    result = simulate_fmu(
        fmu,
        fmi_type="CoSimulation",
        start_time=t[0],
        stop_time=t[-1],
        output_interval=dt,
        input=signals,
        output=[name for name, _ in pairs],
    )
    assert len(result) == len(replay), (len(result), len(replay))
    assert np.max(np.abs(result["time"] - replay["t_s"])) < 1e-9
    diff = max(np.max(np.abs(result[name] - replay[column])) for name, column in pairs)
    assert np.max(np.abs(replay["beta_hat_rad"])) > 1e-3, "the drive excites the observer"
    if blend:
        apart = np.max(np.abs(replay["beta_hat_rad"] - replay["beta_observer_rad"]))
        assert apart > 1e-3, f"the blend moves the estimate by {apart} at most"
    print(f"{tag}: simulate_fmu vs lpvev replay over {len(result)} rows: max difference {diff:.3e}")
    assert diff <= TOLERANCE, diff
    return diff


def detector(lpvev, work, tag):
    """The chapter-4 detector: FMPy's sample at t_k+1 is replay's row k."""
    design, fmu = export(lpvev, work, tag, os.path.join(ROOT, "examples", "ch4_fault_detector.toml"))
    dt = 0.01
    k = np.arange(700)
    x = k / 700.0
    t = np.array([float(f"{v}") for v in k * dt])
    v = 4.0 + 30.0 * np.sin(np.pi * x) ** 2
    d = 0.03 * np.sin(9.0 * x)
    r = 0.5 * d * v / 3.0 + np.where(x > 0.5, 0.05, 0.0)
    log = os.path.join(work, tag + "_log.csv")
    with open(log, "w") as f:
        f.write("t,r,v,d\n")
        for row in zip(t, r, v, d):
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    cmap = os.path.join(work, tag + "_map.toml")
    with open(cmap, "w") as f:
        f.write(MAP)
    free = os.path.join(work, tag + "_free")
    run(lpvev, "replay", log, "--design", design, "--map", cmap, "-o", free, "--quiet")
    # A threshold crossed mid-log: J of the fault-free replay at row 450.
    threshold = float(np.genfromtxt(os.path.join(free, "replay.csv"), delimiter=",",
                                    names=True)["j_rad2ps2"][450])
    warmup = 0.5
    out = os.path.join(work, tag + "_run")
    run(lpvev, "replay", log, "--design", design, "--map", cmap, "-o", out, "--quiet",
        "--threshold", repr(threshold), "--warmup", repr(warmup))
    replay = np.genfromtxt(os.path.join(out, "replay.csv"), delimiter=",", names=True)
    signals = np.array(list(zip(t, d, r, v)),
                       dtype=[("time", np.double), ("steering", np.double),
                              ("yaw_rate", np.double), ("speed", np.double)])
    result = simulate_fmu(fmu, fmi_type="CoSimulation", start_time=t[0], stop_time=t[-1],
                          output_interval=dt, input=signals, output=["residual", "J", "alarm"],
                          start_values={"threshold": threshold, "warmup": warmup})
    assert len(result) == len(replay)
    diff = max(
        np.max(np.abs(result["residual"][1:] - replay["residual_radps"][:-1])),
        np.max(np.abs(result["J"][1:] - replay["j_rad2ps2"][:-1])),
    )
    alarms = replay["alarm"][:-1]
    assert np.array_equal(result["alarm"][1:].astype(float), alarms), "alarms differ"
    assert 10 < alarms.sum() < len(alarms) - 10, alarms.sum()
    print(f"{tag}: simulate_fmu vs lpvev replay over {len(result)} rows: max difference {diff:.3e}, "
          f"{int(alarms.sum())} alarms, all equal")
    assert diff <= TOLERANCE, diff
    return diff


def controller(lpvev, work, tag, name, inputs, output):
    _, fmu = export(lpvev, work, tag, spec(work, name, False))
    t = np.arange(300) * 0.01
    fields = [("time", np.double)] + [(n, np.double) for n in inputs]
    cols = [t] + [
        (2.0 + 40.0 * np.sin(np.pi * t / 3.0) ** 2) if n == "speed" else 0.1 * np.sin((i + 2) * t)
        for i, n in enumerate(inputs)
    ]
    signals = np.array(list(zip(*cols)), dtype=fields)
    result = simulate_fmu(fmu, fmi_type="CoSimulation", start_time=0.0, stop_time=t[-1],
                          output_interval=0.01, input=signals, output=[output])
    assert np.all(np.isfinite(result[output])), result
    assert np.max(np.abs(result[output])) > 0.0
    print(f"{tag}: simulate_fmu ran {len(result)} steps, max |{output}| = {np.max(np.abs(result[output])):.4g}")


def main():
    lpvev, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    diffs = {
        "ch1_observer": observer(lpvev, work, "ch1_observer",
                                 spec(work, "ch1_observer.toml", False), False),
        "ch2_sliding_mode_observer": observer(lpvev, work, "ch2_sliding_mode_observer",
                                              spec(work, "ch2_sliding_mode_observer.toml", False),
                                              False),
        "ch3_observer": observer(lpvev, work, "ch3_observer",
                                 spec(work, "ch3_finite_frequency_observer.toml", False), False),
        "ch1_observer_ay": observer(lpvev, work, "ch1_observer_ay",
                                    spec(work, "ch1_observer.toml", True), True),
        "ch2_sliding_mode_observer_ay": observer(
            lpvev, work, "ch2_sliding_mode_observer_ay",
            spec(work, "ch2_sliding_mode_observer.toml", True), True),
        "observer_blend": observer(lpvev, work, "observer_blend",
                                   preset_spec(work, "observer_from_log_blend.toml"), True,
                                   blend=True),
        "observer_blend_roll": observer(lpvev, work, "observer_blend_roll",
                                        preset_spec(work, "observer_from_log_blend_roll.toml"),
                                        True, blend=True, roll=True),
        "ch4_fault_detector": detector(lpvev, work, "ch4_fault_detector"),
    }
    controller(lpvev, work, "ch1_state_feedback", "ch1_state_feedback.toml",
               ["speed", "sideslip", "yaw_rate"], "yaw_moment")
    controller(lpvev, work, "ch5_output_feedback", "ch5_output_feedback.toml",
               ["speed", "yaw_rate_error"], "yaw_moment")
    controller(lpvev, work, "ch6_delayed_feedback", "ch6_delayed_feedback.toml",
               ["lateral_error", "heading_error", "sideslip", "yaw_rate"], "steering")
    controller(lpvev, work, "ch7_input_constrained", "ch7_input_constrained.toml",
               ["speed", "sideslip", "yaw_rate", "yaw_rate_reference"], "yaw_moment")
    print("FMPy checks passed; max |FMU - replay|:", {k: f"{v:.3e}" for k, v in diffs.items()})


if __name__ == "__main__":
    main()
