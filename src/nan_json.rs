//! JSON has no NaN: serde_json writes a NaN `f64` as `null`. Results use NaN on purpose (the
//! break between two branches of an overlay, an amplitude that does not exist), so the fields
//! that may hold one read `null` back as NaN with these `deserialize_with` helpers, and every
//! result the tool writes re-plots.

use serde::{Deserialize, Deserializer};

/// An `f64` that may be `null` (NaN).
pub fn f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A list of `f64` whose entries may be `null` (NaN).
pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Labelled `(name, parameter, value)` points whose numbers may be `null` (NaN).
pub fn labelled<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, f64, f64)>, D::Error> {
    let v = Vec::<(String, Option<f64>, Option<f64>)>::deserialize(d)?;
    Ok(v.into_iter()
        .map(|(s, a, b)| (s, a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)))
        .collect())
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct T {
        #[serde(deserialize_with = "super::f64")]
        a: f64,
        #[serde(deserialize_with = "super::vec")]
        v: Vec<f64>,
    }

    /// NaN → `null` → NaN, finite values unchanged.
    #[test]
    fn round_trip() {
        let text = serde_json::to_string(&T {
            a: f64::NAN,
            v: vec![1.5, f64::NAN],
        })
        .unwrap();
        assert_eq!(text, r#"{"a":null,"v":[1.5,null]}"#);
        let t: T = serde_json::from_str(&text).unwrap();
        assert!(t.a.is_nan() && t.v[0] == 1.5 && t.v[1].is_nan());
    }
}
