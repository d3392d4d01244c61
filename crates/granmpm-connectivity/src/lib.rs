//! Domains of interaction and the assignment of velocity fields.
//!
//! Each material point `p` of mass `m_p` has a critical volume
//! `V_c = m_p / rho_c` (the largest volume at which it is still solid) and a
//! [`DomainOfInteraction`]: its particle domain scaled uniformly about its
//! centre to `V_c`. In 1D it is the segment of length `V_c` centred on `x_p`;
//! in 2D and 3D an axis-aligned box (original MPM, uGIMP, cpGIMP) or a
//! parallelogram / parallelepiped (CPDI). Two points *interact* when their
//! domains of interaction overlap with positive measure (touching is not
//! overlapping); for parallelepipeds this is decided by the separating-axis
//! test (4 candidate axes in 2D, 15 in 3D).
//!
//! Velocity fields are the connected components of "interacts", labelled as
//! the paper's flood fill labels them: the component of the first point is
//! field 0, the component of the first point not yet labelled is field 1, and
//! so on, in storage order. [`FieldAssigner`] finds them without testing all
//! pairs: a [`BroadPhase`] bins the domains' bounds on a uniform lattice
//! (cost `O(N + K)` for `K` candidate pairs, linear for domain sizes within a
//! bounded spread) into a list of candidates that stays complete while the
//! domains move little, and a union-find joins the pairs that overlap. When
//! the last fields provably still hold (their spanning forest intact, no
//! candidate between two of them overlapping) they are kept, after one pass
//! over the points that writes no array of boxes ([`AssignWork`] counts what
//! the calls did). In 1D a sort
//! and sweep is faster still: its components are the runs of the sorted
//! segments ([`PairSearch`] picks the method). Along periodic axes
//! ([`Periodicity`]) domains interact across the seams too.
//!
//! **Depends on:** `granmpm-math`, `rayon` (the proof that the last fields
//! hold, in ranges of points on the pool: [`FieldAssigner::set_pool`]),
//! `serde`, `thiserror`; no other granmpm crate (a downstream crate may use
//! this one alone).
//!
//! ```
//! use granmpm_connectivity::{critical_volume, DomainOfInteraction, FieldAssigner};
//! use granmpm_math::{Tensor, Vector};
//! // Two solid points 1 cm apart (mass 15, rho_c 1400: V_c = 1.07 cm) and a
//! // disconnected one further on.
//! let vc = critical_volume(15.0, 1400.0).unwrap();
//! let domains: Vec<_> = [0.0045, 0.0145, 0.0400]
//!     .iter()
//!     .map(|&x| DomainOfInteraction::segment(x, vc))
//!     .collect();
//! let mut fields = Vec::new();
//! let count = FieldAssigner::new().assign(&domains, &mut fields).unwrap();
//! assert_eq!((count, fields), (2, vec![0, 0, 1]));
//!
//! // In 2D, a sheared CPDI domain (a parallelogram) and a square: their
//! // bounding boxes overlap, the domains do not.
//! let sheared = DomainOfInteraction::parallelepiped(
//!     Vector::new([0.0, 0.0]),
//!     Tensor::new([[1.0, 1.0], [0.0, 0.2]]), // half-axes (1, 0) and (1, 0.2)
//! );
//! let square = DomainOfInteraction::aligned_box(Vector::new([-1.4, 0.6]), Vector::splat(0.5));
//! assert!(sheared.bounds().overlaps(&square.bounds()));
//! assert!(!sheared.overlaps(&square));
//! ```

mod assign;
mod broad_phase;
mod domain;
mod error;
mod names;
mod pair_list;
mod periodic;
mod separating_axes;
mod union_find;

pub use assign::{FieldAssigner, PairSearch};
pub use broad_phase::{Bounds, BroadPhase, PairVisitor};
pub use domain::{critical_half_side, critical_volume, scaled_half_lengths, DomainOfInteraction};
pub use error::ConnectivityError;
pub use names::{dense_labels, dense_labels_of, local_names};
pub use pair_list::AssignWork;
pub use periodic::Periodicity;
