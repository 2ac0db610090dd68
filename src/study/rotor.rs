//! Rotor study files: the `kind = "rotor"` model (material, shaft sections, disks, bearings),
//! its keys and validation (every error positioned) and the assembled [`RotorModel`]; the
//! analyses' keys are in `rotor_analyses.rs`.

use super::error::{Seg, Source, StudyError};
use super::resolve::finite;
use crate::fe::rotor::DofSet;
use crate::fe::{
    AxialBearing, Bearing, Coefficient, Disk, Material, Rotor, ShaftEffects, ShaftElement,
};
use crate::path;
use serde::Deserialize;

/// `[model] kind = "rotor"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorSpec {
    /// The shaft material.
    pub material: MaterialSpec,
    /// Shaft sections in order along the axis; nodes are numbered from 0.
    pub shaft: Vec<SectionSpec>,
    /// Rigid disks and point masses.
    #[serde(default)]
    pub disks: Vec<DiskSpec>,
    /// Bearings and seals.
    #[serde(default)]
    pub bearings: Vec<BearingSpec>,
    /// DOFs per node: `"lateral"` (default: x, y, θx, θy) or `"lateral_axial_torsional"`
    /// (also z and θz).
    pub dofs: Option<String>,
    /// The dynamics analyses' reduction (`reduce = { method, modes, boundary, speed }`).
    pub reduce: Option<super::reduce::ReduceSpec>,
    /// Nonlinear elements and loads (`nonlinear = [...]`, `loads = [...]`).
    #[serde(skip)]
    pub attached: super::composed::Attached,
}

/// The accepted values of `dofs`.
const DOF_SETS: [DofSet; 2] = [DofSet::Lateral, DofSet::LateralAxialTorsional];

/// The DOF set named by `dofs` at `at` (default lateral).
pub fn dof_set(src: &Source<'_>, dofs: &Option<String>, at: &[Seg]) -> Result<DofSet, StudyError> {
    let Some(name) = dofs else {
        return Ok(DofSet::Lateral);
    };
    DOF_SETS
        .into_iter()
        .find(|d| d.label() == name)
        .ok_or_else(|| {
            src.at(
                at,
                format!(
                    "unknown dofs `{name}`; expected one of \"lateral\", \
                     \"lateral_axial_torsional\""
                ),
            )
        })
}

/// `material = { density, youngs_modulus, shear_modulus }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// ρ [kg/m³].
    pub density: f64,
    /// E [Pa].
    pub youngs_modulus: f64,
    /// G [Pa].
    pub shear_modulus: f64,
}

fn yes() -> bool {
    true
}
fn one_usize() -> usize {
    1
}

/// A shaft section split into `elements` equal elements: uniform, or conical when
/// `outer_diameter_right` / `inner_diameter_right` are given (diameters varying linearly
/// from the left end to the right end, interpolated at the element nodes).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Length [m].
    pub length: f64,
    /// Outer diameter [m].
    pub outer_diameter: f64,
    /// Inner diameter [m] (default 0: solid).
    #[serde(default)]
    pub inner_diameter: f64,
    /// Outer diameter at the right end [m] (default: `outer_diameter`).
    pub outer_diameter_right: Option<f64>,
    /// Inner diameter at the right end [m] (default: `inner_diameter`).
    pub inner_diameter_right: Option<f64>,
    /// Number of equal elements (default 1).
    #[serde(default = "one_usize")]
    pub elements: usize,
    /// Shear deformation (default true).
    #[serde(default = "yes")]
    pub shear: bool,
    /// Rotary inertia (default true).
    #[serde(default = "yes")]
    pub rotary_inertia: bool,
    /// Gyroscopic effect (default true).
    #[serde(default = "yes")]
    pub gyroscopic: bool,
    /// Axial force [N], tension positive (default 0).
    #[serde(default)]
    pub axial_force: f64,
    /// Viscous internal damping η [s] (rotating-frame damping η K; default 0).
    #[serde(default)]
    pub internal_damping: f64,
    /// Hysteretic internal damping: the loss factor η_h [-] of the shaft material (complex
    /// modulus E(1 + i η_h sgn ν) in the rotating frame; default 0).
    #[serde(default)]
    pub loss_factor: f64,
    /// Mass-proportional damping factor α [1/s]: stationary damping α M of each element
    /// (ROSS `alpha`; default 0).
    #[serde(default)]
    pub alpha: f64,
    /// Stiffness-proportional damping factor β [s]: stationary damping β K of each element
    /// (ROSS `beta`; default 0).
    #[serde(default)]
    pub beta: f64,
    /// `[I₁, I₂]` [m⁴]: an asymmetric section (rotating frame; `stability_map` only).
    #[serde(default, deserialize_with = "super::fixed::exact_opt")]
    pub principal_second_moments: Option<[f64; 2]>,
}

