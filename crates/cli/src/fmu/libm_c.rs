//! `exp`, `sin` and `cos` as `lpvev-rt` computes them, in C for the FMU
//! wrapper.  `lpvev-rt` is `no_std` and takes them from the `libm` crate
//! (`lpvev_rt::real::Real`), a port of musl's (FreeBSD's `e_exp.c`,
//! `k_sin.c`, `k_cos.c`, `e_rem_pio2.c`), whose results differ from the C
//! library's in the last bit for some arguments; the kinematic blend and
//! the roll-gravity correction of a blended observer's FMU use these
//! ports so that its estimates equal `lpvev replay`'s bit for bit (a
//! build without FMA contraction).  The same operations in the same
//! order; for `|x| ≥ 2²⁰·π/2` (a roll angle no filter reaches) `sin` and
//! `cos` use the C library's, which may differ in the last bit.

/// `lpvev_fmu_exp(x)`, `lpvev_fmu_sin(x)` and `lpvev_fmu_cos(x)`.
pub const LIBM: &str = r#"/* exp, sin, cos of the libm crate (musl's), as lpvev-rt computes them. */
static unsigned lpvev_fmu_high_word(double x) {
    unsigned long long u;
    memcpy(&u, &x, sizeof u);
    return (unsigned)(u >> 32);
}

static double lpvev_fmu_exp(double x) {
    static const double half[2] = {0.5, -0.5};
    const double ln2hi = 6.93147180369123816490e-01, ln2lo = 1.90821492927058770002e-10;
    const double invln2 = 1.44269504088896338700e+00;
    const double p1 = 1.66666666666666019037e-01, p2 = -2.77777777770155933842e-03;
    const double p3 = 6.61375632143793436117e-05, p4 = -1.65339022054652515390e-06;
    const double p5 = 4.13813679705723846039e-08;
    double hi, lo, c, xx, y;
    int k, sign;
    unsigned hx = lpvev_fmu_high_word(x);
    sign = (int)(hx >> 31);
    hx &= 0x7fffffffu;
    if (hx >= 0x4086232bu) {
        if (isnan(x)) return x;
        if (x > 709.782712893383973096) return x * 0x1p1023;
        if (x < -745.13321910194110842) return 0.0;
    }
    if (hx > 0x3fd62e42u) {
        if (hx >= 0x3ff0a2b2u)
            k = (int)(invln2 * x + half[sign]);
        else
            k = 1 - sign - sign;
        hi = x - (double)k * ln2hi;
        lo = (double)k * ln2lo;
        x = hi - lo;
    } else if (hx > 0x3e300000u) {
        k = 0;
        hi = x;
        lo = 0.0;
    } else {
        return 1.0 + x;
    }
    xx = x * x;
    c = x - xx * (p1 + xx * (p2 + xx * (p3 + xx * (p4 + xx * p5))));
    y = 1.0 + (x * c / (2.0 - c) - lo + hi);
    return k == 0 ? y : scalbn(y, k);
}

static double lpvev_fmu_k_sin(double x, double y, int iy) {
    const double s1 = -1.66666666666666324348e-01, s2 = 8.33333333332248946124e-03;
    const double s3 = -1.98412698298579493134e-04, s4 = 2.75573137070700676789e-06;
    const double s5 = -2.50507602534068634195e-08, s6 = 1.58969099521155010221e-10;
    const double z = x * x, w = z * z;
    const double r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    const double v = z * x;
    if (iy == 0) return x + v * (s1 + z * r);
    return x - ((z * (0.5 * y - v * r) - y) - v * s1);
}

static double lpvev_fmu_k_cos(double x, double y) {
    const double c1 = 4.16666666666666019037e-02, c2 = -1.38888888888741095749e-03;
    const double c3 = 2.48015872894767294178e-05, c4 = -2.75573143513906633035e-07;
    const double c5 = 2.08757232129817482790e-09, c6 = -1.13596475577881948265e-11;
    const double z = x * x, w = z * z;
    const double r = z * (c1 + z * (c2 + z * c3)) + w * w * (c4 + z * (c5 + z * c6));
    const double hz = 0.5 * z, w1 = 1.0 - hz;
    return w1 + (((1.0 - w1) - hz) + (z * r - x * y));
}

