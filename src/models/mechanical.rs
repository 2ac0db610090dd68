//! The composed model every dynamics analysis takes: a linear *structure* (dense matrices, or
//! a finite-element rotor whose C(Ω) = C₀ + C_b(Ω) + Ω G and K(Ω) = K₀ + K_b(Ω) + Ω K_c follow
//! its spin speed) + local nonlinear *elements* + *loads*,
//!
//! M q'' + C(Ω) q' + K(Ω) q + Σ f_e(q, q̇; t, Ω) = a · f cos(ω t) + Σ loads(t; ω, Ω),
//!
//! with `a` the scale `forcing.amplitude` (1 unless continued) and f the forcing vector [N] of
//! matrix models, and the loads of [`super::loads`] (harmonic, unbalance, constant).
//! Named parameters: `speed` [rad/s] (rotors, and any model with an unbalance),
//! `forcing.amplitude`, `mass[i][j]`, `damping[i][j]`, `stiffness[i][j]` (dense structures;
//! setting one keeps the matrix symmetric), `nonlinear[e].<name>` for the scalars of element e,
//! plus any aliases a shorthand model declares (the Duffing oscillator's `cubic`, `force`, …).

use super::loads::Loads;
use super::speed_profile::SpeedProfile;
use crate::fe::Rotor;
use crate::reduce::ReducedRotor;
use crate::system::{
    HarmonicForce, LocalNonlinearity, MatrixPart, Param, ParamId, ParamTarget, SecondOrderSystem,
    Spin,
};
use faer::Mat;

/// The linear part of a composed model.
#[derive(Clone)]
pub enum Structure {
    /// Dense symmetric M, C, K.
    Dense {
        /// [kg]
        mass: Mat<f64>,
        /// [N·s/m]
        damping: Mat<f64>,
        /// [N/m]
        stiffness: Mat<f64>,
    },
    /// A finite-element rotor at its current speed (dense copies made on first use).
    Rotor(Box<Rotor>),
    /// A rotor reduced on a Craig–Bampton, Guyan or modal basis (dense, its C(Ω), K(Ω)
    /// exact in the speed).
    Reduced(Box<ReducedRotor>),
}

/// A linear structure with local nonlinear elements and loads.
pub struct MechanicalModel {
    structure: Structure,
    elements: Vec<Box<dyn LocalNonlinearity>>,
    loads: Loads,
    /// Spin speed Ω [rad/s] (the rotor's, or the unbalances' on a dense structure).
    speed: f64,
    has_speed: bool,
    /// A prescribed speed history (run-up), followed in the time domain.
    profile: Option<SpeedProfile>,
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
            structure: self.structure.clone(),
            elements: self.elements.iter().map(|e| e.clone_box()).collect(),
            loads: self.loads.clone(),
            speed: self.speed,
            has_speed: self.has_speed,
            profile: self.profile,
            force_shape: self.force_shape.clone(),
            force_harmonic: self.force_harmonic,
            force_scale: self.force_scale,
            forcing: self.forcing.clone(),
            aliases: self.aliases.clone(),
        }
    }
}

impl std::fmt::Debug for MechanicalModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MechanicalModel")
            .field("ndof", &self.ndof())
            .field("elements", &self.elements.len())
            .field("loads", &self.loads)
            .field("speed", &self.speed)
            .finish()
    }
}

impl MechanicalModel {
    /// Builds the model; `force` is the cosine amplitude per DOF [N] at harmonic 1 of ω. With
    /// a journal bearing among the elements it has the parameter `speed`.
    pub fn new(
        mass: Mat<f64>,
        damping: Mat<f64>,
        stiffness: Mat<f64>,
        elements: Vec<Box<dyn LocalNonlinearity>>,
        force: Vec<f64>,
    ) -> Self {
        // A journal bearing turns with a shaft: the model has a spin speed.
        let has_speed = elements.iter().any(|e| e.film().is_some_and(|f| f.spins));
        let mut m = MechanicalModel {
            structure: Structure::Dense {
                mass,
                damping,
                stiffness,
            },
            elements,
            loads: Loads::default(),
            speed: 0.0,
            has_speed,
            profile: None,
            force_shape: force,
            force_harmonic: 1,
            force_scale: 1.0,
            forcing: Vec::new(),
            aliases: Vec::new(),
        };
        m.update_forcing();
        m
    }