/// A resolved rotor: the assembled rotor, and its rotating-frame form for `stability_map`
/// (built when the study has one and every bearing is isotropic).
#[derive(Clone, Debug)]
pub struct RotorModel {
    /// The fixed-frame rotor (asymmetric sections enter with their circular envelope).
    pub rotor: Rotor,
    /// The rotating-frame rotor, or why there is none.
    pub rotating: Result<crate::fe::AsymmetricRotor, String>,
    /// Whether any section is asymmetric (then only `stability_map` applies).
    pub asymmetric: bool,
    /// The hysteretic loss factor of each shaft element (in `rotor.elements()` order), when
    /// any section has one: `modal`, `campbell` and `stability` then solve the complex modes.
    pub loss_factors: Option<Vec<f64>>,
    /// The composed model (the rotor with its nonlinear elements and loads, dense) for the
    /// dynamics analyses (harmonic balance, time domain), when the study has any.
    pub dynamic: Option<crate::models::MechanicalModel>,
    /// The reduction `reduce` asks for (the dynamic model's structure), if any.
    pub reduction: Option<crate::reduce::ReducedRotor>,
}

/// A disk from geometry (`width`, `outer_diameter`, `inner_diameter`) or from values
/// (`mass`, `polar_inertia`, `diametral_inertia`; a point mass without the inertias).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiskSpec {
    /// Node index.
    pub node: usize,
    /// Width [m].
    pub width: Option<f64>,
    /// Outer diameter [m].
    pub outer_diameter: Option<f64>,
    /// Bore [m].
    pub inner_diameter: Option<f64>,
    /// Mass [kg].
    pub mass: Option<f64>,
    /// Ip [kg·m²].
    pub polar_inertia: Option<f64>,
    /// Id [kg·m²].
    pub diametral_inertia: Option<f64>,
}

/// A coefficient: a number, or a list over the bearing's `speed` table.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum CoefficientSpec {
    /// Constant.
    Constant(f64),
    /// One value per speed.
    Table(Vec<f64>),
}

/// A linear bearing or seal at `node` (to ground, or to `to_node`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingSpec {
    /// Node index.
    pub node: usize,
    /// Second node for a bearing between two nodes.
    pub to_node: Option<usize>,
    /// Rotor speeds [rad/s] of tabulated coefficients, strictly increasing.
    #[serde(default)]
    pub speed: Vec<f64>,
    /// [N/m]
    pub kxx: Option<CoefficientSpec>,
    /// [N/m]
    pub kxy: Option<CoefficientSpec>,
    /// [N/m]
    pub kyx: Option<CoefficientSpec>,
    /// [N/m]
    pub kyy: Option<CoefficientSpec>,
    /// [N·s/m]
    pub cxx: Option<CoefficientSpec>,
    /// [N·s/m]
    pub cxy: Option<CoefficientSpec>,
    /// [N·s/m]
    pub cyx: Option<CoefficientSpec>,
    /// [N·s/m]
    pub cyy: Option<CoefficientSpec>,
    /// Axial stiffness [N/m] (`dofs = "lateral_axial_torsional"` only).
    pub kzz: Option<CoefficientSpec>,
    /// Axial damping [N·s/m] (`dofs = "lateral_axial_torsional"` only).
    pub czz: Option<CoefficientSpec>,
}

