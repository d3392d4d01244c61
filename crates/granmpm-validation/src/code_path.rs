//! The code path the validation cases' simulations run on.
//!
//! The library takes its code path from each simulation's configuration
//! ([`granmpm_solver::SimulationConfig::code_path`]); the cases build their
//! simulations from scenario files, many levels down, so the test that runs
//! every case on both paths chooses one for all of them here, around the
//! cases it runs, on its own thread.

use granmpm_solver::{CodePath, Simulation};
use std::cell::Cell;

thread_local! {
    static CURRENT: Cell<CodePath> = const { Cell::new(CodePath::Fastest) };
}

/// Run `f` with every simulation a validation case builds inside it, on
/// this thread, on `code_path`; the previous path is restored after, also
/// when `f` panics.
pub fn on_code_path<R>(code_path: CodePath, f: impl FnOnce() -> R) -> R {
    struct Restore(CodePath);
    impl Drop for Restore {
        fn drop(&mut self) {
            CURRENT.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(CURRENT.with(|c| c.replace(code_path)));
    f()
}

/// Put a simulation a case has just built on the chosen path.
pub(crate) fn apply<const D: usize>(simulation: &mut Simulation<D>) {
    simulation.set_code_path(CURRENT.with(|c| c.get()));
}
