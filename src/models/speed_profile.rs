//! Prescribed spin-speed histories Ω(t) for run-ups and coast-downs: the shaft angle
//! φ(t) = ∫₀ᵗ Ω dτ, Ω(t) and Ω̇(t) that unbalances, gyroscopic and bearing terms and the
//! elements' context follow in the time domain.

use crate::system::Spin;

/// A spin-speed history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedProfile {
    /// Ω = `from` + (`to` − `from`) t / `duration` for 0 ≤ t ≤ `duration` [s], then `to`:
    /// a run-up (or coast-down) at constant angular acceleration [rad/s].
    Ramp {
        /// Ω(0) [rad/s].
        from: f64,
        /// Ω after the ramp [rad/s].
        to: f64,
        /// Length of the ramp [s], > 0.
        duration: f64,
    },
}

impl SpeedProfile {
    /// Shaft angle, speed and acceleration at time `t` [s] (t < 0 is before the ramp).
    pub fn spin(&self, t: f64) -> Spin {
        match *self {
            SpeedProfile::Ramp { from, to, duration } => {
                let a = (to - from) / duration;
                if t <= 0.0 {
                    Spin::steady(from, t)
                } else if t < duration {
                    Spin {
                        angle: from * t + 0.5 * a * t * t,
                        speed: from + a * t,
                        acceleration: a,
                    }
                } else {
                    Spin {
                        angle: 0.5 * (from + to) * duration + to * (t - duration),
                        speed: to,
                        acceleration: 0.0,
                    }
                }
            }
        }
    }

    /// The largest speed reached [rad/s].
    pub fn top_speed(&self) -> f64 {
        match *self {
            SpeedProfile::Ramp { from, to, .. } => from.abs().max(to.abs()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The angle is the integral of the speed (trapezoidal rule exact for a piecewise-linear
    /// Ω) and continuous at the ramp's end.
    #[test]
    fn angle_integrates_speed() {
        let p = SpeedProfile::Ramp {
            from: 10.0,
            to: 110.0,
            duration: 2.0,
        };
        let n = 3000;
        let (mut angle, dt) = (0.0, 3.0 / n as f64);
        for i in 0..n {
            let (a, b) = (
                p.spin(i as f64 * dt).speed,
                p.spin((i + 1) as f64 * dt).speed,
            );
            angle += 0.5 * (a + b) * dt;
        }
        assert!((p.spin(3.0).angle - angle).abs() < 1e-9 * angle);
        assert_eq!(p.spin(1.0).acceleration, 50.0);
        assert_eq!(p.spin(2.5).acceleration, 0.0);
    }
}