/// Largest bearing stiffness |k| [N/m] (a rigid support is ~1e12; at 1e25 the lowest modes
/// of a steel rotor are lost in rounding, and 1e308 never finished).
pub const MAX_BEARING_STIFFNESS: f64 = 1e15;
/// Largest bearing damping |c| [N·s/m] (squeeze films are ~1e4–1e6; at 1e12 the modes are
/// lost, and 1e308 never finished).
pub const MAX_BEARING_DAMPING: f64 = 1e10;
/// Largest spin speed [rad/s] of a rotor analysis (~10⁷ rev/min, 100× the fastest
/// ultracentrifuge; 1e308 never finished).
pub const MAX_SPEED: f64 = 1e6;

pub(super) fn positive(src: &Source<'_>, v: f64, at: &[Seg], what: &str) -> Result<(), StudyError> {
    finite(src, v, at)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(src.at(at, format!("expected {what} > 0, found {v}")))
    }
}

pub(super) fn node_exists(
    src: &Source<'_>,
    node: usize,
    last: usize,
    at: &[Seg],
) -> Result<(), StudyError> {
    if node <= last {
        Ok(())
    } else {
        Err(src.at(
            at,
            format!("node {node} does not exist; expected a node in 0..={last} along the shaft"),
        ))
    }
}

fn inner_below_outer(
    src: &Source<'_>,
    inner: f64,
    outer: f64,
    at: &[Seg],
) -> Result<(), StudyError> {
    finite(src, inner, at)?;
    if (0.0..outer).contains(&inner) {
        Ok(())
    } else {
        Err(src.at(
            at,
            format!("expected 0 ≤ inner_diameter < outer_diameter = {outer} [m], found {inner}"),
        ))
    }
}