    /// A finite-element rotor at speed `speed` [rad/s] with `elements` and `loads` (no
    /// `forcing.amplitude` vector: rotors are loaded by `loads`).
    pub fn rotor(
        rotor: Rotor,
        speed: f64,
        elements: Vec<Box<dyn LocalNonlinearity>>,
        loads: Loads,
    ) -> Self {
        let n = rotor.ndof();
        Self::spinning(Structure::Rotor(Box::new(rotor)), n, speed, elements, loads)
    }

    /// A reduced rotor at speed `speed` [rad/s] with `elements` and `loads` on its reduced
    /// coordinates ([`super::on_boundary`]).
    pub fn reduced(
        reduced: ReducedRotor,
        speed: f64,
        elements: Vec<Box<dyn LocalNonlinearity>>,
        loads: Loads,
    ) -> Self {
        let n = reduced.ndof();
        Self::spinning(
            Structure::Reduced(Box::new(reduced)),
            n,
            speed,
            elements,
            loads,
        )
    }

    /// A spinning structure of `n` DOFs loaded by `loads`, at `speed` [rad/s].
    fn spinning(
        structure: Structure,
        n: usize,
        speed: f64,
        elements: Vec<Box<dyn LocalNonlinearity>>,
        loads: Loads,
    ) -> Self {
        let mut m = MechanicalModel {
            structure,
            elements,
            loads,
            speed,
            has_speed: true,
            profile: None,
            force_shape: vec![0.0; n],
            force_harmonic: 1,
            force_scale: 1.0,
            forcing: Vec::new(),
            aliases: Vec::new(),
        };
        m.set_speed(speed);
        m
    }

    /// Adds `loads`; an unbalance gives the model the parameter `speed` (at `speed` [rad/s]).
    pub fn with_loads(mut self, loads: Loads, speed: f64) -> Self {
        self.has_speed |= loads.has_unbalance();
        self.loads = loads;
        // The rotor's C(Ω), K(Ω) follow too (setting only the field left a rotor at its old
        // speed, which a later set to the same value does not repair).
        self.set_speed(speed);
        self
    }

    /// Follows the speed history `profile` in the time domain (the speed starts at its
    /// value at t = 0).
    pub fn with_profile(mut self, profile: SpeedProfile) -> Self {
        self.set_speed(profile.spin(0.0).speed);
        self.profile = Some(profile);
        self
    }

    /// The linear structure.
    pub fn structure(&self) -> &Structure {
        &self.structure
    }

    /// The physical DOF that coordinate `i` is: itself, or on a reduced rotor the boundary
    /// DOF it keeps (`None`: a modal coordinate).
    pub fn physical_dof(&self, i: usize) -> Option<usize> {
        match &self.structure {
            Structure::Reduced(r) => r.basis().boundary.get(i).copied(),
            _ => Some(i),
        }
    }

    /// The coordinate that keeps physical DOF `dof`: itself, or on a reduced rotor its place
    /// in the boundary (`None`: the reduction does not keep it).
    pub fn coordinate_of(&self, dof: usize) -> Option<usize> {
        match &self.structure {
            Structure::Reduced(r) => r.coordinate_of(dof),
            _ => Some(dof),
        }
    }

    /// The loads.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }

    /// Whether `speed` is a parameter (rotors and models with an unbalance).
    pub fn has_speed(&self) -> bool {
        self.has_speed
    }

