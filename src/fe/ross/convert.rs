//! A parsed ROSS rotor as a whirl [`Rotor`]: element for element, or an error naming the
//! element table and key whirl cannot represent.

use super::RossRotor;
use crate::fe::assembly::{Sink, Triplets};
use crate::fe::bearing::{AxialBearing, Bearing, Coefficient};
use crate::fe::disk::Disk;
use crate::fe::rotor::{DofSet, Rotor, RotorError};
use crate::fe::shaft::{Material, ShaftEffects, ShaftElement};
use crate::system::SecondOrderSystem;

/// Why a parsed ROSS rotor cannot become a whirl [`Rotor`]: the element's TOML table, the key
/// (when one key is to blame) and what whirl would need.
#[derive(Clone, Debug, PartialEq)]
pub struct ConversionError {
    /// TOML table name (`ShaftElement_ShaftElement 3`, `parameters`; empty: the whole file).
    pub table: String,
    /// The offending key.
    pub key: Option<String>,
    /// What is not supported and what was expected.
    pub message: String,
}

/// Relative tolerance under which two ROSS values count as equal (e.g. `idl` and `idr`).
const SAME: f64 = 1e-12;

fn differs(a: f64, b: f64) -> bool {
    (a - b).abs() > SAME * a.abs().max(b.abs())
}

/// The whirl rotor of a ROSS file, element for element:
///
/// - `ShaftElement` → [`ShaftElement`] at its node `n` (sleeves sharing `n` stay separate),
///   with the element's own material, `shear_effects` / `rotary_inertia` / `gyroscopic`, and
///   Cowper's shear coefficient (`shear_method_calc = "cowper"`, the same formula as ROSS's);
/// - `DiskElement` → [`Disk`] with m, Ip, Id; `PointMass` with `mx = my` → a point mass;
/// - `BearingElement` / `SealElement` → [`Bearing`] at `n` (to `n_link` if given) with the
///   eight tables kxx … cyy over `frequency`, evaluated as ROSS 3.x does: PCHIP between the
///   speeds, linear with the end slope outside ([`Coefficient::Pchip`]).
///
/// Tapered elements (`idl ≠ idr` or `odl ≠ odr`) become tapered [`ShaftElement`]s. A shaft
/// element's `axial_force` [N], `torque` [N·m] and proportional damping `alpha` [1/s], `beta`
/// [s] (C_e = α M_e + β K_e, ROSS's `ShaftElement.C`) carry over
/// ([`ShaftElement::axial_force`], [`ShaftElement::torque`], [`ShaftElement::alpha`],
/// [`ShaftElement::beta`]; α, β ≥ 0).
///
/// Rotor-level `[parameters]` `alpha` [1/s], `beta` [s] (≥ 0) add ROSS 3.0.0's
/// C₀ = α M₀ + β K₀ of the rotor without bearings ([`Rotor::with_stationary_damping`]). Rejected
/// there: `modal_damping_ratio` (modal damping, not in whirl), a non-zero
/// `default_damping_ratio` (ROSS 3.0.0 ignores it without `modal_damping_ratio`), and
/// rotor-level `alpha`/`beta` together with element-level `alpha`/`beta` (ROSS keeps the
/// rotor-level damping only, with a warning).
///
/// Rejected (whirl has no equivalent), naming the element and key: a shear formula other
/// than Cowper's, non-zero bearing mass coefficients
/// (`mxx … myy`), an `interpolation` other than "pchip", anisotropic point masses (`mx ≠ my`),
/// and disks or bearings on nodes the shaft does not have.
///
/// The rotor is lateral ([`DofSet::Lateral`]; the bearings' `kzz`, `czz`, `mzz` are read and
/// ignored); [`to_rotor_with`] builds it with other DOFs.
pub fn to_rotor(r: &RossRotor) -> Result<Rotor, ConversionError> {
    to_rotor_with(r, DofSet::Lateral)
}