/* x = n pi/2 + y[0] + y[1] for pi/4 < |x| < 2^20 pi/2 (rem_pio2 without the large case). */
static int lpvev_fmu_rem_pio2(double x, unsigned ix, double y[2]) {
    const double to_int = 1.5 / 2.2204460492503131e-16, inv_pio2 = 6.36619772367581382433e-01;
    const double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
    const double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
    const double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
    const int sign = x < 0.0 || (x == 0.0 && signbit(x));
    int n, k;
    double z, t, r, w, fn, tmp;
    if (ix <= 0x400f6a7au && (ix & 0xfffffu) != 0x921fbu) {
        /* |x| ~<= 5pi/4: one or two pi/2 off. */
        k = ix <= 0x4002d97cu ? 1 : 2;
        if (!sign) {
            z = x - k * pio2_1;
            y[0] = z - k * pio2_1t;
            y[1] = (z - y[0]) - k * pio2_1t;
            return k;
        }
        z = x + k * pio2_1;
        y[0] = z + k * pio2_1t;
        y[1] = (z - y[0]) + k * pio2_1t;
        return -k;
    }
    if (ix > 0x400f6a7au && ix <= 0x401c463bu && ix != 0x4012d97cu && ix != 0x401921fbu) {
        /* |x| ~<= 9pi/4 but not near 3pi/2 or 4pi/2: three or four pi/2 off. */
        k = ix <= 0x4015fdbcu ? 3 : 4;
        if (!sign) {
            z = x - k * pio2_1;
            y[0] = z - k * pio2_1t;
            y[1] = (z - y[0]) - k * pio2_1t;
            return k;
        }
        z = x + k * pio2_1;
        y[0] = z + k * pio2_1t;
        y[1] = (z - y[0]) + k * pio2_1t;
        return -k;
    }
    /* The medium case: rint(x / (pi/2)), then three rounds at most. */
    tmp = x * inv_pio2 + to_int;
    fn = tmp - to_int;
    n = (int)fn;
    r = x - fn * pio2_1;
    w = fn * pio2_1t;
    y[0] = r - w;
    {
        const int ex = (int)(ix >> 20);
        int ey = (int)((lpvev_fmu_high_word(y[0]) >> 20) & 0x7ffu);
        if (ex - ey > 16) {
            t = r;
            w = fn * pio2_2;
            r = t - w;
            w = fn * pio2_2t - ((t - r) - w);
            y[0] = r - w;
            ey = (int)((lpvev_fmu_high_word(y[0]) >> 20) & 0x7ffu);
            if (ex - ey > 49) {
                t = r;
                w = fn * pio2_3;
                r = t - w;
                w = fn * pio2_3t - ((t - r) - w);
                y[0] = r - w;
            }
        }
    }
    y[1] = (r - y[0]) - w;
    return n;
}

static double lpvev_fmu_sin(double x) {
    const unsigned ix = lpvev_fmu_high_word(x) & 0x7fffffffu;
    double y[2];
    if (ix <= 0x3fe921fbu) {
        if (ix < 0x3e500000u) return x;
        return lpvev_fmu_k_sin(x, 0.0, 0);
    }
    if (ix >= 0x7ff00000u) return x - x;
    if (ix >= 0x413921fbu) return sin(x);
    switch (lpvev_fmu_rem_pio2(x, ix, y) & 3) {
    case 0: return lpvev_fmu_k_sin(y[0], y[1], 1);
    case 1: return lpvev_fmu_k_cos(y[0], y[1]);
    case 2: return -lpvev_fmu_k_sin(y[0], y[1], 1);
    default: return -lpvev_fmu_k_cos(y[0], y[1]);
    }
}

static double lpvev_fmu_cos(double x) {
    const unsigned ix = lpvev_fmu_high_word(x) & 0x7fffffffu;
    double y[2];
    if (ix <= 0x3fe921fbu) {
        if (ix < 0x3e46a09eu && (int)x == 0) return 1.0;
        return lpvev_fmu_k_cos(x, 0.0);
    }
    if (ix >= 0x7ff00000u) return x - x;
    if (ix >= 0x413921fbu) return cos(x);
    switch (lpvev_fmu_rem_pio2(x, ix, y) & 3) {
    case 0: return lpvev_fmu_k_cos(y[0], y[1]);
    case 1: return -lpvev_fmu_k_sin(y[0], y[1], 1);
    case 2: return -lpvev_fmu_k_cos(y[0], y[1]);
    default: return lpvev_fmu_k_sin(y[0], y[1], 1);
    }
}
"#;

