//! Which kernels a simulation runs where 1D has a direct path of its own.

use granmpm_connectivity::PairSearch;
use std::cell::Cell;

/// The kernels of a simulation. 2D and 3D always run the generic code; 1D
/// has direct paths of its own for speed (GIMP supports without the product
/// over axes, velocity fields by a sort and sweep). The generic path runs the
/// D-dimensional code in 1D too, so that tests can show both give the same
/// bits, and so that what the 1D validation checks is what 2D and 3D run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CodePath {
    /// The fastest kernels for the dimension (the default).
    #[default]
    Fastest,
    /// The code every dimension shares, in every dimension.
    Generic,
}

thread_local! {
    static CURRENT: Cell<CodePath> = const { Cell::new(CodePath::Fastest) };
}

impl CodePath {
    /// Run `f` with every [`Simulation`](crate::Simulation) made inside it,
    /// on this thread, on this path; the previous path is restored after,
    /// also when `f` panics.
    pub fn scope<R>(self, f: impl FnOnce() -> R) -> R {
        struct Restore(CodePath);
        impl Drop for Restore {
            fn drop(&mut self) {
                CURRENT.with(|c| c.set(self.0));
            }
        }
        let _restore = Restore(CURRENT.with(|c| c.replace(self)));
        f()
    }

    /// The path a simulation made now takes: [`CodePath::Fastest`] unless
    /// inside [`CodePath::scope`].
    pub fn current() -> Self {
        CURRENT.with(|c| c.get())
    }

    /// The connectivity crate's pair search for this path.
    pub fn pair_search(self) -> PairSearch {
        match self {
            Self::Fastest => PairSearch::Fastest,
            Self::Generic => PairSearch::Binning,
        }
    }
}
