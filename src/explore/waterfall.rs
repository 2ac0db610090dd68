//! Waterfall (cascade) of a run-up or coast-down: amplitude spectra of one response component
//! over consecutive windows of the record, each at the mean spin speed of its window, and the
//! order tracks — the amplitude at n × Ω (0.5X, 1X, 2X, …) against speed.

use super::trajectory::{amplitude_spectrum, Window};
use crate::system::Status;
use serde::{Deserialize, Serialize};

/// Layout version of [`Waterfall`].
pub const SCHEMA_VERSION: u32 = 1;

/// The result of `kind = "waterfall"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Waterfall {
    /// Layout version.
    pub schema_version: u32,
    /// `waterfall`.
    pub kind: String,
    /// The analysed state component.
    pub component: String,
    /// The window applied to each slice.
    pub window: Window,
    /// Mid time of each slice [s].
    pub time: Vec<f64>,
    /// Mean spin speed of each slice [rad/s].
    pub speed: Vec<f64>,
    /// Frequencies of the spectra [rad/s] (the same bins for every slice).
    pub frequency: Vec<f64>,
    /// One 0-peak amplitude spectrum per slice.
    pub amplitude: Vec<Vec<f64>>,
    /// The tracked orders n (frequency n × Ω).
    pub orders: Vec<f64>,
    /// Per order, its 0-peak amplitude in each slice from the energy in the band the order
    /// sweeps over the slice (n × Ω at its ends, widened by two bins each side):
    /// A = √(Σ a_k² / B) with B the window's equivalent noise bandwidth in bins (Hann 1.5,
    /// rectangular 1), exact for a tone on or between bins and for a chirp inside the band.
    pub order_amplitude: Vec<Vec<f64>>,
    /// How the integration ended.
    pub status: Status,
}

/// Slices `x` (sampled every `dt` s from t = 0) into `slices` equal windows and reads each
/// one's spectrum and order amplitudes; `speed_at(t)` is the spin speed [rad/s]. The status is
/// `Success`; callers set the integration's.
pub fn waterfall(
    component: &str,
    x: &[f64],
    dt: f64,
    slices: usize,
    window: Window,
    orders: &[f64],
    speed_at: impl Fn(f64) -> f64,
) -> Waterfall {
    let len = x.len() / slices.max(1);
    let mut w = Waterfall {
        schema_version: SCHEMA_VERSION,
        kind: "waterfall".into(),
        component: component.into(),
        window,
        time: Vec::new(),
        speed: Vec::new(),
        frequency: Vec::new(),
        amplitude: Vec::new(),
        orders: orders.to_vec(),
        order_amplitude: vec![Vec::new(); orders.len()],
        status: Status::Success,
    };
    if len < 2 {
        return w;
    }
    for s in 0..slices {
        let part = &x[s * len..(s + 1) * len];
        let (f, a) = amplitude_spectrum(part, dt, window);
        let t_mid = (s as f64 + 0.5) * len as f64 * dt;
        // The mean speed over the slice (Simpson on its ends and middle).
        let (t0, t1) = (s as f64 * len as f64 * dt, (s + 1) as f64 * len as f64 * dt);
        let speed = (speed_at(t0) + 4.0 * speed_at(t_mid) + speed_at(t1)) / 6.0;
        let bin = if f.len() > 1 { f[1] - f[0] } else { 1.0 };
        let enbw = match window {
            Window::Hann => 1.5,
            Window::Rectangular => 1.0,
        };
        let (w0, w1) = (speed_at(t0), speed_at(t1));
        for (k, &n) in orders.iter().enumerate() {
            let (lo, hi) = (n * w0.min(w1) - 2.0 * bin, n * w0.max(w1) + 2.0 * bin);
            let energy: f64 = f
                .iter()
                .zip(&a)
                .filter(|(fi, _)| (lo..=hi).contains(*fi) && **fi > 0.0)
                .map(|(_, &ai)| ai * ai)
                .sum();
            w.order_amplitude[k].push((energy / enbw).sqrt());
        }
        if w.frequency.is_empty() {
            w.frequency = f;
        }
        w.time.push(t_mid);
        w.speed.push(speed);
        w.amplitude.push(a);
    }
    w
}

/// CSV of the order tracks: `time,speed,order_<n>…` rows, one per slice.
pub fn order_csv(w: &Waterfall) -> String {
    let mut s = String::from("time,speed");
    for n in &w.orders {
        s.push_str(&format!(",order_{n}"));
    }
    s.push('\n');
    for i in 0..w.time.len() {
        s.push_str(&format!("{:.12e},{:.12e}", w.time[i], w.speed[i]));
        for o in &w.order_amplitude {
            s.push_str(&format!(",{:.12e}", o[i]));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic run-up signal a₁ cos θ + a₂ cos 2θ with θ = α t²/2: the 1X and 2X tracks
    /// read a₁ and a₂ in every slice past the first two (whose band reaches 0 rad/s) to 3 %
    /// (band-energy estimate: Parseval over the band, the tone's leakage beyond two bins of a
    /// Hann window is below 1 %), the 0.5X track nearly nothing once its band clears the 1X
    /// tone's (the orders need Ω ≫ a few bins 2π/T apart: choose the slices accordingly).
    #[test]
    fn orders_of_a_synthetic_run_up() {
        let (alpha, dt, n) = (100.0, 1e-4, 40000);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                let th = 0.5 * alpha * t * t;
                2.0 * th.cos() + 0.5 * (2.0 * th).cos()
            })
            .collect();
        let w = waterfall("x", &x, dt, 10, Window::Hann, &[0.5, 1.0, 2.0], |t| {
            alpha * t
        });
        assert_eq!(w.speed.len(), 10);
        assert!((w.speed[5] - alpha * w.time[5]).abs() < 1e-9);
        for i in 2..10 {
            assert!(
                (w.order_amplitude[1][i] / 2.0 - 1.0).abs() < 0.03,
                "{:?}",
                w.order_amplitude[1]
            );
            assert!(
                (w.order_amplitude[2][i] / 0.5 - 1.0).abs() < 0.03,
                "{:?}",
                w.order_amplitude[2]
            );
            // Once the 0.5X band clears the 1X tone's (slices 4 on).
            if i >= 4 {
                assert!(w.order_amplitude[0][i] < 0.05, "{:?}", w.order_amplitude[0]);
            }
        }
    }
}