    /// Sets the spin speed Ω [rad/s]: the rotor's C(Ω), K(Ω) and the unbalances' Ω² follow.
    pub fn set_speed(&mut self, speed: f64) {
        self.speed = speed;
        match &mut self.structure {
            Structure::Rotor(r) => r.set_speed(speed),
            Structure::Reduced(r) => r.set_speed(speed),
            Structure::Dense { .. } => {}
        }
        self.update_forcing();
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

    /// Recomputes the forcing harmonics in place: the scaled forcing vector, then the loads at
    /// the current speed (no allocation once built).
    fn update_forcing(&mut self) {
        let n = self.force_shape.len();
        if self.forcing.is_empty() || self.forcing[0].harmonic != self.force_harmonic {
            self.forcing = vec![HarmonicForce {
                harmonic: self.force_harmonic,
                cos: vec![0.0; n],
                sin: vec![0.0; n],
            }];
        }
        for h in &mut self.forcing {
            h.cos
                .iter_mut()
                .chain(h.sin.iter_mut())
                .for_each(|v| *v = 0.0);
        }
        let h = &mut self.forcing[0];
        for (c, f) in h.cos.iter_mut().zip(&self.force_shape) {
            *c = f * self.force_scale;
        }
        self.loads.harmonics_into(n, self.speed, &mut self.forcing);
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

    /// A dense model's M, C or K (`None` on rotors).
    fn dense_part(&self, part: MatrixPart) -> Option<&Mat<f64>> {
        let Structure::Dense {
            mass,
            damping,
            stiffness,
        } = &self.structure
        else {
            return None;
        };
        Some(match part {
            MatrixPart::Mass => mass,
            MatrixPart::Damping => damping,
            MatrixPart::Stiffness => stiffness,
        })
    }

    /// `prefix[i].field` → (i, field).
    fn indexed_param<'a>(name: &'a str, prefix: &str) -> Option<(usize, &'a str)> {
        let rest = name.strip_prefix(prefix)?.strip_prefix('[')?;
        let (e, field) = rest.split_once("].")?;
        Some((e.parse().ok()?, field))
    }
}

impl SecondOrderSystem for MechanicalModel {
    fn ndof(&self) -> usize {
        self.force_shape.len()
    }
    fn mass(&self) -> &Mat<f64> {
        match &self.structure {
            Structure::Dense { mass, .. } => mass,
            Structure::Rotor(r) => r.mass(),
            Structure::Reduced(r) => r.mass(),
        }
    }
    fn damping(&self) -> &Mat<f64> {
        match &self.structure {
            Structure::Dense { damping, .. } => damping,
            Structure::Rotor(r) => r.damping(),
            Structure::Reduced(r) => r.damping(),
        }
    }
    fn stiffness(&self) -> &Mat<f64> {
        match &self.structure {
            Structure::Dense { stiffness, .. } => stiffness,
            Structure::Rotor(r) => r.stiffness(),
            Structure::Reduced(r) => r.stiffness(),
        }
    }
    fn sparse_pattern(&self) -> Option<(&[usize], &[usize])> {
        match &self.structure {
            Structure::Dense { .. } | Structure::Reduced(_) => None,
            Structure::Rotor(r) => SecondOrderSystem::sparse_pattern(r.as_ref()),
        }
    }
    fn sparse_values_into(&self, mck: [&mut [f64]; 3]) {
        if let Structure::Rotor(r) = &self.structure {
            SecondOrderSystem::sparse_values_into(r.as_ref(), mck);
        }
    }
    fn spin(&self, t: f64) -> Spin {
        match &self.profile {
            Some(p) => p.spin(t),
            None => Spin::steady(self.speed, t),
        }
    }
    fn follow_spin(&mut self, t: f64) -> bool {
        let Some(p) = self.profile else {
            return false;
        };
        let w = p.spin(t).speed;
        if w == self.speed {
            return false;
        }
        self.speed = w;
        match &mut self.structure {
            Structure::Rotor(r) => {
                r.set_speed(w);
                true
            }
            Structure::Reduced(r) => {
                r.set_speed(w);
                true
            }
            Structure::Dense { .. } => false,
        }
    }
    fn speed_profiled(&self) -> bool {
        self.profile.is_some()
    }
    fn coordinate_names(&self) -> Option<Vec<String>> {
        match &self.structure {
            Structure::Reduced(r) => Some(r.labels().to_vec()),
            _ => None,
        }
    }
    fn synchronous_omega(&self) -> Option<f64> {
        (self.loads.has_unbalance() && self.profile.is_none()).then_some(self.speed)
    }
    /// The scaled forcing vector at ω, harmonic loads at ω, unbalances at the spin (with its
    /// acceleration terms), constant loads.
    fn external_force_into(&self, t: f64, omega: f64, f: &mut [f64]) {
        let cs = (self.force_harmonic as f64 * omega * t).cos();
        for (a, b) in f.iter_mut().zip(&self.force_shape) {
            *a = b * self.force_scale * cs;
        }
        self.loads.add_at(t, omega, self.spin(t), f);
    }
    fn nonlinear(&self) -> &[Box<dyn LocalNonlinearity>] {
        &self.elements
    }
    fn forcing(&self) -> &[HarmonicForce] {
        &self.forcing
    }

