//! Volts → DAC code (SPEC §2): 16-bit offset binary over ±10 V.
//!
//! ```text
//!  u (V) ──► NaN/inf? ──yes──► fault latched, code 0x8000 (0 V)
//!              │no
//!              ▼
//!        clamp to ±u_max ──► code = round(0x8000 + u·32768/10) ──► clamp to
//!                                          0x8000 ± limit (18022 for 5.5 V)
//! ```
//!
//! The fault is sticky: once a non-finite value has been seen every later
//! sample gives midscale until [`Output::reset`] is called explicitly.

use crate::params::{check_u_max, ParamError, U_MAX};

/// Midscale code (0 V).
pub const MIDSCALE: u16 = 0x8000;
/// Codes per volt: 32768 / 10 V.
pub const CODES_PER_VOLT: f32 = 3276.8;
/// Code span of 5.5 V from midscale (SPEC §2, the DAC_LIMIT reset value).
pub const LIMIT_5V5: u16 = 18022;

/// Code for a voltage, clamped to 0x8000 ± `limit` (no fault handling; a
/// non-finite input gives midscale).
pub fn volts_to_code(v: f32, limit: u16) -> u16 {
    if !v.is_finite() {
        return MIDSCALE;
    }
    let off = libm::roundf(v * CODES_PER_VOLT);
    let lim = limit.min(0x7FFF) as f32;
    let off = off.clamp(-lim, lim);
    (MIDSCALE as i32 + off as i32) as u16
}

/// Voltage of a code.
pub fn code_to_volts(code: u16) -> f32 {
    (code as i32 - MIDSCALE as i32) as f32 / CODES_PER_VOLT
}

/// The output stage: clamp, convert, latch faults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    u_max: f32,
    limit: u16,
    fault: bool,
}

/// What the output stage did with one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applied {
    /// Voltage applied (after clamp; 0 on fault), V.
    pub volts: f32,
    /// DAC code written.
    pub code: u16,
    /// Fault latched.
    pub fault: bool,
}

impl Default for Output {
    fn default() -> Self {
        Self::new()
    }
}

impl Output {
    /// ±5.5 V, code limit 18022.
    pub fn new() -> Self {
        Self {
            u_max: U_MAX,
            limit: LIMIT_5V5,
            fault: false,
        }
    }

    /// A custom limit in volts (0, 10].
    pub fn with_limit(u_max: f32) -> Result<Self, ParamError> {
        let u_max = check_u_max(u_max)?;
        let limit = libm::roundf(u_max * CODES_PER_VOLT).min(32767.0) as u16;
        Ok(Self {
            u_max,
            limit,
            fault: false,
        })
    }

    /// Limit in volts.
    pub fn u_max(&self) -> f32 {
        self.u_max
    }

    /// Fault latched?
    pub fn fault(&self) -> bool {
        self.fault
    }

    /// Latch a fault from outside (e.g. a NaN measurement).
    pub fn trip(&mut self) {
        self.fault = true;
    }

    /// Clear the latched fault (explicit operator action).
    pub fn reset(&mut self) {
        self.fault = false;
    }

    /// Clamp and convert one voltage.
    pub fn apply(&mut self, v: f32) -> Applied {
        if !v.is_finite() {
            self.fault = true;
        }
        if self.fault {
            return Applied {
                volts: 0.0,
                code: MIDSCALE,
                fault: true,
            };
        }
        let volts = v.clamp(-self.u_max, self.u_max);
        let code = volts_to_code(volts, self.limit);
        Applied {
            volts,
            code,
            fault: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn codes_from_the_spec() {
        assert_eq!(volts_to_code(0.0, LIMIT_5V5), 0x8000);
        assert_eq!(volts_to_code(5.5, LIMIT_5V5), 0x8000 + 18022);
        assert_eq!(volts_to_code(-5.5, LIMIT_5V5), 0x8000 - 18022);
        assert_eq!(volts_to_code(9.0, LIMIT_5V5), 0x8000 + 18022);
        assert_eq!(volts_to_code(1.0, 0x7FFF), 0x8000 + 3277);
        assert_eq!(volts_to_code(-10.0, 0x7FFF), 1);
    }

    #[test]
    fn nan_latches_until_reset() {
        let mut o = Output::new();
        assert_eq!(o.apply(1.0).code, 0x8000 + 3277);
        let a = o.apply(f32::NAN);
        assert!(a.fault && a.code == MIDSCALE && a.volts == 0.0);
        assert_eq!(o.apply(1.0).code, MIDSCALE);
        o.reset();
        assert_eq!(o.apply(1.0).code, 0x8000 + 3277);
        assert!(o.apply(f32::NEG_INFINITY).fault);
    }

    #[test]
    fn with_limit_checks() {
        assert_eq!(
            Output::with_limit(12.0).unwrap_err().to_string(),
            "u_max (output limit) must be finite and in (0, 10] V, got 12"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]
        #[test]
        fn codes_are_monotone_and_within_5v5(v in -20.0f32..20.0, dv in 0.0f32..1.0) {
            let (c1, c2) = (volts_to_code(v, LIMIT_5V5), volts_to_code(v + dv, LIMIT_5V5));
            proptest::prop_assert!(c1 <= c2);
            proptest::prop_assert!((c1 as i32 - 0x8000).abs() <= 18022);
            // within half an LSB of the ideal inside the range
            if v.abs() < 5.49 {
                let ideal = 32768.0 + v as f64 * 32768.0 / 10.0;
                proptest::prop_assert!((c1 as f64 - ideal).abs() <= 0.5 + 1e-3);
            }
        }
    }
}
