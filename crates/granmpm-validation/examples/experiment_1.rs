//! The paper's experiment 1 in one command: point 3's velocity in the four
//! variants, with and without velocity fields.
//!
//!     cargo run --release -p granmpm-validation --example experiment-1
#![allow(clippy::print_stdout)]

use granmpm_grid::ShapeFunction;
use granmpm_validation::paper::{first_shared_field_step, recorded, EXPERIMENT_1};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("Experiment 1: velocity of point 3 (m/s), initially 0.5, 2000 steps of 2e-5 s");
    println!(
        "{:<8} {:<7} {:>10} {:>10} {:>10} {:>10} {:>10}  first shared field",
        "variant", "fields", "step 50", "step 500", "step 1000", "step 1500", "step 2000"
    );
    for shape in ShapeFunction::ALL {
        for fields in [false, true] {
            let s = recorded(EXPERIMENT_1, shape, fields, None, 2)?;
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
