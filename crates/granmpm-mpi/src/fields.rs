//! Velocity fields across ranks. Each rank splits the points it holds (its
//! own and its ghosts) into fields by their domains of interaction, as one
//! rank does; a field is named by the smallest global point id in it. A
//! point held by more than one rank ties the fields it is in on each of
//! them together: the ranks pass the names of those fields to each other
//! and keep the smaller, round by round (`RankSimulation`'s
//! `resolve_fields`), until each field is named by the smallest global id
//! in the whole of it, and so the same partition as one rank: every
//! overlap of two domains of interaction is seen by the rank owning either
//! point (the other is its ghost), and a field seen in pieces on several
//! ranks is joined through the points the pieces share. The names and the
//! labels by first appearance are [`granmpm_connectivity`]'s.

pub use granmpm_connectivity::{dense_labels, dense_labels_of, local_names};
