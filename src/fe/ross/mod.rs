//! Reading rotor files written by ROSS (Rotordynamic Open Source Software, `Rotor.save`) into
//! plain structs, with errors that point at file:line:col.
//!
//! # The file layout (ROSS 2.x)
//!
//! ```toml
//! ross_version = "2.0.0"
//! [parameters]                                  # empty in the files seen
//! ["ShaftElement_ShaftElement 0"]               # "<ElementType>_<tag>"
//! L = 0.0355                                    # length [m]
//! idl = 0.141  odl = 0.151  idr = …  odr = …    # inner/outer diameters left/right [m]
//! n = 0                                         # left node
//! axial_force = 0  torque = 0  alpha = 0.0  beta = 0.0
//! shear_effects = true  rotary_inertia = true  gyroscopic = true
//! shear_method_calc = "cowper"  tag = "ShaftElement 0"
//! ["ShaftElement_ShaftElement 0".material]      # the element's own material
//! name = "shaft_mat_3"  rho = 7833.4  E = 2.068e11  G_s = 8.27e10  color = "#525252"
//! ["DiskElement_Disk 0"]    n, m [kg], Id, Ip [kg m²], tag, scale_factor, color
//! ["BearingElement_Bearing 0"] / ["SealElement_Seal 1"]
//!   n, frequency = [...] (rotor speed [rad/s]), kxx … kyy [N/m], cxx … cyy [N s/m],
//!   kzz, czz, mxx … mzz (tables of the same length, or constants), tag, scale_factor, color
//! ["PointMass_…"]           n, mx, my [kg], tag
//! ```
//!
//! ROSS 3.x writes the same tables plus rotor-level `[parameters]` (`default_damping_ratio`,
//! `alpha`, `beta`, and `modal_damping_ratio` when it was given) and, in bearings and seals, `interpolation` (e.g. "pchip"), the rule ROSS
//! uses between the table's speeds.
//!
//! Several shaft elements may share a node `n` (concentric layers, e.g. a sleeve over the shaft):
//! they are kept as separate elements. Coefficients are kept as stored: ROSS 2.x evaluates a
//! bearing table with a smoothing cubic spline through the points, ROSS 3.0.0 with PCHIP inside
//! the table and linearly with the end slope outside it; [`to_rotor`] (and [`load`], which
//! parses and converts) builds the whirl [`Rotor`] with ROSS 3.0.0's rule, so imported rotors
//! reproduce ROSS 3.0.0's results at every speed (tests/ross_compressor.rs).
//!
//! Rejected, with the position of the offending key or table: a TOML syntax error, a missing or
//! mistyped key, an unknown key, an element type whirl does not support (named, with its table), a
//! `ross_version` whose major version is not 2 or 3, coefficient tables of unequal length, a
//! `frequency` table that is not strictly increasing, a coefficient table whose length is not
//! that of `frequency` (a plain number is a constant), negative lengths, diameters or masses,
//! and any NaN or infinite number.

use super::rotor::Rotor;
use std::fmt;
use std::ops::Range;
use toml_edit::{Document, Item, TableLike, Value};

mod convert;

pub use convert::{to_rotor, to_rotor_with, ConversionError};

/// ROSS major versions whose file layout this reader knows.
pub const SUPPORTED_MAJOR_VERSIONS: [u64; 2] = [2, 3];

/// Element types whirl reads.
pub const SUPPORTED_ELEMENTS: [&str; 5] = [
    "ShaftElement",
    "DiskElement",
    "BearingElement",
    "SealElement",
    "PointMass",
];

/// An unusable ROSS file, at 1-based line and column (columns count characters).
#[derive(Clone, Debug, PartialEq)]
pub struct RossError {
    /// The file name shown.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub col: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for RossError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.col, self.message
        )
    }
}

impl std::error::Error for RossError {}

