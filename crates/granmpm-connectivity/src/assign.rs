//! Velocity fields as connected components of overlapping domains of interaction.

use crate::pair_list::{AssignWork, PairList};
use crate::periodic::translated;
use crate::union_find::UnionFind;
use crate::{Bounds, BroadPhase, ConnectivityError, DomainOfInteraction, Periodicity};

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
    periodicity: Periodicity<D>,
    images: Images<D>,
}

/// Scratch of a periodic assignment: the domains and their images across
/// the seams, and what joins an image to its point.
#[derive(Clone, Debug, Default)]
struct Images<const D: usize> {
    bounds: Vec<Bounds<D>>,
    domains: Vec<DomainOfInteraction<D>>,
    /// The point each image (after the points themselves) is of.
    of: Vec<u32>,
    fields: Vec<u32>,
    sets: UnionFind,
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

    /// Make the axes of `periodicity` periodic: domains interact across
    /// their seams too (through images of the domains that reach past a
    /// seam). The domains' centres must lie in the periodic range, and each
    /// domain be narrower than the period.
    pub fn set_periodicity(&mut self, periodicity: Periodicity<D>) {
        self.periodicity = periodicity;
    }

    /// Let the proof that the last fields still hold (the cost of a step
    /// whose fields do not change) run in ranges of points on the rayon
    /// pool, where the pool has more than one thread and the points make at
    /// least two ranges of 4096; the fields are the same either way (the
    /// proof is exact). Where the proof fails, the pass in storage order is
    /// made after it, as without the pool. Off by default.
    pub fn set_pool(&mut self, on: bool) {
        self.pairs.set_pool(on);
    }

    /// The periodic axes.
    pub fn periodicity(&self) -> &Periodicity<D> {
        &self.periodicity
    }

    /// What the pair searches of the calls so far did (the 1D sweep keeps
    /// no pairs and counts nothing).
    pub fn work(&self) -> AssignWork {
        self.pairs.work()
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
        let boxes = domains
            .iter()
            .all(|d| matches!(d, DomainOfInteraction::AlignedBox { .. }));
        if boxes {
            return self.assign_boxes_with(n, |k| domains[k].bounds(), fields);
        }
        if self.generic_search() {
            return self.pairs.assign(
                n,
                |k| domains[k].bounds(),
                |a, _, b, _| domains[a as usize].overlaps(&domains[b as usize]),
                &mut self.broad,
                &mut self.sets,
                fields,
            );
        }
        let mut bounds = std::mem::take(&mut self.bounds);
        bounds.clear();
        bounds.extend(domains.iter().map(|d| d.bounds()));
        let count = self.points_components(&bounds, Some(domains), fields);
        self.bounds = bounds;
        count
    }

    /// [`FieldAssigner::assign`] for domains that are all axis-aligned boxes,
    /// given as their [`Bounds`] (the box itself): the path of original MPM,
    /// uGIMP and cpGIMP, which never makes the [`DomainOfInteraction`]s.
    pub fn assign_boxes(
        &mut self,
        boxes: &[Bounds<D>],
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        self.assign_boxes_with(boxes.len(), |k| boxes[k], fields)
    }

    /// [`FieldAssigner::assign_boxes`] for the `n` boxes `bound(0..n)`, made
    /// as the search reads them (so that the caller keeps no array of them:
    /// a step then reads each point's data once); `bound` may be called on
    /// several threads ([`FieldAssigner::set_pool`]).
    pub fn assign_boxes_with(
        &mut self,
        n: usize,
        bound: impl Fn(usize) -> Bounds<D> + Sync,
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        if n >= u32::MAX as usize {
            return Err(ConnectivityError::TooManyPoints(n));
        }
        if self.generic_search() {
            // The pair list tests finiteness itself, when the boxes have
            // moved beyond its reach (a box inside it is finite).
            return self.pairs.assign(
                n,
                bound,
                |_, x, _, y| x.overlaps(y),
                &mut self.broad,
                &mut self.sets,
                fields,
            );
        }
        let mut bounds = std::mem::take(&mut self.bounds);
        bounds.clear();
        bounds.extend((0..n).map(bound));
        let count = match bounds.iter().position(|b| !b.is_finite()) {
            Some(point) => Err(ConnectivityError::NotFinite { point }),
            None => self.points_components(&bounds, None, fields),
        };
        self.bounds = bounds;
        count
    }

