//! Special points of a branch: the test functions compared across a step and each sign
//! change located by Illinois regula falsi on the step's arclength, every trial point solved on
//! the same arclength constraint (folds, branch points, period doublings, Neimark–Sacker
//! points, and the landing on the parameter bound).

use super::{Node, Palc, Which};
use crate::continuation::branch::EventKind;
use crate::linalg::C64;
use crate::system::Residual;

/// A special point found inside a step: arclength from the base, kind, the point, whether
/// it was located, the crossing multiplier.
pub(super) type Found = (f64, EventKind, Node, bool, Option<[f64; 2]>);

/// Which test function a location targets.
#[derive(Clone, Copy, Debug)]
pub(super) enum Test {
    Fold,
    BranchPoint {
        ref_log_det: f64,
    },
    /// The k-th largest |μ| minus one.
    Stability {
        k: usize,
    },
    /// p minus a bound.
    Bound {
        value: f64,
    },
}

/// The stagnation level, in corrector tolerances, accepted for a located point's solve.
const EVENT_FLOOR: f64 = 1e3;

impl<R: Residual + ?Sized> Palc<'_, R> {
    /// Solves the point at arclength `s` from the base and the tests that `test` needs
    /// (bordered with the base tangent; the parameter bound needs only the point).
    pub(super) fn trial(&mut self, s: f64, test: Test) -> Option<Node> {
        let base = self.base.clone()?;
        // Located points may sit on the residual's noise floor (a shooting residual near a
        // branch point), which the steps themselves never need to.
        let floor = EVENT_FLOOR * self.opts.tolerance;
        let (y, _) = self.correct(&base.y, &base.t, s, floor)?;
        if let Test::Bound { .. } = test {
            return Some(Node {
                y,
                t: base.t,
                tests: base.tests,
            });
        }
        self.evaluate(
            &y,
            &base.t,
            Which::Trial,
            matches!(test, Test::Stability { .. }),
        )
    }

    pub(super) fn test_value(&self, test: Test, node: &Node) -> f64 {
        match test {
            Test::Fold => node.tests.tau_p,
            Test::BranchPoint { ref_log_det } => {
                node.tests.det_sign
                    * (node.tests.log_det - ref_log_det)
                        .clamp(-700.0, 700.0)
                        .exp()
            }
            Test::Stability { k } => node.tests.moduli().get(k).copied().unwrap_or(0.0) - 1.0,
            Test::Bound { value } => node.y[self.n] - value,
        }
    }

    /// Illinois regula falsi for the zero of `test` on s ∈ (0, s1), with values f0 at 0 and
    /// f1 at s1 of opposite signs. Returns (s, node, located).
    pub(super) fn locate(
        &mut self,
        test: Test,
        s1: f64,
        f0: f64,
        f1: f64,
    ) -> Option<(f64, Node, bool)> {
        let (mut a, mut fa, mut b, mut fb) = (0.0, f0, s1, f1);
        let mut side = 0i32;
        let mut best: Option<(f64, Node)> = None;
        for _ in 0..80 {
            let s = if fa.is_finite() && fb.is_finite() && fb != fa {
                (a * fb - b * fa) / (fb - fa)
            } else {
                0.5 * (a + b)
            };
            let s = if s <= a || s >= b { 0.5 * (a + b) } else { s };
            let node = self.trial(s, test)?;
            let fs = self.test_value(test, &node);
            best = Some((s, node));
            if fs == 0.0 {
                a = s;
                b = s;
            } else if (fs > 0.0) == (fb > 0.0) {
                b = s;
                fb = fs;
                if side == 1 {
                    fa *= 0.5;
                }
                side = 1;
            } else {
                a = s;
                fa = fs;
                if side == -1 {
                    fb *= 0.5;
                }
                side = -1;
            }
            if b - a <= self.opts.event_tolerance {
                let (s, node) = best?;
                return Some((s, self.finalise(test, node), true));
            }
        }
        best.map(|(s, n)| (s, self.finalise(test, n), false))
    }

    /// Adds the Floquet multipliers to a located special point evaluated without them (the
    /// bound's point is evaluated in full by the step that lands on it).
    pub(super) fn finalise(&mut self, test: Test, mut node: Node) -> Node {
        if !matches!(test, Test::Bound { .. }) {
            self.add_multipliers(&mut node);
        }
        node
    }

    /// Compares the tests at both ends of the step and locates each change.
    pub(super) fn detect(&mut self, base: &Node, end: &Node, s_end: f64) -> Vec<Found> {
        let mut out = Vec::new();
        let (a, b) = (&base.tests, &end.tests);
        let fold = a.tau_p * b.tau_p < 0.0;
        let bp = a.det_sign * b.det_sign < 0.0 && !fold;
        if fold {
            if let Some((s, node, ok)) = self.locate(Test::Fold, s_end, a.tau_p, b.tau_p) {
                out.push((s, EventKind::Fold, node, ok, Some([1.0, 0.0])));
            }
        }
        if bp {
            let ref_log_det = a.log_det;
            let test = Test::BranchPoint { ref_log_det };
            let f0 = self.test_value(test, base);
            let f1 = self.test_value(test, end);
            if let Some((s, node, ok)) = self.locate(test, s_end, f0, f1) {
                out.push((s, EventKind::BranchPoint, node, ok, Some([1.0, 0.0])));
            }
        }
        let (Some(ua), Some(ub)) = (a.unstable(), b.unstable()) else {
            return out;
        };
        // A fold or branch point accounts for one real multiplier through +1.
        let explained = if fold || bp { 1 } else { 0 };
        let diff = ua.abs_diff(ub);
        if diff <= explained {
            return out;
        }
        let k = if ub > ua { ua } else { ub };
        let k = if explained == 1 && ub > ua { k + 1 } else { k };
        let test = Test::Stability { k };
        let f0 = self.test_value(test, base);
        let f1 = self.test_value(test, end);
        if f0 * f1 >= 0.0 {
            return out;
        }
        if let Some((s, node, ok)) = self.locate(test, s_end, f0, f1) {
            // The crossing multiplier: the one nearest the unit circle.
            let mu = node
                .tests
                .multipliers
                .as_ref()
                .and_then(|m| {
                    m.iter()
                        .min_by(|x, y| {
                            (x.norm() - 1.0)
                                .abs()
                                .partial_cmp(&(y.norm() - 1.0).abs())
                                .unwrap_or(std::cmp::Ordering::Equal)
                        })
                        .copied()
                })
                .unwrap_or(C64::new(1.0, 0.0));
            let kind = if mu.im.abs() > 1e-3 * mu.norm() {
                EventKind::NeimarkSacker
            } else if mu.re < 0.0 {
                EventKind::PeriodDoubling
            } else if mu.im != 0.0 {
                // A pair through the circle at a small angle (|θ| < 1e-3 rad), not a real +1.
                EventKind::NeimarkSacker
            } else {
                // A real multiplier through +1 is a fold's or a branch point's, which their own
                // tests locate (in this step, or in the neighbouring one when the point sits on
                // a step's end): reporting it again would duplicate them.
                return out;
            };
            out.push((s, kind, node, ok, Some([mu.re, mu.im])));
        }
        out
    }
}