/// A whole ROSS rotor file.
#[derive(Clone, Debug, PartialEq)]
pub struct RossRotor {
    /// `ross_version` as written.
    pub version: String,
    /// Rotor-level `[parameters]` (all zero in 2.x files).
    pub parameters: RossParameters,
    /// Shaft elements, in file order.
    pub shaft: Vec<RossShaftElement>,
    /// Rigid disks.
    pub disks: Vec<RossDisk>,
    /// Bearings and seals.
    pub bearings: Vec<RossBearing>,
    /// Point masses.
    pub point_masses: Vec<RossPointMass>,
}

/// Rotor-level parameters of ROSS 3.x files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RossParameters {
    /// Modal damping ratio of the modes beyond `modal_damping_ratio` [-] (ROSS 3.0.0 uses it
    /// only together with `modal_damping_ratio`).
    pub default_damping_ratio: f64,
    /// Modal damping ratios of the lowest flexible modes [-], when the file has them.
    pub modal_damping_ratio: Option<Vec<f64>>,
    /// Rotor mass-proportional damping factor α [1/s].
    pub alpha: f64,
    /// Rotor stiffness-proportional damping factor β [s].
    pub beta: f64,
}

/// A shaft element's material.
#[derive(Clone, Debug, PartialEq)]
pub struct RossMaterial {
    /// Name (empty when absent).
    pub name: String,
    /// Density ρ [kg/m³].
    pub rho: f64,
    /// Young's modulus E [Pa].
    pub e: f64,
    /// Shear modulus G_s [Pa].
    pub g_s: f64,
    /// Poisson's ratio: as written, or E/(2 G_s) − 1.
    pub poisson: f64,
}

/// A (possibly conical) hollow shaft element from node `n` to node `n + 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct RossShaftElement {
    /// The TOML table name, e.g. `ShaftElement_ShaftElement 0` (for error positions).
    pub table: String,
    /// Tag.
    pub tag: String,
    /// Left node.
    pub n: usize,
    /// Length L [m].
    pub l: f64,
    /// Inner diameter at the left end [m].
    pub idl: f64,
    /// Outer diameter at the left end [m].
    pub odl: f64,
    /// Inner diameter at the right end [m].
    pub idr: f64,
    /// Outer diameter at the right end [m].
    pub odr: f64,
    /// Material.
    pub material: RossMaterial,
    /// Timoshenko shear deformation on.
    pub shear_effects: bool,
    /// Rotary inertia on.
    pub rotary_inertia: bool,
    /// Gyroscopic matrix on.
    pub gyroscopic: bool,
    /// Shear-coefficient formula ("cowper" …).
    pub shear_method_calc: String,
    /// Mass-proportional damping factor α [1/s].
    pub alpha: f64,
    /// Stiffness-proportional damping factor β [s].
    pub beta: f64,
    /// Axial force [N].
    pub axial_force: f64,
    /// Torque [N m].
    pub torque: f64,
}

impl RossShaftElement {
    /// Mass [kg] of the conical tube: ρ π L/12 [(d_ol² + d_ol d_or + d_or²) − (d_il² + d_il d_ir
    /// + d_ir²)] (exact for linearly varying diameters).
    pub fn mass(&self) -> f64 {
        let sq = |a: f64, b: f64| a * a + a * b + b * b;
        self.material.rho * std::f64::consts::PI * self.l / 12.0
            * (sq(self.odl, self.odr) - sq(self.idl, self.idr))
    }
}

/// A rigid disk at node `n`.
#[derive(Clone, Debug, PartialEq)]
pub struct RossDisk {
    /// The TOML table name, e.g. `ShaftElement_ShaftElement 0` (for error positions).
    pub table: String,
    /// Tag.
    pub tag: String,
    /// Node.
    pub n: usize,
    /// Mass [kg].
    pub m: f64,
    /// Polar moment of inertia [kg m²].
    pub ip: f64,
    /// Diametral moment of inertia [kg m²].
    pub id: f64,
}

/// Bearing-like element types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RossBearingKind {
    /// `BearingElement`.
    Bearing,
    /// `SealElement`.
    Seal,
}

impl RossBearingKind {
    /// The ROSS class name.
    pub fn as_str(self) -> &'static str {
        match self {
            RossBearingKind::Bearing => "BearingElement",
            RossBearingKind::Seal => "SealElement",
        }
    }
}

