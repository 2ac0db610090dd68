//! `short_journal`: a short (Ocvirk) fluid-film journal bearing at a node, half-Sommerfeld
//! or full film, its housing grounded or on another node.

use super::{ElementKind, Placement};
use crate::elements::{Cavitation, FilmBearing, ShortFilm};
use crate::study::StudyError;
use crate::system::LocalNonlinearity;
use serde::Deserialize;

/// `cavitation = "half_sommerfeld" | "full_film"` (`"pi_film"` is the same as
/// `"half_sommerfeld"`).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CavitationSpec {
    /// Only the positive pressures (π film, Gümbel).
    #[default]
    #[serde(alias = "pi_film")]
    HalfSommerfeld,
    /// The whole 2π film.
    FullFilm,
}

impl From<CavitationSpec> for Cavitation {
    fn from(c: CavitationSpec) -> Self {
        match c {
            CavitationSpec::HalfSommerfeld => Cavitation::HalfSommerfeld,
            CavitationSpec::FullFilm => Cavitation::FullFilm,
        }
    }
}

/// Keys of `short_journal`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShortJournal {
    /// Bearing length L [m].
    pub length: f64,
    /// Journal diameter D [m].
    pub diameter: f64,
    /// Radial clearance c [m], below D/2.
    pub clearance: f64,
    /// Oil dynamic viscosity μ [Pa·s].
    pub viscosity: f64,
    /// Cavitation model (default half-Sommerfeld).
    #[serde(default)]
    pub cavitation: CavitationSpec,
    /// The housing's node (default: grounded).
    pub housing: Option<usize>,
}

/// The film of length L, diameter D, clearance c, viscosity μ.
pub(super) fn film(
    length: f64,
    diameter: f64,
    clearance: f64,
    viscosity: f64,
    cavitation: CavitationSpec,
) -> ShortFilm {
    ShortFilm {
        radius: 0.5 * diameter,
        length,
        clearance,
        viscosity,
        cavitation: cavitation.into(),
    }
}

/// The checks of a film's geometry: L, D, c, μ > 0, c < D/2.
pub(super) fn film_geometry(
    at: &Placement<'_, '_>,
    (length, diameter, clearance, viscosity): (f64, f64, f64, f64),
) -> Result<(), StudyError> {
    for (k, v, what) in [
        ("length", length, "a film length [m]"),
        ("diameter", diameter, "a journal diameter [m]"),
        ("clearance", clearance, "a radial clearance [m]"),
        ("viscosity", viscosity, "a dynamic viscosity [Pa·s]"),
    ] {
        at.finite(v, k)?;
        if v <= 0.0 {
            return Err(at.error(k, format!("expected {what} > 0, found {v}")));
        }
    }
    if clearance >= 0.5 * diameter {
        return Err(at.error(
            "clearance",
            format!(
                "expected a radial clearance below the journal radius {} m, found {clearance}",
                0.5 * diameter
            ),
        ));
    }
    Ok(())
}

impl ElementKind for ShortJournal {
    const NAME: &'static str = "short_journal";
    const SUMMARY: &'static str =
        "short (Ocvirk) fluid-film journal bearing at a node: nonlinear film forces at the spin";
    fn build(&self, at: &Placement<'_, '_>) -> Result<Box<dyn LocalNonlinearity>, StudyError> {
        let journal = at.pair()?;
        film_geometry(
            at,
            (self.length, self.diameter, self.clearance, self.viscosity),
        )?;
        let b = FilmBearing::journal(
            journal,
            film(
                self.length,
                self.diameter,
                self.clearance,
                self.viscosity,
                self.cavitation,
            ),
        );
        Ok(Box::new(match at.housing(self.housing, journal)? {
            Some(h) => b.with_housing(h),
            None => b,
        }))
    }
}