/// [`to_rotor`] with the DOF set `dofs`. With [`DofSet::LateralAxialTorsional`] (ROSS's own
/// 6 DOF per node) each bearing or seal with a non-zero `kzz` or `czz` adds an
/// [`AxialBearing`] with those tables (PCHIP as the lateral ones); a non-zero `mzz` and
/// point masses are rejected (ROSS's `PointMass` has its own axial mass `mz`, 0 unless given,
/// which the file does not keep apart from `mx`).
pub fn to_rotor_with(r: &RossRotor, dofs: DofSet) -> Result<Rotor, ConversionError> {
    let fail = |table: &str, key: &str, message: String| ConversionError {
        table: table.to_string(),
        key: (!key.is_empty()).then(|| key.to_string()),
        message,
    };
    let p = &r.parameters;
    if let Some(ratios) = &p.modal_damping_ratio {
        return Err(fail(
            "parameters",
            "modal_damping_ratio",
            format!(
                "rotor-level modal damping ratios {ratios:?} are not supported by the ROSS \
                 import (ROSS 3.0.0 builds them into C from the undamped modes of the \
                 bearing-free rotor; whirl has no modal damping: expected no \
                 `modal_damping_ratio`, or the proportional `alpha`, `beta`)"
            ),
        ));
    }
    for (key, v) in [
        ("default_damping_ratio", p.default_damping_ratio),
        ("alpha", p.alpha),
        ("beta", p.beta),
    ] {
        if !v.is_finite() {
            return Err(fail(
                "parameters",
                key,
                format!("expected a finite number, found {v}"),
            ));
        }
    }
    if p.default_damping_ratio != 0.0 {
        return Err(fail(
            "parameters",
            "default_damping_ratio",
            format!(
                "default_damping_ratio = {} has no effect in ROSS 3.0.0 without \
                 `modal_damping_ratio` (it is the ratio of the modes beyond that list), so \
                 ROSS's rotor is not damped by it; whirl refuses it rather than drop it \
                 silently (expected 0; rotor-level damping: `alpha`, `beta`)",
                p.default_damping_ratio
            ),
        ));
    }
    for (key, v, what) in [
        ("alpha", p.alpha, "mass-proportional damping factor α [1/s]"),
        (
            "beta",
            p.beta,
            "stiffness-proportional damping factor β [s]",
        ),
    ] {
        if v < 0.0 {
            return Err(fail(
                "parameters",
                key,
                format!("rotor-level {what} = {v} is negative (expected ≥ 0)"),
            ));
        }
    }
    let rotor_damping = p.alpha != 0.0 || p.beta != 0.0;
    if rotor_damping {
        if let Some(s) = r.shaft.iter().find(|s| s.alpha != 0.0 || s.beta != 0.0) {
            let (key, v) = if p.alpha != 0.0 {
                ("alpha", p.alpha)
            } else {
                ("beta", p.beta)
            };
            return Err(fail(
                "parameters",
                key,
                format!(
                    "rotor-level {key} = {v} together with shaft elements' own proportional \
                     damping ([\"{}\"] alpha = {}, beta = {}): ROSS 3.0.0 then keeps only the \
                     rotor-level α M₀ + β K₀ and ignores the elements' damping with a warning; \
                     whirl refuses the ambiguous combination (expected damping at one level: \
                     [parameters] or the elements)",
                    s.table, s.alpha, s.beta
                ),
            ));
        }
    }
    let mut elements = Vec::with_capacity(r.shaft.len());
    for s in &r.shaft {
        let t = s.table.as_str();
        for (key, v) in [
            ("alpha", s.alpha),
            ("beta", s.beta),
            ("axial_force", s.axial_force),
            ("torque", s.torque),
        ] {
            if !v.is_finite() {
                return Err(fail(t, key, format!("expected a finite number, found {v}")));
            }
        }
        for (key, v, what) in [
            ("alpha", s.alpha, "mass-proportional damping factor α [1/s]"),
            (
                "beta",
                s.beta,
                "stiffness-proportional damping factor β [s]",
            ),
        ] {
            if v < 0.0 {
                return Err(fail(
                    t,
                    key,
                    format!("{what} = {v} is negative (expected ≥ 0)"),
                ));
            }
        }
        if s.shear_effects && s.shear_method_calc != "cowper" {
            return Err(fail(
                t,
                "shear_method_calc",
                format!(
                    "shear coefficient formula `{}` is not supported (expected \"cowper\")",
                    s.shear_method_calc
                ),
            ));
        }
        let m = &s.material;
        if differs(m.poisson, m.e / (2.0 * m.g_s) - 1.0) {
            return Err(fail(
                t,
                "material",
                format!(
                    "Poisson's ratio {} differs from E / (2 G_s) − 1 = {}: whirl's isotropic \
                     material needs the three consistent",
                    m.poisson,
                    m.e / (2.0 * m.g_s) - 1.0
                ),
            ));
        }
        let mut el = ShaftElement::tapered(
            s.l,
            s.odl,
            s.idl,
            s.odr,
            s.idr,
            Material {
                density: m.rho,
                youngs_modulus: m.e,
                shear_modulus: m.g_s,
            },
        );
        el.effects = ShaftEffects {
            shear: s.shear_effects,
            rotary_inertia: s.rotary_inertia,
            gyroscopic: s.gyroscopic,
        };
        el.axial_force = s.axial_force;
        el.torque = s.torque;
        el.alpha = s.alpha;
        el.beta = s.beta;
        elements.push((s.n, el));
    }
    let mut disks: Vec<Disk> = r
        .disks
        .iter()
        .map(|d| Disk::new(d.n, d.m, d.ip, d.id))
        .collect();
    for pm in &r.point_masses {
        if differs(pm.mx, pm.my) {
            return Err(fail(
                &pm.table,
                "my",
                format!(
                    "point mass with mx = {} ≠ my = {}: whirl's point masses are isotropic \
                     (expected mx = my)",
                    pm.mx, pm.my
                ),
            ));
        }
        disks.push(Disk::point_mass(pm.n, pm.mx));
    }
    let full = dofs == DofSet::LateralAxialTorsional;
    if full {
        if let Some(pm) = r.point_masses.first() {
            return Err(fail(
                &pm.table,
                "",
                "a ROSS point mass with axial DOFs: its axial mass `mz` is not in the file \
                 (expected dofs = \"lateral\")"
                    .into(),
            ));
        }
    }
    let mut bearings = Vec::with_capacity(r.bearings.len());
    let mut axial = Vec::new();
    for b in &r.bearings {
        let t = b.table.as_str();
        if full {
            if let Some(x) = b.mzz.iter().find(|x| **x != 0.0) {
                return Err(fail(
                    t,
                    "mzz",
                    format!(
                        "bearing mass coefficient mzz = {x} [kg]: whirl's bearings have \
                         stiffness and damping only (expected zeros)"
                    ),
                ));
            }
        }
        for (key, v) in [
            ("mxx", &b.mxx),
            ("mxy", &b.mxy),
            ("myx", &b.myx),
            ("myy", &b.myy),
        ] {
            if let Some(x) = v.iter().find(|x| **x != 0.0) {
                return Err(fail(
                    t,
                    key,
                    format!(
                        "bearing mass coefficient {key} = {x} [kg]: whirl's bearings have \
                         stiffness and damping only (expected zeros)"
                    ),
                ));
            }
        }
        if let Some(i) = &b.interpolation {
            if i != "pchip" {
                return Err(fail(
                    t,
                    "interpolation",
                    format!("interpolation `{i}` is not supported (expected \"pchip\")"),
                ));
            }
        }
        let coef = |v: &Vec<f64>| {
            if b.frequency.len() < 2 {
                Coefficient::Constant(v[0])
            } else {
                Coefficient::Pchip(v.clone())
            }
        };
        bearings.push(Bearing {
            node: b.n,
            to_node: b.n_link,
            speeds: if b.frequency.len() < 2 {
                Vec::new()
            } else {
                b.frequency.clone()
            },
            stiffness: [coef(&b.kxx), coef(&b.kxy), coef(&b.kyx), coef(&b.kyy)],
            damping: [coef(&b.cxx), coef(&b.cxy), coef(&b.cyx), coef(&b.cyy)],
        });
        if full && b.kzz.iter().chain(&b.czz).any(|x| *x != 0.0) {
            axial.push(AxialBearing {
                node: b.n,
                to_node: b.n_link,
                speeds: bearings
                    .last()
                    .map(|l| l.speeds.clone())
                    .unwrap_or_default(),
                stiffness: coef(&b.kzz),
                damping: coef(&b.czz),
            });
        }
    }
    let bearing_count = bearings.len();
    let rotor = Rotor::with_dofs(elements, disks, bearings, axial, dofs).map_err(|e| match e {
        RotorError::UnknownNode {
            what,
            index,
            node,
            last,
            ..
        } => {
            let (table, key) = if what == "disk" {
                if index < r.disks.len() {
                    (r.disks[index].table.clone(), "n")
                } else {
                    (r.point_masses[index - r.disks.len()].table.clone(), "n")
                }
            } else {
                // Axial bearings are numbered after the lateral ones; they share its nodes.
                let b = &r.bearings[index.min(bearing_count.saturating_sub(1))];
                let key = if b.n > last { "n" } else { "n_link" };
                (b.table.clone(), key)
            };
            fail(
                &table,
                key,
                format!(
                    "node {node} is not a shaft node (expected 0..={last}; whirl has no \
                     support nodes off the shaft)"
                ),
            )
        }
        other => fail("", "", other.to_string()),
    })?;
    if !rotor_damping {
        return Ok(rotor);
    }
    let c0 = rotor_level_damping(&rotor, p.alpha, p.beta);
    Ok(rotor.with_stationary_damping(&c0))
}

/// ROSS 3.0.0's rotor-level proportional damping C₀ = α M₀ + β K₀ (`Rotor._build_base_matrices`)
/// of `rotor`'s DOF set: M₀ and K₀ are the matrices of the rotor without bearings and seals —
/// shaft elements, disks and point masses — with the shafts' full stiffness (bending, the
/// geometric stiffness of the axial force, the torque stiffness, and the axial and torsional
/// bars when the rotor has those DOFs), as ROSS sums the elements' `K()`. No gyroscopic or
/// bearing term enters, so C₀ is speed independent.
fn rotor_level_damping(rotor: &Rotor, alpha: f64, beta: f64) -> Triplets {
    let free = Rotor::with_dofs(
        rotor.elements().to_vec(),
        rotor.disks().to_vec(),
        Vec::new(),
        Vec::new(),
        rotor.dof_set(),
    )
    .expect("the elements and disks of an assembled rotor assemble without bearings");
    let m0 = free.mass();
    let (_, k0) = free.matrices_at(0.0);
    let n = m0.nrows();
    let mut c0 = Triplets::new(n);
    for j in 0..n {
        for i in 0..n {
            c0.add(i, j, alpha * m0[(i, j)] + beta * k0[(i, j)]);
        }
    }
    c0
}