/// A bearing or seal: speed-dependent stiffness, damping and mass coefficients between node `n`
/// and ground (or node `n_link`). Every coefficient vector has `frequency.len()` entries, or one
/// entry and an empty `frequency` for constant coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct RossBearing {
    /// The TOML table name, e.g. `ShaftElement_ShaftElement 0` (for error positions).
    pub table: String,
    /// Tag.
    pub tag: String,
    /// Element type.
    pub kind: RossBearingKind,
    /// Node.
    pub n: usize,
    /// Linked node (None: ground).
    pub n_link: Option<usize>,
    /// Rotor speeds of the table [rad/s], strictly increasing (empty: constant coefficients).
    pub frequency: Vec<f64>,
    /// ROSS's interpolation rule between the speeds, when the file names one (3.x: "pchip").
    pub interpolation: Option<String>,
    /// Stiffness kxx [N/m].
    pub kxx: Vec<f64>,
    /// Stiffness kxy [N/m].
    pub kxy: Vec<f64>,
    /// Stiffness kyx [N/m].
    pub kyx: Vec<f64>,
    /// Stiffness kyy [N/m].
    pub kyy: Vec<f64>,
    /// Damping cxx [N s/m].
    pub cxx: Vec<f64>,
    /// Damping cxy [N s/m].
    pub cxy: Vec<f64>,
    /// Damping cyx [N s/m].
    pub cyx: Vec<f64>,
    /// Damping cyy [N s/m].
    pub cyy: Vec<f64>,
    /// Mass mxx [kg] (zeros when absent).
    pub mxx: Vec<f64>,
    /// Mass mxy [kg] (zeros when absent).
    pub mxy: Vec<f64>,
    /// Mass myx [kg] (zeros when absent).
    pub myx: Vec<f64>,
    /// Mass myy [kg] (zeros when absent).
    pub myy: Vec<f64>,
    /// Axial stiffness kzz [N/m] (zeros when absent).
    pub kzz: Vec<f64>,
    /// Axial damping czz [N s/m] (zeros when absent).
    pub czz: Vec<f64>,
    /// Axial mass mzz [kg] (zeros when absent).
    pub mzz: Vec<f64>,
}

/// A point mass at node `n`.
#[derive(Clone, Debug, PartialEq)]
pub struct RossPointMass {
    /// The TOML table name, e.g. `ShaftElement_ShaftElement 0` (for error positions).
    pub table: String,
    /// Tag.
    pub tag: String,
    /// Node.
    pub n: usize,
    /// Mass in x [kg].
    pub mx: f64,
    /// Mass in y [kg].
    pub my: f64,
}

impl RossRotor {
    /// Total shaft mass [kg].
    pub fn shaft_mass(&self) -> f64 {
        self.shaft.iter().map(RossShaftElement::mass).sum()
    }

    /// Total disk mass [kg].
    pub fn disk_mass(&self) -> f64 {
        self.disks.iter().map(|d| d.m).sum()
    }

    /// Shaft, disks and point masses (x direction) [kg].
    pub fn total_mass(&self) -> f64 {
        self.shaft_mass() + self.disk_mass() + self.point_masses.iter().map(|p| p.mx).sum::<f64>()
    }

    /// Number of shaft nodes (highest left node of a shaft element + 2; 0 without elements).
    pub fn n_nodes(&self) -> usize {
        self.shaft.iter().map(|e| e.n + 2).max().unwrap_or(0)
    }
}

