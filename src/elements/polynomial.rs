//! A polynomial force over several DOFs (NLvib's `polynomialStiffness` element, Krack & Gross,
//! *Harmonic Balance for Nonlinear Vibration Problems*, Springer 2019, §A):
//!
//! f_a(q) = Σ_z C[a][z] · Π_b q_b^E[z][b],   a = 1..m (local DOFs), z = 1..monomials,
//!
//! added to the left-hand side of M q̈ + C q̇ + K q + f_nl = f_ext. It expresses any polynomial
//! stiffness, e.g. the isotropic (von Kármán) shaft stiffening f = γ (x² + y²) (x, y) with the
//! monomials x³, x y², x² y, y³ and C = [[γ, γ, 0, 0], [0, 0, γ, γ]].

use crate::system::{Context, LocalNonlinearity};

/// f_a = Σ_z C[a][z] Π_b q_b^E[z][b] on DOFs `dofs` [N].
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    dofs: Vec<usize>,
    /// E[z][b]: the exponent of local DOF b in monomial z.
    exponents: Vec<Vec<u32>>,
    /// C[a][z]: the coefficient of monomial z in the force on local DOF a [N/m^Σ E[z]].
    coefficients: Vec<Vec<f64>>,
}

impl Polynomial {
    /// The element on global `dofs` with `exponents[z][b]` and `coefficients[a][z]`; errors
    /// name the first size that does not fit.
    pub fn new(
        dofs: Vec<usize>,
        exponents: Vec<Vec<u32>>,
        coefficients: Vec<Vec<f64>>,
    ) -> Result<Self, String> {
        let m = dofs.len();
        if m == 0 {
            return Err("dofs: expected at least one DOF".into());
        }
        for (z, e) in exponents.iter().enumerate() {
            if e.len() != m {
                return Err(format!(
                    "exponents[{z}]: expected {m} exponents (one per DOF), got {}",
                    e.len()
                ));
            }
        }
        if coefficients.len() != m {
            return Err(format!(
                "coefficients: expected {m} rows (one per DOF), got {}",
                coefficients.len()
            ));
        }
        for (a, c) in coefficients.iter().enumerate() {
            if c.len() != exponents.len() {
                return Err(format!(
                    "coefficients[{a}]: expected {} entries (one per monomial), got {}",
                    exponents.len(),
                    c.len()
                ));
            }
        }
        Ok(Polynomial {
            dofs,
            exponents,
            coefficients,
        })
    }

    /// The isotropic cubic stiffening f = γ (x² + y²) (x, y) of a shaft at DOFs x, y [N/m³].
    pub fn isotropic_cubic(x: usize, y: usize, gamma: f64) -> Self {
        Polynomial {
            dofs: vec![x, y],
            exponents: vec![vec![3, 0], vec![1, 2], vec![2, 1], vec![0, 3]],
            coefficients: vec![vec![gamma, gamma, 0.0, 0.0], vec![0.0, 0.0, gamma, gamma]],
        }
    }

    /// Π_b q_b^E[z][b].
    fn monomial(&self, z: usize, q: &[f64]) -> f64 {
        self.exponents[z]
            .iter()
            .zip(q)
            .map(|(&e, &x)| x.powi(e as i32))
            .product()
    }

    /// ∂/∂q_k of monomial z.
    fn monomial_slope(&self, z: usize, k: usize, q: &[f64]) -> f64 {
        let e = &self.exponents[z];
        if e[k] == 0 {
            return 0.0;
        }
        let mut p = e[k] as f64 * q[k].powi(e[k] as i32 - 1);
        for (b, (&eb, &x)) in e.iter().zip(q).enumerate() {
            if b != k {
                p *= x.powi(eb as i32);
            }
        }
        p
    }
}

