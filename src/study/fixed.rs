//! Fixed-length arrays of the study schema (`omega = [from, to]`, `dofs = [i, j]`,
//! `principal_second_moments = [I₁, I₂]`, …).
//!
//! serde's `[T; N]` reads the first N elements and leaves the rest to the deserializer, and
//! toml_edit's array deserializer never checks that nothing is left: `omega = [0.5, 2.5, 100]`
//! would run 0.5 → 2.5 with the 100 silently dropped. Every fixed-length key of the schema is
//! read through [`Fixed`] (`#[serde(deserialize_with = "super::fixed::exact")]`, or
//! [`exact_opt`] for an optional one), which reads the whole array and refuses any other
//! length; toml_edit positions the error at the array. The fields keep their `[T; N]` type.

use serde::de::{Deserialize, Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// An array of exactly `N` values in a study file; derefs to `[T; N]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed<const N: usize, T = f64>(pub [T; N]);

impl<const N: usize, T> std::ops::Deref for Fixed<N, T> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<const N: usize, T> std::ops::DerefMut for Fixed<N, T> {
    fn deref_mut(&mut self) -> &mut [T; N] {
        &mut self.0
    }
}

impl<const N: usize, T> From<[T; N]> for Fixed<N, T> {
    fn from(a: [T; N]) -> Self {
        Fixed(a)
    }
}

/// The form a fixed-length key takes, for messages: `[a, b]` for two, `N values` otherwise.
fn form(n: usize) -> String {
    match n {
        2 => "two values `[a, b]`".to_string(),
        n => format!("{n} values"),
    }
}

struct FixedVisitor<const N: usize, T>(PhantomData<T>);

impl<'de, const N: usize, T: Deserialize<'de>> Visitor<'de> for FixedVisitor<N, T> {
    type Value = Fixed<N, T>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of exactly {}", form(N))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut items = Vec::with_capacity(N);
        while items.len() < N {
            match seq.next_element::<T>()? {
                Some(v) => items.push(v),
                None => {
                    return Err(A::Error::custom(format!(
                        "expected an array of exactly {}, found {}",
                        form(N),
                        items.len()
                    )))
                }
            }
        }
        let mut extra = 0usize;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(A::Error::custom(format!(
                "expected an array of exactly {}, found {}",
                form(N),
                N + extra
            )));
        }
        match items.try_into() {
            Ok(a) => Ok(Fixed(a)),
            Err(_) => unreachable!("exactly N items were read"),
        }
    }
}

impl<'de, const N: usize, T: Deserialize<'de>> Deserialize<'de> for Fixed<N, T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(FixedVisitor::<N, T>(PhantomData))
    }
}

/// Deserialises `[T; N]`, refusing arrays of any other length.
pub fn exact<'de, D, T, const N: usize>(d: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Fixed::<N, T>::deserialize(d).map(|f| f.0)
}

/// Deserialises an optional `[T; N]` (with `#[serde(default)]` for the absent key).
pub fn exact_opt<'de, D, T, const N: usize>(d: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    Option::<Fixed<N, T>>::deserialize(d).map(|f| f.map(|f| f.0))
}

#[cfg(test)]
mod tests {
    use super::Fixed;
    use serde::Deserialize;

    #[derive(Deserialize)]
    struct S {
        omega: Fixed<2>,
    }

    fn parse(text: &str) -> Result<S, String> {
        let v: toml_edit::Document<String> = text.parse().map_err(|e| format!("{e}"))?;
        let t = v.as_table().clone().into_inline_table();
        use serde::de::IntoDeserializer;
        S::deserialize(toml_edit::Value::InlineTable(t).into_deserializer())
            .map_err(|e| e.message().to_string())
    }

    /// Exactly two values are read; more or fewer are refused, naming both counts (before
    /// this type the third and fourth values were silently dropped).
    #[test]
    fn exact_length_only() {
        assert_eq!(*parse("omega = [0.5, 2.5]").unwrap().omega, [0.5, 2.5]);
        let long = parse("omega = [0.5, 2.5, 100, -7]").err().unwrap();
        assert!(
            long.contains("exactly two values") && long.contains("found 4"),
            "{long}"
        );
        let short = parse("omega = [0.5]").err().unwrap();
        assert!(short.contains("found 1"), "{short}");
    }
}