/// Parses the text of a ROSS rotor file; `file_name` is only shown in errors.
pub fn parse(file_name: &str, text: &str) -> Result<RossRotor, RossError> {
    let p = Parser {
        file: file_name,
        text,
    };
    let doc = Document::parse(text).map_err(|e| {
        p.err(
            e.span().map_or(0, |s| s.start),
            format!("TOML syntax: {}", e.message().trim()),
        )
    })?;
    let root = doc.as_table();
    let mut rotor = RossRotor {
        version: String::new(),
        parameters: RossParameters::default(),
        shaft: vec![],
        disks: vec![],
        bearings: vec![],
        point_masses: vec![],
    };
    // ross_version
    let Some((vkey, vitem)) = root.get_key_value("ross_version") else {
        return Err(p.err(
            0,
            "missing `ross_version` (expected e.g. ross_version = \"2.0.0\")",
        ));
    };
    let vpos = item_pos(vitem).or(key_pos(vkey)).unwrap_or(0);
    let version = vitem
        .as_str()
        .ok_or_else(|| p.err(vpos, "`ross_version`: expected a string like \"2.0.0\""))?;
    let major: Option<u64> = version
        .split('.')
        .next()
        .and_then(|m| m.trim().parse().ok());
    match major {
        Some(m) if SUPPORTED_MAJOR_VERSIONS.contains(&m) => {}
        _ => {
            return Err(p.err(
                vpos,
                format!(
                    "`ross_version` = \"{version}\": files of ROSS major version {} are not \
                     supported (expected {})",
                    major.map_or("?".to_string(), |m| m.to_string()),
                    SUPPORTED_MAJOR_VERSIONS
                        .iter()
                        .map(|m| format!("{m}.x"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ))
        }
    }
    rotor.version = version.to_string();

    for (name, item) in root.iter() {
        let key = root.key(name).expect("key of an iterated entry");
        let pos = key_pos(key).or(item_pos(item)).unwrap_or(0);
        if name == "ross_version" {
            continue;
        }
        let Some(table) = item.as_table_like() else {
            return Err(p.err(
                pos,
                format!(
                    "unknown top-level key `{name}` (expected `ross_version`, `[parameters]` or \
                     element tables named \"<ElementType>_<tag>\")"
                ),
            ));
        };
        if name == "parameters" {
            let t = Tab {
                p: &p,
                header: "[parameters]".to_string(),
                table,
                pos,
            };
            t.check_keys(&[
                "default_damping_ratio",
                "modal_damping_ratio",
                "alpha",
                "beta",
            ])?;
            rotor.parameters = RossParameters {
                default_damping_ratio: t.f64_opt("default_damping_ratio")?.unwrap_or(0.0),
                modal_damping_ratio: t.table_values("modal_damping_ratio")?.map(|v| v.0),
                alpha: t.f64_opt("alpha")?.unwrap_or(0.0),
                beta: t.f64_opt("beta")?.unwrap_or(0.0),
            };
            continue;
        }
        let Some((kind, tag)) = name.split_once('_') else {
            return Err(p.err(
                pos,
                format!("table [\"{name}\"]: expected a name \"<ElementType>_<tag>\""),
            ));
        };
        let t = Tab {
            p: &p,
            header: format!("[\"{name}\"]"),
            table,
            pos,
        };
        match kind {
            "ShaftElement" => rotor.shaft.push(t.shaft(tag)?),
            "DiskElement" => rotor.disks.push(t.disk(tag)?),
            "BearingElement" => rotor
                .bearings
                .push(t.bearing(tag, RossBearingKind::Bearing)?),
            "SealElement" => rotor.bearings.push(t.bearing(tag, RossBearingKind::Seal)?),
            "PointMass" => rotor.point_masses.push(t.point_mass(tag)?),
            other => {
                return Err(p.err(
                    pos,
                    format!(
                        "element type `{other}` (table [\"{name}\"]) is not supported by whirl \
                         (supported: {})",
                        SUPPORTED_ELEMENTS.join(", ")
                    ),
                ))
            }
        }
    }
    Ok(rotor)
}

struct Parser<'a> {
    file: &'a str,
    text: &'a str,
}

impl Parser<'_> {
    fn err(&self, offset: usize, message: impl Into<String>) -> RossError {
        let (line, col) = line_col(self.text, offset);
        RossError {
            file: self.file.to_string(),
            line,
            col,
            message: message.into(),
        }
    }
}

fn key_pos(k: &toml_edit::Key) -> Option<usize> {
    k.span().map(|s: Range<usize>| s.start)
}

fn item_pos(i: &Item) -> Option<usize> {
    i.span().map(|s| s.start)
}

fn value_pos(v: &Value) -> Option<usize> {
    v.span().map(|s| s.start)
}

/// One element table.
struct Tab<'a> {
    p: &'a Parser<'a>,
    /// The table header as written, e.g. `["ShaftElement_ShaftElement 0"]`.
    header: String,
    table: &'a dyn TableLike,
    pos: usize,
}

