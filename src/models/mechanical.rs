//! The generic mechanical model: dense M, C, K, local nonlinear elements and a harmonic force,
//!
//! M q'' + C q' + K q + Σ f_e(q, q̇) = a · f cos(ω t),
//!
//! with `a` the scale `forcing.amplitude` (1 unless continued) and f the forcing vector [N].
//! Named parameters: `forcing.amplitude`, `mass[i][j]`, `damping[i][j]`, `stiffness[i][j]`
//! (setting one keeps the matrix symmetric), `nonlinear[e].<name>` for the scalars of element e,
//! plus any aliases a shorthand model declares (the Duffing oscillator's `cubic`, `force`, …).

use crate::system::{HarmonicForce, LocalNonlinearity, ParamId, SecondOrderSystem};
use faer::Mat;

/// Dense forced mechanical system with local nonlinearities.
pub struct MechanicalModel {
    mass: Mat<f64>,
    damping: Mat<f64>,
    stiffness: Mat<f64>,
    elements: Vec<Box<dyn LocalNonlinearity>>,
    /// Unscaled forcing vector per DOF [N] and the harmonic of ω it acts at.
    force_shape: Vec<f64>,
    force_harmonic: usize,
    force_scale: f64,
    forcing: Vec<HarmonicForce>,
    aliases: Vec<(String, String)>,
}

impl Clone for MechanicalModel {
    fn clone(&self) -> Self {
        MechanicalModel {
            mass: self.mass.clone(),
            damping: self.damping.clone(),
            stiffness: self.stiffness.clone(),
            elements: self.elements.iter().map(|e| e.clone_box()).collect(),
            force_shape: self.force_shape.clone(),
            force_harmonic: self.force_harmonic,
            force_scale: self.force_scale,
            forcing: self.forcing.clone(),
            aliases: self.aliases.clone(),
        }
    }
}

impl MechanicalModel {
    /// Builds the model; `force` is the cosine amplitude per DOF [N] at harmonic 1 of ω.
    pub fn new(
        mass: Mat<f64>,
        damping: Mat<f64>,
        stiffness: Mat<f64>,
        elements: Vec<Box<dyn LocalNonlinearity>>,
        force: Vec<f64>,
    ) -> Self {
        let mut m = MechanicalModel {
            mass,
            damping,
            stiffness,
            elements,
            force_shape: force,
            force_harmonic: 1,
            force_scale: 1.0,
            forcing: Vec::new(),
            aliases: Vec::new(),
        };
        m.update_forcing();
        m
    }

    /// Declares `alias` as another name of parameter `target` (for shorthand models).
    pub fn with_alias(mut self, alias: &str, target: &str) -> Self {
        self.aliases.push((alias.into(), target.into()));
        self
    }

    /// Sets the scale `forcing.amplitude` on the forcing vector.
    pub fn with_force_scale(mut self, scale: f64) -> Self {
        self.force_scale = scale;
        self.update_forcing();
        self
    }

    /// Recomputes the scaled forcing in place (no allocation once built).
    fn update_forcing(&mut self) {
        let n = self.force_shape.len();
        if self.forcing.len() != 1 {
            self.forcing = vec![HarmonicForce {
                harmonic: self.force_harmonic,
                cos: vec![0.0; n],
                sin: vec![0.0; n],
            }];
        }
        let h = &mut self.forcing[0];
        for (c, f) in h.cos.iter_mut().zip(&self.force_shape) {
            *c = f * self.force_scale;
        }
    }

    fn resolve<'a>(&'a self, name: &'a str) -> &'a str {
        self.aliases
            .iter()
            .find(|(a, _)| a == name)
            .map(|(_, t)| t.as_str())
            .unwrap_or(name)
    }

    fn matrix_entry(name: &str) -> Option<(&str, usize, usize)> {
        let (base, rest) = name.split_once('[')?;
        let (i, rest) = rest.split_once("][")?;
        let j = rest.strip_suffix(']')?;
        Some((base, i.parse().ok()?, j.parse().ok()?))
    }