impl LocalNonlinearity for Polynomial {
    fn clone_box(&self) -> Box<dyn LocalNonlinearity> {
        Box::new(self.clone())
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn add_force(&self, _ctx: &Context, q: &[f64], _v: &[f64], f: &mut [f64]) {
        for z in 0..self.exponents.len() {
            let p = self.monomial(z, q);
            for (fa, c) in f.iter_mut().zip(&self.coefficients) {
                *fa += c[z] * p;
            }
        }
    }
    fn add_jacobian(&self, _ctx: &Context, q: &[f64], _v: &[f64], kq: &mut [f64], _cq: &mut [f64]) {
        let m = self.dofs.len();
        for z in 0..self.exponents.len() {
            for k in 0..m {
                let d = self.monomial_slope(z, k, q);
                if d != 0.0 {
                    for a in 0..m {
                        kq[a * m + k] += self.coefficients[a][z] * d;
                    }
                }
            }
        }
    }
    fn param_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (a, c) in self.coefficients.iter().enumerate() {
            for z in 0..c.len() {
                v.push(format!("coefficients[{a}][{z}]"));
            }
        }
        v
    }
    fn param(&self, name: &str) -> Option<f64> {
        let (a, z) = parse_index(name)?;
        self.coefficients.get(a)?.get(z).copied()
    }
    fn set_param(&mut self, name: &str, value: f64) -> bool {
        match parse_index(name).and_then(|(a, z)| self.coefficients.get_mut(a)?.get_mut(z)) {
            Some(c) => {
                *c = value;
                true
            }
            None => false,
        }
    }
}

/// `coefficients[a][z]` → (a, z).
fn parse_index(name: &str) -> Option<(usize, usize)> {
    let rest = name.strip_prefix("coefficients[")?.strip_suffix(']')?;
    let (a, z) = rest.split_once("][")?;
    Some((a.parse().ok()?, z.parse().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Analytic Jacobian against central differences (step 1e-6, error O(h²) ~ 1e-12 relative
    /// to the entries), for a 3-DOF element with mixed monomials including a constant and
    /// zero exponents.
    #[test]
    fn jacobian_matches_finite_differences() {
        let p = Polynomial::new(
            vec![4, 1, 7],
            vec![
                vec![3, 0, 0],
                vec![1, 2, 0],
                vec![0, 1, 1],
                vec![0, 0, 0],
                vec![2, 1, 3],
            ],
            vec![
                vec![2.0, -1.5, 0.3, 0.7, 1.1],
                vec![0.0, 4.0, -2.0, 0.0, 0.5],
                vec![1.0, 0.0, 0.0, -3.0, 2.5],
            ],
        )
        .unwrap();
        let q = [0.31, -0.72, 0.45];
        let mut kq = vec![0.0; 9];
        p.add_jacobian(&Context::default(), &q, &[0.0; 3], &mut kq, &mut [0.0; 9]);
        let h = 1e-6;
        for k in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += h;
            qm[k] -= h;
            let (mut fp, mut fm) = ([0.0; 3], [0.0; 3]);
            p.add_force(&Context::default(), &qp, &[0.0; 3], &mut fp);
            p.add_force(&Context::default(), &qm, &[0.0; 3], &mut fm);
            for a in 0..3 {
                let fd = (fp[a] - fm[a]) / (2.0 * h);
                assert!(
                    (fd - kq[a * 3 + k]).abs() < 1e-8,
                    "∂f{a}/∂q{k}: {fd} vs {}",
                    kq[a * 3 + k]
                );
            }
        }
    }

    /// The isotropic form is γ r² times the position: radial, of magnitude γ r³.
    #[test]
    fn isotropic_cubic_is_radial() {
        let p = Polynomial::isotropic_cubic(0, 1, 2.0);
        let mut f = [0.0; 2];
        p.add_force(&Context::default(), &[0.3, 0.4], &[0.0; 2], &mut f);
        assert!((f[0] - 2.0 * 0.25 * 0.3).abs() < 1e-15 && (f[1] - 2.0 * 0.25 * 0.4).abs() < 1e-15);
    }

    /// Sizes that do not fit are named.
    #[test]
    fn sizes_are_checked() {
        let e = Polynomial::new(vec![0, 1], vec![vec![1]], vec![vec![1.0], vec![1.0]]);
        assert!(e.unwrap_err().starts_with("exponents[0]"));
        let e = Polynomial::new(vec![0], vec![vec![1]], vec![vec![1.0, 2.0]]);
        assert!(e.unwrap_err().starts_with("coefficients[0]"));
    }
}
