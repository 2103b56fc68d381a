//! Clock synthesis: the settings of the iCE40 `SB_PLL40_CORE` and the
//! 7-series `MMCME2_BASE` that make the core clock from a board oscillator.
//!
//! ```text
//!   iCE40:  f_in ─▶ ÷(DIVR+1) ─▶ PFD ─▶ VCO = f_pfd·(DIVF+1) ─▶ ÷2^DIVQ ─▶ f_out
//!           DIVR 0..=15, DIVF 0..=127, DIVQ 1..=6
//!           PFD 10..=133 MHz, VCO 533..=1066 MHz (iCE40 LP/HX data sheet)
//!           FILTER_RANGE from f_pfd: <17 → 1, <26 → 2, <44 → 3, <66 → 4, <101 → 5, else 6
//!
//!   MMCM:   f_in ─▶ ÷D ─▶ PFD ─▶ VCO = f_pfd·M ─▶ ÷O ─▶ f_out
//!           D 1..=106, M 2..=64 (integer), O 1..=128 (integer)
//!           PFD 10..=450 MHz, VCO 600..=1200 MHz (Artix-7 −1, DS181)
//! ```
//!
//! Rule: every legal setting is enumerated and the one closest to the target
//! wins (ties: the smallest input divider, i.e. the highest PFD frequency,
//! then the lowest VCO frequency, so the choice is deterministic). The result must lie within
//! [`CLOCK_TOLERANCE`] of the target, else [`BoardError::ClockUnreachable`]
//! names the nearest reachable frequencies.

use super::BoardError;

/// Largest relative clock error accepted (0.5 %).
pub const CLOCK_TOLERANCE: f64 = 0.005;

/// `SB_PLL40_CORE` divider settings (`FEEDBACK_PATH = "SIMPLE"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ice40Pll {
    /// Reference divider − 1 (0..=15).
    pub divr: u8,
    /// Feedback divider − 1 (0..=127).
    pub divf: u8,
    /// Output divider exponent: ÷2^DIVQ (1..=6).
    pub divq: u8,
    /// Loop filter range (1..=6), from the PFD frequency.
    pub filter_range: u8,
}

/// `MMCME2_BASE` settings (integer multiply and divide).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mmcm {
    /// `DIVCLK_DIVIDE` (1..=106).
    pub divclk: u32,
    /// `CLKFBOUT_MULT_F` (2..=64).
    pub mult: u32,
    /// `CLKOUT0_DIVIDE_F` (1..=128).
    pub div: u32,
}

/// A clock generator's settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockGen {
    /// No PLL: the core clock is the clock pin (the DSP's ECLKOUT).
    Direct,
    /// iCE40 PLL.
    Ice40(Ice40Pll),
    /// 7-series MMCM.
    Mmcm(Mmcm),
}

impl Ice40Pll {
    /// PFD frequency for `fin_hz`.
    pub fn f_pfd(&self, fin_hz: f64) -> f64 {
        fin_hz / f64::from(self.divr + 1)
    }
    /// VCO frequency for `fin_hz`.
    pub fn f_vco(&self, fin_hz: f64) -> f64 {
        self.f_pfd(fin_hz) * f64::from(self.divf as u32 + 1)
    }
    /// Output frequency for `fin_hz`.
    pub fn f_out(&self, fin_hz: f64) -> f64 {
        self.f_vco(fin_hz) / f64::from(1u32 << self.divq)
    }
}

impl Mmcm {
    /// VCO frequency for `fin_hz`.
    pub fn f_vco(&self, fin_hz: f64) -> f64 {
        fin_hz / f64::from(self.divclk) * f64::from(self.mult)
    }
    /// Output frequency for `fin_hz`.
    pub fn f_out(&self, fin_hz: f64) -> f64 {
        self.f_vco(fin_hz) / f64::from(self.div)
    }
}

/// The iCE40 loop filter range for a PFD frequency (icepll's table).
pub fn ice40_filter_range(f_pfd_hz: f64) -> u8 {
    let mhz = f_pfd_hz / 1e6;
    match mhz {
        m if m < 17.0 => 1,
        m if m < 26.0 => 2,
        m if m < 44.0 => 3,
        m if m < 66.0 => 4,
        m if m < 101.0 => 5,
        _ => 6,
    }
}

fn check_freq(param: &str, hz: f64) -> Result<(), BoardError> {
    if !(hz.is_finite() && hz > 0.0) {
        return Err(BoardError::BadParam {
            param: param.into(),
            rule: format!("must be a positive frequency in Hz, got {hz}"),
        });
    }
    Ok(())
}

