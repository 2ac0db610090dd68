//! Linear bearings and seals: 2 × 2 stiffness and damping on the lateral translations of one
//! node (to ground) or between two nodes, each coefficient constant or a table over rotor
//! speed, linearly interpolated and held constant beyond its ends (ROSS `BearingElement` with
//! `kxx … cyy` over `frequency`).

/// A coefficient: constant, or values over the bearing's speed table.
#[derive(Clone, Debug, PartialEq)]
pub enum Coefficient {
    /// The same at every speed.
    Constant(f64),
    /// One value per entry of [`Bearing::speeds`].
    Table(Vec<f64>),
    /// One value per entry of [`Bearing::speeds`], interpolated by PCHIP and extrapolated
    /// with the end cubics, as ROSS 3.x evaluates its tables ([`pchip`]).
    Pchip(Vec<f64>),
}

impl Coefficient {
    fn at(&self, speeds: &[f64], speed: f64) -> f64 {
        match self {
            Coefficient::Constant(v) => *v,
            Coefficient::Table(v) => interpolate(speeds, v, speed),
            Coefficient::Pchip(v) => pchip(speeds, v, speed),
        }
    }
}

/// Linear interpolation in a strictly increasing table, constant beyond its ends.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if ys.len() == 1 || x <= xs[0] {
        return ys[0];
    }
    let n = xs.len();
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    ys[k - 1] + t * (ys[k] - ys[k - 1])
}

/// Piecewise cubic Hermite interpolation preserving monotonicity (Fritsch & Carlson 1980,
/// with the slopes of Fritsch & Butland 1984 and the one-sided three-point end slopes), as
/// `scipy.interpolate.PchipInterpolator(xs, ys)` computes it; outside the table it continues
/// linearly with the end slope. That is how ROSS 3.0.0 evaluates bearing and seal tables
/// (checked against its `kxx_interpolated(0.0)` etc. for the compressor example's tables to
/// the 6 digits it printed).
pub fn pchip(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n < 2 || ys.len() < 2 {
        return ys[0];
    }
    let h = |k: usize| xs[k + 1] - xs[k];
    let delta = |k: usize| (ys[k + 1] - ys[k]) / h(k);
    // Interval holding x (the end intervals beyond the table).
    let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
    let slope = |i: usize| -> f64 {
        if n == 2 {
            return delta(0);
        }
        if i == 0 || i == n - 1 {
            // scipy `_edge_case`: three-point slope, then the shape-preserving limits.
            let (h0, h1, m0, m1) = if i == 0 {
                (h(0), h(1), delta(0), delta(1))
            } else {
                (h(n - 2), h(n - 3), delta(n - 2), delta(n - 3))
            };
            let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
            if d.signum() != m0.signum() || d == 0.0 {
                return 0.0;
            }
            if m0.signum() != m1.signum() && d.abs() > 3.0 * m0.abs() {
                return 3.0 * m0;
            }
            return d;
        }
        let (m0, m1) = (delta(i - 1), delta(i));
        if m0 == 0.0 || m1 == 0.0 || m0.signum() != m1.signum() {
            return 0.0;
        }
        let (w1, w2) = (2.0 * h(i) + h(i - 1), h(i) + 2.0 * h(i - 1));
        (w1 + w2) / (w1 / m0 + w2 / m1)
    };
    if x < xs[0] {
        return ys[0] + slope(0) * (x - xs[0]);
    }
    if x > xs[n - 1] {
        return ys[n - 1] + slope(n - 1) * (x - xs[n - 1]);
    }
    let (d0, d1) = (slope(k), slope(k + 1));
    let hk = h(k);
    let t = (x - xs[k]) / hk;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * ys[k]
        + (t3 - 2.0 * t2 + t) * hk * d0
        + (-2.0 * t3 + 3.0 * t2) * ys[k + 1]
        + (t3 - t2) * hk * d1
}

/// A linear bearing or seal.
#[derive(Clone, Debug, PartialEq)]
pub struct Bearing {
    /// The node it acts on.
    pub node: usize,
    /// A second node for a bearing between two nodes (`None`: to ground).
    pub to_node: Option<usize>,
    /// Rotor speeds [rad/s] of the tables, strictly increasing (empty for constants).
    pub speeds: Vec<f64>,
    /// `[kxx, kxy, kyx, kyy]` [N/m].
    pub stiffness: [Coefficient; 4],
    /// `[cxx, cxy, cyx, cyy]` [N·s/m].
    pub damping: [Coefficient; 4],
}

