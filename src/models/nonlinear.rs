//! Local nonlinear force elements of the generic mechanical model. Each acts on one DOF
//! (grounded) or on the relative displacement δ = q_i − q_j of two DOFs, and adds its force to
//! the left-hand side of M q'' + C q' + K q + f_nl = f_ext.

use crate::system::{Context, LocalNonlinearity};

/// Where an element acts: grounded on one DOF or between two.
#[derive(Clone, Debug, PartialEq)]
pub enum Attachment {
    /// f acts on DOF i with δ = q_i.
    Grounded(usize),
    /// f acts on i and −f on j with δ = q_i − q_j.
    Between(usize, usize),
}

impl Attachment {
    fn dofs(&self) -> Vec<usize> {
        match *self {
            Attachment::Grounded(i) => vec![i],
            Attachment::Between(i, j) => vec![i, j],
        }
    }
}

/// Relative coordinate of an element from its local DOF values.
#[inline]
fn relative(x: &[f64]) -> f64 {
    if x.len() == 2 {
        x[0] - x[1]
    } else {
        x[0]
    }
}

/// Adds a scalar force `s` (along δ) into the local forces.
#[inline]
fn scatter(s: f64, f: &mut [f64]) {
    f[0] += s;
    if f.len() == 2 {
        f[1] -= s;
    }
}

/// Adds a scalar stiffness `k` = ∂s/∂δ into a row-major local Jacobian.
#[inline]
fn scatter_jac(k: f64, jac: &mut [f64]) {
    if jac.len() == 4 {
        jac[0] += k;
        jac[1] -= k;
        jac[2] -= k;
        jac[3] += k;
    } else {
        jac[0] += k;
    }
}

/// A polynomial spring s(δ) = Σ_k c_k δ^k, k = 1..=m [N]. The cubic spring is the case
/// `coefficients = [0, 0, c]`.
#[derive(Clone, Debug)]
pub struct PolynomialSpring {
    dofs: Vec<usize>,
    /// c_1, c_2, … [N/m^k]
    pub coefficients: Vec<f64>,
    cubic_only: bool,
}

impl PolynomialSpring {
    /// General polynomial spring with coefficients c_1, c_2, …
    pub fn new(at: Attachment, coefficients: Vec<f64>) -> Self {
        PolynomialSpring {
            dofs: at.dofs(),
            coefficients,
            cubic_only: false,
        }
    }
    /// Cubic spring s = c δ³ [N], c in [N/m³].
    pub fn cubic(at: Attachment, coefficient: f64) -> Self {
        PolynomialSpring {
            dofs: at.dofs(),
            coefficients: vec![0.0, 0.0, coefficient],
            cubic_only: true,
        }
    }
    fn value_and_slope(&self, d: f64) -> (f64, f64) {
        // Horner for s and s'.
        let mut s = 0.0;
        let mut ds = 0.0;
        for &c in self.coefficients.iter().rev() {
            ds = ds * d + s;
            s = s * d + c;
        }
        (s * d, ds * d + s)
    }
}

impl LocalNonlinearity for PolynomialSpring {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(self.clone())
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, _ctx: &Context, q: &[f64], _v: &[f64], f: &mut [f64]) {
        scatter(self.value_and_slope(relative(q)).0, f);
    }
    fn add_jacobian(&self, _ctx: &Context, q: &[f64], _v: &[f64], kq: &mut [f64], _cq: &mut [f64]) {
        scatter_jac(self.value_and_slope(relative(q)).1, kq);
    }
    fn polynomial(&self) -> Option<&[f64]> {
        Some(&self.coefficients)
    }
    fn param_names(&self) -> Vec<String> {
        if self.cubic_only {
            vec!["coefficient".into()]
        } else {
            (0..self.coefficients.len())
                .map(|k| format!("coefficients[{k}]"))
                .collect()
        }
    }
    fn param(&self, name: &str) -> Option<f64> {
        if self.cubic_only && name == "coefficient" {
            return Some(self.coefficients[2]);
        }
        index_of("coefficients", name).and_then(|k| self.coefficients.get(k).copied())
    }
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        if self.cubic_only && name == "coefficient" {
            self.coefficients[2] = value;
            return true;
        }
        match index_of("coefficients", name) {
            Some(k) if k < self.coefficients.len() && !self.cubic_only => {
                self.coefficients[k] = value;
                true
            }
            _ => false,
        }
    }
}

/// Parses `base[k]` into k.
fn index_of(base: &str, name: &str) -> Option<usize> {
    name.strip_prefix(base)?
        .strip_prefix('[')?
        .strip_suffix(']')?
        .parse()
        .ok()
}

/// A one-sided (unilateral) contact spring: s = k (δ − g) for δ > g, 0 otherwise [N], with gap
/// g ≥ 0 [m] and contact stiffness k [N/m]. Piecewise linear: harmonic balance resolves the
/// kink with its time samples, so use many samples. With `smoothing` ε > 0 [m] the kink is
/// rounded, s = k ½[(δ − g) + √((δ − g)² + ε²)], which gives continuation a continuous
/// Jacobian near flat folds (ε ≪ gap changes the response by O(ε)).
#[derive(Clone, Debug)]
pub struct UnilateralSpring {
    dofs: Vec<usize>,
    /// Gap before contact [m].
    pub gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
    /// Smoothing length ε [m] (0 = exact kink).
    pub smoothing: f64,
}