    fn element_param(name: &str) -> Option<(usize, &str)> {
        let rest = name.strip_prefix("nonlinear[")?;
        let (e, field) = rest.split_once("].")?;
        Some((e.parse().ok()?, field))
    }
}

impl SecondOrderSystem for MechanicalModel {
    fn ndof(&self) -> usize {
        self.mass.nrows()
    }
    fn mass(&self) -> &Mat<f64> {
        &self.mass
    }
    fn damping(&self) -> &Mat<f64> {
        &self.damping
    }
    fn stiffness(&self) -> &Mat<f64> {
        &self.stiffness
    }
    fn nonlinear(&self) -> &[Box<dyn LocalNonlinearity>] {
        &self.elements
    }
    fn forcing(&self) -> &[HarmonicForce] {
        &self.forcing
    }

    fn param(&self, id: &ParamId) -> Option<f64> {
        let name = self.resolve(&id.0);
        if name == "forcing.amplitude" {
            return Some(self.force_scale);
        }
        if let Some((base, i, j)) = Self::matrix_entry(name) {
            let m = match base {
                "mass" => &self.mass,
                "damping" => &self.damping,
                "stiffness" => &self.stiffness,
                _ => return None,
            };
            return (i < m.nrows() && j < m.ncols()).then(|| m[(i, j)]);
        }
        let (e, field) = Self::element_param(name)?;
        self.elements.get(e)?.param(field)
    }

    fn set_param(&mut self, id: &ParamId, value: f64) -> bool {
        let name = self.resolve(&id.0).to_string();
        if name == "forcing.amplitude" {
            self.force_scale = value;
            self.update_forcing();
            return true;
        }
        if let Some((base, i, j)) = Self::matrix_entry(&name) {
            let m = match base {
                "mass" => &mut self.mass,
                "damping" => &mut self.damping,
                "stiffness" => &mut self.stiffness,
                _ => return false,
            };
            if i >= m.nrows() || j >= m.ncols() {
                return false;
            }
            m[(i, j)] = value;
            m[(j, i)] = value;
            return true;
        }
        match Self::element_param(&name) {
            Some((e, field)) => match self.elements.get_mut(e) {
                Some(el) => el.set_param(field, value),
                None => false,
            },
            None => false,
        }
    }

    fn param_names(&self) -> Vec<String> {
        let n = self.ndof();
        let mut v = vec!["omega".to_string(), "forcing.amplitude".to_string()];
        v.extend(self.aliases.iter().map(|(a, _)| a.clone()));
        for base in ["mass", "damping", "stiffness"] {
            v.push(format!("{base}[i][j] (i, j < {n})"));
        }
        for (e, el) in self.elements.iter().enumerate() {
            v.extend(
                el.param_names()
                    .into_iter()
                    .map(|p| format!("nonlinear[{e}].{p}")),
            );
        }
        v
    }
}

/// The Duffing oscillator m x'' + c x' + k x + γ x³ = F cos(ω t) as a one-DOF mechanical model
/// with parameters `mass`, `damping`, `stiffness`, `cubic`, `force`.
pub fn duffing(mass: f64, damping: f64, stiffness: f64, cubic: f64, force: f64) -> MechanicalModel {
    use super::nonlinear::{Attachment, PolynomialSpring};
    let one = |x: f64| Mat::from_fn(1, 1, |_, _| x);
    MechanicalModel::new(
        one(mass),
        one(damping),
        one(stiffness),
        vec![Box::new(PolynomialSpring::cubic(
            Attachment::Grounded(0),
            cubic,
        ))],
        vec![1.0],
    )
    .with_force_scale(force)
    .with_alias("mass", "mass[0][0]")
    .with_alias("damping", "damping[0][0]")
    .with_alias("stiffness", "stiffness[0][0]")
    .with_alias("cubic", "nonlinear[0].coefficient")
    .with_alias("force", "forcing.amplitude")
}
