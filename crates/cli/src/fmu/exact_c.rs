//! The exact zero-order-hold step of `lpvev replay` in C, for the FMU
//! wrapper: the same floating-point operations in the same order as
//! `lpvev_rt::output_feedback::zoh` (scaling and squaring of a 12-term
//! Horner Taylor series of `e^{A h}` and `∫₀ʰ e^{A s} ds`) and
//! `lpvev_rt::observer::Observer::step_exact` (the blend of `A, B, C, L`
//! at the frozen `η`, `M = A − L C`, `x̂⁺ = Φ x̂ + Ψ B u + Ψ L y`), so a
//! build without FMA contraction reproduces replay's estimates bit for
//! bit.  The exported header's continuous-time vertex data (`LPVEV_A`,
//! `LPVEV_B`, `LPVEV_C`, `LPVEV_L`, and `LPVEV_D` of a design with a
//! known-input feedthrough) is used unchanged.

/// `lpvev_fmu_matmul` (`out = a b`, row-major `m × k` by `k × n`, the loop
/// order of `lpvev-rt`'s `mul`) and `lpvev_fmu_zoh` for an `n × n` matrix
/// (`n` ≤ `LPVEV_FMU_ZOH_MAX`).
pub const ZOH: &str = r#"#define LPVEV_FMU_ZOH_MAX 4

static void lpvev_fmu_matmul(int m, int k, int n, const double *a, const double *b, double *out) {
    int i, q, j;
    for (i = 0; i < m * n; ++i) out[i] = 0.0;
    for (i = 0; i < m; ++i)
        for (q = 0; q < k; ++q) {
            const double aiq = a[i * k + q];
            for (j = 0; j < n; ++j) out[i * n + j] += aiq * b[q * n + j];
        }
}

/* (Phi, Psi) = (e^{A t}, int_0^t e^{A s} ds) of the n x n matrix a (lpvev_rt zoh). */
static void lpvev_fmu_zoh(int n, const double *a, double t, double *phi, double *psi) {
    double norm = 0.0, h = t;
    double ah[LPVEV_FMU_ZOH_MAX * LPVEV_FMU_ZOH_MAX], p[LPVEV_FMU_ZOH_MAX * LPVEV_FMU_ZOH_MAX],
        q[LPVEV_FMU_ZOH_MAX * LPVEV_FMU_ZOH_MAX];
    int i, j, k, doublings = 0;
    for (i = 0; i < n; ++i) {
        double s = 0.0;
        for (j = 0; j < n; ++j) s += fabs(a[i * n + j]);
        if (s > norm) norm = s;
    }
    while (norm * h > 0.5 && doublings < 200) {
        h *= 0.5;
        ++doublings;
    }
    for (i = 0; i < n * n; ++i) ah[i] = a[i] * h;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) phi[i * n + j] = psi[i * n + j] = i == j ? 1.0 : 0.0;
    for (k = 12; k >= 1; --k) {
        const double inv_p = 1.0 / (double)k, inv_q = 1.0 / (double)(k + 1);
        lpvev_fmu_matmul(n, n, n, ah, phi, p);
        lpvev_fmu_matmul(n, n, n, ah, psi, q);
        for (i = 0; i < n; ++i)
            for (j = 0; j < n; ++j) {
                const double id = i == j ? 1.0 : 0.0;
                phi[i * n + j] = id + p[i * n + j] * inv_p;
                psi[i * n + j] = id + q[i * n + j] * inv_q;
            }
    }
    for (i = 0; i < n * n; ++i) psi[i] *= h;
    for (k = 0; k < doublings; ++k) {
        lpvev_fmu_matmul(n, n, n, phi, psi, p);
        for (i = 0; i < n * n; ++i) psi[i] += p[i];
        lpvev_fmu_matmul(n, n, n, phi, phi, q);
        for (i = 0; i < n * n; ++i) phi[i] = q[i];
    }
}

