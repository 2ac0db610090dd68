//! A rolling-element (deep-groove ball) bearing with radial internal clearance, Hertzian ball
//! contacts and the varying compliance of the turning ball set (Harris & Kotzalas, *Rolling
//! Bearing Analysis*, 5th ed., CRC 2006, §6–7; Tiwari, Gupta & Prakash, "Effect of radial
//! internal clearance of a ball bearing on the dynamics of a balanced horizontal rotor",
//! J. Sound Vib. 238 (2000) 723–756; Harsha, "Nonlinear dynamic response of a balanced rotor
//! supported on rolling element bearings", Mech. Syst. Signal Process. 19 (2005) 551–578).
//!
//! The inner race moves with the journal node (x, y) [m]; the outer race is grounded. With
//! the outer race fixed and pure rolling, the cage turns at the cage ratio ρ = r_i/(r_i + r_o)
//! of the shaft (inner and outer race radii r_i, r_o [m]), so ball j = 0..Z−1 sits at
//!
//! θ_j = ρ φ + 2π j / Z   (shaft angle φ = `ctx.angle` [rad]).
//!
//! Its contact deflection is δ_j = x cos θ_j + y sin θ_j − γ (radial clearance γ [m]); a ball
//! carries load only while δ_j > 0, with the Hertzian force
//!
//! F_j = max(k δ_j^e + d δ̇_j, 0),   δ̇_j = ẋ cos θ_j + ẏ sin θ_j,
//!
//! (contact stiffness k [N/m^e], exponent e = 3/2 for point contacts, optional viscous contact
//! damping d [N·s/m] switched on and off with the contact, the total clipped at 0 so a
//! separating ball does not pull). The element adds
//!
//! f_e = Σ_j F_j (cos θ_j, sin θ_j)
//!
//! to the left-hand side of M q̈ + C q̇ + K q + f_e = f_ext. Because the ball set turns, the
//! stiffness seen by a fixed load varies with period 2π/(ρ Z) in φ: the varying compliance
//! excitation at the outer-race ball-pass frequency ρ Z Ω
//! ([`BallBearing::varying_compliance_frequency`]).

use std::f64::consts::TAU;

use crate::system::{Context, LocalNonlinearity};

/// A ball bearing on the journal DOFs [x, y] with `balls` balls, radial clearance [m], Hertz
/// contact stiffness [N/m^exponent] and exponent, viscous contact damping [N·s/m] and cage
/// ratio [-].
#[derive(Clone, Debug, PartialEq)]
pub struct BallBearing {
    dofs: [usize; 2],
    /// Number of balls Z.
    balls: usize,
    /// Radial internal clearance γ [m] (negative: a preload).
    clearance: f64,
    /// Hertz contact stiffness k [N/m^e] of one ball (both races in series).
    stiffness: f64,
    /// Load–deflection exponent e [-] (3/2 for balls, 10/9 for rollers).
    exponent: f64,
    /// Viscous contact damping d [N·s/m] of one loaded ball.
    damping: f64,
    /// Cage speed over shaft speed ρ [-].
    cage_ratio: f64,
}

/// The state of one ball: its direction (cos θ, sin θ), deflection δ [m] and, while δ > 0,
/// its unclipped force k δ^e + d δ̇ [N] (0 out of contact).
struct Ball {
    cos: f64,
    sin: f64,
    deflection: f64,
    load: f64,
}

impl BallBearing {
    /// The bearing at global DOFs `x_dof`, `y_dof` with `balls` balls between races of radii
    /// `inner_radius`, `outer_radius` [m] (cage ratio r_i/(r_i + r_o), see
    /// [`BallBearing::cage_ratio_of`]), radial `clearance` [m] and Hertz `stiffness`
    /// [N/m^1.5]; exponent 3/2, no damping. Every finite value is accepted and nothing
    /// panics (zero balls is a bearing that carries nothing).
    pub fn new(
        x_dof: usize,
        y_dof: usize,
        balls: usize,
        inner_radius: f64,
        outer_radius: f64,
        clearance: f64,
        stiffness: f64,
    ) -> Self {
        BallBearing {
            dofs: [x_dof, y_dof],
            balls,
            clearance,
            stiffness,
            exponent: 1.5,
            damping: 0.0,
            cage_ratio: Self::cage_ratio_of(inner_radius, outer_radius),
        }
    }

