//! Temporal coherence of the field assignment: a list of candidate pairs
//! that stays complete while the domains move little, and the proof that
//! the fields of the last call still hold.
//!
//! The list holds every pair whose bounds, each widened by a pad on every
//! face, overlapped when it was made (a Verlet list). While every box stays
//! inside its widened bounds, every pair that overlaps is in the list. The
//! fields of the last call are still the fields when (1) every edge of the
//! spanning forest that joined them still overlaps, so no field has split,
//! and (2) no candidate pair in two different fields overlaps, so no two have
//! merged. Both are exact tests, so the result is the one a fresh assignment
//! would give, bit for bit.

use crate::union_find::UnionFind;
use crate::{Bounds, BroadPhase};

/// The candidate pairs and the last labelling.
#[derive(Clone, Debug, Default)]
pub(crate) struct PairList<const D: usize> {
    /// Each box's bounds when the list was made, widened by the pad.
    reach: Vec<Bounds<D>>,
    /// Every pair whose widened bounds overlapped, the pairs of a box in a run.
    candidates: Vec<(u32, u32)>,
    /// The pairs that joined two sets in the last labelling.
    forest: Vec<(u32, u32)>,
    /// The candidates that lay in two different fields in the last labelling.
    apart: Vec<(u32, u32)>,
    /// The last labelling and its number of fields, if it is current.
    fields: Vec<u32>,
    count: Option<usize>,
}

/// The pad, as a share of the boxes' mean largest side.
const PAD: f64 = 0.125;

impl<const D: usize> PairList<D> {
    /// Heap memory held (bytes).
    pub(crate) fn allocated_bytes(&self) -> usize {
        self.reach.capacity() * std::mem::size_of::<Bounds<D>>()
            + 8 * (self.candidates.capacity() + self.forest.capacity() + self.apart.capacity())
            + 4 * self.fields.capacity()
    }

    /// Whether the list holds every pair of `bounds` that can overlap: as
    /// many boxes as when it was made, each inside its widened bounds.
    fn covers(&self, bounds: &[Bounds<D>]) -> bool {
        self.reach.len() == bounds.len()
            && self
                .reach
                .iter()
                .zip(bounds)
                .all(|(r, b)| (0..D).all(|k| b.lower[k] >= r.lower[k] && b.upper[k] <= r.upper[k]))
    }

    /// Make the list anew for `bounds`, with the broad phase.
    fn rebuild(&mut self, bounds: &[Bounds<D>], broad: &mut BroadPhase<D>) {
        let n = bounds.len().max(1) as f64;
        let mean = bounds.iter().map(Bounds::extent).sum::<f64>() / n;
        let pad = PAD * mean;
        self.reach.clear();
        self.reach.extend(bounds.iter().map(|b| Bounds {
            lower: b.lower.map(|x| x - pad),
            upper: b.upper.map(|x| x + pad),
        }));
        self.candidates.clear();
        let candidates = &mut self.candidates;
        broad.for_each_pair(&self.reach, |a: usize, b: usize| {
            candidates.push((a as u32, b as u32))
        });
        self.count = None;
    }

    /// The fields of `bounds` (`overlaps` the exact test of a pair) into
    /// `fields`, and their number: the last ones when they provably still
    /// hold, otherwise joined anew from the candidates.
    pub(crate) fn assign(
        &mut self,
        bounds: &[Bounds<D>],
        broad: &mut BroadPhase<D>,
        sets: &mut UnionFind,
        overlaps: impl Fn(u32, u32) -> bool,
        fields: &mut Vec<u32>,
    ) -> usize {
        if !self.covers(bounds) {
            self.rebuild(bounds, broad);
        }
        let count = match self.count {
            Some(count)
                if self.forest.iter().all(|&(a, b)| overlaps(a, b))
                    && !self.apart.iter().any(|&(a, b)| overlaps(a, b)) =>
            {
                count
            }
            _ => self.join(bounds.len(), sets, &overlaps),
        };
        fields.clone_from(&self.fields);
        count
    }

    /// Join the candidates that overlap; record the forest and the pairs
    /// left apart; label the sets in storage order.
    fn join(
        &mut self,
        n: usize,
        sets: &mut UnionFind,
        overlaps: &impl Fn(u32, u32) -> bool,
    ) -> usize {
        sets.reset(n);
        self.forest.clear();
        // The pairs of one box come in a run: that box and its root, which
        // only a union of its own set can change.
        let mut cached = (u32::MAX, 0u32);
        for &(a, b) in &self.candidates {
            let (repeated, other) = if b == cached.0 { (b, a) } else { (a, b) };
            let root = if repeated == cached.0 {
                cached.1
            } else {
                sets.find(repeated)
            };
            let other_root = sets.find(other);
            let root = if root != other_root && overlaps(a, b) {
                self.forest.push((a, b));
                sets.link(root, other_root)
            } else {
                root
            };
            cached = (repeated, root);
        }
        let count = sets.label(&mut self.fields);
        self.apart.clear();
        let f = &self.fields;
        self.apart.extend(
            self.candidates
                .iter()
                .copied()
                .filter(|&(a, b)| f[a as usize] != f[b as usize]),
        );
        self.count = Some(count);
        count
    }
}
