//! Which kernels a simulation runs where a dimension or a variant has a
//! direct path of its own.

use granmpm_connectivity::PairSearch;

/// The kernels of a simulation, an option of its configuration
/// ([`SimulationConfig::code_path`](crate::SimulationConfig::code_path),
/// [`Simulation::set_code_path`](crate::Simulation::set_code_path)).
///
/// The fastest path has direct kernels: in 1D GIMP supports without the
/// product over axes and velocity fields by a sort and sweep; in every
/// dimension, for the explicit step, the tensor-product supports held as
/// per-axis factors or cells and formed where they are read. The generic
/// path stores every support entry and runs the code every dimension
/// shares, so that tests can show that both give the same bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum CodePath {
    /// The fastest kernels (the default).
    #[default]
    Fastest,
    /// Every support entry stored; the code every dimension shares.
    Generic,
}

impl CodePath {
    /// The connectivity crate's pair search for this path.
    pub fn pair_search(self) -> PairSearch {
        match self {
            Self::Fastest => PairSearch::Fastest,
            Self::Generic => PairSearch::Binning,
        }
    }
}