    /// The cage ratio r_i/(r_i + r_o) of a bearing with fixed outer race and pure rolling
    /// (Harris & Kotzalas 2006, §7; Tiwari et al. 2000, eq. 2), from the inner and outer race
    /// radii [m] at the ball contacts; 0 (a cage at rest) when the ratio is not finite.
    pub fn cage_ratio_of(inner_radius: f64, outer_radius: f64) -> f64 {
        let rho = inner_radius / (inner_radius + outer_radius);
        if rho.is_finite() {
            rho
        } else {
            0.0
        }
    }

    /// With load–deflection exponent e [-] (the stiffness then in [N/m^e]).
    pub fn with_exponent(mut self, exponent: f64) -> Self {
        self.exponent = exponent;
        self
    }

    /// With viscous contact damping d [N·s/m] per loaded ball.
    pub fn with_damping(mut self, damping: f64) -> Self {
        self.damping = damping;
        self
    }

    /// With cage ratio ρ [-] set directly (instead of from the race radii).
    pub fn with_cage_ratio(mut self, cage_ratio: f64) -> Self {
        self.cage_ratio = cage_ratio;
        self
    }

    /// The varying-compliance (outer-race ball-pass) frequency ρ Z Ω [rad/s] at spin speed
    /// `speed` Ω [rad/s]: the frequency at which the ball set's stiffness repeats.
    pub fn varying_compliance_frequency(&self, speed: f64) -> f64 {
        self.balls as f64 * self.cage_ratio * speed
    }

    /// δ^e for δ > 0 (δ √δ for the Hertz exponent).
    fn power(&self, delta: f64) -> f64 {
        if self.exponent == 1.5 {
            delta * delta.sqrt()
        } else {
            delta.powf(self.exponent)
        }
    }

    /// d(δ^e)/dδ = e δ^(e−1) for δ > 0.
    fn slope(&self, delta: f64) -> f64 {
        if self.exponent == 1.5 {
            1.5 * delta.sqrt()
        } else if self.exponent == 0.0 {
            0.0
        } else {
            self.exponent * delta.powf(self.exponent - 1.0)
        }
    }

    /// Ball `j` at `q`, `v` in `ctx`.
    fn ball(&self, ctx: &Context, j: usize, q: &[f64], v: &[f64]) -> Ball {
        let theta = self.cage_ratio * ctx.angle + TAU * j as f64 / self.balls as f64;
        let (sin, cos) = theta.sin_cos();
        let deflection = q[0] * cos + q[1] * sin - self.clearance;
        let load = if deflection > 0.0 {
            self.stiffness * self.power(deflection) + self.damping * (v[0] * cos + v[1] * sin)
        } else {
            0.0
        };
        Ball {
            cos,
            sin,
            deflection,
            load,
        }
    }
}

