//! Profiling driver for the fast-forward co-simulation: runs the
//! bench's thesis experiment with fast-forward `N` times (argument 1,
//! default 3) and prints wall time, core calls and the real-time factor.
//!
//! `cargo run --release -p jcservo-testbench --example ff_profile -- 3 1.5`
//! (under `perf record -g` for a profile).

use jcservo_dsp::dob::DobSpec;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::{LawConfig, LoopConfig};
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run::run;
use jcservo_testbench::disturbance::Disturbance;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: u32 = args.next().map_or(3, |s| s.parse().expect("runs"));
    let dur: f64 = args.next().map_or(1.5, |s| s.parse().expect("seconds"));
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.observer = Some("t1o2:650".parse::<DobSpec>().expect("observer"));
    lp.disturbance = Disturbance::thesis_triangle();
    lp.duration = dur;
    let cfg = CosimConfig::new(lp);
    for _ in 0..n {
        let t0 = std::time::Instant::now();
        let (r, _) = run(
            &cfg,
            JcservoCore::new(&cfg.core).expect("core"),
            None,
            &mut |_| {},
        )
        .expect("run");
        let w = t0.elapsed().as_secs_f64();
        println!(
            "wall {w:.3} s, cycles {}, core calls {} ({:.1}/period), {:.2}× real time",
            r.stats.cycles,
            r.core_calls,
            r.core_calls as f64 / (r.stats.cycles as f64 / f64::from(cfg.core.sample_div)),
            r.stats.cycles as f64 / f64::from(cfg.core.clk_hz) / w
        );
    }
}
