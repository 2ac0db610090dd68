//! Branch switching: starting a continuation on the branch that crosses a located branch
//! point of another.

use super::{Palc, StepOutcome, Which};
use crate::system::{Residual, Status};

impl<R: Residual + ?Sized> Palc<'_, R> {
    /// Starts on the branch that crosses another at its located branch point `y_bp` = (u, p),
    /// where that branch's tangent is along `t_bp` (y-space; only its direction counts):
    /// the second direction of the Jacobian [F_u F_p]'s two-dimensional null space there,
    /// orthogonal to `t_bp` in the scaled metric, exact for a symmetry-breaking pitchfork and
    /// transversal to the old branch otherwise (Seydel 2010, *Practical Bifurcation and
    /// Stability Analysis*, §5.6); the first point lies at scaled distance `h` along it, by
    /// Newton on the hyperplane normal to it, and the branch goes on away from the branch
    /// point. Scales as [`Palc::init`] (`state_scale`, else
    /// |u_bp|∞).
    pub fn init_switched(&mut self, y_bp: &[f64], t_bp: &[f64], h: f64) -> StepOutcome {
        let n = self.n;
        let su = if self.opts.state_scale > 0.0 {
            self.opts.state_scale
        } else {
            crate::linalg::norm_inf(&y_bp[..n]).max(1e-300)
        };
        let sp = (self.p_end - self.p_start).abs().max(1e-300);
        for i in 0..=n {
            self.scale[i] = if i < n { su } else { sp };
            self.w[i] = 1.0 / (self.scale[i] * self.scale[i]);
        }
        let Some(dir) = self.second_direction(y_bp, t_bp) else {
            return self.finish(Status::start_failed(f64::NAN));
        };
        // The corrector from y_bp along dir at arclength h, its chord on the Jacobian at the
        // predicted point (at the branch point itself it would be singular).
        let guess: Vec<f64> = y_bp.iter().zip(&dir).map(|(a, d)| a + h * d).collect();
        self.factor_bordered(Which::New, &guess, &dir);
        std::mem::swap(&mut self.lu_base, &mut self.lu_new);
        self.curvature = None;
        let Some((y, _)) = self.correct(y_bp, &dir, h, self.opts.tolerance) else {
            return self.finish(Status::start_failed(f64::NAN));
        };
        let Some(first) = self.evaluate(&y, &dir, Which::New, true) else {
            return self.finish(Status::start_failed(f64::NAN));
        };
        self.push_point(&first, None);
        std::mem::swap(&mut self.lu_base, &mut self.lu_new);
        self.base = Some(first);
        StepOutcome::Continue
    }

    /// The unit direction (scaled metric) of [F_u F_p]'s null space at `y` orthogonal to `t`:
    /// the two right singular vectors of least singular value, in scaled coordinates.
    fn second_direction(&mut self, y: &[f64], t: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        let mut jac = faer::Mat::<f64>::zeros(n, n);
        self.r.jacobian_into(&y[..n], y[n], jac.as_mut());
        self.r.dfdp_into(&y[..n], y[n], &mut self.fp);
        self.branch.stats.jacobians += 1;
        // Scaled coordinates z_j = y_j / s_j; a zero row squares the matrix so that the SVD
        // returns all n + 1 right singular vectors.
        let a = nalgebra::DMatrix::from_fn(n + 1, n + 1, |i, j| {
            if i == n {
                0.0
            } else if j < n {
                jac[(i, j)] * self.scale[j]
            } else {
                self.fp[i] * self.scale[n]
            }
        });
        let svd = a.try_svd(false, true, 1e-14, 1000)?;
        let vt = svd.v_t?;
        let mut order: Vec<usize> = (0..=n).collect();
        order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
        let (v1, v2) = (vt.row(order[0]), vt.row(order[1]));
        let tz: Vec<f64> = (0..=n).map(|i| t[i] / self.scale[i]).collect();
        let c1: f64 = (0..=n).map(|i| v1[i] * tz[i]).sum();
        let c2: f64 = (0..=n).map(|i| v2[i] * tz[i]).sum();
        let norm = c1.hypot(c2);
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        // The combination of v1, v2 orthogonal to t's projection (unit, as v1 ⊥ v2).
        let (a1, a2) = (-c2 / norm, c1 / norm);
        let mut d: Vec<f64> = (0..=n)
            .map(|i| (a1 * v1[i] + a2 * v2[i]) * self.scale[i])
            .collect();
        // A deterministic orientation: the largest scaled component positive.
        let k = (0..=n).max_by(|&i, &j| {
            (d[i] / self.scale[i])
                .abs()
                .total_cmp(&(d[j] / self.scale[j]).abs())
        })?;
        if d[k] < 0.0 {
            d.iter_mut().for_each(|x| *x = -*x);
        }
        d.iter().all(|x| x.is_finite()).then_some(d)
    }
}
