"""CSV and params.toml writers of make_reference.py."""

import numpy as np

COLUMNS = ["t_s", "delta_rad", "vx_mps", "vy_mps", "r_radps", "beta_rad", "ay_mps2", "roll_rad",
           "roll_rate_radps", "pitch_rad"]
SIG = 6  # significant digits written


# MB state indices (0-based) of the columns written; see the package's vehicle_dynamics_mb.py.
IX = {"delta": 2, "vx": 3, "r": 5, "roll": 6, "roll_rate": 7, "pitch": 8, "vy": 10}


def columns(t, x, ay, sae):
    """The logged columns (dict of arrays) from the MB state trajectory, in ISO 8855 axes.

    The model's axes are SAE (x forward, y right, z down); ISO 8855 (x forward, y left, z up) is
    the SAE frame turned half a turn about x, so the lateral quantities (delta, vy, r, beta) and
    the pitch angle change sign (`sae` = -1) and the roll angle and roll rate keep theirs.
    `ay` is already in ISO sign."""
    vx = x[:, IX["vx"]]
    vy = sae * x[:, IX["vy"]]
    return {
        "t_s": t,
        "delta_rad": sae * x[:, IX["delta"]],
        "vx_mps": vx,
        "vy_mps": vy,
        "r_radps": sae * x[:, IX["r"]],
        "beta_rad": np.arctan(vy / vx),
        "ay_mps2": ay,
        "roll_rad": x[:, IX["roll"]],
        "roll_rate_radps": x[:, IX["roll_rate"]],
        "pitch_rad": sae * x[:, IX["pitch"]],
    }


def fmt(v):
    """SIG significant digits, shortest form; -0 written as 0."""
    s = f"{v:.{SIG}g}"
    return "0" if s in ("-0", "0") else s


def write_csv(path, cols):
    """One header line, then one row per sample."""
    n = len(cols["t_s"])
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(",".join(COLUMNS) + "\n")
        for i in range(n):
            row = [f"{cols['t_s'][i]:.2f}"] + [fmt(float(cols[c][i])) for c in COLUMNS[1:]]
            fh.write(",".join(row) + "\n")


def phasor(t, y, freq, t0, t_from):
    """The complex amplitude s + j c of y ~ o + s sin(w(t - t0)) + c cos(w(t - t0)), t >= t_from."""
    pick = t >= t_from - 1e-9
    w = 2 * np.pi * freq * (t[pick] - t0)
    basis = np.column_stack([np.ones_like(w), np.sin(w), np.cos(w)])
    coef, *_ = np.linalg.lstsq(basis, y[pick], rcond=None)
    return complex(coef[1], coef[2])


def summary(name, vx, steer, t, cols):
    """Per-file facts for the README: the steer, the final means, the extremes, and for a sine
    the responses at its frequency after the first two periods."""
    last = t >= t[-1] - 1.5
    freq = getattr(steer, "freq", None)
    resp = None
    if freq is not None:
        ph = {c: phasor(t, cols[c], freq, steer.t0, steer.t0 + 2.0 / freq)
              for c in ("delta_rad", "r_radps", "ay_mps2", "roll_rad")}
        resp = {"ay": abs(ph["ay_mps2"]), "r": ph["r_radps"] / ph["delta_rad"],
                "roll": ph["roll_rad"] / ph["ay_mps2"]}
    return {
        "resp": resp,
        "rate_max": float(np.max(np.abs(np.diff(cols["delta_rad"])))) / float(t[1] - t[0]),
        "name": name,
        "vx_ref": vx,
        "steer": steer.describe(),
        "duration": steer.duration,
        "delta_max": float(np.max(np.abs(cols["delta_rad"]))),
        "ay_max": float(np.max(np.abs(cols["ay_mps2"]))),
        "roll_max": float(np.max(np.abs(cols["roll_rad"]))),
        "vx_min": float(np.min(cols["vx_mps"])),
        "vx_max": float(np.max(cols["vx_mps"])),
        "ay_end": float(np.mean(cols["ay_mps2"][last])),
        "r_end": float(np.mean(cols["r_radps"][last])),
        "delta_end": float(np.mean(cols["delta_rad"][last])),
        "roll_end": float(np.mean(cols["roll_rad"][last])),
        "pitch_end": float(np.mean(cols["pitch_rad"][last])),
        "beta_end": float(np.mean(cols["beta_rad"][last])),
    }


def summary_line(row):
    """One console line per file."""
    s = (f"{row['name']:>16}: |delta|max {row['delta_max']:.4g} rad, |ay|max {row['ay_max']:.3f},"
         f" |roll|max {row['roll_max']:.4g} rad, vx [{row['vx_min']:.3f}, {row['vx_max']:.3f}];"
         f" last 1.5 s: ay {row['ay_end']:.3f}, r/delta {row['r_end'] / row['delta_end']:.4f}"
         if abs(row["delta_end"]) > 1e-9 else f"{row['name']:>16}: |ay|max {row['ay_max']:.3f}")
    if "check" in row:
        s += "\n" + " " * 18 + "DOP853 rtol 1e-11 max |diff|: " + ", ".join(
            f"{k} {v:.1e}" for k, v in row["check"].items() if k != "t_s")
    return s