impl UnilateralSpring {
    /// Contact at `at` with `gap` [m] and `stiffness` [N/m].
    pub fn new(at: Attachment, gap: f64, stiffness: f64) -> Self {
        UnilateralSpring {
            dofs: at.dofs(),
            gap,
            stiffness,
            smoothing: 0.0,
        }
    }

    /// Rounds the kink over a length `eps` [m].
    pub fn with_smoothing(mut self, eps: f64) -> Self {
        self.smoothing = eps;
        self
    }

    /// Force and slope along δ.
    fn value_and_slope(&self, d: f64) -> (f64, f64) {
        let pen = d - self.gap;
        if self.smoothing > 0.0 {
            let r = pen.hypot(self.smoothing);
            (
                0.5 * self.stiffness * (pen + r),
                0.5 * self.stiffness * (1.0 + pen / r),
            )
        } else if pen > 0.0 {
            (self.stiffness * pen, self.stiffness)
        } else {
            (0.0, 0.0)
        }
    }
}

impl LocalNonlinearity for UnilateralSpring {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(self.clone())
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, _ctx: &Context, q: &[f64], _v: &[f64], f: &mut [f64]) {
        scatter(self.value_and_slope(relative(q)).0, f);
    }
    fn add_jacobian(&self, _ctx: &Context, q: &[f64], _v: &[f64], kq: &mut [f64], _cq: &mut [f64]) {
        scatter_jac(self.value_and_slope(relative(q)).1, kq);
    }
    fn param_names(&self) -> Vec<String> {
        vec!["gap".into(), "stiffness".into(), "smoothing".into()]
    }
    fn param(&self, name: &str) -> Option<f64> {
        match name {
            "gap" => Some(self.gap),
            "stiffness" => Some(self.stiffness),
            "smoothing" => Some(self.smoothing),
            _ => None,
        }
    }
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        match name {
            "gap" => self.gap = value,
            "stiffness" => self.stiffness = value,
            "smoothing" => self.smoothing = value,
            _ => return false,
        }
        true
    }
}

/// A quadratic (velocity-squared) damper: s = c δ̇ |δ̇| [N], c in [N·s²/m²].
#[derive(Clone, Debug)]
pub struct QuadraticDamper {
    dofs: Vec<usize>,
    /// Coefficient [N·s²/m²].
    pub coefficient: f64,
}

impl QuadraticDamper {
    /// Damper at `at` with `coefficient` [N·s²/m²].
    pub fn new(at: Attachment, coefficient: f64) -> Self {
        QuadraticDamper {
            dofs: at.dofs(),
            coefficient,
        }
    }
}

impl LocalNonlinearity for QuadraticDamper {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(self.clone())
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, _ctx: &Context, _q: &[f64], v: &[f64], f: &mut [f64]) {
        let r = relative(v);
        scatter(self.coefficient * r * r.abs(), f);
    }
    fn add_jacobian(&self, _ctx: &Context, _q: &[f64], v: &[f64], _kq: &mut [f64], cq: &mut [f64]) {
        scatter_jac(2.0 * self.coefficient * relative(v).abs(), cq);
    }
    fn depends_on_velocity(&self) -> bool {
        true
    }
    fn param_names(&self) -> Vec<String> {
        vec!["coefficient".into()]
    }
    fn param(&self, name: &str) -> Option<f64> {
        (name == "coefficient").then_some(self.coefficient)
    }
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        if name == "coefficient" {
            self.coefficient = value;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each element's analytic Jacobian against central differences of its own force.
    #[test]
    fn jacobians_match_finite_differences() {
        let elems: Vec<Box<dyn LocalNonlinearity>> = vec![
            Box::new(PolynomialSpring::new(
                Attachment::Between(0, 1),
                vec![0.3, -0.7, 1.1],
            )),
            Box::new(PolynomialSpring::cubic(Attachment::Grounded(0), 0.5)),
            Box::new(UnilateralSpring::new(Attachment::Between(0, 1), 0.1, 50.0)),
            Box::new(
                UnilateralSpring::new(Attachment::Between(0, 1), 1.2, 50.0).with_smoothing(0.05),
            ),
            Box::new(QuadraticDamper::new(Attachment::Between(0, 1), 0.2)),
        ];
        let q = [0.9, -0.4];
        let v = [0.3, -1.2];
        for e in &elems {
            let m = e.dofs().len();
            let (ql, vl) = (&q[..m], &v[..m]);
            let mut kq = vec![0.0; m * m];
            let mut cq = vec![0.0; m * m];
            e.add_jacobian(&Context::default(), ql, vl, &mut kq, &mut cq);
            for j in 0..m {
                let h = 1e-6;
                for (jac, on_v) in [(&kq, false), (&cq, true)] {
                    let (mut a, mut b) = (ql.to_vec(), vl.to_vec());
                    let (mut c, mut d) = (ql.to_vec(), vl.to_vec());
                    if on_v {
                        b[j] += h;
                        d[j] -= h;
                    } else {
                        a[j] += h;
                        c[j] -= h;
                    }
                    let (mut fp, mut fm) = (vec![0.0; m], vec![0.0; m]);
                    e.add_force(&Context::default(), &a, &b, &mut fp);
                    e.add_force(&Context::default(), &c, &d, &mut fm);
                    for i in 0..m {
                        let fd = (fp[i] - fm[i]) / (2.0 * h);
                        assert!((jac[i * m + j] - fd).abs() < 1e-6, "{i},{j}");
                    }
                }
            }
        }
    }
}
