//! A table of the kinds a list of study tables may name (`kind = "…"`): each kind's name, its
//! line for `whirl list` and how its keys are read. Elements ([`super::elements`]) and loads
//! ([`super::loads`]) each keep one.

use super::error::{Seg, Source, StudyError};
use std::sync::Arc;
use toml_edit::Value;

/// Reads a kind's keys into its object-safe face `B`.
pub type Parse<B> = fn(&Source<'_>, Value, &[Seg]) -> Result<Arc<B>, StudyError>;

/// One registered kind.
pub struct Entry<B: ?Sized + 'static> {
    /// `kind = "…"`.
    pub name: &'static str,
    /// One line for `whirl list`.
    pub summary: &'static str,
    /// Reads its keys.
    pub parse: Parse<B>,
}

/// "`a`, `b`, …", for messages.
pub fn names<B: ?Sized>(kinds: &[Entry<B>]) -> String {
    let names: Vec<String> = kinds.iter().map(|k| format!("`{}`", k.name)).collect();
    names.join(", ")
}

/// The kind called `kind`.
pub fn find<'a, B: ?Sized>(kinds: &'a [Entry<B>], kind: &str) -> Option<&'a Entry<B>> {
    kinds.iter().find(|k| k.name == kind)
}

/// The table's machinery for a kind trait `$kind` whose keys build an `$out` at a `$site`:
/// the object-safe face `Build`, `Entry`, and `entry::<K>()` for the table `KINDS`.
macro_rules! kind_table {
    ($kind:ident, $site:ty, $out:ty) => {
        /// The object-safe face of a kind's keys.
        trait Build: std::fmt::Debug + Send + Sync {
            fn build(&self, at: $site) -> Result<$out, $crate::study::StudyError>;
        }

        impl<K: $kind> Build for K {
            fn build(&self, at: $site) -> Result<$out, $crate::study::StudyError> {
                $kind::build(self, at)
            }
        }

        type Entry = $crate::study::kinds::Entry<dyn Build>;

        const fn entry<K: $kind>() -> Entry {
            fn parse<K: $kind>(
                src: &$crate::study::error::Source<'_>,
                rest: toml_edit::Value,
                path: &[$crate::study::error::Seg],
            ) -> Result<std::sync::Arc<dyn Build>, $crate::study::StudyError> {
                Ok(std::sync::Arc::new(
                    $crate::study::schema::deserialize::<K>(src, rest, path)?,
                ))
            }
            Entry {
                name: K::NAME,
                summary: K::SUMMARY,
                parse: parse::<K>,
            }
        }
    };
}
pub(crate) use kind_table;

/// Where in the study a listed table sits (`[model] nonlinear[e]`, `loads[l]`), with the
/// checks that name its keys.
pub struct Keys<'s> {
    /// The study file.
    pub src: &'s Source<'s>,
    list: &'static str,
    index: usize,
}

impl<'s> Keys<'s> {
    /// Entry `index` of `[model] list`.
    pub fn new(src: &'s Source<'s>, list: &'static str, index: usize) -> Self {
        Keys { src, list, index }
    }

    /// The table's index in its list.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The path of key `k` of this table.
    pub fn key(&self, k: &str) -> Vec<Seg> {
        crate::path!["model", self.list, self.index, k].to_vec()
    }

    /// The path of this table.
    pub fn table(&self) -> Vec<Seg> {
        crate::path!["model", self.list, self.index].to_vec()
    }

    /// The path of entry `i` of list key `k`.
    pub fn entry(&self, k: &str, i: usize) -> Vec<Seg> {
        crate::path!["model", self.list, self.index, k, i].to_vec()
    }

    /// A finite value, or an error at key `k`.
    pub fn finite(&self, v: f64, k: &str) -> Result<(), StudyError> {
        super::resolve::finite(self.src, v, &self.key(k))
    }

    /// A value ≥ 0 (finite), or an error at key `k` saying it expected `what`.
    pub fn non_negative(&self, v: f64, k: &str, what: &str) -> Result<(), StudyError> {
        super::composed::non_negative(self.src, v, &self.key(k), what)
    }

    /// An error at key `k`.
    pub fn error(&self, k: &str, msg: impl Into<String>) -> StudyError {
        self.src.at(&self.key(k), msg)
    }
}
