//! Domains of interaction and the assignment of velocity fields.
//!
//! Each material point `p` of mass `m_p` has a critical volume
//! `V_c = m_p / rho_c` (the largest volume at which it is still solid) and a
//! [`DomainOfInteraction`]: its particle domain scaled to `V_c` about the same
//! centre (in 1D, a segment of length `V_c` centred on `x_p`). Two points
//! *interact* when their domains of interaction overlap with positive measure
//! (touching is not overlapping).
//!
//! Velocity fields are the connected components of "interacts", labelled as
//! the paper's flood fill labels them: the component of the first point is
//! field 0, the component of the first point not yet labelled is field 1, and
//! so on, in storage order. [`FieldAssigner`] finds them with a sort-and-sweep
//! along the first axis, never by testing all pairs: in 1D the components are
//! the runs of the sorted segments, `O(N log N)`; in 2D and 3D a union-find
//! over the candidate pairs, `O(N log N + K)` with `K` the pairs whose extents
//! overlap along the first axis.
//!
//! **Depends on:** `granmpm-math`, `serde`, `thiserror`; no other granmpm crate
//! (a downstream crate may use this one alone).
//!
//! ```
//! use granmpm_connectivity::{critical_volume, DomainOfInteraction, FieldAssigner};
//! use granmpm_math::Vector;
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
//! ```

mod assign;
mod domain;
mod error;
mod union_find;

pub use assign::FieldAssigner;
pub use domain::{critical_volume, DomainOfInteraction};
pub use error::ConnectivityError;
