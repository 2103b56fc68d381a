//! `jcservo step`: the library entry point and the built binary.

#[allow(dead_code)]
#[path = "../src/outdir.rs"]
mod outdir;
#[allow(dead_code)]
#[path = "../src/step.rs"]
mod step;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("jcservo_step_{}_{}", name, std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

#[test]
fn smoke() {
    let base = scratch("smoke");
    let out = base.join("out");
    let args = step::StepArgs {
        controller: step::ControllerKind::Jctoc,
        k: None, rf: 2.0, lambda: None, wpd: None,
        dob: "none".into(), disturbance: "none".into(), duration: None,
        sensor: step::SensorKind::Ideal, model_a: 0.001642, model_b: 180.5,
        plant_a: None, plant_b: None, out: out.clone(),
    };
    step::run_step(&args).unwrap();
    let _ = Path::new(&out);
}
