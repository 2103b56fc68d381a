//! The long core stimulus (`jcservo_tests::stimulus`) really contains what
//! it is meant to, judged from the raw input waveforms with the SPEC §2
//! rules (not from the generator's internals): encoder motion up to and
//! beyond the maximum speed, glitches, illegal transitions, EMIF reads held
//! ≥ 4 cycles, writes to every RW register incl. CLEAR, long DAC-write-free
//! stretches (watchdog trips), resets shortly after DAC writes
//! (mid-frame), and the EMIF abuse (AOE without ARE, ARE
//! without AOE, CE rising before AWE, back-to-back strobes, reads during
//! writes, reads shorter than 4 cycles, strobes during reset).

use jcservo_model::config::CoreConfig;
use jcservo_regs as regs;
use jcservo_tests::stimulus::{StimConfig, Stimulus};

const CYCLES: usize = 2_000_000;

fn cfg() -> StimConfig {
    let c = CoreConfig::default();
    StimConfig {
        filter_len: c.filter_len as u32,
        min_edge_cycles: c.min_edge_spacing_cycles(),
        sample_div: c.sample_div,
    }
}

#[test]
fn long_stimulus_covers_the_issue_list() {
    let c = cfg();
    let mut prev = None;
    let (mut legal, mut illegal, mut glitches, mut resets) = (0u64, 0u64, 0u64, 0u64);
    let (mut last_edge, mut min_gap, mut at_max) = (0usize, usize::MAX, 0u64);
    let mut change_at = [0usize; 2];
    let mut read_run = 0u32;
    let mut short_reads = 0u64;
    let mut reads = 0u64;
    let mut awe_low: Option<(u8, u32)> = None;
    let mut writes = [0u64; 32];
    let mut clears = 0u64;
    let mut last_dac_write = 0usize;
    let mut longest_quiet = 0usize;
    let mut resets_after_dac = 0u64;
    let mut prev_rst = false;
    // abuse, from the strobes: [aoe w/o are, are w/o aoe, ce before awe,
    // back-to-back, read during write, strobe in reset]
    let mut abuse = [0u64; 6];
    let mut last: [Option<jcservo_tests::stimulus::CoreStim>; 2] = [None, None];
    for (t, s) in Stimulus::new(1, c).take(CYCLES).enumerate() {
        // ── bus abuse (counted at the first cycle of each occurrence)
        let rd_of =
            |x: &jcservo_tests::stimulus::CoreStim| !x.emif_ce_n && !x.emif_aoe_n && !x.emif_are_n;
        let wr_of = |x: &jcservo_tests::stimulus::CoreStim| !x.emif_ce_n && !x.emif_awe_n;
        let strobe = |x: &jcservo_tests::stimulus::CoreStim| rd_of(x) || wr_of(x);
        let aoe_only =
            |x: &jcservo_tests::stimulus::CoreStim| !x.emif_ce_n && !x.emif_aoe_n && x.emif_are_n;
        let are_only =
            |x: &jcservo_tests::stimulus::CoreStim| !x.emif_ce_n && x.emif_aoe_n && !x.emif_are_n;
        let rw = |x: &jcservo_tests::stimulus::CoreStim| rd_of(x) && wr_of(x);
        let in_rst = |x: &jcservo_tests::stimulus::CoreStim| {
            x.rst && (strobe(x) || aoe_only(x) || are_only(x))
        };
        if let [Some(p2), Some(p1)] = last {
            abuse[0] += (aoe_only(&s) && !aoe_only(&p1)) as u64;
            abuse[1] += (are_only(&s) && !are_only(&p1)) as u64;
            abuse[2] += (!p1.emif_ce_n && !p1.emif_awe_n && s.emif_ce_n && !s.emif_awe_n) as u64;
            let b2b = (strobe(&p2) && !strobe(&p1) && strobe(&s))
                || (wr_of(&p1) && !wr_of(&s) && rd_of(&s) && !rd_of(&p1))
                || (rd_of(&p1) && !rd_of(&s) && wr_of(&s) && !wr_of(&p1));
            abuse[3] += b2b as u64;
            abuse[4] += (rw(&s) && !rw(&p1)) as u64;
            abuse[5] += (in_rst(&s) && !in_rst(&p1)) as u64;
        }
        last = [last[1], Some(s)];
        // ── encoder
        if let Some((pa, pb)) = prev {
            let (ca, cb) = (s.enc_a != pa, s.enc_b != pb);
            for (ch, changed) in [ca, cb].into_iter().enumerate() {
                if changed {
                    if t - change_at[ch] <= c.filter_len as usize {
                        glitches += 1;
                    }
                    change_at[ch] = t;
                }
            }
            if ca && cb {
                illegal += 1;
            } else if ca || cb {
                legal += 1;
                let gap = t - last_edge;
                if gap > c.filter_len as usize + 1 {
                    min_gap = min_gap.min(gap);
                    if (gap as f64 - c.min_edge_cycles).abs() < 1.0 {
                        at_max += 1;
                    }
                }
                last_edge = t;
            }
        }
        prev = Some((s.enc_a, s.enc_b));
        // ── bus reads: strobe runs
        let rd = !s.emif_ce_n && !s.emif_aoe_n && !s.emif_are_n;
        if rd {
            read_run += 1;
        } else if read_run > 0 {
            reads += 1;
            if read_run < 4 {
                short_reads += 1;
            }
            read_run = 0;
        }
        // ── bus writes (SPEC rule: effect when awe_n is high again after low with ce_n = 0)
        if !s.emif_ce_n && !s.emif_awe_n {
            awe_low = Some((s.emif_ea, s.emif_ed_in));
        } else if s.emif_awe_n {
            if let Some((a, d)) = awe_low.take() {
                writes[a as usize] += 1;
                if a == regs::ADDR_CONTROL && d & regs::CONTROL_CLEAR != 0 {
                    clears += 1;
                }
                if a == regs::ADDR_DAC_CODE {
                    longest_quiet = longest_quiet.max(t - last_dac_write);
                    last_dac_write = t;
                }
            }
        }
        // ── resets
        if s.rst && !prev_rst && t > 10 {
            resets += 1;
            if t - last_dac_write < 200 {
                resets_after_dac += 1;
            }
        }
        prev_rst = s.rst;
    }
    let max_gap_cycles = c.min_edge_cycles.ceil() as usize;
    println!(
        "legal {legal} illegal {illegal} glitches {glitches} min_gap {min_gap} at_max {at_max} reads {reads} \
         writes {writes:?} clears {clears} longest_quiet {longest_quiet} resets {resets} after_dac {resets_after_dac}"
    );
    assert!(legal > 20_000, "legal edges {legal}");
    assert!(illegal >= 10, "illegal transitions {illegal}");
    assert!(glitches >= 100, "glitches {glitches}");
    assert!(
        min_gap < max_gap_cycles,
        "fastest edge spacing {min_gap} never beyond the maximum speed"
    );
    assert!(at_max > 1_000, "edges at the maximum speed {at_max}");
    println!("abuse [aoe w/o are, are w/o aoe, ce before awe, back-to-back, read during write, strobe in reset]: {abuse:?}, short reads {short_reads}");
    for (n, what) in abuse.iter().zip([
        "AOE without ARE",
        "ARE without AOE",
        "CE rising before AWE",
        "back-to-back strobes",
        "reads during writes",
        "strobes during reset",
    ]) {
        assert!(*n >= 10, "{what}: {n}");
    }
    assert!(
        short_reads >= 20,
        "reads shorter than 4 strobe cycles {short_reads}"
    );
    assert!(reads > 1_000, "reads {reads}");
    for (a, name) in [
        (regs::ADDR_CONTROL, "CONTROL"),
        (regs::ADDR_DAC_CODE, "DAC_CODE"),
        (regs::ADDR_DAC_LIMIT, "DAC_LIMIT"),
        (regs::ADDR_WATCHDOG, "WATCHDOG"),
    ] {
        assert!(
            writes[a as usize] >= 5,
            "writes to {name}: {}",
            writes[a as usize]
        );
    }
    assert!(clears >= 5, "CLEAR writes {clears}");
    let wdt_cycles = (regs::WATCHDOG_RESET as usize + 1) * c.sample_div as usize;
    assert!(
        longest_quiet > wdt_cycles,
        "longest DAC-write-free stretch {longest_quiet} cycles"
    );
    assert!(resets >= 3, "resets after power-up {resets}");
    assert!(
        resets_after_dac >= 1,
        "resets within 200 cycles of a DAC write {resets_after_dac}"
    );
}
