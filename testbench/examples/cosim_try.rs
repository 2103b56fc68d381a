use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::*;
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run::run;
fn main() {
    let k: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1024.0);
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(k));
    lp.duration = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.6);
    let fl = jcservo_testbench::closed_loop::run(&lp).unwrap();
    let cfg = CosimConfig::new(lp.clone());
    let t0 = std::time::Instant::now();
    let (r, _) = run(
        &cfg,
        JcservoCore::new(&CoreConfig::default()).unwrap(),
        None,
        &mut |_| {},
    )
    .unwrap();
    let dt = t0.elapsed().as_secs_f64();
    let s = Summary::of(&r.trace);
    let f = Summary::of(&fl);
    println!("floating {f:?}\ncosim    {s:?}");
    println!("stats {:?}", r.stats);
    println!(
        "wall {dt:.2} s, {:.2} M cycles/s",
        r.stats.cycles as f64 / dt / 1e6
    );
    let n = r.trace.len();
    let last: Vec<f64> = r.trace.e1[n - 20..]
        .iter()
        .map(|e| e / RAD_PER_COUNT)
        .collect();
    println!("last e1 counts {last:?}");
}
