//! JSON output: pretty-printed, one trailing newline.
//!
//! ```text
//!  #[derive(Serialize)] value ──► to_pretty ──► "{\n  \"k\": 1.5,\n  \"x\": null\n}\n"
//! ```
//!
//! # Rules
//! * Two-space indentation (serde_json's pretty form), keys in the order of
//!   the struct's fields, and exactly one `\n` after the closing bracket.
//! * A float that is not finite (NaN, ±∞) is written as `null`, the same as
//!   `None`: a reader never meets a made-up number or invalid JSON.
//! * A finite float is written so that parsing it gives back the same bits.

use serde::Serialize;

/// Pretty JSON text of `value` with a trailing newline.
pub(crate) fn to_pretty<T: Serialize + ?Sized>(value: &T) -> Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct S {
        a: f64,
        b: f64,
        c: f64,
        d: Option<f64>,
        e: Option<f64>,
        f: f32,
        g: f64,
    }

    #[test]
    fn non_finite_floats_become_null() {
        let s = S {
            a: f64::NAN,
            b: f64::INFINITY,
            c: f64::NEG_INFINITY,
            d: None,
            e: Some(f64::NAN),
            f: f32::NAN,
            g: 0.1,
        };
        let text = to_pretty(&s).unwrap();
        let want = "{\n  \"a\": null,\n  \"b\": null,\n  \"c\": null,\n  \"d\": null,\n  \
                    \"e\": null,\n  \"f\": null,\n  \"g\": 0.1\n}\n";
        assert_eq!(text, want);
        // and it is valid JSON
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert!(v["a"].is_null() && v["f"].is_null());
    }

    #[test]
    fn finite_floats_round_trip_and_one_newline_ends_the_text() {
        let xs: [f64; 4] = [1.0 / 3.0, -2.5e-300, 6.02214076e23, 0.0];
        let text = to_pretty(&xs[..]).unwrap();
        assert!(text.ends_with("]\n") && !text.ends_with("\n\n"), "{text:?}");
        let back: Vec<f64> = serde_json::from_str(&text).unwrap();
        for (a, b) in back.iter().zip(&xs) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }
}
