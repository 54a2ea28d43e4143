"""Parameter variants of make_reference.py: the published set 3, and a left/right-symmetric one."""

# Tyre coefficients zeroed by the symmetric variant: the constant shifts of the pure- and
# combined-slip curves and the camber offsets that tyre_model.formula_lateral switches with
# sign(camber), S_hy = sign(g)(p_hy1 + p_hy3|g|) and S_vy = sign(g) F_z (p_vy1 + p_vy3|g|).
SYMMETRIC_ZERO = ["p_hx1", "p_vx1", "p_hy1", "p_hy3", "p_vy1", "p_vy3", "r_hx1", "r_hy1",
                  "r_vy1", "r_vy3"]


class Variant:
    """A named change of the parameters, the folder it writes to and its default manoeuvres."""

    def __init__(self, name, folder, zero, stems, note):
        self.name, self.folder, self.zero, self.stems, self.note = name, folder, zero, stems, note

    def apply(self, p):
        """Returns `p` with the variant's tyre coefficients set to zero."""
        for key in self.zero:
            setattr(p.tire, key, 0.0)
        return p


VARIANTS = {
    "published": Variant(
        "published", "vehicle3", [],
        ["straight", "step_ay2", "step_ay5", "sine_0p5hz", "sine_1p5hz", "random"],
        "Parameter set 3 exactly as the package ships it."),
    "symmetric": Variant(
        "symmetric", "vehicle3_symmetric", SYMMETRIC_ZERO, ["step_ay2", "step_ay5"],
        "Parameter set 3 with the tyre coefficients " + ", ".join(f"`{k}`" for k in SYMMETRIC_ZERO)
        + " set to zero: the constant force shifts and the camber offsets that the package's"
        " `formula_lateral` switches with the sign of the camber. The model is then left/right"
        " symmetric and rests when driving straight (no sway); the other coefficients, the"
        " camber kinematics (`D_f`, `D_r`) and the camber term of the friction (`p_dy3`) are"
        " unchanged. Only the steps are stored (the folder size); `make_reference.py --variant"
        " symmetric --all` writes every manoeuvre."),
}
