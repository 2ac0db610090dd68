//! The load kinds of study files (`[model] loads = [...]`), one file each: a kind's keys
//! (serde), its checks and the [`Load`] it makes. Adding a kind is a file here and its line
//! in [`KINDS`].

mod gravity;
mod harmonic;
mod static_force;
mod unbalance;

use super::composed::DofMap;
use super::error::{Seg, Source, StudyError};
use super::kinds::Keys;
use crate::models::Load;
use faer::Mat;
use serde::de::DeserializeOwned;
use std::fmt::Debug;
use std::sync::Arc;
use toml_edit::Value;

/// One load kind: its `kind` name, a line for `whirl list`, and its keys, which make the
/// load on the model's DOFs.
pub trait LoadKind: DeserializeOwned + Debug + Send + Sync + 'static {
    /// `kind = "…"`.
    const NAME: &'static str;
    /// One line for `whirl list`.
    const SUMMARY: &'static str;
    /// The load (its values checked, errors at their keys).
    fn build(&self, at: &mut LoadSite<'_, '_>) -> Result<Load, StudyError>;
}

super::kinds::kind_table!(LoadKind, &mut LoadSite<'_, '_>, Load);

/// Every load kind, in the order `whirl list` and messages give them.
const KINDS: &[Entry] = &[
    entry::<unbalance::Unbalance>(),
    entry::<gravity::Gravity>(),
    entry::<harmonic::Harmonic>(),
    entry::<static_force::Static>(),
];

/// A load of a study file: its kind's keys.
#[derive(Clone, Debug)]
pub struct LoadSpec {
    /// `kind = "…"`.
    pub kind: &'static str,
    keys: Arc<dyn Build>,
}

/// The load kinds, for messages.
pub fn kind_names() -> String {
    super::kinds::names(KINDS)
}

/// `(name, summary)` per kind, for `whirl list`.
pub fn catalogue() -> impl Iterator<Item = (&'static str, &'static str)> {
    KINDS.iter().map(|k| (k.name, k.summary))
}

/// Reads a load of `kind` with its keys `rest` (`None` when no kind has that name).
pub fn parse(
    src: &Source<'_>,
    kind: &str,
    rest: Value,
    path: &[Seg],
) -> Option<Result<LoadSpec, StudyError>> {
    let entry = super::kinds::find(KINDS, kind)?;
    Some((entry.parse)(src, rest, path).map(|keys| LoadSpec {
        kind: entry.name,
        keys,
    }))
}

impl LoadSpec {
    /// The load on `map`'s DOFs (load `l` of the model, for messages); `mass` gives the
    /// structure's mass matrix to loads on all the mass.
    pub fn build(
        &self,
        src: &Source<'_>,
        l: usize,
        map: &DofMap<'_>,
        mass: &mut dyn FnMut() -> Mat<f64>,
    ) -> Result<Load, StudyError> {
        let mut at = LoadSite {
            keys: Keys::new(src, "loads", l),
            map,
            mass,
        };
        self.keys.build(&mut at)
    }
}

/// Where a load is being built: the study, its index and the model's DOFs.
pub struct LoadSite<'s, 'm> {
    keys: Keys<'s>,
    /// The model's DOF names.
    pub map: &'s DofMap<'m>,
    mass: &'s mut dyn FnMut() -> Mat<f64>,
}

impl<'s> std::ops::Deref for LoadSite<'s, '_> {
    type Target = Keys<'s>;
    fn deref(&self) -> &Keys<'s> {
        &self.keys
    }
}

impl LoadSite<'_, '_> {
    /// The structure's mass matrix.
    pub fn mass(&mut self) -> Mat<f64> {
        (self.mass)()
    }
}
