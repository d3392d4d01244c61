//! Velocity fields as connected components of overlapping domains of interaction.

use crate::union_find::UnionFind;
use crate::{ConnectivityError, DomainOfInteraction};

/// Assigns velocity fields; keeps its scratch memory between calls, so that
/// assigning every time step allocates nothing once the sizes have settled.
#[derive(Clone, Debug, Default)]
pub struct FieldAssigner {
    order: Vec<u32>,
    active: Vec<u32>,
    sets: UnionFind,
    /// A component id (< n) per point, before labelling.
    component: Vec<u32>,
    label: Vec<u32>,
}

const UNLABELLED: u32 = u32::MAX;

impl FieldAssigner {
    /// A fresh assigner.
    pub fn new() -> Self {
        Self::default()
    }

    /// Heap memory held as scratch (bytes).
    pub fn allocated_bytes(&self) -> usize {
        4 * (self.order.capacity()
            + self.active.capacity()
            + self.component.capacity()
            + self.label.capacity())
            + self.sets.allocated_bytes()
    }

    /// Write into `fields[p]` the velocity field of material point `p` and
    /// return the number of fields. Fields are numbered in order of their
    /// first point in storage order (the paper's flood fill), so the result
    /// depends only on the domains, never on the order of previous calls.
    pub fn assign<const D: usize>(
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
        // Sort by lower bound along axis 0. The previous order is kept as the
        // starting permutation: between steps points barely move, and the
        // sort is then close to linear.
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n as u32);
        }
        self.order.sort_unstable_by(|&a, &b| {
            domains[a as usize].lower[0].total_cmp(&domains[b as usize].lower[0])
        });
        self.component.clear();
        self.component.resize(n, 0);
        if D == 1 {
            self.sweep_1d(domains);
        } else {
            self.sweep(domains);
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

    /// 1D: in the order of lower bounds, the components are contiguous runs.
    /// A segment whose lower bound lies strictly below the furthest upper
    /// bound so far overlaps (with positive length) the segment holding that
    /// bound; one that does not overlaps no segment before it, and no later
    /// segment (their lower bounds are no smaller) reaches back past it.
    fn sweep_1d<const D: usize>(&mut self, domains: &[DomainOfInteraction<D>]) {
        let mut reach = f64::NEG_INFINITY;
        let mut run = 0u32;
        for (k, &j) in self.order.iter().enumerate() {
            let d = &domains[j as usize];
            if k > 0 && d.lower[0] >= reach {
                run += 1;
            }
            reach = reach.max(d.upper[0]);
            self.component[j as usize] = run;
        }
    }

    /// Any dimension: sweep along axis 0 with the list of boxes still open
    /// there; test the other axes for each candidate pair; union-find.
    fn sweep<const D: usize>(&mut self, domains: &[DomainOfInteraction<D>]) {
        self.sets.reset(domains.len());
        self.active.clear();
        for &j in &self.order {
            let d = &domains[j as usize];
            self.active
                .retain(|&a| domains[a as usize].upper[0] > d.lower[0]);
            for &a in &self.active {
                if domains[a as usize].overlaps(d) {
                    self.sets.union(a, j);
                }
            }
            self.active.push(j);
        }
        for p in 0..domains.len() as u32 {
            self.component[p as usize] = self.sets.find(p);
        }
    }
}