/// Validates a rotor spec and assembles the rotor; its rotating-frame form (a second assembly)
/// only with `rotating_frame` (a study with a `stability_map` analysis).
pub fn build(
    src: &Source<'_>,
    spec: &RotorSpec,
    rotating_frame: bool,
) -> Result<RotorModel, StudyError> {
    let dofs = dof_set(src, &spec.dofs, &path!["model", "dofs"])?;
    let m = &spec.material;
    positive(
        src,
        m.density,
        &path!["model", "material", "density"],
        "a density [kg/m³]",
    )?;
    positive(
        src,
        m.youngs_modulus,
        &path!["model", "material", "youngs_modulus"],
        "a Young's modulus [Pa]",
    )?;
    positive(
        src,
        m.shear_modulus,
        &path!["model", "material", "shear_modulus"],
        "a shear modulus [Pa]",
    )?;
    let material = Material {
        density: m.density,
        youngs_modulus: m.youngs_modulus,
        shear_modulus: m.shear_modulus,
    };
    if spec.shaft.is_empty() {
        return Err(src.at(
            &path!["model", "shaft"],
            "expected at least one shaft section { length, outer_diameter, … }",
        ));
    }
    let mut elements = Vec::new();
    let mut rotating = Vec::new();
    let mut loss = Vec::new();
    for (i, s) in spec.shaft.iter().enumerate() {
        let at = |k: &str| path!["model", "shaft", i, k];
        positive(src, s.length, &at("length"), "a section length [m]")?;
        positive(
            src,
            s.outer_diameter,
            &at("outer_diameter"),
            "an outer diameter [m]",
        )?;
        inner_below_outer(
            src,
            s.inner_diameter,
            s.outer_diameter,
            &at("inner_diameter"),
        )?;
        if !(1..=100_000).contains(&s.elements) {
            return Err(src.at(
                &at("elements"),
                format!("expected 1 ≤ elements ≤ 100000, found {}", s.elements),
            ));
        }
        finite(src, s.axial_force, &at("axial_force"))?;
        finite(src, s.internal_damping, &at("internal_damping"))?;
        if s.internal_damping < 0.0 {
            return Err(src.at(&at("internal_damping"), "expected η ≥ 0 [s]"));
        }
        for (key, v, what) in [
            (
                "alpha",
                s.alpha,
                "a mass-proportional damping factor α ≥ 0 [1/s]",
            ),
            (
                "beta",
                s.beta,
                "a stiffness-proportional damping factor β ≥ 0 [s]",
            ),
        ] {
            finite(src, v, &at(key))?;
            if v < 0.0 {
                return Err(src.at(&at(key), format!("expected {what}, found {v}")));
            }
            if v > 0.0 && s.principal_second_moments.is_some() {
                return Err(src.at(
                    &at(key),
                    "expected no proportional damping on an asymmetric section \
                     (`stability_map` has none)",
                ));
            }
        }
        finite(src, s.loss_factor, &at("loss_factor"))?;
        if !(0.0..1.0).contains(&s.loss_factor) {
            return Err(src.at(
                &at("loss_factor"),
                format!(
                    "expected a loss factor 0 ≤ η_h < 1, found {}",
                    s.loss_factor
                ),
            ));
        }
        if s.loss_factor > 0.0 && dofs != DofSet::Lateral {
            return Err(src.at(
                &at("loss_factor"),
                "hysteretic loss acts on bending only; expected dofs = \"lateral\" (the default) \
                 with a loss factor",
            ));
        }
        if s.loss_factor > 0.0 && s.principal_second_moments.is_some() {
            return Err(src.at(
                &at("loss_factor"),
                "expected no loss factor on an asymmetric section (`stability_map` has none)",
            ));
        }
        loss.extend(std::iter::repeat_n(s.loss_factor, s.elements));
        let outer_right = s.outer_diameter_right.unwrap_or(s.outer_diameter);
        let inner_right = s.inner_diameter_right.unwrap_or(s.inner_diameter);
        if s.outer_diameter_right.is_some() {
            positive(
                src,
                outer_right,
                &at("outer_diameter_right"),
                "an outer diameter [m]",
            )?;
        }
        let inner_right_at = if s.inner_diameter_right.is_some() {
            at("inner_diameter_right")
        } else {
            at("outer_diameter_right")
        };
        if s.inner_diameter_right.is_some() || s.outer_diameter_right.is_some() {
            inner_below_outer(src, inner_right, outer_right, &inner_right_at)?;
        }
        if dofs != DofSet::Lateral && s.principal_second_moments.is_some() {
            return Err(src.at(
                &at("principal_second_moments"),
                "an asymmetric shaft is lateral only; expected dofs = \"lateral\" (the default)",
            ));
        }
        let tapered = outer_right != s.outer_diameter || inner_right != s.inner_diameter;
        if tapered && s.principal_second_moments.is_some() {
            return Err(src.at(
                &at("principal_second_moments"),
                "expected a uniform section for an asymmetric shaft (no outer_diameter_right / \
                 inner_diameter_right)",
            ));
        }
        let n = s.elements as f64;
        let diameters = |j: usize| {
            let x = j as f64 / n;
            (
                s.outer_diameter + (outer_right - s.outer_diameter) * x,
                s.inner_diameter + (inner_right - s.inner_diameter) * x,
            )
        };
        let mut el = ShaftElement::new(
            s.length / s.elements as f64,
            s.outer_diameter,
            s.inner_diameter,
            material,
        );
        el.effects = ShaftEffects {
            shear: s.shear,
            rotary_inertia: s.rotary_inertia,
            gyroscopic: s.gyroscopic,
        };
        el.axial_force = s.axial_force;
        el.internal_damping = s.internal_damping;
        el.alpha = s.alpha;
        el.beta = s.beta;
        let moments = match s.principal_second_moments {
            Some(m) => {
                for (k, &v) in m.iter().enumerate() {
                    positive(
                        src,
                        v,
                        &path!["model", "shaft", i, "principal_second_moments", k],
                        "a second moment [m⁴]",
                    )?;
                }
                m
            }
            None => [el.second_moment(); 2],
        };
        let asym = crate::fe::AsymmetricShaftElement {
            shaft: el.clone(),
            second_moments: moments,
        };
        if tapered {
            for j in 0..s.elements {
                let ((ol, il), (or, ir)) = (diameters(j), diameters(j + 1));
                let e = ShaftElement {
                    outer_diameter: ol,
                    inner_diameter: il,
                    outer_diameter_right: or,
                    inner_diameter_right: ir,
                    ..el.clone()
                };
                rotating.push(crate::fe::AsymmetricShaftElement {
                    shaft: e.clone(),
                    second_moments: [e.second_moment(); 2],
                });
                elements.push(e);
            }
        } else {
            rotating.extend(std::iter::repeat_n(asym, s.elements));
            elements.extend(std::iter::repeat_n(el, s.elements));
        }
    }
    let last = elements.len();
    let mut disks = Vec::new();
    for (i, d) in spec.disks.iter().enumerate() {
        let at = |k: &str| path!["model", "disks", i, k];
        node_exists(src, d.node, last, &at("node"))?;
        let geometry =
            d.width.is_some() || d.outer_diameter.is_some() || d.inner_diameter.is_some();
        let values = d.mass.is_some() || d.polar_inertia.is_some() || d.diametral_inertia.is_some();
        disks.push(match (geometry, values) {
            (true, false) => {
                let (Some(w), Some(od)) = (d.width, d.outer_diameter) else {
                    return Err(src.at(
                        &path!["model", "disks", i],
                        "expected `width` and `outer_diameter` [m] (and optionally `inner_diameter`)",
                    ));
                };
                positive(src, w, &at("width"), "a disk width [m]")?;
                positive(src, od, &at("outer_diameter"), "an outer diameter [m]")?;
                let id = d.inner_diameter.unwrap_or(0.0);
                inner_below_outer(src, id, od, &at("inner_diameter"))?;
                Disk::from_geometry(d.node, &material, w, od, id)
            }
            (false, true) => {
                let Some(mass) = d.mass else {
                    return Err(src.at(&path!["model", "disks", i], "expected `mass` [kg]"));
                };
                positive(src, mass, &at("mass"), "a mass [kg]")?;
                let ip = d.polar_inertia.unwrap_or(0.0);
                let id = d.diametral_inertia.unwrap_or(0.0);
                for (k, v) in [("polar_inertia", ip), ("diametral_inertia", id)] {
                    finite(src, v, &at(k))?;
                    if v < 0.0 {
                        return Err(src.at(&at(k), format!("expected {k} ≥ 0 [kg·m²]")));
                    }
                }
                Disk::new(d.node, mass, ip, id)
            }
            _ => {
                return Err(src.at(
                    &path!["model", "disks", i],
                    "expected either geometry (`width`, `outer_diameter`, `inner_diameter`) or \
                     values (`mass`, `polar_inertia`, `diametral_inertia`), not both",
                ))
            }
        });
    }
    let mut bearings = Vec::new();
    let mut axial = Vec::new();
    for (i, b) in spec.bearings.iter().enumerate() {
        let (lateral, z) = bearing(src, i, b, last, dofs)?;
        bearings.push(lateral);
        axial.extend(z);
    }
    // The rotating-frame form repeats the assembly: made only when `stability_map` reads it.
    let rotating = if rotating_frame {
        crate::fe::AsymmetricRotor::new(rotating, disks.clone(), bearings.clone())
            .map_err(|e| e.to_string())
    } else {
        Err("the study has no `stability_map` analysis (rotating frame not built)".into())
    };
    let rotor = Rotor::with_dofs(
        elements.into_iter().enumerate().collect(),
        disks,
        bearings,
        axial,
        dofs,
    )
    .map_err(|e| src.at(&path!["model"], e.to_string()))?;
    Ok(RotorModel {
        rotor,
        rotating,
        asymmetric: spec
            .shaft
            .iter()
            .any(|s| s.principal_second_moments.is_some()),
        loss_factors: loss.iter().any(|&l| l > 0.0).then_some(loss),
        dynamic: None,
        reduction: None,
    })
}

