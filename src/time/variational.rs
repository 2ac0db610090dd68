//! The variational equations of x' = f(t, x) integrated alongside the orbit:
//! x' = f(t, x), Y' = ∂f/∂x(t, x) Y, with Y an n × k matrix (k = n for the monodromy
//! matrix Φ(T) from Y(0) = I; k = 1 for a tangent vector in Lyapunov exponents).

use crate::system::{FirstOrderSystem, Param, ParamId};
use faer::Mat;

/// Parameter, its value, the difference step and scratch for f(p ± h).
type Sensitivity = (Param, f64, f64, Vec<f64>, Vec<f64>);

/// The augmented system z = [x; vec(Y)] (Y column-major) of dimension n(1 + k).
pub struct Variational<'a, S: FirstOrderSystem + ?Sized> {
    /// The underlying system.
    pub sys: &'a mut S,
    jac: &'a mut Mat<f64>,
    k: usize,
    /// Parameter sensitivity: the last column s obeys s' = J s + ∂f/∂p (central differences
    /// of the rhs in p with step `h`), with scratch for f(p ± h).
    sens: Option<Sensitivity>,
}

impl<'a, S: FirstOrderSystem + ?Sized> Variational<'a, S> {
    /// Wraps `sys` with `columns` tangent vectors; `jac` is n × n scratch for ∂f/∂x.
    pub fn new(sys: &'a mut S, jac: &'a mut Mat<f64>, columns: usize) -> Self {
        let n = sys.dim();
        if jac.nrows() != n || jac.ncols() != n {
            *jac = Mat::zeros(n, n);
        }
        Variational {
            sys,
            jac,
            k: columns,
            sens: None,
        }
    }

    /// Makes the last of the columns a parameter sensitivity s = ∂x/∂p at parameter value
    /// `p` of `param`: s' = J s + ∂f/∂p, ∂f/∂p by central differences of the rhs with step
    /// h = 1e-6 max(|p|, 1e-2) (truncation ~h², rounding ~ε/h: both ≲ 1e-10 relative).
    pub fn with_sensitivity(mut self, param: Param, p: f64) -> Self {
        let n = self.sys.dim();
        let h = 1e-6 * p.abs().max(1e-2);
        self.sens = Some((param, p, h, vec![0.0; n], vec![0.0; n]));
        self
    }
}

impl<S: FirstOrderSystem + ?Sized> FirstOrderSystem for Variational<'_, S> {
    fn dim(&self) -> usize {
        self.sys.dim() * (1 + self.k)
    }

    fn rhs_into(&mut self, t: f64, z: &[f64], dz: &mut [f64]) {
        let n = self.sys.dim();
        let (x, y) = z.split_at(n);
        let (dx, dy) = dz.split_at_mut(n);
        self.sys.rhs_into(t, x, dx);
        self.sys.jacobian_into(t, x, self.jac.as_mut());
        let j = &*self.jac;
        for c in 0..self.k {
            let yc = &y[c * n..(c + 1) * n];
            let out = &mut dy[c * n..(c + 1) * n];
            out.iter_mut().for_each(|v| *v = 0.0);
            for l in 0..n {
                let ylc = yc[l];
                if ylc != 0.0 {
                    let col = j.col(l);
                    for i in 0..n {
                        out[i] += col[i] * ylc;
                    }
                }
            }
        }
        if let Some((id, p, h, fp, fm)) = self.sens.as_mut() {
            self.sys.set_param_of(id, *p + *h);
            self.sys.rhs_into(t, x, fp);
            self.sys.set_param_of(id, *p - *h);
            self.sys.rhs_into(t, x, fm);
            self.sys.set_param_of(id, *p);
            let out = &mut dy[(self.k - 1) * n..self.k * n];
            for i in 0..n {
                out[i] += (fp[i] - fm[i]) / (2.0 * *h);
            }
        }
    }

    fn forcing_period(&self) -> Option<f64> {
        self.sys.forcing_period()
    }
    fn param(&self, id: &ParamId) -> Option<f64> {
        self.sys.param(id)
    }
    fn set_param(&mut self, id: &ParamId, value: f64) -> bool {
        self.sys.set_param(id, value)
    }
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        self.sys.resolve_param(id)
    }
    fn param_of(&self, p: &Param) -> Option<f64> {
        self.sys.param_of(p)
    }
    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        self.sys.set_param_of(p, value)
    }
    fn param_names(&self) -> Vec<String> {
        self.sys.param_names()
    }
}