# CommonRoad names of parameter set 3 with units and meanings (the package's parameters_vehicle3.yaml;
# the upper-case names in brackets are the original DOT/ADAMS names quoted there).
SCALARS = [
    ("l", "m", "vehicle length"),
    ("w", "m", "vehicle width"),
    ("m", "kg", "vehicle mass (MASS)"),
    ("m_s", "kg", "sprung mass (SMASS)"),
    ("m_uf", "kg", "unsprung mass front (UMASSF)"),
    ("m_ur", "kg", "unsprung mass rear (UMASSR)"),
    ("a", "m", "sprung-mass CG to front axle (LENA)"),
    ("b", "m", "sprung-mass CG to rear axle (LENB)"),
    ("I_Phi_s", "kg m^2", "sprung-mass roll inertia (IXS)"),
    ("I_y_s", "kg m^2", "sprung-mass pitch inertia (IYS)"),
    ("I_z", "kg m^2", "yaw inertia used by the yaw equation (IZZ)"),
    ("I_xz_s", "kg m^2", "sprung-mass roll-yaw product of inertia (IXZ)"),
    ("K_sf", "N/m", "suspension spring rate per corner, front (KSF)"),
    ("K_sdf", "N s/m", "suspension damping rate per corner, front (KSDF)"),
    ("K_sr", "N/m", "suspension spring rate per corner, rear (KSR)"),
    ("K_sdr", "N s/m", "suspension damping rate per corner, rear (KSDR)"),
    ("T_f", "m", "track width front (TRWF)"),
    ("T_r", "m", "track width rear (TRWB)"),
    ("K_ras", "N/m", "lateral spring rate of the compliant pin joint sprung/unsprung (KRAS)"),
    ("K_tsf", "N m/rad", "auxiliary torsion roll stiffness per axle, front (KTSF)"),
    ("K_tsr", "N m/rad", "auxiliary torsion roll stiffness per axle, rear (KTSR)"),
    ("K_rad", "N s/m", "damping rate of the compliant pin joint (KRADP)"),
    ("K_zt", "N/m", "vertical tyre spring rate (KZT)"),
    ("h_cg", "m", "CG height of the total mass (HCG; not used by the MB model)"),
    ("h_raf", "m", "roll-axis height above ground, front (HRAF)"),
    ("h_rar", "m", "roll-axis height above ground, rear (HRAR)"),
    ("h_s", "m", "sprung-mass CG height above ground (HS)"),
    ("I_uf", "kg m^2", "unsprung-mass roll inertia, front (IXUF)"),
    ("I_ur", "kg m^2", "unsprung-mass roll inertia, rear (IXUR)"),
    ("I_y_w", "kg m^2", "wheel spin inertia"),
    ("K_lt", "m/N", "lateral compliance of tyre, wheel and suspension per tyre (KLT)"),
    ("R_w", "m", "effective wheel radius (RR)"),
    ("T_sb", "1", "front share of the brake torque"),
    ("T_se", "1", "front share of the engine torque"),
    ("D_f", "rad/m", "camber change per suspension travel, front (DF)"),
    ("D_r", "rad/m", "camber change per suspension travel, rear (DR)"),
    ("E_f", "rad/m^2", "quadratic camber change, front (EF)"),
    ("E_r", "rad/m^2", "quadratic camber change, rear (ER)"),
]
STEERING = [("min", "rad"), ("max", "rad"), ("v_min", "rad/s"), ("v_max", "rad/s"),
            ("kappa_dot_max", "1/(m s)"), ("kappa_dot_dot_max", "1/(m s^2)")]
LONGITUDINAL = [("a_max", "m/s^2"), ("j_max", "m/s^3"), ("j_dot_max", "m/s^4"),
                ("v_max", "m/s"), ("v_min", "m/s"), ("v_switch", "m/s")]
TIRE = ["p_cx1", "p_dx1", "p_dx3", "p_ex1", "p_kx1", "p_hx1", "p_vx1", "r_bx1", "r_bx2", "r_cx1",
        "r_ex1", "r_hx1", "p_cy1", "p_dy1", "p_dy3", "p_ey1", "p_ky1", "p_hy1", "p_hy3", "p_vy1",
        "p_vy3", "r_by1", "r_by2", "r_by3", "r_cy1", "r_ey1", "r_hy1", "r_vy1", "r_vy3", "r_vy4",
        "r_vy5", "r_vy6"]


def _num(v):
    return repr(float(v))


def write_params(path, p, versions, var):
    """params.toml: every scalar of parameter set 3 under its CommonRoad name, with a unit table."""
    out = [
        "# CommonRoad vehicle parameter set 3 (VW Vanagon), as returned by parameters_vehicle3() of",
        f"# commonroad-vehicle-models {versions['commonroad-vehicle-models']}; names are CommonRoad's,",
        "# SI units as listed in [units]. Generated by bench/commonroad/make_reference.py.",
    ]
    if var.zero:
        out.append(f"# Variant '{var.name}': tyre coefficients {', '.join(var.zero)} set to 0.")
    out += [
        "",
        "[vehicle]",
    ]
    for name, unit, what in SCALARS:
        out.append(f"{name} = {_num(getattr(p, name))}  # [{unit}] {what}")
    out += ["", "[steering]"]
    out += [f"{n} = {_num(getattr(p.steering, n))}  # [{u}]" for n, u in STEERING]
    out += ["", "[longitudinal]"]
    out += [f"{n} = {_num(getattr(p.longitudinal, n))}  # [{u}]" for n, u in LONGITUDINAL]
    out += ["", "# Magic Formula (pure and combined slip) coefficients, dimensionless; shared by all",
            "# CommonRoad parameter sets.", "[tire]"]
    out += [f"{n} = {_num(getattr(p.tire, n))}" for n in TIRE]
    out += ["", "[units]"]
    out += [f'{n} = "{u}"' for n, u, _ in SCALARS]
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(out) + "\n")