#[cfg(test)]
mod tests {
    use lpvev_rt::real::Real;
    use std::io::Write;
    use std::process::{Command, Stdio};

    /// A C program printing the bits of `lpvev_fmu_exp`, `lpvev_fmu_sin`
    /// and `lpvev_fmu_cos` of each argument (bits in hex) read.
    const MAIN: &str = r#"
int main(void) {
    unsigned long long b;
    while (scanf("%llx", &b) == 1) {
        double x, r[3];
        unsigned long long o[3];
        int i;
        memcpy(&x, &b, sizeof x);
        r[0] = lpvev_fmu_exp(x);
        r[1] = lpvev_fmu_sin(x);
        r[2] = lpvev_fmu_cos(x);
        for (i = 0; i < 3; ++i) memcpy(&o[i], &r[i], sizeof o[i]);
        printf("%llx %llx %llx\n", o[0], o[1], o[2]);
    }
    return 0;
}
"#;

    /// Arguments over every branch: tiny, the kernels' range, the
    /// reductions by one to four `π/2`, near multiples of `π/2`, the
    /// medium reduction, exp's reduction, its overflow and underflow.
    fn arguments() -> Vec<f64> {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut xs = vec![
            0.0, -0.0, 1e-300, -3e-9, 1e-5, 0.5, -0.7, 709.8, -745.2, 710.0,
        ];
        for span in [1e-6, 0.1, 0.8, 2.5, 4.0, 7.5, 100.0, 1.0e4, 1.6e6, 720.0] {
            for _ in 0..4000 {
                xs.push(span * (2.0 * uniform() - 1.0));
            }
        }
        for k in 1..=40 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [-2, -1, 0, 1, 2] {
                xs.push(f64::from_bits((x.to_bits() as i64 + d) as u64));
                xs.push(-f64::from_bits((x.to_bits() as i64 + d) as u64));
            }
        }
        xs
    }

    #[test]
    fn the_c_ports_compute_what_lpvev_rt_computes_bit_for_bit() {
        let Ok(cc) = crate::fmu::compile::compiler() else {
            eprintln!("no C compiler: skipped");
            return;
        };
        let dir = std::env::temp_dir().join(format!("lpvev-libm-c-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let src = dir.join("libm.c");
        let exe = dir.join("libm");
        std::fs::write(
            &src,
            format!(
                "#include <math.h>\n#include <stdio.h>\n#include <string.h>\n{}{MAIN}",
                super::LIBM
            ),
        )
        .unwrap();
        let o = Command::new(cc)
            .args([
                "-std=c99",
                "-O2",
                "-ffp-contract=off",
                "-Wall",
                "-Werror",
                "-o",
            ])
            .arg(&exe)
            .arg(&src)
            .arg("-lm")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let xs = arguments();
        let input: String = xs.iter().map(|x| format!("{:x}\n", x.to_bits())).collect();
        let mut child = Command::new(&exe)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = child.stdin.take().unwrap();
        let feeder = std::thread::spawn(move || stdin.write_all(input.as_bytes()).unwrap());
        let out = child.wait_with_output().unwrap();
        feeder.join().unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let text = String::from_utf8(out.stdout).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), xs.len());
        let mut reduced = 0;
        for (x, line) in xs.iter().zip(lines) {
            let got: Vec<u64> = line
                .split(' ')
                .map(|h| u64::from_str_radix(h, 16).unwrap())
                .collect();
            let want = [Real::exp(*x), Real::sin(*x), Real::cos(*x)];
            for (k, (g, w)) in got.iter().zip(want).enumerate() {
                let same = *g == w.to_bits() || (w.is_nan() && f64::from_bits(*g).is_nan());
                assert!(
                    same,
                    "{}({x:e}): C {:e}, lpvev-rt {w:e}",
                    ["exp", "sin", "cos"][k],
                    f64::from_bits(*g)
                );
            }
            reduced += usize::from(x.abs() > std::f64::consts::FRAC_PI_4);
        }
        assert!(reduced > 10_000, "{reduced} arguments reduced");
    }
}
