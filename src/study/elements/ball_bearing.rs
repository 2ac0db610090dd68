//! `ball_bearing`: a rolling-element bearing at a node, Hertzian ball contacts with a radial
//! clearance and the cage turning at the ball-pass rate (varying compliance).

use super::{ElementKind, Placement};
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// Keys of `ball_bearing`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallBearing {
    /// Number of balls.
    pub balls: usize,
    /// Radial internal clearance [m], ≥ 0.
    pub clearance: f64,
    /// Hertzian contact stiffness [N/m^exponent].
    pub stiffness: f64,
    /// Inner race radius [m].
    pub inner_radius: f64,
    /// Outer race radius [m].
    pub outer_radius: f64,
    /// Load–deflection exponent (default 1.5: point contact).
    #[serde(default = "three_halves")]
    pub exponent: f64,
    /// Contact damping [N·s/m] (default 0).
    #[serde(default)]
    pub damping: f64,
}

fn three_halves() -> f64 {
    1.5
}

impl ElementKind for BallBearing {
    const NAME: &'static str = "ball_bearing";
    const SUMMARY: &'static str =
        "rolling-element bearing: clearance, Hertzian balls, cage turning (varying compliance)";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let (x, y) = at.pair()?;
        if !(1..=1000).contains(&self.balls) {
            return Err(at.error(
                "balls",
                format!("expected 1..=1000 balls, found {}", self.balls),
            ));
        }
        at.non_negative(self.clearance, "clearance", "a radial clearance [m]")?;
        at.non_negative(self.stiffness, "stiffness", "a contact stiffness")?;
        at.non_negative(self.damping, "damping", "a contact damping [N·s/m]")?;
        at.finite(self.exponent, "exponent")?;
        if !(1.0..=3.0).contains(&self.exponent) {
            return Err(at.error(
                "exponent",
                format!(
                    "expected a contact exponent in [1, 3] (Hertz: 1.5), found {}",
                    self.exponent
                ),
            ));
        }
        for (k, v) in [
            ("inner_radius", self.inner_radius),
            ("outer_radius", self.outer_radius),
        ] {
            at.finite(v, k)?;
            if v <= 0.0 {
                return Err(at.error(k, format!("expected a race radius > 0 [m], found {v}")));
            }
        }
        if self.outer_radius <= self.inner_radius {
            return Err(at.error(
                "outer_radius",
                "expected an outer race radius larger than the inner one",
            ));
        }
        Ok(Box::new(
            crate::elements::BallBearing::new(
                x,
                y,
                self.balls,
                self.inner_radius,
                self.outer_radius,
                self.clearance,
                self.stiffness,
            )
            .with_exponent(self.exponent)
            .with_damping(self.damping),
        ))
    }
}