/// Values of a table with the byte offset of each.
type Located = (Vec<f64>, Vec<usize>);

const COSMETIC: [&str; 2] = ["color", "scale_factor"];

impl<'a> Tab<'a> {
    fn err_at(&self, key: &str, message: impl Into<String>) -> RossError {
        let pos = self
            .table
            .get_key_value(key)
            .and_then(|(k, i)| item_pos(i).or(key_pos(k)))
            .unwrap_or(self.pos);
        self.p
            .err(pos, format!("{} `{key}`: {}", self.header, message.into()))
    }

    fn missing(&self, key: &str, what: &str) -> RossError {
        self.p.err(
            self.pos,
            format!("{}: missing key `{key}` ({what})", self.header),
        )
    }

    fn check_keys(&self, known: &[&str]) -> Result<(), RossError> {
        for (k, item) in self.table.iter() {
            if known.contains(&k) || COSMETIC.contains(&k) {
                continue;
            }
            let pos = self
                .table
                .get_key_value(k)
                .and_then(|(key, _)| key_pos(key))
                .or(item_pos(item))
                .unwrap_or(self.pos);
            return Err(self.p.err(
                pos,
                format!(
                    "{}: unknown key `{k}` (expected one of: {})",
                    self.header,
                    known.join(", ")
                ),
            ));
        }
        Ok(())
    }