static int lpvev_fmu_all_finite(int n, const double *v) {
    int i;
    for (i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* acc[i] += e * (m v)[i] for an r x c matrix m (lpvev_rt add_scaled_matvec). */
static void lpvev_fmu_add_matvec(int r, int c, double *acc, double e, const double *m, const double *v) {
    int i, j;
    for (i = 0; i < r; ++i) {
        double s = 0.0;
        for (j = 0; j < c; ++j) s += m[i * c + j] * v[j];
        acc[i] += e * s;
    }
}
"#;

/// `lpvev_fmu_solve(n, m, f, y, x)`: `x = f⁻¹ y` for an `n × n` `f` and
/// an `n × m` `y` by Gaussian elimination with partial pivoting, the
/// operations of `lpvev_rt::blend::solve` (the slack-variable gains
/// `L = G₂⁻¹ L̃`); returns 0, or -1 for a (numerically) singular `f` or a
/// non-finite result.
pub const SOLVE: &str = r#"static int lpvev_fmu_solve(int n, int m, const double *f, const double *y, double *x) {
    double a[LPVEV_FMU_ZOH_MAX * LPVEV_FMU_ZOH_MAX], invs[LPVEV_FMU_ZOH_MAX], scale = 0.0, tol;
    int i, j, k, p;
    if (!(lpvev_fmu_all_finite(n * n, f) && lpvev_fmu_all_finite(n * m, y))) return -1;
    for (i = 0; i < n * n; ++i) a[i] = f[i];
    for (i = 0; i < n * m; ++i) x[i] = y[i];
    for (i = 0; i < n * n; ++i)
        if (fabs(a[i]) > scale) scale = fabs(a[i]);
    tol = (double)n * 2.220446049250313e-16 * scale;
    if (scale <= 0.0) return -1;
    for (k = 0; k < n; ++k) {
        double inv;
        p = k;
        for (i = k + 1; i < n; ++i)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k])) p = i;
        if (fabs(a[p * n + k]) <= tol) return -1;
        for (j = 0; j < n; ++j) {
            const double t = a[k * n + j];
            a[k * n + j] = a[p * n + j];
            a[p * n + j] = t;
        }
        for (j = 0; j < m; ++j) {
            const double t = x[k * m + j];
            x[k * m + j] = x[p * m + j];
            x[p * m + j] = t;
        }
        inv = 1.0 / a[k * n + k];
        invs[k] = inv;
        for (i = k + 1; i < n; ++i) {
            const double mk = a[i * n + k] * inv;
            for (j = k; j < n; ++j) a[i * n + j] -= mk * a[k * n + j];
            for (j = 0; j < m; ++j) x[i * m + j] -= mk * x[k * m + j];
        }
    }
    for (k = n - 1; k >= 0; --k)
        for (j = 0; j < m; ++j) {
            double s = x[k * m + j];
            for (i = k + 1; i < n; ++i) s -= a[k * n + i] * x[i * m + j];
            x[k * m + j] = s * invs[k];
        }
    return lpvev_fmu_all_finite(n * m, x) ? 0 : -1;
}
"#;

/// `lpvev_fmu_observer_exact(xhat, vx, u, y, h)`: one exact step of the
/// observer over `h` with `u = [M_z, δ]` and `y` held and `η` frozen at
/// `vx`; returns 0, or -1 leaving `xhat` unchanged.  `feedthrough`: the
/// design's `LPVEV_D` is removed from `y` first (`lpvev_rt::feedthrough`).
pub fn observer_step(feedthrough: bool) -> String {
    let d = if feedthrough {
        "    for (j = 0; j < LPVEV_NV; ++j)\n        for (i = 0; i < LPVEV_NY; ++i) {\n            \
         double s = 0.0;\n            for (k = 0; k < LPVEV_NU; ++k) s += LPVEV_D[j][i][k] * u[k];\n            \
         y[i] -= eta[j] * s;\n        }\n    if (!lpvev_fmu_all_finite(LPVEV_NY, y)) return -1;\n"
    } else {
        ""
    };
    format!(
        "{head}{d}{tail}",
        head = OBSERVER_HEAD,
        tail = OBSERVER_TAIL
    )
}

