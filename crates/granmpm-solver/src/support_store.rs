//! The supports of every material point, held in chunks of points, as
//! entries or as per-axis factors.

use crate::step::CHUNK;
use granmpm_grid::{
    CellSupports, EntryVisitor, FactorSupports, NodeWeight, PointSupports, Supports,
};
use std::ops::Range;

/// How the supports are held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Layout {
    /// Every entry (node, weight, gradient): CPDI, the implicit step, the
    /// generic code path.
    Entries,
    /// The per-axis factors of uGIMP and cpGIMP, the products formed by the
    /// phases that read them (`granmpm_grid::FactorSupports`).
    Factors,
    /// Original MPM: each point's cell, its `2^D` entries formed by the
    /// phases that read them (`granmpm_grid::CellSupports`).
    Cells,
}

/// The supports of the points, chunk `c` holding points
/// `c * CHUNK..(c + 1) * CHUNK` in a store of its own.
///
/// Each chunk's store is filled by one task of the support phase and read
/// where it is, by the scatter, the gather and the slots: the supports are
/// written once a step and never copied into one array (on two threads a
/// copy doubled the phase's memory traffic). The entries are numbered
/// across the chunks in point order, as if they were one array: point `p`'s
/// are [`Chunks::range`], the numbers the per-entry lists are keyed by.
#[derive(Clone, Debug)]
pub(crate) struct SupportStore<const D: usize> {
    /// Points held.
    points: usize,
    layout: Layout,
    /// The chunks' stores in the entries layout (more may be kept, empty, for reuse).
    entries: Vec<Supports<D>>,
    /// The chunks' stores in the factors layout.
    factors: Vec<FactorSupports<D>>,
    /// The chunks' stores in the cells layout.
    cells: Vec<CellSupports<D>>,
    /// The entries before each chunk, and the total: `chunks_in_use + 1`.
    base: Vec<usize>,
    /// The support entries per point each chunk's store is first sized for
    /// (the widest initial particle domain's support,
    /// [`MemoryEstimate::support_nodes`](crate::MemoryEstimate::support_nodes)).
    pub(crate) per_point_bound: usize,
    /// Per chunk, made on the pool: the least grid node its supports reach
    /// and one past the greatest (empty off the pool).
    pub(crate) chunk_nodes: Vec<(u32, u32)>,
}

/// The chunks of a [`SupportStore`] in one layout, read as one store.
pub(crate) struct Chunks<'a, const D: usize, S> {
    chunks: &'a [S],
    base: &'a [usize],
}

impl<const D: usize, S> Clone for Chunks<'_, D, S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<const D: usize, S> Copy for Chunks<'_, D, S> {}