    fn get(&self, key: &str) -> Option<&'a Item> {
        self.table.get(key)
    }

    fn f64_opt(&self, key: &str) -> Result<Option<f64>, RossError> {
        match self.get(key) {
            None => Ok(None),
            Some(item) => match number(item.as_value()) {
                Some(x) if x.is_finite() => Ok(Some(x)),
                Some(x) => Err(self.err_at(key, format!("expected a finite number, found {x}"))),
                None => Err(self.err_at(key, "expected a number")),
            },
        }
    }

    fn f64_req(&self, key: &str, what: &str) -> Result<f64, RossError> {
        self.f64_opt(key)?.ok_or_else(|| self.missing(key, what))
    }

    fn nonneg(&self, key: &str, what: &str) -> Result<f64, RossError> {
        let v = self.f64_req(key, what)?;
        if v < 0.0 {
            return Err(self.err_at(key, format!("expected a non-negative number, got {v}")));
        }
        Ok(v)
    }

    fn node(&self, key: &str) -> Result<Option<usize>, RossError> {
        match self.get(key) {
            None => Ok(None),
            Some(item) => {
                let v = item.as_value();
                let n = match v {
                    Some(Value::Integer(i)) if *i.value() >= 0 => Some(*i.value() as usize),
                    Some(Value::Float(f))
                        if *f.value() >= 0.0 && f.value().fract() == 0.0 && *f.value() < 1e15 =>
                    {
                        Some(*f.value() as usize)
                    }
                    _ => None,
                };
                n.map(Some)
                    .ok_or_else(|| self.err_at(key, "expected a node number (integer ≥ 0)"))
            }
        }
    }

    fn bool_or(&self, key: &str, default: bool) -> Result<bool, RossError> {
        match self.get(key) {
            None => Ok(default),
            Some(item) => item
                .as_bool()
                .ok_or_else(|| self.err_at(key, "expected true or false")),
        }
    }

    fn str_or(&self, key: &str, default: &str) -> Result<String, RossError> {
        match self.get(key) {
            None => Ok(default.to_string()),
            Some(item) => item
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| self.err_at(key, "expected a string")),
        }
    }

    /// A coefficient: an array of numbers or a single number, every one finite. Returns the
    /// values and the positions of each value (for errors); a single number (not an array)
    /// has an empty position list, so that only it stands for a constant.
    fn table_values(&self, key: &str) -> Result<Option<Located>, RossError> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        match item.as_value() {
            Some(Value::Array(a)) => {
                let mut vals = Vec::with_capacity(a.len());
                let mut pos = Vec::with_capacity(a.len());
                for (i, v) in a.iter().enumerate() {
                    let Some(x) = number(Some(v)) else {
                        let at = value_pos(v).unwrap_or(self.pos);
                        return Err(self.p.err(
                            at,
                            format!("{} `{key}`[{i}]: expected a number", self.header),
                        ));
                    };
                    if !x.is_finite() {
                        let at = value_pos(v).unwrap_or(self.pos);
                        return Err(self.p.err(
                            at,
                            format!(
                                "{} `{key}`[{i}]: expected a finite number, found {x}",
                                self.header
                            ),
                        ));
                    }
                    vals.push(x);
                    pos.push(value_pos(v).unwrap_or(self.pos));
                }
                if vals.is_empty() {
                    return Err(self.err_at(key, "expected at least one value"));
                }
                Ok(Some((vals, pos)))
            }
            v => match number(v) {
                Some(x) if x.is_finite() => Ok(Some((vec![x], Vec::new()))),
                Some(x) => Err(self.err_at(key, format!("expected a finite number, found {x}"))),
                None => Err(self.err_at(key, "expected a number or an array of numbers")),
            },
        }
    }

    /// The table name without `["` `"]`.
    fn name(&self) -> String {
        self.header
            .trim_start_matches("[\"")
            .trim_end_matches("\"]")
            .to_string()
    }

    fn tag(&self, tag: &str) -> Result<String, RossError> {
        self.str_or("tag", tag)
    }

    fn shaft(&self, tag: &str) -> Result<RossShaftElement, RossError> {
        const KNOWN: [&str; 16] = [
            "L",
            "idl",
            "odl",
            "idr",
            "odr",
            "n",
            "material",
            "axial_force",
            "torque",
            "shear_effects",
            "rotary_inertia",
            "gyroscopic",
            "shear_method_calc",
            "tag",
            "alpha",
            "beta",
        ];
        self.check_keys(&KNOWN)?;
        let l = self.nonneg("L", "element length [m]")?;
        if l == 0.0 {
            return Err(self.err_at("L", "expected a positive length [m]"));
        }
        let idl = self.nonneg("idl", "left inner diameter [m]")?;
        let odl = self.nonneg("odl", "left outer diameter [m]")?;
        let idr = self.nonneg("idr", "right inner diameter [m]")?;
        let odr = self.nonneg("odr", "right outer diameter [m]")?;
        for (ik, ov, iv) in [("idl", odl, idl), ("idr", odr, idr)] {
            if iv >= ov {
                return Err(self.err_at(
                    ik,
                    format!("inner diameter {iv} must be smaller than the outer {ov}"),
                ));
            }
        }
        let n = self
            .node("n")?
            .ok_or_else(|| self.missing("n", "left node number"))?;
        let material = self.material()?;
        Ok(RossShaftElement {
            table: self.name(),
            tag: self.tag(tag)?,
            n,
            l,
            idl,
            odl,
            idr,
            odr,
            material,
            shear_effects: self.bool_or("shear_effects", true)?,
            rotary_inertia: self.bool_or("rotary_inertia", true)?,
            gyroscopic: self.bool_or("gyroscopic", true)?,
            shear_method_calc: self.str_or("shear_method_calc", "cowper")?,
            alpha: self.f64_opt("alpha")?.unwrap_or(0.0),
            beta: self.f64_opt("beta")?.unwrap_or(0.0),
            axial_force: self.f64_opt("axial_force")?.unwrap_or(0.0),
            torque: self.f64_opt("torque")?.unwrap_or(0.0),
        })
    }

    fn material(&self) -> Result<RossMaterial, RossError> {
        let Some(item) = self.get("material") else {
            return Err(self.missing("material", "a [\"…\".material] table with rho, E and G_s"));
        };
        let Some(table) = item.as_table_like() else {
            return Err(self.err_at(
                "material",
                "expected a table with rho, E and G_s (ROSS writes [\"<element>\".material])",
            ));
        };
        let pos = item_pos(item)
            .or_else(|| {
                self.table
                    .get_key_value("material")
                    .and_then(|(k, _)| key_pos(k))
            })
            .unwrap_or(self.pos);
        let m = Tab {
            p: self.p,
            header: format!("{}.material]", self.header.trim_end_matches(']')),
            table,
            pos,
        };
        m.check_keys(&["name", "rho", "E", "G_s", "Poisson"])?;
        let rho = m.nonneg("rho", "density [kg/m³]")?;
        let e = m.nonneg("E", "Young's modulus [Pa]")?;
        let g_s = m.nonneg("G_s", "shear modulus [Pa]")?;
        if e == 0.0 || g_s == 0.0 {
            return Err(m.err_at(
                if e == 0.0 { "E" } else { "G_s" },
                "expected a positive modulus",
            ));
        }
        let poisson = m.f64_opt("Poisson")?.unwrap_or(e / (2.0 * g_s) - 1.0);
        Ok(RossMaterial {
            name: m.str_or("name", "")?,
            rho,
            e,
            g_s,
            poisson,
        })
    }

    fn disk(&self, tag: &str) -> Result<RossDisk, RossError> {
        self.check_keys(&["n", "m", "Id", "Ip", "tag"])?;
        Ok(RossDisk {
            table: self.name(),
            tag: self.tag(tag)?,
            n: self
                .node("n")?
                .ok_or_else(|| self.missing("n", "node number"))?,
            m: self.nonneg("m", "mass [kg]")?,
            id: self.nonneg("Id", "diametral moment of inertia [kg m²]")?,
            ip: self.nonneg("Ip", "polar moment of inertia [kg m²]")?,
        })
    }

    fn point_mass(&self, tag: &str) -> Result<RossPointMass, RossError> {
        self.check_keys(&["n", "m", "mx", "my", "tag"])?;
        let m = self.f64_opt("m")?;
        let mx = self
            .f64_opt("mx")?
            .or(m)
            .ok_or_else(|| self.missing("mx", "mass [kg]"))?;
        let my = self
            .f64_opt("my")?
            .or(m)
            .ok_or_else(|| self.missing("my", "mass [kg]"))?;
        Ok(RossPointMass {
            table: self.name(),
            tag: self.tag(tag)?,
            n: self
                .node("n")?
                .ok_or_else(|| self.missing("n", "node number"))?,
            mx,
            my,
        })
    }

    fn bearing(&self, tag: &str, kind: RossBearingKind) -> Result<RossBearing, RossError> {
        const REQUIRED: [&str; 8] = ["kxx", "kxy", "kyx", "kyy", "cxx", "cxy", "cyx", "cyy"];
        const OPTIONAL: [&str; 7] = ["kzz", "czz", "mxx", "mxy", "myx", "myy", "mzz"];
        let mut known: Vec<&str> = vec!["n", "n_link", "frequency", "interpolation", "tag"];
        known.extend(REQUIRED);
        known.extend(OPTIONAL);
        self.check_keys(&known)?;
        let n = self
            .node("n")?
            .ok_or_else(|| self.missing("n", "node number"))?;
        let n_link = self.node("n_link")?;
        let frequency = match self.table_values("frequency")? {
            None => vec![],
            Some((f, pos)) => {
                for i in 1..f.len() {
                    if f[i] <= f[i - 1] {
                        return Err(self.p.err(
                            pos[i],
                            format!(
                                "{} `frequency`[{i}] = {}: the table must be strictly \
                                 increasing (previous value {})",
                                self.header,
                                f[i],
                                f[i - 1]
                            ),
                        ));
                    }
                }
                f
            }
        };
        // Length every coefficient must have (1 without a frequency table).
        let len = frequency.len().max(1);
        let coef = |key: &str, required: bool| -> Result<Vec<f64>, RossError> {
            match self.table_values(key)? {
                None if required => Err(self.missing(
                    key,
                    "a coefficient: one number or a table as long as `frequency`",
                )),
                None => Ok(vec![0.0; len]),
                Some((v, _)) if v.len() == len => Ok(v),
                // A plain number is a constant; a one-value table against a longer
                // `frequency` is a table of the wrong length.
                Some((v, pos)) if pos.is_empty() => Ok(vec![v[0]; len]),
                Some((v, _)) => Err(self.err_at(
                    key,
                    if frequency.is_empty() {
                        format!(
                            "a table of {} values needs a `frequency` table of the same length",
                            v.len()
                        )
                    } else {
                        format!(
                            "{} values, but `frequency` has {} (expected a table of {} values, \
                             one per frequency, or a plain number for a constant)",
                            v.len(),
                            frequency.len(),
                            frequency.len()
                        )
                    },
                )),
            }
        };
        let [kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy] = REQUIRED.map(|k| coef(k, true));
        // Axial terms: used by rotors with axial DOFs only.
        let [kzz, czz, mzz] = ["kzz", "czz", "mzz"].map(|k| coef(k, false));
        let [mxx, mxy, myx, myy] = ["mxx", "mxy", "myx", "myy"].map(|k| coef(k, false));
        let tag = self.tag(tag)?;
        Ok(RossBearing {
            table: self.name(),
            tag,
            kind,
            n,
            n_link,
            frequency: frequency.clone(),
            interpolation: match self.get("interpolation") {
                None => None,
                Some(_) => Some(self.str_or("interpolation", "")?),
            },
            kxx: kxx?,
            kxy: kxy?,
            kyx: kyx?,
            kyy: kyy?,
            cxx: cxx?,
            cxy: cxy?,
            cyx: cyx?,
            cyy: cyy?,
            mxx: mxx?,
            mxy: mxy?,
            myx: myx?,
            myy: myy?,
            kzz: kzz?,
            czz: czz?,
            mzz: mzz?,
        })
    }
}

