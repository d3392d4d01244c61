//! Velocity fields as connected components of overlapping domains of interaction.

use crate::union_find::UnionFind;
use crate::{Bounds, BroadPhase, ConnectivityError, DomainOfInteraction};

/// How [`FieldAssigner`] finds the pairs of overlapping domains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum PairSearch {
    /// The fastest method for the dimension: in 1D a sort and sweep, whose
    /// components are the runs of the sorted segments; otherwise binning.
    #[default]
    Fastest,
    /// Uniform binning ([`BroadPhase`]) and a union-find, in every dimension:
    /// the generic path that 2D and 3D always take. The 1D sweep is tested
    /// to give the same fields.
    Binning,
}

/// Assigns velocity fields; keeps its scratch memory between calls, so that
/// assigning every time step allocates nothing once the sizes have settled.
#[derive(Clone, Debug, Default)]
pub struct FieldAssigner<const D: usize> {
    search: PairSearch,
    order: Vec<u32>,
    bounds: Vec<Bounds<D>>,
    broad: BroadPhase<D>,
    sets: UnionFind,
    /// A component id (< n) per point, before labelling.
    component: Vec<u32>,
    label: Vec<u32>,
}

const UNLABELLED: u32 = u32::MAX;

impl<const D: usize> FieldAssigner<D> {
    /// A fresh assigner, with [`PairSearch::Fastest`].
    pub fn new() -> Self {
        Self::default()
    }

    /// A fresh assigner that finds pairs with `search`.
    pub fn with_search(search: PairSearch) -> Self {
        Self {
            search,
            ..Self::default()
        }
    }

    /// How pairs are found.
    pub fn search(&self) -> PairSearch {
        self.search
    }

    /// Heap memory held as scratch (bytes).
    pub fn allocated_bytes(&self) -> usize {
        4 * (self.order.capacity() + self.component.capacity() + self.label.capacity())
            + self.bounds.capacity() * std::mem::size_of::<Bounds<D>>()
            + self.broad.allocated_bytes()
            + self.sets.allocated_bytes()
    }

    /// Write into `fields[p]` the velocity field of material point `p` and
    /// return the number of fields. Fields are numbered in order of their
    /// first point in storage order (the paper's flood fill), so the result
    /// depends only on the domains, never on the order of previous calls.
    pub fn assign(
        &mut self,
        domains: &[DomainOfInteraction<D>],
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        let n = domains.len();
        if n >= u32::MAX as usize {
            return Err(ConnectivityError::TooManyPoints(n));
        }
        if let Some(point) = domains.iter().position(|d| !d.is_finite()) {
            return Err(ConnectivityError::NotFinite { point });
        }
        self.bounds.clear();
        self.bounds.extend(domains.iter().map(|d| d.bounds()));
        self.component.clear();
        self.component.resize(n, 0);
        if D == 1 && self.search == PairSearch::Fastest {
            self.sweep_1d();
        } else {
            self.binning(domains);
        }
        // Label the components in storage order.
        self.label.clear();
        self.label.resize(n, UNLABELLED);
        fields.clear();
        fields.reserve(n);
        let mut count = 0u32;
        for &c in &self.component {
            let label = &mut self.label[c as usize];
            if *label == UNLABELLED {
                *label = count;
                count += 1;
            }
            fields.push(*label);
        }
        Ok(count as usize)
    }

    /// 1D: sorted by lower bound, the components are contiguous runs. A
    /// segment whose lower bound lies strictly below the furthest upper
    /// bound so far overlaps (with positive length) the segment holding that
    /// bound; one that does not overlaps no segment before it, and no later
    /// segment (their lower bounds are no smaller) reaches back past it. The
    /// previous order seeds the sort: between steps points barely move.
    fn sweep_1d(&mut self) {
        let n = self.bounds.len();
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n as u32);
        }
        let bounds = &self.bounds;
        self.order.sort_unstable_by(|&a, &b| {
            bounds[a as usize].lower[0].total_cmp(&bounds[b as usize].lower[0])
        });
        let mut reach = f64::NEG_INFINITY;
        let mut run = 0u32;
        for (k, &j) in self.order.iter().enumerate() {
            let b = &bounds[j as usize];
            if k > 0 && b.lower[0] >= reach {
                run += 1;
            }
            reach = reach.max(b.upper[0]);
            self.component[j as usize] = run;
        }
    }

    /// Any dimension: the pairs whose bounds overlap from the broad phase,
    /// the exact test for each ([`DomainOfInteraction::overlaps`]; for two
    /// boxes the bounds are the boxes), and a union-find.
    fn binning(&mut self, domains: &[DomainOfInteraction<D>]) {
        let n = domains.len();
        self.sets.reset(n);
        let sets = &mut self.sets;
        self.broad.for_each_pair(&self.bounds, |a, b| {
            let boxes = matches!(
                (&domains[a], &domains[b]),
                (
                    DomainOfInteraction::AlignedBox { .. },
                    DomainOfInteraction::AlignedBox { .. }
                )
            );
            // For two boxes the bounds are the boxes: the broad phase has
            // tested them. A parallelepiped needs the exact test, skipped
            // when the pair is already connected.
            let (a, b) = (a as u32, b as u32);
            if boxes
                || (sets.find(a) != sets.find(b)
                    && domains[a as usize].overlaps(&domains[b as usize]))
            {
                sets.union(a, b);
            }
        });
        for p in 0..n as u32 {
            self.component[p as usize] = self.sets.find(p);
        }
    }
}