/// A [`SupportStore`]'s chunks, in the layout it holds.
pub(crate) enum View<'a, const D: usize> {
    /// [`Layout::Entries`].
    Entries(Chunks<'a, D, Supports<D>>),
    /// [`Layout::Factors`].
    Factors(Chunks<'a, D, FactorSupports<D>>),
    /// [`Layout::Cells`].
    Cells(Chunks<'a, D, CellSupports<D>>),
}

/// Run `$body` with `$chunks` bound to the store's [`Chunks`] in its layout:
/// the body is compiled once per layout, so every hot loop is monomorphic.
macro_rules! with_chunks {
    ($store:expr, |$chunks:ident| $body:expr) => {
        match $store.view() {
            $crate::support_store::View::Entries($chunks) => $body,
            $crate::support_store::View::Factors($chunks) => $body,
            $crate::support_store::View::Cells($chunks) => $body,
        }
    };
}
pub(crate) use with_chunks;

impl<'a, const D: usize, S: PointSupports<D>> Chunks<'a, D, S> {
    /// The number of chunk `c`'s first entry, and its store (whose point
    /// `i` is point `c * CHUNK + i`).
    #[inline(always)]
    pub(crate) fn chunk(&self, c: usize) -> (usize, &'a S) {
        (self.base[c], &self.chunks[c])
    }

    /// The chunks in use.
    pub(crate) fn count(&self) -> usize {
        self.chunks.len()
    }

    /// `f(number, entry)` for the entries of point `p`, numbered across the chunks.
    #[inline(always)]
    pub(crate) fn visit(&self, p: usize, v: &mut impl EntryVisitor<D>) {
        let (base, store) = self.chunk(p / CHUNK);
        store.visit_from(p % CHUNK, base, v);
    }

    /// The numbers of point `p`'s entries.
    #[cfg(test)]
    pub(crate) fn range(&self, p: usize) -> Range<usize> {
        let (base, store) = self.chunk(p / CHUNK);
        let r = store.entry_range(p % CHUNK);
        base + r.start..base + r.end
    }

    /// The numbers of chunk `c`'s entries.
    pub(crate) fn chunk_range(&self, c: usize) -> Range<usize> {
        self.base[c]..self.base[c + 1]
    }
}

impl<const D: usize> SupportStore<D> {
    /// An empty store.
    pub(crate) fn new() -> Self {
        Self {
            points: 0,
            layout: Layout::Entries,
            entries: Vec::new(),
            factors: Vec::new(),
            cells: Vec::new(),
            base: vec![0],
            per_point_bound: 0,
            chunk_nodes: Vec::new(),
        }
    }

    /// The layout in use.
    #[cfg(test)]
    pub(crate) fn layout(&self) -> Layout {
        self.layout
    }

    /// The chunks, in the layout in use.
    #[inline]
    pub(crate) fn view(&self) -> View<'_, D> {
        let chunks = self.base.len() - 1;
        match self.layout {
            Layout::Entries => View::Entries(Chunks {
                chunks: &self.entries[..chunks],
                base: &self.base,
            }),
            Layout::Factors => View::Factors(Chunks {
                chunks: &self.factors[..chunks],
                base: &self.base,
            }),
            Layout::Cells => View::Cells(Chunks {
                chunks: &self.cells[..chunks],
                base: &self.base,
            }),
        }
    }

    /// The chunk stores for `points` points in the entries layout, cleared,
    /// to be filled in order (chunk `c` with points `c * CHUNK..`), each
    /// with room for `per_point` entries a point; [`SupportStore::finish`]
    /// then numbers the entries.
    pub(crate) fn start_entries(&mut self, points: usize, per_point: usize) -> &mut [Supports<D>] {
        let chunks = self.start(points, Layout::Entries);
        for (c, store) in self.entries[..chunks].iter_mut().enumerate() {
            store.clear();
            let held = CHUNK.min(points - c * CHUNK);
            store.reserve(held, held.saturating_mul(per_point));
        }
        &mut self.entries[..chunks]
    }

    /// [`SupportStore::start_entries`] in the factors layout, with room for
    /// `per_axis` nodes along each axis a point.
    pub(crate) fn start_factors(
        &mut self,
        points: usize,
        per_axis: usize,
    ) -> &mut [FactorSupports<D>] {
        let chunks = self.start(points, Layout::Factors);
        for (c, store) in self.factors[..chunks].iter_mut().enumerate() {
            store.clear();
            store.reserve(CHUNK.min(points - c * CHUNK), per_axis);
        }
        &mut self.factors[..chunks]
    }

    /// [`SupportStore::start_entries`] in the cells layout.
    pub(crate) fn start_cells(&mut self, points: usize) -> &mut [CellSupports<D>] {
        let chunks = self.start(points, Layout::Cells);
        for (c, store) in self.cells[..chunks].iter_mut().enumerate() {
            store.clear();
            store.reserve(CHUNK.min(points - c * CHUNK));
        }
        &mut self.cells[..chunks]
    }

    /// Size the chunk list of `layout` for `points`; the other layouts'
    /// stores are dropped. The number of chunks.
    fn start(&mut self, points: usize, layout: Layout) -> usize {
        let chunks = points.div_ceil(CHUNK);
        if layout != Layout::Entries {
            self.entries = Vec::new();
        }
        if layout != Layout::Factors {
            self.factors = Vec::new();
        }
        if layout != Layout::Cells {
            self.cells = Vec::new();
        }
        match layout {
            Layout::Entries if self.entries.len() < chunks => {
                self.entries.resize_with(chunks, Supports::new);
            }
            Layout::Factors if self.factors.len() < chunks => {
                self.factors.resize_with(chunks, FactorSupports::new);
            }
            Layout::Cells if self.cells.len() < chunks => {
                self.cells.resize_with(chunks, CellSupports::new);
            }
            _ => {}
        }
        self.layout = layout;
        self.points = points;
        self.base.clear();
        self.base.push(0);
        chunks
    }

    /// Number the entries across the chunks filled since the start; chunks
    /// beyond them keep nothing.
    pub(crate) fn finish(&mut self) {
        let chunks = self.points.div_ceil(CHUNK);
        self.base.clear();
        self.base.push(0);
        let mut total = 0;
        match self.layout {
            Layout::Entries => {
                for store in &self.entries[..chunks] {
                    total += store.entries().len();
                    self.base.push(total);
                }
                for store in &mut self.entries[chunks..] {
                    *store = Supports::new();
                }
            }
            Layout::Factors => {
                for store in &self.factors[..chunks] {
                    total += store.entry_count();
                    self.base.push(total);
                }
                for store in &mut self.factors[chunks..] {
                    *store = FactorSupports::new();
                }
            }
            Layout::Cells => {
                for store in &self.cells[..chunks] {
                    total += store.entry_count();
                    self.base.push(total);
                }
                for store in &mut self.cells[chunks..] {
                    *store = CellSupports::new();
                }
            }
        }
    }

    /// Number of entries of all points.
    pub(crate) fn entry_count(&self) -> usize {
        *self.base.last().unwrap_or(&0)
    }

    /// The entries layout's chunks (empty in the factors layout): what the
    /// implicit step, which always stores entries, reads.
    fn entry_chunks(&self) -> &[Supports<D>] {
        match self.layout {
            Layout::Entries => &self.entries[..self.base.len() - 1],
            Layout::Factors | Layout::Cells => &[],
        }
    }

    /// The entries layout: the number of point `p`'s first entry, and its entries.
    #[inline(always)]
    pub(crate) fn point(&self, p: usize) -> (usize, &[NodeWeight<D>]) {
        let (c, local) = (p / CHUNK, p % CHUNK);
        let store = &self.entry_chunks()[c];
        (self.base[c] + store.offsets()[local], store.point(local))
    }

    /// The entries layout: the numbers of point `p`'s entries.
    #[inline(always)]
    pub(crate) fn range(&self, p: usize) -> Range<usize> {
        let (first, entries) = self.point(p);
        first..first + entries.len()
    }

    /// The entries layout: where each point's entries start, and the end,
    /// as one array (for the implicit step's pattern).
    pub(crate) fn offsets_into(&self, out: &mut Vec<usize>) {
        out.clear();
        out.reserve(self.points + 1);
        for (c, store) in self.entry_chunks().iter().enumerate() {
            let base = self.base[c];
            let offsets = store.offsets();
            out.extend(offsets[..offsets.len() - 1].iter().map(|&o| base + o));
        }
        out.push(self.entry_count());
    }

    /// Heap memory held (bytes).
    pub(crate) fn allocated_bytes(&self) -> usize {
        self.entries
            .iter()
            .map(Supports::allocated_bytes)
            .sum::<usize>()
            + self
                .factors
                .iter()
                .map(FactorSupports::allocated_bytes)
                .sum::<usize>()
            + self
                .cells
                .iter()
                .map(CellSupports::allocated_bytes)
                .sum::<usize>()
            + self.entries.capacity() * std::mem::size_of::<Supports<D>>()
            + self.factors.capacity() * std::mem::size_of::<FactorSupports<D>>()
            + self.cells.capacity() * std::mem::size_of::<CellSupports<D>>()
            + self.base.capacity() * std::mem::size_of::<usize>()
            + self.chunk_nodes.capacity() * 2 * std::mem::size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::{Layout, SupportStore, CHUNK};
    use granmpm_grid::{Grid, NodeWeight, ShapeFunction, Supports};
    use granmpm_math::{Tensor, Vector};

    /// The store's entries, numbered across its chunks, are those of one
    /// store holding every point, in order, in every layout; after a refill
    /// with fewer points (or in the other layout) nothing of the earlier
    /// fill is left.
    #[test]
    fn chunks_number_their_entries_as_one_array() {
        let grid = Grid::new(Vector::zeros(), 0.1, [40, 40]).unwrap();
        let point = |p: usize| {
            let x = Vector::new([0.3 + 0.0011 * p as f64, 0.5 + 0.0007 * (p % 13) as f64]);
            // Domains of 1 to 3 cells: supports of 9 to 25 entries.
            let l = 0.05 + 0.1 * (p % 3) as f64 / 2.0;
            (x, Tensor::from_diagonal(&Vector::new([l, 0.05])))
        };
        // One store refilled with fewer points each time, in turn in each layout.
        let mut store = SupportStore::<2>::new();
        for (n, layout) in [
            (2 * CHUNK + 77, Layout::Entries),
            (2 * CHUNK + 77, Layout::Factors),
            (CHUNK, Layout::Factors),
            (CHUNK + 3, Layout::Cells),
            (5, Layout::Entries),
        ] {
            // The cells layout holds original MPM's supports.
            let shape = match layout {
                Layout::Cells => ShapeFunction::Mpm,
                _ => ShapeFunction::Cpgimp,
            };
            let mut whole = Supports::new();
            for p in 0..n {
                let (x, r) = point(p);
                shape.push_support(&grid, &x, &r, &mut whole).unwrap();
            }
            match layout {
                Layout::Entries => {
                    let chunks = store.start_entries(n, 9);
                    for p in 0..n {
                        let (x, r) = point(p);
                        ShapeFunction::Cpgimp
                            .push_support(&grid, &x, &r, &mut chunks[p / CHUNK])
                            .unwrap();
                    }
                }
                Layout::Factors => {
                    let chunks = store.start_factors(n, 3);
                    for p in 0..n {
                        let (x, r) = point(p);
                        ShapeFunction::Cpgimp
                            .push_factors(&grid, &x, &r, &mut chunks[p / CHUNK])
                            .unwrap();
                    }
                }
                Layout::Cells => {
                    let chunks = store.start_cells(n);
                    for p in 0..n {
                        chunks[p / CHUNK].push(&grid, &point(p).0).unwrap();
                    }
                }
            }
            store.finish();
            assert_eq!(store.layout(), layout);
            // The cells layout numbers every product, the zero ones a point
            // on a grid line has too (which are never visited); the others
            // number exactly the entries of `whole` here.
            let numbered_as_whole = layout != Layout::Cells;
            if numbered_as_whole {
                assert_eq!(store.entry_count(), whole.entries().len());
            }
            with_chunks!(store, |chunks| {
                assert_eq!(chunks.count(), n.div_ceil(CHUNK));
                let mut last = None;
                for p in 0..n {
                    let mut seen: Vec<(usize, NodeWeight<2>)> = Vec::new();
                    chunks.visit(p, &mut |e, w: &NodeWeight<2>| seen.push((e, *w)));
                    let entries: Vec<_> = seen.iter().map(|(_, w)| *w).collect();
                    assert_eq!(entries, whole.point(p));
                    let range = chunks.range(p);
                    for &(e, _) in &seen {
                        assert!(range.contains(&e) && last < Some(e), "point {p}: {e}");
                        last = Some(e);
                    }
                    if numbered_as_whole {
                        assert_eq!(range, whole.range(p));
                    }
                }
                let c = n.div_ceil(CHUNK) - 1;
                assert_eq!(chunks.chunk_range(c).end, store.entry_count());
            });
            if layout == Layout::Entries {
                for p in 0..n {
                    let (first, entries) = store.point(p);
                    assert_eq!(first..first + entries.len(), whole.range(p));
                    assert_eq!(entries, whole.point(p));
                }
                let mut offsets = Vec::new();
                store.offsets_into(&mut offsets);
                assert_eq!(offsets, whole.offsets());
            }
        }
    }
}
