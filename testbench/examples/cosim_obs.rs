use jcservo_dsp::dob::DobSpec;
use jcservo_model::config::CoreConfig;
use jcservo_model::core::JcservoCore;
use jcservo_testbench::closed_loop::*;
use jcservo_testbench::cosim::config::CosimConfig;
use jcservo_testbench::cosim::run::run;
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::indices;
fn main() {
    let list: Vec<String> = std::env::args().skip(1).collect();
    for obs in list {
        let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
        lp.observer = Some(obs.parse::<DobSpec>().unwrap());
        lp.disturbance = Disturbance::thesis_triangle();
        lp.duration = 2.0;
        let (r, _) = run(
            &CosimConfig::new(lp),
            JcservoCore::new(&CoreConfig::default()).unwrap(),
            None,
            &mut |_| {},
        )
        .unwrap();
        let tr = &r.trace;
        let ss = indices::max_ss_error(&tr.t, &tr.e1, 1.2).unwrap();
        let itse = indices::itse(&tr.t, &tr.e1);
        let ci = indices::chattering_index(&tr.t, &tr.u, 1000.0, tr.ts).unwrap();
        println!("{obs:14} cosim: max_ss {ss:.3e} ({:.1} counts) itse {itse:.3e} ci1000 {ci:.2e} state {}", ss / RAD_PER_COUNT, r.stats.final_state);
    }
}