/// Picks the candidate closest to `fout`, or the unreachable error listing
/// the nearest frequencies below and above.
fn pick<T: Copy>(
    cands: Vec<(f64, f64, u32, T)>,
    fin: f64,
    fout: f64,
    what: &str,
) -> Result<T, BoardError> {
    // (f_out, f_vco, divider, settings)
    let best = cands.iter().copied().min_by(|a, b| {
        let ea = (a.0 - fout).abs();
        let eb = (b.0 - fout).abs();
        ea.total_cmp(&eb)
            .then(a.2.cmp(&b.2))
            .then(a.1.total_cmp(&b.1))
    });
    if let Some(b) = best {
        if (b.0 - fout).abs() <= CLOCK_TOLERANCE * fout {
            return Ok(b.3);
        }
    }
    let below = cands
        .iter()
        .map(|c| c.0)
        .filter(|&f| f < fout)
        .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.max(f))));
    let above = cands
        .iter()
        .map(|c| c.0)
        .filter(|&f| f > fout)
        .fold(None, |m: Option<f64>, f| Some(m.map_or(f, |m| m.min(f))));
    let fmt = |f: Option<f64>| f.map_or("none".to_string(), |f| format!("{:.4} MHz", f / 1e6));
    Err(BoardError::ClockUnreachable {
        generator: what.into(),
        fin_mhz: fin / 1e6,
        target_mhz: fout / 1e6,
        nearest: format!("{} below, {} above", fmt(below), fmt(above)),
    })
}

/// The `SB_PLL40_CORE` settings making `fout_hz` from `fin_hz`.
pub fn ice40_pll(fin_hz: f64, fout_hz: f64) -> Result<Ice40Pll, BoardError> {
    check_freq("oscillator_hz", fin_hz)?;
    check_freq("core_clock_hz", fout_hz)?;
    let mut cands = vec![];
    for divr in 0..=15u8 {
        for divf in 0..=127u8 {
            for divq in 1..=6u8 {
                let p = Ice40Pll {
                    divr,
                    divf,
                    divq,
                    filter_range: 0,
                };
                let (pfd, vco) = (p.f_pfd(fin_hz), p.f_vco(fin_hz));
                if !(10e6..=133e6).contains(&pfd) || !(533e6..=1066e6).contains(&vco) {
                    continue;
                }
                let p = Ice40Pll {
                    filter_range: ice40_filter_range(pfd),
                    ..p
                };
                cands.push((p.f_out(fin_hz), vco, u32::from(divr), p));
            }
        }
    }
    pick(cands, fin_hz, fout_hz, "SB_PLL40_CORE")
}

/// The `MMCME2_BASE` settings making `fout_hz` from `fin_hz`.
pub fn xilinx_mmcm(fin_hz: f64, fout_hz: f64) -> Result<Mmcm, BoardError> {
    check_freq("oscillator_hz", fin_hz)?;
    check_freq("core_clock_hz", fout_hz)?;
    let mut cands = vec![];
    for divclk in 1..=106u32 {
        let pfd = fin_hz / f64::from(divclk);
        if !(10e6..=450e6).contains(&pfd) {
            continue;
        }
        for mult in 2..=64u32 {
            let vco = pfd * f64::from(mult);
            if !(600e6..=1200e6).contains(&vco) {
                continue;
            }
            for div in 1..=128u32 {
                let m = Mmcm { divclk, mult, div };
                cands.push((m.f_out(fin_hz), vco, divclk, m));
            }
        }
    }
    pick(cands, fin_hz, fout_hz, "MMCME2_BASE")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twelve_to_ninety_is_sixty_over_eight() {
        // 12 MHz × 60 / 8 = 90 MHz exactly; VCO 720 MHz in range.
        let p = ice40_pll(12e6, 90e6).unwrap();
        assert_eq!(
            p,
            Ice40Pll {
                divr: 0,
                divf: 59,
                divq: 3,
                filter_range: 1
            }
        );
        assert_eq!(p.f_out(12e6), 90e6);
        assert_eq!(p.f_vco(12e6), 720e6);
    }

    #[test]
    fn hundred_to_ninety_on_the_mmcm() {
        // 100 MHz / 1 × 9 = 900 MHz VCO, / 10 = 90 MHz.
        let m = xilinx_mmcm(100e6, 90e6).unwrap();
        assert_eq!(
            m,
            Mmcm {
                divclk: 1,
                mult: 9,
                div: 10
            }
        );
        assert_eq!(m.f_out(100e6), 90e6);
        assert!((600e6..=1200e6).contains(&m.f_vco(100e6)));
    }

    #[test]
    fn filter_range_table_edges() {
        assert_eq!(ice40_filter_range(12e6), 1);
        assert_eq!(ice40_filter_range(17e6), 2);
        assert_eq!(ice40_filter_range(43.9e6), 3);
        assert_eq!(ice40_filter_range(100e6), 5);
        assert_eq!(ice40_filter_range(133e6), 6);
    }

    #[test]
    fn unreachable_clock_names_the_neighbours() {
        // 12 MHz: above 533/64·… the top output is 1066/2 = 533 MHz;
        // 600 MHz is out of reach.
        let e = ice40_pll(12e6, 600e6).unwrap_err().to_string();
        assert_eq!(
            e,
            "SB_PLL40_CORE cannot make 600.0000 MHz from 12.0000 MHz within 0.5 %: \
             nearest reachable 528.0000 MHz below, none above"
        );
    }

    #[test]
    fn a_bad_frequency_is_rejected() {
        let e = ice40_pll(0.0, 90e6).unwrap_err().to_string();
        assert_eq!(
            e,
            "board parameter `oscillator_hz`: must be a positive frequency in Hz, got 0"
        );
    }
}