fn bearing(
    src: &Source<'_>,
    i: usize,
    b: &BearingSpec,
    last: usize,
    dofs: DofSet,
) -> Result<(Bearing, Option<AxialBearing>), StudyError> {
    let at = |k: &str| path!["model", "bearings", i, k];
    node_exists(src, b.node, last, &at("node"))?;
    if let Some(t) = b.to_node {
        node_exists(src, t, last, &at("to_node"))?;
        if t == b.node {
            return Err(src.at(&at("to_node"), "expected a node other than `node`"));
        }
    }
    for (k, &s) in b.speed.iter().enumerate() {
        finite(src, s, &path!["model", "bearings", i, "speed", k])?;
        if k > 0 && s <= b.speed[k - 1] {
            return Err(src.at(
                &path!["model", "bearings", i, "speed", k],
                format!(
                    "expected strictly increasing speeds [rad/s]; {s} follows {}",
                    b.speed[k - 1]
                ),
            ));
        }
    }
    let coef = |key: &str, c: &Option<CoefficientSpec>| -> Result<Coefficient, StudyError> {
        let bounded = |v: f64, at: &[Seg]| -> Result<(), StudyError> {
            finite(src, v, at)?;
            let (max, unit) = if key.starts_with('k') {
                (MAX_BEARING_STIFFNESS, "N/m")
            } else {
                (MAX_BEARING_DAMPING, "N·s/m")
            };
            if v.abs() > max {
                return Err(src.at(
                    at,
                    format!(
                        "expected |{key}| ≤ {max:e} {unit} (beyond any bearing; the modes are \
                         lost in rounding above it), found {v:e}"
                    ),
                ));
            }
            Ok(())
        };
        match c {
            None => Ok(Coefficient::Constant(0.0)),
            Some(CoefficientSpec::Constant(v)) => {
                bounded(*v, &at(key))?;
                Ok(Coefficient::Constant(*v))
            }
            Some(CoefficientSpec::Table(v)) => {
                if b.speed.is_empty() || v.len() != b.speed.len() {
                    return Err(src.at(
                        &at(key),
                        format!(
                            "expected one value per entry of `speed` ({} entries), found {}",
                            b.speed.len(),
                            v.len()
                        ),
                    ));
                }
                for (k, &x) in v.iter().enumerate() {
                    bounded(x, &path!["model", "bearings", i, key, k])?;
                }
                Ok(Coefficient::Table(v.clone()))
            }
        }
    };
    for (key, c) in [("kzz", &b.kzz), ("czz", &b.czz)] {
        if c.is_some() && dofs == DofSet::Lateral {
            return Err(src.at(
                &at(key),
                format!("`{key}` acts on the axial DOF; expected dofs = \"lateral_axial_torsional\" in [model]"),
            ));
        }
    }
    let axial = if b.kzz.is_some() || b.czz.is_some() {
        Some(AxialBearing {
            node: b.node,
            to_node: b.to_node,
            speeds: b.speed.clone(),
            stiffness: coef("kzz", &b.kzz)?,
            damping: coef("czz", &b.czz)?,
        })
    } else {
        None
    };
    let lateral = Bearing {
        node: b.node,
        to_node: b.to_node,
        speeds: b.speed.clone(),
        stiffness: [
            coef("kxx", &b.kxx)?,
            coef("kxy", &b.kxy)?,
            coef("kyx", &b.kyx)?,
            coef("kyy", &b.kyy)?,
        ],
        damping: [
            coef("cxx", &b.cxx)?,
            coef("cxy", &b.cxy)?,
            coef("cyx", &b.cyx)?,
            coef("cyy", &b.cyy)?,
        ],
    };
    Ok((lateral, axial))
}