    fn param(&self, id: &ParamId) -> Option<f64> {
        self.param_of(&self.resolve_param(id)?)
    }

    fn set_param(&mut self, id: &ParamId, value: f64) -> bool {
        match self.resolve_param(id) {
            Some(p) => self.set_param_of(&p, value),
            None => false,
        }
    }

    /// Aliases, `forcing.amplitude`, `speed`, `mass|damping|stiffness[i][j]` (matrix models),
    /// `loads[l].field` and `nonlinear[e].field`, parsed here once.
    fn resolve_param(&self, id: &ParamId) -> Option<Param> {
        let name = self.resolve(&id.0);
        let target = if name == "forcing.amplitude" {
            ParamTarget::ForcingAmplitude
        } else if name == "speed" {
            ParamTarget::Speed
        } else if let Some((base, i, j)) = Self::matrix_entry(name) {
            let part = match base {
                "mass" => MatrixPart::Mass,
                "damping" => MatrixPart::Damping,
                "stiffness" => MatrixPart::Stiffness,
                _ => return None,
            };
            ParamTarget::Matrix(part, i, j)
        } else if let Some((l, field)) = Self::indexed_param(name, "loads") {
            ParamTarget::Load(l, field.to_string())
        } else {
            let (e, field) = Self::indexed_param(name, "nonlinear")?;
            ParamTarget::Element(e, field.to_string())
        };
        let p = Param::new(id, target);
        self.param_of(&p).map(|_| p)
    }

    fn param_of(&self, p: &Param) -> Option<f64> {
        match &p.target {
            ParamTarget::ForcingAmplitude => Some(self.force_scale),
            ParamTarget::Speed => self.has_speed.then_some(self.speed),
            &ParamTarget::Matrix(part, i, j) => {
                let m = self.dense_part(part)?;
                (i < m.nrows() && j < m.ncols()).then(|| m[(i, j)])
            }
            ParamTarget::Element(e, field) => self.elements.get(*e)?.param(field),
            ParamTarget::Load(l, field) => self.loads.list.get(*l)?.param(field),
            ParamTarget::Omega | ParamTarget::Named => None,
        }
    }

