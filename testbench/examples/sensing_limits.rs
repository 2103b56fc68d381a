//! How good would the sensor have to be for an observer to hold the thesis
//! triangle within 2 × the ideal-sensor figure?  The floating
//! loop, JCTOC k = 1024, the thesis triangle, max |e1| for t ≥ 1.2 s in
//! counts over r = 1.94 … 2.06, for:
//!
//! * `ideal`: the exact state for the law and the observer (the reference);
//! * `chain`: the shipped sensor chain for both (`step --sensor quantised`);
//! * `exact law, DOB ω_o`: the law gets the exact state
//!   ([`WithheldResidual`] with no window), the DOB the chain's DOB-side
//!   observer at ω_o: what is left when the law's sensor is perfect;
//! * `… withheld H ms`: as before, but for H ms after each corner of the
//!   triangle the law sees the nominal model's prediction from the corner
//!   (u + d̂ known, the residual d − d̂ not): a law whose sensor shows the
//!   residual's effect H ms late, and exactly from then on.  The row
//!   names the most the residual had moved the shaft, in counts, by the
//!   time the law was told: what a sensor would have to resolve.
//!
//! `cargo run --release -p jcservo-testbench --example sensing_limits [OBSERVER]`
//! (default t2o3:265).  Each row prints the figures, their worst ratio to
//! the ideal figure of the same r, and whether 2 × holds for every r.

use jcservo_dsp::dob::DobSpec;
use jcservo_dsp::sensor::ChainConfig;
use jcservo_testbench::closed_loop::probe::WithheldResidual;
use jcservo_testbench::closed_loop::*;
use jcservo_testbench::disturbance::Disturbance;
use jcservo_testbench::indices;

const RS: [f64; 7] = [1.94, 1.96, 1.98, 2.0, 2.02, 2.04, 2.06];

fn config(obs: &DobSpec, r: f64, sensor: SensorConfig, wo: Option<f32>) -> LoopConfig {
    let mut lp = LoopConfig::thesis(LawConfig::jctoc(1024.0));
    lp.observer = Some(*obs);
    lp.disturbance = Disturbance::thesis_triangle();
    lp.duration = 2.0;
    lp.r = r;
    lp.sensor = sensor;
    lp.chain = wo.map(|w| ChainConfig {
        observer_bandwidth: w,
        ..ChainConfig::for_observer(Some(obs))
    });
    lp
}

fn counts(tr: &Trace) -> f64 {
    indices::max_ss_error(&tr.t, &tr.e1, 1.2).expect("a 2 s run has t >= 1.2 s") / RAD_PER_COUNT
}

fn row(name: &str, got: &[f64], ideal: &[f64]) {
    let worst = got
        .iter()
        .zip(ideal)
        .map(|(g, i)| g / i)
        .fold(0.0f64, f64::max);
    let cells: Vec<String> = got.iter().map(|g| format!("{g:5.1}")).collect();
    let verdict = if worst <= 2.0 { "holds" } else { "misses" };
    println!(
        "{name:34} {}  worst {worst:4.2} x  2 x {verdict}",
        cells.join(" ")
    );
}

fn main() {
    let obs: DobSpec = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "t2o3:265".into())
        .parse()
        .unwrap_or_else(|e| panic!("OBSERVER: {e}"));
    let (first, every) = Disturbance::thesis_triangle()
        .corners()
        .expect("the thesis triangle has corners");
    // (max |e1|, the largest shaft motion the law was not told of), counts
    let run_one = |lp: &LoopConfig, window: Option<f64>| -> (f64, f64) {
        match window {
            None => (counts(&run(lp).expect("the thesis settings run")), 0.0),
            Some(w) => {
                let m = lp.model().expect("the thesis model");
                let mut p = WithheldResidual::new(m, w, first, every).expect("window < every");
                let tr = run_probed(lp, &mut p).expect("the thesis settings run");
                (counts(&tr), p.max_gap() / RAD_PER_COUNT)
            }
        }
    };
    println!(
        "{obs}: max |e1|, counts, t >= 1.2 s; r = {}",
        RS.map(|r| format!("{r:.2}")).join(" ")
    );
    let ideal: Vec<f64> = RS
        .iter()
        .map(|&r| run_one(&config(&obs, r, SensorConfig::Ideal, None), None).0)
        .collect();
    row("ideal", &ideal, &ideal);
    let est = SensorConfig::QuantisedMEstimated;
    let chain: Vec<f64> = RS
        .iter()
        .map(|&r| run_one(&config(&obs, r, est, None), None).0)
        .collect();
    row("chain (as shipped)", &chain, &ideal);
    for wo in [10000.0, 5000.0, 3000.0, 2000.0, 1000.0, 700.0, 500.0] {
        for h in [0.0, 0.001, 0.002, 0.003] {
            let (got, gap): (Vec<f64>, Vec<f64>) = RS
                .iter()
                .map(|&r| run_one(&config(&obs, r, est, Some(wo)), Some(h)))
                .unzip();
            let name = if h == 0.0 {
                format!("exact law, DOB ω_o {wo}")
            } else {
                let g = gap.iter().fold(0.0f64, |m, g| m.max(*g));
                format!("  … withheld {:.0} ms (≤ {g:.2} c)", h * 1e3)
            };
            row(&name, &got, &ideal);
        }
    }
}