impl LocalNonlinearity for BallBearing {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(self.clone())
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, ctx: &Context, q: &[f64], v: &[f64], f: &mut [f64]) {
        for j in 0..self.balls {
            let b = self.ball(ctx, j, q, v);
            if b.load > 0.0 {
                f[0] += b.load * b.cos;
                f[1] += b.load * b.sin;
            }
        }
    }
    /// Each loaded ball (δ_j > 0, F_j > 0) adds k e δ_j^(e−1) u_j u_jᵀ to ∂f/∂q and d u_j u_jᵀ
    /// to ∂f/∂q̇, u_j = (cos θ_j, sin θ_j).
    fn add_jacobian(&self, ctx: &Context, q: &[f64], v: &[f64], kq: &mut [f64], cq: &mut [f64]) {
        for j in 0..self.balls {
            let b = self.ball(ctx, j, q, v);
            if b.load > 0.0 {
                let k = self.stiffness * self.slope(b.deflection);
                let u = [b.cos, b.sin];
                for a in 0..2 {
                    for c in 0..2 {
                        kq[a * 2 + c] += k * u[a] * u[c];
                        cq[a * 2 + c] += self.damping * u[a] * u[c];
                    }
                }
            }
        }
    }
    fn depends_on_velocity(&self) -> bool {
        self.damping != 0.0
    }
    fn param_names(&self) -> Vec<String> {
        [
            "clearance",
            "stiffness",
            "exponent",
            "damping",
            "cage_ratio",
            "balls",
        ]
        .map(String::from)
        .to_vec()
    }
    fn param(&self, name: &str) -> Option<f64> {
        Some(match name {
            "clearance" => self.clearance,
            "stiffness" => self.stiffness,
            "exponent" => self.exponent,
            "damping" => self.damping,
            "cage_ratio" => self.cage_ratio,
            "balls" => self.balls as f64,
            _ => return None,
        })
    }
    /// Sets any parameter but `balls` (read-only: the ball count is not a continuous
    /// parameter).
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        let p = match name {
            "clearance" => &mut self.clearance,
            "stiffness" => &mut self.stiffness,
            "exponent" => &mut self.exponent,
            "damping" => &mut self.damping,
            "cage_ratio" => &mut self.cage_ratio,
            _ => return false,
        };
        *p = value;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn force(e: &BallBearing, ctx: &Context, q: &[f64; 2], v: &[f64; 2]) -> [f64; 2] {
        let mut f = [0.0; 2];
        e.add_force(ctx, q, v, &mut f);
        f
    }

    fn at_angle(angle: f64) -> Context {
        Context {
            t: 0.21,
            angle,
            speed: 314.0,
            acceleration: -2.0,
            omega: 157.0,
        }
    }

    /// A bearing of typical size: 8 balls, γ = 10 µm, k = 1e10 N/m^1.5, ρ = 0.4.
    fn bearing() -> BallBearing {
        BallBearing::new(6, 7, 8, 0.02, 0.03, 1e-5, 1e10)
    }

    /// Checks ∂f/∂q and ∂f/∂q̇ against central differences of `add_force` (steps 1e-6 |q| and
    /// 1e-6 |q̇|) and returns the number of loaded balls. It first asserts that every ball's
    /// deflection and unclipped force are at least 0.1 γ resp. 1e-3 k |q|^e away from the
    /// kinks at δ = 0 and F = 0 (≥ 100× what the steps change them by), so the quotient sees
    /// a smooth function: truncation O(h²/δ²) ≲ 1e-9 and rounding ε |f| / h ~ 1e-10 relative
    /// to the largest entry, under the 1e-6 tolerance by orders of magnitude, while a loaded
    /// ball left out would be ≳ 1e-2 of it.
    fn check_jacobian(e: &BallBearing, ctx: &Context, q: [f64; 2], v: [f64; 2]) -> usize {
        let scale_f = e.stiffness * q[0].hypot(q[1]).powf(e.exponent);
        let mut loaded = 0;
        for j in 0..e.balls {
            let b = e.ball(ctx, j, &q, &v);
            assert!(
                b.deflection.abs() > 0.1 * e.clearance,
                "ball {j} at the contact edge"
            );
            assert!(
                b.load == 0.0 || b.load.abs() > 1e-3 * scale_f,
                "ball {j} at F = 0: {} N, δ = {}, q = {q:?}, v = {v:?}, φ = {}, {e:?}",
                b.load,
                b.deflection,
                ctx.angle
            );
            loaded += usize::from(b.load > 0.0);
        }
        let mut kq = [0.0; 4];
        let mut cq = [0.0; 4];
        e.add_jacobian(ctx, &q, &v, &mut kq, &mut cq);
        let hq = 1e-6 * q[0].hypot(q[1]);
        let hv = 1e-6 * v[0].hypot(v[1]).max(1e-3);
        let scale_k = kq.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        let scale_c = cq.iter().fold(e.damping.abs(), |m: f64, x| m.max(x.abs()));
        let (kd, cd) = super::super::finite_difference_jacobians(e, ctx, &q, &v, (hq, hv));
        for i in 0..4 {
            let (a, c) = (i / 2, i % 2);
            assert!(
                (kd[i] - kq[i]).abs() <= 1e-6 * scale_k,
                "∂f{a}/∂q{c} at q = {q:?}: fd {} vs {}",
                kd[i],
                kq[i]
            );
            assert!(
                (cd[i] - cq[i]).abs() <= 1e-6 * scale_c + 1e-9 * scale_k,
                "∂f{a}/∂q̇{c} at q = {q:?}: fd {} vs {}",
                cd[i],
                cq[i]
            );
        }
        loaded
    }

    /// Jacobians against central differences with several balls loaded, at non-zero contexts,
    /// with and without contact damping (including a ball whose damped force is clipped to
    /// 0), with a roller exponent 10/9; out of contact everything is zero.
    #[test]
    fn jacobian_matches_finite_differences() {
        let plain = bearing();
        let damped = bearing().with_damping(2e3);
        let roller = bearing().with_exponent(10.0 / 9.0).with_damping(500.0);
        let q = [3e-5, 1e-5];
        for angle in [0.7, 2.3, -4.1] {
            let ctx = at_angle(angle);
            for e in [&plain, &damped, &roller] {
                let loaded = check_jacobian(e, &ctx, q, [0.01, -0.02]);
                assert!(loaded >= 3, "only {loaded} balls loaded at φ = {angle}");
                check_jacobian(e, &ctx, [-2e-5, 2.5e-5], [-0.005, 0.0]);
            }
        }
        // A fast separation: the lightly loaded balls' damped forces are clipped.
        let ctx = at_angle(0.7);
        let clipped = (0..8)
            .filter(|&j| {
                let b = damped.ball(&ctx, j, &q, &[-0.3, 0.0]);
                b.deflection > 0.0 && b.load < 0.0
            })
            .count();
        assert!(clipped >= 1);
        check_jacobian(&damped, &ctx, q, [-0.3, 0.0]);
        // Out of contact.
        let (mut kq, mut cq) = ([0.0; 4], [0.0; 4]);
        damped.add_jacobian(&ctx, &[4e-6, -5e-6], &[1.0, 1.0], &mut kq, &mut cq);
        assert_eq!((kq, cq), ([0.0; 4], [0.0; 4]));
    }

    /// Stribeck's relation (Harris & Kotzalas, *Rolling Bearing Analysis* 2006, §6.2): with
    /// zero clearance, a radial displacement x along the load line and a ball on it, the
    /// maximum ball load is Q_max = Z/Σ_j cos^(5/2) θ_j · F_r/Z, the sum over the loaded half;
    /// the sum → Z/π ∫₀^{π/2} cos^(5/2) for Z → ∞, i.e. the factor → 4.3701 (Stribeck's 4.37).
    /// Measured: Z = 8: 4.3457, Z = 12: 4.3645, Z = 16: 4.3681 (and Z = 1000: 4.3701). Asserted:
    /// the force matches the exact finite-Z factor to 1e-12 (rounding), and every factor is
    /// within 1 % of 4.37 — the finite-Z sum is a trapezoidal rule of a function with a
    /// |θ − π/2|^(5/2) kink, whose error falls like Z^(−3.5) (0.56 % at Z = 8).
    #[test]
    fn stribeck_maximum_ball_load() {
        let k = 1e10;
        let x = 2e-5;
        let mut measured = Vec::new();
        for z in [8usize, 12, 16, 1000] {
            let e = BallBearing::new(0, 1, z, 0.02, 0.03, 0.0, k);
            // Ball 3 on the load line θ = 0 (mod 2π) at a non-zero shaft angle.
            let rho = e.cage_ratio;
            let ctx = at_angle(TAU * (z as f64 - 3.0) / (z as f64 * rho));
            let f = force(&e, &ctx, &[x, 0.0], &[0.0; 2]);
            assert!(f[1].abs() < 1e-9 * f[0], "symmetric load: {f:?}");
            let q_max = k * x.powf(1.5);
            let factor = z as f64 * q_max / f[0];
            let sum: f64 = (0..z)
                .map(|j| (TAU * j as f64 / z as f64).cos())
                .filter(|c| *c > 0.0)
                .map(|c| c.powf(2.5))
                .sum();
            let exact = z as f64 / sum;
            assert!(
                (factor - exact).abs() < 1e-12 * exact,
                "Z = {z}: {factor} vs {exact}"
            );
            assert!(
                (factor - 4.37).abs() < 0.01 * 4.37,
                "Z = {z}: factor {factor}"
            );
            measured.push((z, factor));
        }
        println!("Stribeck factors Z Q_max / F_r: {measured:?}");
        assert!((measured[3].1 - 4.3701).abs() < 1e-4, "{measured:?}");
    }

    /// The varying compliance: the force is periodic in φ with period 2π/(ρ Z) (the ball set
    /// repeats when each ball reaches its neighbour's place), to rounding (1e-10 relative at
    /// φ ~ 10 rad), but not constant within the period (a ball on the load line vs two
    /// straddling it differ by a few %); the frequency ρ Z Ω matches.
    #[test]
    fn force_is_periodic_with_the_ball_pass_period() {
        let e = BallBearing::new(0, 1, 9, 0.02, 0.03, 1e-5, 1e10).with_damping(300.0);
        let rho = e.cage_ratio;
        assert!((rho - 0.4).abs() < 1e-15);
        let period = TAU / (rho * 9.0);
        assert!((e.varying_compliance_frequency(314.0) - TAU / period * 314.0).abs() < 1e-9);
        for (q, v) in [
            ([3e-5, 1e-5], [0.01, -0.02]),
            ([-1e-5, -2.2e-5], [0.0, 0.03]),
        ] {
            for phi in [0.0, 0.4, 3.3, 10.0] {
                let f0 = force(&e, &at_angle(phi), &q, &v);
                for m in [1.0, 2.0, -1.0] {
                    let f1 = force(&e, &at_angle(phi + m * period), &q, &v);
                    let scale = f0[0].hypot(f0[1]);
                    assert!(
                        (f1[0] - f0[0]).hypot(f1[1] - f0[1]) < 1e-10 * scale,
                        "φ = {phi}: {f0:?} vs {f1:?}"
                    );
                }
            }
        }
        let on_line = force(&e, &at_angle(0.0), &[3e-5, 0.0], &[0.0; 2]);
        let straddle = force(&e, &at_angle(0.5 * period), &[3e-5, 0.0], &[0.0; 2]);
        let change = (on_line[0] - straddle[0]).abs() / on_line[0];
        assert!(change > 1e-2, "relative stiffness variation {change}");
    }

    /// Inside the clearance (|q| < γ) no ball touches: force and Jacobians are exactly zero,
    /// whatever the velocity and the cage angle.
    #[test]
    fn zero_inside_the_clearance() {
        let e = bearing().with_damping(1e3);
        for i in 0..50 {
            let s = i as f64;
            let radius = 0.999e-5 * ((0.37 * s).sin() * 0.5 + 0.5);
            let alpha = 1.3 * s;
            let q = [radius * alpha.cos(), radius * alpha.sin()];
            let v = [(2.1 * s).cos(), (0.7 * s).sin()];
            let ctx = at_angle(0.61 * s);
            assert_eq!(force(&e, &ctx, &q, &v), [0.0; 2]);
            let (mut kq, mut cq) = ([0.0; 4], [0.0; 4]);
            e.add_jacobian(&ctx, &q, &v, &mut kq, &mut cq);
            assert_eq!((kq, cq), ([0.0; 4], [0.0; 4]));
        }
    }

    /// q = 0 is finite for clearance, zero clearance and preload (all balls loaded, the
    /// forces cancelling), also with zero balls and degenerate race radii.
    #[test]
    fn no_nan_at_the_origin() {
        for gamma in [1e-5, 0.0, -1e-5] {
            for e in [
                BallBearing::new(0, 1, 8, 0.02, 0.03, gamma, 1e10).with_damping(100.0),
                BallBearing::new(0, 1, 0, 0.0, 0.0, gamma, 1e10),
                BallBearing::new(0, 1, 7, 0.02, -0.02, gamma, 1e10).with_exponent(0.0),
            ] {
                let ctx = at_angle(1.2);
                let f = force(&e, &ctx, &[0.0; 2], &[0.1, 0.2]);
                let (mut kq, mut cq) = ([0.0; 4], [0.0; 4]);
                e.add_jacobian(&ctx, &[0.0; 2], &[0.1, 0.2], &mut kq, &mut cq);
                assert!(
                    f.iter().chain(&kq).chain(&cq).all(|x| x.is_finite()),
                    "{e:?}"
                );
            }
        }
        let preloaded = BallBearing::new(0, 1, 8, 0.02, 0.03, -1e-5, 1e10);
        let f = force(&preloaded, &at_angle(0.3), &[0.0; 2], &[0.0; 2]);
        assert!(f[0].hypot(f[1]) < 1e-9 * 1e10 * 1e-5f64.powf(1.5), "{f:?}");
    }

    /// Parameters round-trip by name; `balls` is read-only; velocity dependence follows the
    /// damping.
    #[test]
    fn parameters_and_velocity_dependence() {
        let mut e = bearing();
        assert!(!e.depends_on_velocity());
        assert_eq!(e.param("balls"), Some(8.0));
        assert!(!e.set_param("balls", 9.0));
        assert_eq!(e.param("balls"), Some(8.0));
        for (i, name) in e.param_names().iter().enumerate() {
            if name != "balls" {
                assert!(e.set_param(name, i as f64 + 0.5));
                assert_eq!(e.param(name), Some(i as f64 + 0.5));
            }
        }
        assert!(e.depends_on_velocity());
        assert!(!e.set_param("gap", 1.0));
        assert_eq!(e.param("gap"), None);
        assert_eq!(e.dofs(), &[6, 7]);
    }
}