    fn set_param_of(&mut self, p: &Param, value: f64) -> bool {
        match &p.target {
            ParamTarget::ForcingAmplitude => {
                self.force_scale = value;
                self.update_forcing();
                true
            }
            ParamTarget::Speed if self.has_speed => {
                self.set_speed(value);
                true
            }
            &ParamTarget::Matrix(part, i, j) => {
                let Structure::Dense {
                    mass,
                    damping,
                    stiffness,
                } = &mut self.structure
                else {
                    return false;
                };
                let m = match part {
                    MatrixPart::Mass => mass,
                    MatrixPart::Damping => damping,
                    MatrixPart::Stiffness => stiffness,
                };
                if i >= m.nrows() || j >= m.ncols() {
                    return false;
                }
                m[(i, j)] = value;
                m[(j, i)] = value;
                true
            }
            ParamTarget::Element(e, field) => match self.elements.get_mut(*e) {
                Some(el) => el.set_param(field, value),
                None => false,
            },
            ParamTarget::Load(l, field) => {
                let set = self
                    .loads
                    .list
                    .get_mut(*l)
                    .is_some_and(|load| load.set_param(field, value));
                if set {
                    self.update_forcing();
                }
                set
            }
            _ => false,
        }
    }

    fn param_names(&self) -> Vec<String> {
        let n = self.ndof();
        let mut v = vec!["omega".to_string(), "forcing.amplitude".to_string()];
        if self.has_speed {
            v.push("speed".into());
        }
        v.extend(self.aliases.iter().map(|(a, _)| a.clone()));
        if let Structure::Dense { .. } = self.structure {
            for base in ["mass", "damping", "stiffness"] {
                v.push(format!("{base}[i][j] (i, j < {n})"));
            }
        }
        for (e, el) in self.elements.iter().enumerate() {
            v.extend(
                el.param_names()
                    .into_iter()
                    .map(|p| format!("nonlinear[{e}].{p}")),
            );
        }
        for (l, load) in self.loads.list.iter().enumerate() {
            v.extend(load.param_names().iter().map(|p| format!("loads[{l}].{p}")));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::nonlinear::{Attachment, PolynomialSpring};

    fn diag(v: &[f64]) -> Mat<f64> {
        Mat::from_fn(v.len(), v.len(), |i, j| if i == j { v[i] } else { 0.0 })
    }

    /// Every name resolves once to its typed target, and setting through the handle changes
    /// exactly what setting by name does (reference: `param` by name, read back).
    #[test]
    fn parameters_resolve_once_to_their_targets() {
        let spring = PolynomialSpring::new(Attachment::Grounded(1), vec![0.0, 0.0, 5.0]);
        let mut m = MechanicalModel::new(
            diag(&[1.0, 2.0]),
            diag(&[0.1, 0.2]),
            diag(&[10.0, 20.0]),
            vec![Box::new(spring)],
            vec![1.0, 0.0],
        )
        .with_alias("k1", "stiffness[1][1]");
        let cases = [
            ("forcing.amplitude", ParamTarget::ForcingAmplitude),
            ("k1", ParamTarget::Matrix(MatrixPart::Stiffness, 1, 1)),
            ("mass[0][1]", ParamTarget::Matrix(MatrixPart::Mass, 0, 1)),
            (
                "nonlinear[0].coefficients[2]",
                ParamTarget::Element(0, "coefficients[2]".into()),
            ),
        ];
        for (k, (name, target)) in cases.into_iter().enumerate() {
            let id = ParamId(name.into());
            let p = m.resolve_param(&id).expect(name);
            assert_eq!(p.target, target, "{name}");
            let v = 3.0 + k as f64;
            assert!(m.set_param_of(&p, v), "{name}");
            assert_eq!(m.param(&id), Some(v), "{name}");
            assert_eq!(m.param_of(&p), Some(v), "{name}");
        }
        // Symmetric entry: both halves.
        assert_eq!(m.stiffness()[(1, 1)], 4.0);
        assert_eq!(m.mass()[(1, 0)], 5.0);
        for bad in [
            "speed",
            "mass[2][0]",
            "nonlinear[1].coefficient",
            "stiffness[0]",
            "x",
        ] {
            assert!(m.resolve_param(&ParamId(bad.into())).is_none(), "{bad}");
            assert!(!m.set_param(&ParamId(bad.into()), 1.0), "{bad}");
        }
    }
}