fn number(v: Option<&Value>) -> Option<f64> {
    match v? {
        Value::Float(f) => Some(*f.value()),
        Value::Integer(i) => Some(*i.value() as f64),
        _ => None,
    }
}

/// 1-based (line, column) of a byte offset; the column counts characters.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |p| p + 1);
    (line, before[start..].chars().count() + 1)
}

/// Reads a ROSS file into a whirl [`Rotor`]: [`parse`], then [`to_rotor`], with every error
/// at the file:line:col of the offending table or key.
pub fn load(file_name: &str, text: &str) -> Result<Rotor, RossError> {
    load_with(file_name, text, crate::fe::rotor::DofSet::Lateral)
}

/// [`load`] with the DOF set `dofs` (with axial DOFs the bearings' `kzz`, `czz` are kept;
/// see [`to_rotor_with`]).
pub fn load_with(
    file_name: &str,
    text: &str,
    dofs: crate::fe::rotor::DofSet,
) -> Result<Rotor, RossError> {
    let parsed = parse(file_name, text)?;
    to_rotor_with(&parsed, dofs).map_err(|e| {
        let p = Parser {
            file: file_name,
            text,
        };
        let offset = locate(text, &e.table, e.key.as_deref()).unwrap_or(0);
        let what = match (&e.table, &e.key) {
            (t, _) if t.is_empty() => String::new(),
            (t, Some(k)) if t == "parameters" => format!("[parameters] `{k}`: "),
            (t, Some(k)) => format!("[\"{t}\"] `{k}`: "),
            (t, None) => format!("[\"{t}\"]: "),
        };
        p.err(offset, format!("{what}{}", e.message))
    })
}

/// Byte offset of `key` in the top-level table `table` (of the table itself without a key).
fn locate(text: &str, table: &str, key: Option<&str>) -> Option<usize> {
    let doc: Document<&str> = Document::parse(text).ok()?;
    let root = doc.as_table();
    let (tkey, item) = root.get_key_value(table)?;
    let tpos = key_pos(tkey).or(item_pos(item));
    let Some(key) = key else { return tpos };
    let t = item.as_table_like()?;
    t.get_key_value(key)
        .and_then(|(k, i)| item_pos(i).or(key_pos(k)))
        .or(tpos)
}
