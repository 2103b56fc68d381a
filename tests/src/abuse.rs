//! EMIF abuse for the core-level stimulus: bus waveforms a correct DSP
//! never produces, which model and HDL must still treat identically
//! (harder equivalence stimulus).
//!
//! Each [`Abuse`] kind is a short script of bus cycles ([`BusCycle`]) the
//! stimulus plays instead of a legal transaction (see
//! [`crate::stimulus`]): `ce_n aoe_n are_n awe_n` per cycle, 1 = high.
//!
//! ```text
//!  AoeWithoutAre      ce 0000  aoe 0000  are 1111  awe 1111     output enable, no read strobe
//!  AreWithoutAoe      ce 0000  aoe 1111  are 0000  awe 1111     read strobe, no output enable
//!  CeRisesBeforeAwe   ce 0011  aoe 1111  are 1111  awe 0001     CE released while AWE still low
//!  BackToBack         ce 0000000  awe 0101 / 0 then read / read then 0: no idle cycle between strobes
//!  ReadDuringWrite    ce 0000  aoe 0000  are 0000  awe 0001     read and write strobes together
//!  ShortRead          ce 00    aoe 00    are 00    awe 11       1..3 cycles, never drives the bus
//!  StrobeInReset      any of the above with rst = 1 over part of it
//! ```
//!
//! Address and data lines change freely during a script (also mid-strobe),
//! so a write's "last low cycle" rule and the read's address latency are
//! exercised too.

use crate::Rng;
use jcservo_regs as regs;

/// One cycle of bus (and reset) inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BusCycle {
    /// Force the synchronous reset during this cycle.
    pub rst: bool,
    /// `emif_ce_n`.
    pub ce_n: bool,
    /// `emif_aoe_n`.
    pub aoe_n: bool,
    /// `emif_are_n`.
    pub are_n: bool,
    /// `emif_awe_n`.
    pub awe_n: bool,
    /// `emif_ea` (5 bits).
    pub ea: u8,
    /// `emif_ed_in`.
    pub ed: u32,
}

/// The kinds of abuse (see the [module table](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Abuse {
    /// `aoe_n` low with `ce_n` low but `are_n` high.
    AoeWithoutAre,
    /// `are_n` low with `ce_n` low but `aoe_n` high.
    AreWithoutAoe,
    /// `ce_n` rises while `awe_n` is still low, then `awe_n` rises.
    CeRisesBeforeAwe,
    /// Two strobes with no idle cycle between them (write-write,
    /// write-read, read-write).
    BackToBack,
    /// Read and write strobes low together.
    ReadDuringWrite,
    /// A read strobe of 1..=3 cycles.
    ShortRead,
    /// One of the others with `rst` high over part of it.
    StrobeInReset,
}

/// Every kind; [`Abuse::StrobeInReset`] last.
pub const ALL: [Abuse; 7] = [
    Abuse::AoeWithoutAre,
    Abuse::AreWithoutAoe,
    Abuse::CeRisesBeforeAwe,
    Abuse::BackToBack,
    Abuse::ReadDuringWrite,
    Abuse::ShortRead,
    Abuse::StrobeInReset,
];

/// One in [`RESET_ODDS`] abuses is [`Abuse::StrobeInReset`]: a reset
/// restarts the core (DAC control frame, watchdog, counters), so they stay
/// rare enough for the long states (watchdog trips, counter growth) to be
/// reached between them.
pub const RESET_ODDS: u32 = 60;

/// A kind: [`Abuse::StrobeInReset`] one time in [`RESET_ODDS`], else one of
/// the other six, uniformly.
pub fn pick(rng: &mut Rng) -> Abuse {
    if rng.chance(1, RESET_ODDS) {
        Abuse::StrobeInReset
    } else {
        ALL[rng.below(ALL.len() as u64 - 1) as usize]
    }
}

/// An address mostly among the mapped registers, data that hits the RW
/// registers' interesting bits.
fn addr_data(rng: &mut Rng) -> (u8, u32) {
    let a = if rng.chance(1, 4) {
        rng.below(32) as u8
    } else {
        [
            regs::ADDR_CONTROL,
            regs::ADDR_DAC_CODE,
            regs::ADDR_DAC_LIMIT,
            regs::ADDR_WATCHDOG,
            regs::ADDR_STATUS,
        ][rng.below(5) as usize]
    };
    let d = match a {
        regs::ADDR_CONTROL => rng.next_u32() & (regs::CONTROL_STORED_MASK | regs::CONTROL_CLEAR),
        regs::ADDR_WATCHDOG => rng.below(6) as u32,
        _ => rng.next_u32(),
    };
    (a, d)
}

const IDLE: BusCycle = BusCycle {
    rst: false,
    ce_n: true,
    aoe_n: true,
    are_n: true,
    awe_n: true,
    ea: 0,
    ed: 0,
};

/// Cycles of `ce_n aoe_n are_n awe_n` patterns (one char per cycle, `0`/`1`),
/// with address/data that change with probability 1/3 per cycle.
fn pattern(rng: &mut Rng, ce: &str, aoe: &str, are: &str, awe: &str) -> Vec<BusCycle> {
    let (mut ea, mut ed) = addr_data(rng);
    let bit = |s: &str, k: usize| s.as_bytes()[k] == b'1';
    (0..ce.len())
        .map(|k| {
            if rng.chance(1, 3) {
                (ea, ed) = addr_data(rng);
            }
            BusCycle {
                rst: false,
                ce_n: bit(ce, k),
                aoe_n: bit(aoe, k),
                are_n: bit(are, k),
                awe_n: bit(awe, k),
                ea,
                ed,
            }
        })
        .collect()
}

