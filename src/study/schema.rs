//! The study-file schema: TOML, `deny_unknown_fields`, `kind` tags in snake_case, SI units,
//! keys identical to the Rust field names. Defaults come from the option structs' `Default`.

use crate::continuation::ContinuationOptions;
use crate::harmonic::HarmonicOptions;
use serde::Deserialize;

/// A whole study: a name, one model, a list of analyses.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Plain file name; the default output folder is `output/<name>/`.
    pub name: String,
    /// The model every analysis runs on.
    pub model: ModelSpec,
    /// The analyses, run in order.
    #[serde(default)]
    pub analysis: Vec<AnalysisSpec>,
}

/// Model kinds.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelSpec {
    /// M q'' + C q' + K q + f_nl = a · f cos(ω t) with dense symmetric matrices.
    Mechanical {
        /// Mass matrix [kg], symmetric positive definite.
        mass: Vec<Vec<f64>>,
        /// Damping matrix [N·s/m], symmetric; zero when omitted.
        #[serde(default)]
        damping: Option<Vec<Vec<f64>>>,
        /// Stiffness matrix [N/m], symmetric.
        stiffness: Vec<Vec<f64>>,
        /// Local nonlinear elements.
        #[serde(default)]
        nonlinear: Vec<ElementSpec>,
        /// The harmonic excitation.
        forcing: ForcingSpec,
    },
    /// m x'' + c x' + k x + γ x³ = F cos(ω t).
    Duffing {
        /// m [kg].
        #[serde(default = "one")]
        mass: f64,
        /// c [N·s/m].
        damping: f64,
        /// k [N/m].
        stiffness: f64,
        /// γ [N/m³].
        cubic: f64,
        /// F [N].
        force: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// The excitation of the mechanical model.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcingSpec {
    /// Cosine amplitude per DOF [N]: f_ext = amplitude · cos(ω t).
    pub amplitude: Vec<f64>,
}

/// Nonlinear element kinds. Each acts on `dof` (grounded) or between `dofs = [i, j]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ElementSpec {
    /// f = coefficient · δ³ [N], coefficient [N/m³].
    CubicSpring {
        dof: Option<usize>,
        dofs: Option<[usize; 2]>,
        coefficient: f64,
    },
    /// f = c₁ δ + c₂ δ² + c₃ δ³ + … [N].
    PolynomialSpring {
        dof: Option<usize>,
        dofs: Option<[usize; 2]>,
        coefficients: Vec<f64>,
    },
    /// f = stiffness · (δ − gap) when δ > gap, else 0 [N].
    UnilateralSpring {
        dof: Option<usize>,
        dofs: Option<[usize; 2]>,
        gap: f64,
        stiffness: f64,
        /// Rounds the kink over this length [m] (default 0: exact).
        #[serde(default)]
        smoothing: f64,
    },
    /// f = coefficient · δ̇ |δ̇| [N], coefficient [N·s²/m²].
    QuadraticDamper {
        dof: Option<usize>,
        dofs: Option<[usize; 2]>,
        coefficient: f64,
    },
}

impl ElementSpec {
    /// The attachment keys of any element.
    pub fn attachment(&self) -> (Option<usize>, Option<[usize; 2]>) {
        match *self {
            ElementSpec::CubicSpring { dof, dofs, .. }
            | ElementSpec::PolynomialSpring { dof, dofs, .. }
            | ElementSpec::UnilateralSpring { dof, dofs, .. }
            | ElementSpec::QuadraticDamper { dof, dofs, .. } => (dof, dofs),
        }
    }
}

fn default_harmonics() -> usize {
    HarmonicOptions::default().harmonics
}
fn default_samples() -> usize {
    HarmonicOptions::default().samples
}
fn default_subharmonic() -> usize {
    HarmonicOptions::default().subharmonic
}

/// Analysis kinds.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AnalysisSpec {
    /// Frequency response: HB continued in ω.
    Frf(FrfSpec),
    /// HB continued in a named parameter at fixed ω.
    Continuation(ContinuationSpec),
    /// A fold of the FRF followed in (ω, a second parameter).
    FoldCurve(FoldCurveSpec),
}