impl Bearing {
    /// A constant bearing to ground.
    pub fn constant(node: usize, k: [f64; 4], c: [f64; 4]) -> Self {
        Bearing {
            node,
            to_node: None,
            speeds: Vec::new(),
            stiffness: k.map(Coefficient::Constant),
            damping: c.map(Coefficient::Constant),
        }
    }

    /// `[[kxx, kxy], [kyx, kyy]]` at `speed` [rad/s].
    pub fn stiffness_at(&self, speed: f64) -> [[f64; 2]; 2] {
        let k: Vec<f64> = self
            .stiffness
            .iter()
            .map(|c| c.at(&self.speeds, speed))
            .collect();
        [[k[0], k[1]], [k[2], k[3]]]
    }

    /// `[[cxx, cxy], [cyx, cyy]]` at `speed` [rad/s].
    pub fn damping_at(&self, speed: f64) -> [[f64; 2]; 2] {
        let c: Vec<f64> = self
            .damping
            .iter()
            .map(|c| c.at(&self.speeds, speed))
            .collect();
        [[c[0], c[1]], [c[2], c[3]]]
    }

    /// Whether any coefficient depends on speed.
    pub fn speed_dependent(&self) -> bool {
        self.stiffness
            .iter()
            .chain(&self.damping)
            .any(|c| matches!(c, Coefficient::Table(v) | Coefficient::Pchip(v) if v.len() > 1))
    }
}

/// The axial stiffness and damping of a bearing or seal (ROSS `BearingElement`'s `kzz`,
/// `czz`) on the axial DOF z of one node (to ground) or between two nodes, for a rotor with
/// axial DOFs; each coefficient constant or over `speeds` as in [`Bearing`].
#[derive(Clone, Debug, PartialEq)]
pub struct AxialBearing {
    /// The node it acts on.
    pub node: usize,
    /// A second node for a bearing between two nodes (`None`: to ground).
    pub to_node: Option<usize>,
    /// Rotor speeds [rad/s] of the tables, strictly increasing (empty for constants).
    pub speeds: Vec<f64>,
    /// kzz [N/m].
    pub stiffness: Coefficient,
    /// czz [N·s/m].
    pub damping: Coefficient,
}

impl AxialBearing {
    /// A constant axial bearing to ground.
    pub fn constant(node: usize, kzz: f64, czz: f64) -> Self {
        AxialBearing {
            node,
            to_node: None,
            speeds: Vec::new(),
            stiffness: Coefficient::Constant(kzz),
            damping: Coefficient::Constant(czz),
        }
    }

    /// Whether a coefficient depends on speed.
    pub fn speed_dependent(&self) -> bool {
        [&self.stiffness, &self.damping]
            .iter()
            .any(|c| matches!(c, Coefficient::Table(v) | Coefficient::Pchip(v) if v.len() > 1))
    }

    /// `(kzz, czz)` at `speed` [rad/s].
    pub fn at(&self, speed: f64) -> (f64, f64) {
        (
            self.stiffness.at(&self.speeds, speed),
            self.damping.at(&self.speeds, speed),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_and_clamped() {
        let xs = [0.0, 10.0, 20.0];
        let ys = [1.0, 3.0, 7.0];
        assert_eq!(interpolate(&xs, &ys, -5.0), 1.0);
        assert_eq!(interpolate(&xs, &ys, 5.0), 2.0);
        assert_eq!(interpolate(&xs, &ys, 15.0), 5.0);
        assert_eq!(interpolate(&xs, &ys, 25.0), 7.0);
    }

    #[test]
    fn pchip_matches_scipy_inside_and_extends_linearly() {
        // scipy 1.17.1: PchipInterpolator(xs, ys)(x), and its end derivatives 17/6 and 7/4.
        let xs = [0.0, 1.0, 3.0, 4.0, 7.0];
        let ys = [1.0, 3.0, 2.0, 2.0, 5.0];
        for (x, y) in [
            (0.5, 2.3541666666666665),
            (2.0, 2.5),
            (3.5, 2.0),
            (5.0, 2.388888888888889),
            (6.9, 4.826694444444445),
        ] {
            assert!((pchip(&xs, &ys, x) - y).abs() < 1e-14, "{x}");
        }
        for (i, &x) in xs.iter().enumerate() {
            assert_eq!(pchip(&xs, &ys, x), ys[i]);
        }
        assert!((pchip(&xs, &ys, -2.0) - (1.0 - 2.0 * 17.0 / 6.0)).abs() < 1e-14);
        assert!((pchip(&xs, &ys, 9.0) - (5.0 + 2.0 * 1.75)).abs() < 1e-14);
    }
}
