//! Velocity fields as connected components of overlapping domains of interaction.

use crate::pair_list::PairList;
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
    ///
    /// The broad phase fills a list of candidate pairs with bounds widened
    /// by a pad of 1/8 of their mean size, which stays complete until a
    /// domain leaves its widened bounds; until then only the candidates are
    /// tested. And when the spanning forest of the last fields still holds
    /// and no candidate pair between two of them overlaps, the fields are
    /// provably the last ones: a step of a dense block or of a sparse cloud
    /// then costs a few tests per point.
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
    pairs: PairList<D>,
    sets: UnionFind,
    /// 1D: the run of each point, before labelling.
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
            + self.pairs.allocated_bytes()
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
        let mut bounds = std::mem::take(&mut self.bounds);
        bounds.clear();
        bounds.extend(domains.iter().map(|d| d.bounds()));
        let boxes = domains
            .iter()
            .all(|d| matches!(d, DomainOfInteraction::AlignedBox { .. }));
        let count = self.components(&bounds, if boxes { None } else { Some(domains) }, fields);
        self.bounds = bounds;
        Ok(count)
    }

    /// [`FieldAssigner::assign`] for domains that are all axis-aligned boxes,
    /// given as their [`Bounds`] (the box itself): the path of original MPM,
    /// uGIMP and cpGIMP, which never makes the [`DomainOfInteraction`]s.
    pub fn assign_boxes(
        &mut self,
        boxes: &[Bounds<D>],
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        let n = boxes.len();
        if n >= u32::MAX as usize {
            return Err(ConnectivityError::TooManyPoints(n));
        }
        if let Some(point) = boxes.iter().position(|b| !b.is_finite()) {
            return Err(ConnectivityError::NotFinite { point });
        }
        Ok(self.components(boxes, None, fields))
    }

    /// The components of the overlapping `bounds` (with the exact test of
    /// `domains` when they are not all boxes), labelled in storage order.
    fn components(
        &mut self,
        bounds: &[Bounds<D>],
        domains: Option<&[DomainOfInteraction<D>]>,
        fields: &mut Vec<u32>,
    ) -> usize {
        if D == 1 && self.search == PairSearch::Fastest {
            return self.sweep_1d(bounds, fields);
        }
        // The exact test: for two boxes their bounds, otherwise the domains'.
        let overlaps = |a: u32, b: u32| match domains {
            None => bounds[a as usize].overlaps(&bounds[b as usize]),
            Some(d) => d[a as usize].overlaps(&d[b as usize]),
        };
        self.pairs
            .assign(bounds, &mut self.broad, &mut self.sets, overlaps, fields)
    }

    /// 1D: sorted by lower bound, the components are contiguous runs. A
    /// segment whose lower bound lies strictly below the furthest upper
    /// bound so far overlaps (with positive length) the segment holding that
    /// bound; one that does not overlaps no segment before it, and no later
    /// segment (their lower bounds are no smaller) reaches back past it. The
    /// previous order seeds the sort: between steps points barely move.
    fn sweep_1d(&mut self, bounds: &[Bounds<D>], fields: &mut Vec<u32>) -> usize {
        let n = bounds.len();
        self.component.clear();
        self.component.resize(n, 0);
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n as u32);
        }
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
        // Label the runs in storage order.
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
        count as usize
    }
}
