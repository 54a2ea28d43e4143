//! The switching terms of the chapter-2 sliding-mode observer and how they
//! treat small residuals (Remark 2.3 of the book; `docs/theory/ch2.md`).
//!
//! Both switching terms of (2.16) are one output injection
//! `φ₁ + φ₂ = κ W e_y` with the scalar gain
//!
//! ```text
//!   κ = c / (2 e_yᵀe_y),     c = c₁(α̂) + c₂(α̂) x̂ᵀx̂ ≥ 0,
//! ```
//!
//! singular at `e_y = 0`.  [`Switching`] says what replaces it near zero:
//!
//! * [`Switching::DeadZone`]: `κ = 0` while `‖e_y‖ ≤ ε_y` (the book);
//! * [`Switching::BoundaryLayer`]: `e_yᵀe_y` replaced by
//!   `max(e_yᵀe_y, ε_y²)` (continuous in `e_y`);
//! * [`Switching::Off`]: `κ = 0` always (the Luenberger part only).
//!
//! [`SwitchingForm`] is the form without its threshold, with the names
//! design files and command lines use (`dead_zone`, `boundary_layer`,
//! `off`): [`SwitchingForm::name`] and [`core::str::FromStr`] (a serde
//! user deserializes through them; the crate itself depends on `libm`
//! only).

use core::fmt;
use core::str::FromStr;

use crate::real::Real;

/// How the discontinuous terms treat small residuals (Remark 2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching<R: Real> {
    /// `φ₁ = φ₂ = 0` while `‖e_y‖ ≤ ε_y` (the book).
    DeadZone {
        /// `ε_y > 0`, in the units of `y`.
        eps_y: R,
    },
    /// `e_yᵀe_y → max(e_yᵀe_y, ε_y²)` (continuous, Lipschitz).
    BoundaryLayer {
        /// `ε_y > 0`, in the units of `y`.
        eps_y: R,
    },
    /// No switching terms (the Luenberger part only; for comparisons).
    Off,
}

impl<R: Real> Switching<R> {
    /// The form `form` with the threshold `eps_y` (ignored for
    /// [`SwitchingForm::Off`]).
    pub fn new(form: SwitchingForm, eps_y: R) -> Self {
        match form {
            SwitchingForm::DeadZone => Switching::DeadZone { eps_y },
            SwitchingForm::BoundaryLayer => Switching::BoundaryLayer { eps_y },
            SwitchingForm::Off => Switching::Off,
        }
    }

    /// The form without its threshold.
    pub fn form(&self) -> SwitchingForm {
        match self {
            Switching::DeadZone { .. } => SwitchingForm::DeadZone,
            Switching::BoundaryLayer { .. } => SwitchingForm::BoundaryLayer,
            Switching::Off => SwitchingForm::Off,
        }
    }

    /// The threshold `ε_y`, `None` for [`Switching::Off`].
    pub fn eps_y(&self) -> Option<R> {
        match *self {
            Switching::DeadZone { eps_y } | Switching::BoundaryLayer { eps_y } => Some(eps_y),
            Switching::Off => None,
        }
    }

    /// `ε_y` finite and positive (always true for [`Switching::Off`]).
    pub fn is_valid(&self) -> bool {
        match self.eps_y() {
            Some(eps_y) => eps_y.is_finite() && eps_y > R::ZERO,
            None => true,
        }
    }

    /// The injection gain `κ` for `c = c₁(α̂) + c₂(α̂) x̂ᵀx̂` and
    /// `n2 = e_yᵀe_y` (module doc): `c / (2 n2)` outside the dead zone,
    /// `c / (2 max(n2, ε_y²))` in the boundary layer, 0 when off or inside
    /// the dead zone.  Not finite when `n2 = 0` outside a dead zone of
    /// positive width or when `c` overflows; callers check.
    #[inline(always)]
    pub fn gain(&self, c: R, n2: R) -> R {
        let two = R::ONE + R::ONE;
        match *self {
            Switching::Off => R::ZERO,
            Switching::DeadZone { eps_y } => {
                if n2.sqrt() > eps_y {
                    c / (two * n2)
                } else {
                    R::ZERO
                }
            }
            Switching::BoundaryLayer { eps_y } => {
                let den = if n2 > eps_y * eps_y {
                    n2
                } else {
                    eps_y * eps_y
                };
                c / (two * den)
            }
        }
    }
}

/// The form of the switching terms without its threshold `ε_y`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SwitchingForm {
    /// [`Switching::DeadZone`]: `dead_zone`.
    DeadZone,
    /// [`Switching::BoundaryLayer`]: `boundary_layer`.
    BoundaryLayer,
    /// [`Switching::Off`]: `off`.
    Off,
}

impl SwitchingForm {
    /// Every form, in declaration order.
    pub const ALL: [SwitchingForm; 3] = [
        SwitchingForm::DeadZone,
        SwitchingForm::BoundaryLayer,
        SwitchingForm::Off,
    ];

    /// The name in design files and on command lines: `dead_zone`,
    /// `boundary_layer` or `off` (snake case of the variant).
    pub const fn name(self) -> &'static str {
        match self {
            SwitchingForm::DeadZone => "dead_zone",
            SwitchingForm::BoundaryLayer => "boundary_layer",
            SwitchingForm::Off => "off",
        }
    }

    /// The name in prose: `dead zone`, `boundary layer` or `off`.
    pub const fn label(self) -> &'static str {
        match self {
            SwitchingForm::DeadZone => "dead zone",
            SwitchingForm::BoundaryLayer => "boundary layer",
            SwitchingForm::Off => "off",
        }
    }
}

impl fmt::Display for SwitchingForm {
    /// Writes [`SwitchingForm::name`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`SwitchingForm::name`]'s.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnknownSwitchingForm;

impl fmt::Display for UnknownSwitchingForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("expected \"dead_zone\", \"boundary_layer\" or \"off\"")
    }
}

impl FromStr for SwitchingForm {
    type Err = UnknownSwitchingForm;

    /// Parses [`SwitchingForm::name`] exactly (case-sensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SwitchingForm::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or(UnknownSwitchingForm)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for form in SwitchingForm::ALL {
            assert_eq!(form.name().parse::<SwitchingForm>(), Ok(form));
            assert_eq!(Switching::new(form, 0.01).form(), form);
        }
        assert_eq!(
            "Dead_Zone".parse::<SwitchingForm>(),
            Err(UnknownSwitchingForm)
        );
    }

    #[test]
    fn gain_follows_the_form() {
        let (c, eps) = (3.0, 0.1);
        assert_eq!(Switching::Off.gain(c, 1.0), 0.0);
        let dz = Switching::DeadZone { eps_y: eps };
        assert_eq!(dz.gain(c, 0.5 * eps * eps), 0.0);
        assert_eq!(dz.gain(c, 4.0 * eps * eps), c / (2.0 * 4.0 * eps * eps));
        let bl = Switching::BoundaryLayer { eps_y: eps };
        assert_eq!(bl.gain(c, 0.25 * eps * eps), c / (2.0 * eps * eps));
        assert_eq!(bl.gain(c, 4.0), c / 8.0);
        assert!(!Switching::DeadZone { eps_y: 0.0 }.is_valid());
        assert!(Switching::<f64>::Off.is_valid());
    }
}