const OBSERVER_HEAD: &str = r#"static int lpvev_fmu_observer_exact(double xhat[LPVEV_NX], double vx, const double u[LPVEV_NU],
                                    const double y_in[LPVEV_NY], double h) {
    double eta[LPVEV_NV], y[LPVEV_NY], a[LPVEV_NX][LPVEV_NX], b[LPVEV_NX][LPVEV_NU];
    double c[LPVEV_NY][LPVEV_NX], l[LPVEV_NX][LPVEV_NY], phi[LPVEV_NX][LPVEV_NX];
    double psi[LPVEV_NX][LPVEV_NX], gu[LPVEV_NX][LPVEV_NU], gy[LPVEV_NX][LPVEV_NY];
    double nu[LPVEV_NY], next[LPVEV_NX];
    int i, j, k;
    if (!(isfinite(h) && h > 0.0)) return -1;
    if (lpvev_weights(vx, eta)) return -1;
    if (!(lpvev_fmu_all_finite(LPVEV_NU, u) && lpvev_fmu_all_finite(LPVEV_NY, y_in))) return -1;
    for (i = 0; i < LPVEV_NY; ++i) y[i] = y_in[i];
"#;

const OBSERVER_TAIL: &str = r#"    memset(a, 0, sizeof a);
    memset(b, 0, sizeof b);
    memset(c, 0, sizeof c);
    memset(l, 0, sizeof l);
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < LPVEV_NX; ++i)
            for (k = 0; k < LPVEV_NX; ++k) a[i][k] += e * LPVEV_A[j][i][k];
    }
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < LPVEV_NX; ++i)
            for (k = 0; k < LPVEV_NU; ++k) b[i][k] += e * LPVEV_B[j][i][k];
    }
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < LPVEV_NY; ++i)
            for (k = 0; k < LPVEV_NX; ++k) c[i][k] += e * LPVEV_C[j][i][k];
    }
    for (j = 0; j < LPVEV_NV; ++j) {
        const double e = eta[j];
        for (i = 0; i < LPVEV_NX; ++i)
            for (k = 0; k < LPVEV_NY; ++k) l[i][k] += e * LPVEV_L[j][i][k];
    }
    /* M = A - L C, in place of a. */
    for (i = 0; i < LPVEV_NX; ++i)
        for (j = 0; j < LPVEV_NX; ++j) {
            double s = 0.0;
            for (k = 0; k < LPVEV_NY; ++k) s += l[i][k] * c[k][j];
            a[i][j] -= s;
        }
    lpvev_fmu_zoh(LPVEV_NX, &a[0][0], h, &phi[0][0], &psi[0][0]);
    lpvev_fmu_matmul(LPVEV_NX, LPVEV_NX, LPVEV_NU, &psi[0][0], &b[0][0], &gu[0][0]);
    lpvev_fmu_matmul(LPVEV_NX, LPVEV_NX, LPVEV_NY, &psi[0][0], &l[0][0], &gy[0][0]);
    if (!(lpvev_fmu_all_finite(LPVEV_NX * LPVEV_NX, &phi[0][0]) &&
          lpvev_fmu_all_finite(LPVEV_NX * LPVEV_NU, &gu[0][0]) &&
          lpvev_fmu_all_finite(LPVEV_NX * LPVEV_NY, &gy[0][0])))
        return -1;
    for (i = 0; i < LPVEV_NY; ++i) {
        double cx = 0.0, s = 0.0;
        for (j = 0; j < LPVEV_NX; ++j) s += c[i][j] * xhat[j];
        cx += 1.0 * s;
        nu[i] = y[i] - cx;
    }
    for (i = 0; i < LPVEV_NX; ++i) next[i] = 0.0;
    lpvev_fmu_add_matvec(LPVEV_NX, LPVEV_NX, next, 1.0, &phi[0][0], xhat);
    lpvev_fmu_add_matvec(LPVEV_NX, LPVEV_NU, next, 1.0, &gu[0][0], u);
    lpvev_fmu_add_matvec(LPVEV_NX, LPVEV_NY, next, 1.0, &gy[0][0], y);
    if (!(lpvev_fmu_all_finite(LPVEV_NX, next) && lpvev_fmu_all_finite(LPVEV_NY, nu))) return -1;
    for (i = 0; i < LPVEV_NX; ++i) xhat[i] = next[i];
    return 0;
}
"#;
