use jcservo_testbench::closed_loop::*;

fn measure(sensor: SensorConfig, k: f64, coulomb: bool) {
    let mut c = LoopConfig::thesis(LawConfig::jctoc(k));
    c.sensor = sensor;
    c.duration = 1.5;
    if coulomb {
        c.plant.coulomb = 0.05;
        c.observer = Some(jcservo_dsp::dob::DobSpec::Idob { wn: 100.0 });
    }
    let tr = run(&c).unwrap();
    let s = Summary::of(&tr);
    let tf = 4.0 * (1.0 / k).powf(1.0 / 3.0);
    let i0 = (1.3 * tf / TS) as usize;
    let worst = tr.e1[i0..].iter().fold(0.0f64, |m, e| m.max(e.abs())) / RAD_PER_COUNT;
    let n = tr.len();
    let j0 = n - (0.3 / TS) as usize;
    let umax = tr.u[j0..].iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let ts1 = (s.t_s1.unwrap() - tf / 4.0) / TS;
    let ts2 = (s.t_s2.unwrap() - 3.0 * tf / 4.0) / TS;
    eprintln!(
        "{sensor:?} k={k} coul={coulomb}: worst after 1.3tf {worst:.2} counts, max|u| last 0.3s {umax:.5} V, ts1 {ts1:.2} ts2 {ts2:.2} samples, overshoot {:.2} counts, final {:.2}",
        s.overshoot.unwrap() / RAD_PER_COUNT,
        tr.e1[n - 1] / RAD_PER_COUNT
    );
}

#[test]
fn explore() {
    for sensor in [
        SensorConfig::QuantisedMt,
        SensorConfig::QuantisedM,
        SensorConfig::QuantisedMEstimated,
        SensorConfig::QuantisedMtEstimated,
    ] {
        for k in [512.0, 1024.0, 2048.0] {
            measure(sensor, k, false);
        }
        measure(sensor, 1024.0, true);
    }
}
