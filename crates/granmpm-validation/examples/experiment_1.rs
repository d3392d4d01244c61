//! The paper's experiment 1 in one command: point 3's velocity in the four
//! variants, with and without velocity fields.
//!
//!     cargo run --release -p granmpm-validation --example experiment-1
#![allow(clippy::print_stdout)]

use granmpm_grid::ShapeFunction;
use granmpm_validation::paper::{
    experiment_1, first_shared_field_step, record, EXPERIMENT_1_STEPS,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("Experiment 1: velocity of point 3 (m/s), initially 0.5, 2000 steps of 2e-5 s");
    println!(
        "{:<8} {:<7} {:>10} {:>10} {:>10} {:>10} {:>10}  first shared field",
        "variant", "fields", "step 50", "step 500", "step 1000", "step 1500", "step 2000"
    );
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let mut sim = experiment_1(shape, fields)?;
            let s = record(&mut sim, 2, EXPERIMENT_1_STEPS)?;
            let shared = match (fields, first_shared_field_step(&s)) {
                (false, _) => "-".to_string(),
                (true, Some(k)) => format!("step {k}"),
                (true, None) => "never".to_string(),
            };
            println!(
                "{:<8} {:<7} {:>10.6} {:>10.6} {:>10.6} {:>10.6} {:>10.6}  {}",
                shape.name(),
                if fields { "on" } else { "off" },
                s[50].velocity,
                s[500].velocity,
                s[1000].velocity,
                s[1500].velocity,
                s[2000].velocity,
                shared
            );
        }
    }
    Ok(())
}