fn run(c: char, n: usize) -> String {
    c.to_string().repeat(n)
}

/// The bus cycles of one abuse of `kind`, ending with the strobes high.
pub fn script(rng: &mut Rng, kind: Abuse) -> Vec<BusCycle> {
    let n = 1 + rng.below(6) as usize;
    let mut s = match kind {
        Abuse::AoeWithoutAre => {
            let l = n + 2;
            pattern(rng, &run('0', l), &run('0', l), &run('1', l), &run('1', l))
        }
        Abuse::AreWithoutAoe => {
            let l = n + 2;
            pattern(rng, &run('0', l), &run('1', l), &run('0', l), &run('1', l))
        }
        Abuse::CeRisesBeforeAwe => {
            let early = 1 + rng.below(3) as usize;
            let ce = run('0', n) + &run('1', early + 1);
            let awe = run('0', n + early) + "1";
            let l = ce.len();
            pattern(rng, &ce, &run('1', l), &run('1', l), &awe)
        }
        Abuse::BackToBack => {
            let (m, r) = (1 + rng.below(3) as usize, 4 + rng.below(3) as usize);
            match rng.below(3) {
                // write, one high cycle, write again
                0 => {
                    let awe = run('0', n) + "1" + &run('0', m) + "1";
                    let l = awe.len();
                    pattern(rng, &run('0', l), &run('1', l), &run('1', l), &awe)
                }
                // write strobe straight into a read strobe
                1 => {
                    let awe = run('0', n) + &run('1', r + 1);
                    let rd = run('1', n) + &run('0', r) + "1";
                    let l = awe.len();
                    pattern(rng, &run('0', l), &rd, &rd, &awe)
                }
                // read strobe straight into a write strobe
                _ => {
                    let rd = run('0', r) + &run('1', n + 1);
                    let awe = run('1', r) + &run('0', n) + "1";
                    let l = rd.len();
                    pattern(rng, &run('0', l), &rd, &rd, &awe)
                }
            }
        }
        Abuse::ReadDuringWrite => {
            let l = n + 4;
            let rd = run('0', l - 1) + "1";
            let lead = rng.below(3) as usize;
            let awe = run('1', lead) + &run('0', l - 1 - lead) + "1";
            pattern(rng, &run('0', l), &rd, &rd, &awe)
        }
        Abuse::ShortRead => {
            let l = 1 + rng.below(3) as usize;
            let rd = run('0', l) + "1";
            pattern(rng, &rd, &rd, &rd, &run('1', l + 1))
        }
        Abuse::StrobeInReset => {
            let inner = ALL[rng.below(ALL.len() as u64 - 1) as usize];
            let mut s = script(rng, inner);
            let from = rng.below(s.len() as u64) as usize;
            let to = (from + 1 + rng.below(4) as usize).min(s.len());
            for c in &mut s[from..to] {
                c.rst = true;
            }
            return s;
        }
    };
    s.push(BusCycle {
        ea: s[s.len() - 1].ea,
        ..IDLE
    });
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each script is what its name says, judged on the strobes.
    #[test]
    fn scripts_have_their_shape() {
        let mut rng = Rng::new(5);
        for _ in 0..200 {
            for kind in ALL {
                let s = script(&mut rng, kind);
                let last = s[s.len() - 1];
                assert!(last.awe_n && last.are_n && last.aoe_n, "{kind:?} ends idle");
                let any = |f: &dyn Fn(&BusCycle) -> bool| s.iter().any(f);
                match kind {
                    Abuse::AoeWithoutAre => {
                        assert!(any(&|c| !c.ce_n && !c.aoe_n && c.are_n) && !any(&|c| !c.are_n))
                    }
                    Abuse::AreWithoutAoe => {
                        assert!(any(&|c| !c.ce_n && c.aoe_n && !c.are_n) && !any(&|c| !c.aoe_n))
                    }
                    Abuse::CeRisesBeforeAwe => assert!(any(&|c| c.ce_n && !c.awe_n)),
                    Abuse::ReadDuringWrite => assert!(any(&|c| !c.ce_n && !c.are_n && !c.awe_n)),
                    Abuse::ShortRead => {
                        let n = s.iter().filter(|c| !c.are_n).count();
                        assert!((1..4).contains(&n), "{n}");
                    }
                    Abuse::BackToBack => {
                        // a strobe falls in the cycle right after one rose
                        let strobe = |c: &BusCycle| !c.awe_n || !c.are_n;
                        let edges = s
                            .windows(3)
                            .any(|w| strobe(&w[0]) && !strobe(&w[1]) && strobe(&w[2]))
                            || s.windows(2)
                                .any(|w| !w[0].awe_n && w[1].awe_n && !w[1].are_n)
                            || s.windows(2)
                                .any(|w| !w[0].are_n && w[1].are_n && !w[1].awe_n);
                        assert!(edges, "{s:?}");
                    }
                    Abuse::StrobeInReset => assert!(any(&|c| c.rst)),
                }
            }
        }
    }
}