impl AnalysisSpec {
    /// The analysis name.
    pub fn name(&self) -> &str {
        match self {
            AnalysisSpec::Frf(a) => &a.name,
            AnalysisSpec::Continuation(a) => &a.name,
            AnalysisSpec::FoldCurve(a) => &a.name,
        }
    }
    /// The `kind` tag.
    pub fn kind(&self) -> &'static str {
        match self {
            AnalysisSpec::Frf(_) => "frf",
            AnalysisSpec::Continuation(_) => "continuation",
            AnalysisSpec::FoldCurve(_) => "fold_curve",
        }
    }
    /// Harmonic-balance options.
    pub fn harmonic(&self) -> HarmonicOptions {
        let (harmonics, samples, subharmonic) = match self {
            AnalysisSpec::Frf(a) => (a.harmonics, a.samples, a.subharmonic),
            AnalysisSpec::Continuation(a) => (a.harmonics, a.samples, a.subharmonic),
            AnalysisSpec::FoldCurve(a) => (a.harmonics, a.samples, a.subharmonic),
        };
        HarmonicOptions {
            harmonics,
            samples,
            subharmonic,
        }
    }
    /// Continuation options.
    pub fn continuation(&self) -> &ContinuationOptions {
        match self {
            AnalysisSpec::Frf(a) => &a.continuation,
            AnalysisSpec::Continuation(a) => &a.continuation,
            AnalysisSpec::FoldCurve(a) => &a.continuation,
        }
    }
    /// The response DOF.
    pub fn response_dof(&self) -> usize {
        match self {
            AnalysisSpec::Frf(a) => a.response_dof,
            AnalysisSpec::Continuation(a) => a.response_dof,
            AnalysisSpec::FoldCurve(a) => a.response_dof,
        }
    }
}

/// `kind = "frf"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrfSpec {
    /// Plain file name of the outputs.
    pub name: String,
    /// Highest harmonic H (default 7).
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
    /// AFT samples per period (0 = automatic).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Subharmonic order ν (default 1).
    #[serde(default = "default_subharmonic")]
    pub subharmonic: usize,
    /// [from, to] excitation frequency range [rad/s], 0 < from < to.
    pub omega: [f64; 2],
    /// DOF whose amplitude is plotted (default 0).
    #[serde(default)]
    pub response_dof: usize,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
}

/// `kind = "continuation"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// Plain file name of the outputs.
    pub name: String,
    /// Highest harmonic H.
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
    /// AFT samples per period (0 = automatic).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Subharmonic order ν.
    #[serde(default = "default_subharmonic")]
    pub subharmonic: usize,
    /// The continued parameter, e.g. `forcing.amplitude`, `cubic`, `nonlinear[0].gap`.
    pub parameter: String,
    /// [from, to]: start value and end value of the parameter.
    pub range: [f64; 2],
    /// The fixed excitation frequency ω [rad/s].
    pub omega: f64,
    /// DOF whose amplitude is plotted.
    #[serde(default)]
    pub response_dof: usize,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
}

/// `kind = "fold_curve"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FoldCurveSpec {
    /// Plain file name of the outputs.
    pub name: String,
    /// Highest harmonic H.
    #[serde(default = "default_harmonics")]
    pub harmonics: usize,
    /// AFT samples per period (0 = automatic).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Subharmonic order ν.
    #[serde(default = "default_subharmonic")]
    pub subharmonic: usize,
    /// [from, to] ω range [rad/s] of the FRF that finds the starting fold.
    pub omega: [f64; 2],
    /// The second parameter.
    pub parameter: String,
    /// [from, to] of the second parameter; the fold is found at `from`.
    pub range: [f64; 2],
    /// Which fold of the FRF to start from (0 = the first met from `omega[0]`).
    #[serde(default)]
    pub fold: usize,
    /// DOF whose amplitude is reported.
    #[serde(default)]
    pub response_dof: usize,
    /// Continuation options.
    #[serde(default)]
    pub continuation: ContinuationOptions,
}