    /// The components of the points' finite `bounds`: across the seams of
    /// the periodic axes, if any.
    fn points_components(
        &mut self,
        bounds: &[Bounds<D>],
        domains: Option<&[DomainOfInteraction<D>]>,
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        if self.periodicity.is_periodic() {
            self.periodic_components(bounds, domains, fields)
        } else {
            self.components(bounds, domains, fields)
        }
    }

    /// Whether the points' own boxes go straight to the pair list: no
    /// periodic axis (whose images join the points first) and no 1D sweep.
    fn generic_search(&self) -> bool {
        !(self.periodicity.is_periodic() || (D == 1 && self.search == PairSearch::Fastest))
    }

    /// The components with periodic axes: the domains and their images
    /// across the seams, joined as usual; then each image's field merged
    /// with its point's, and the merged fields labelled in storage order.
    fn periodic_components(
        &mut self,
        bounds: &[Bounds<D>],
        domains: Option<&[DomainOfInteraction<D>]>,
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        let p = self.periodicity;
        p.check(bounds)?;
        let mut im = std::mem::take(&mut self.images);
        im.bounds.clear();
        im.bounds.extend_from_slice(bounds);
        im.domains.clear();
        if let Some(d) = domains {
            im.domains.extend_from_slice(d);
        }
        im.of.clear();
        for (k, b) in bounds.iter().enumerate() {
            p.for_each_shift(b, |shift| {
                im.bounds.push(Bounds {
                    lower: b.lower + shift,
                    upper: b.upper + shift,
                });
                if let Some(d) = domains {
                    im.domains.push(translated(&d[k], shift));
                }
                im.of.push(k as u32);
            });
        }
        let n = bounds.len();
        if im.bounds.len() >= u32::MAX as usize {
            self.images = im;
            return Err(ConnectivityError::TooManyPoints(n));
        }
        let count = match self.components(
            &im.bounds,
            domains.map(|_| im.domains.as_slice()),
            &mut im.fields,
        ) {
            Ok(count) => count,
            Err(e) => {
                self.images = im;
                return Err(e);
            }
        };
        // Merge each image's field with its point's; the root of a merged
        // set is its smallest field, and fields are numbered by their first
        // point, so labelling the points' roots in storage order numbers the
        // merged fields by their first point.
        im.sets.reset(count);
        for (i, &k) in im.of.iter().enumerate() {
            let (a, b) = (im.fields[n + i], im.fields[k as usize]);
            let (ra, rb) = (im.sets.find(a), im.sets.find(b));
            if ra != rb {
                im.sets.link(ra, rb);
            }
        }
        self.label.clear();
        self.label.resize(count, UNLABELLED);
        fields.clear();
        fields.reserve(n);
        let mut merged = 0u32;
        for &f in &im.fields[..n] {
            let root = im.sets.find(f) as usize;
            if self.label[root] == UNLABELLED {
                self.label[root] = merged;
                merged += 1;
            }
            fields.push(self.label[root]);
        }
        self.images = im;
        Ok(merged as usize)
    }

    /// The components of the overlapping finite `bounds` (with the exact
    /// test of `domains` when they are not all boxes), labelled in storage
    /// order.
    fn components(
        &mut self,
        bounds: &[Bounds<D>],
        domains: Option<&[DomainOfInteraction<D>]>,
        fields: &mut Vec<u32>,
    ) -> Result<usize, ConnectivityError> {
        if D == 1 && self.search == PairSearch::Fastest {
            return Ok(self.sweep_1d(bounds, fields));
        }
        // The exact test: for two boxes their bounds, otherwise the domains'.
        let overlaps = |a: u32, x: &Bounds<D>, b: u32, y: &Bounds<D>| match domains {
            None => x.overlaps(y),
            Some(d) => d[a as usize].overlaps(&d[b as usize]),
        };
        self.pairs.assign(
            bounds.len(),
            |k| bounds[k],
            overlaps,
            &mut self.broad,
            &mut self.sets,
            fields,
        )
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
