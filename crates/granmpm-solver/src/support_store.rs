//! The supports of every material point, held in chunks of points.

use crate::step::CHUNK;
use granmpm_grid::{NodeWeight, Supports};
use std::ops::Range;

/// The supports of the points, chunk `c` holding points
/// `c * CHUNK..(c + 1) * CHUNK` in a [`Supports`] of its own.
///
/// Each chunk's store is filled by one task of the support phase and read
/// where it is, by the scatter, the gather and the slots: the supports are
/// written once a step and never copied into one array (on two threads a
/// copy doubled the phase's memory traffic). The entries are numbered
/// across the chunks in point order, as if they were one array: point `p`'s
/// are [`SupportStore::range`], the numbers the per-entry lists are keyed by.
#[derive(Clone, Debug)]
pub(crate) struct SupportStore<const D: usize> {
    /// Points held.
    points: usize,
    /// The chunks' stores (more may be kept, empty, for reuse).
    chunks: Vec<Supports<D>>,
    /// The entries before each chunk, and the total: `chunks_in_use + 1`.
    base: Vec<usize>,
}

impl<const D: usize> SupportStore<D> {
    /// An empty store.
    pub(crate) fn new() -> Self {
        Self {
            points: 0,
            chunks: Vec::new(),
            base: vec![0],
        }
    }

    /// The chunk stores for `points` points, cleared, to be filled in
    /// order (chunk `c` with points `c * CHUNK..`), each with room for
    /// `per_point` entries a point; [`SupportStore::finish`] then numbers
    /// the entries.
    pub(crate) fn start(&mut self, points: usize, per_point: usize) -> &mut [Supports<D>] {
        let chunks = points.div_ceil(CHUNK);
        if self.chunks.len() < chunks {
            self.chunks.resize_with(chunks, Supports::new);
        }
        self.points = points;
        self.base.clear();
        self.base.push(0);
        for (c, store) in self.chunks[..chunks].iter_mut().enumerate() {
            store.clear();
            let held = CHUNK.min(points - c * CHUNK);
            store.reserve(held, held.saturating_mul(per_point));
        }
        &mut self.chunks[..chunks]
    }

    /// Number the entries across the chunks filled since
    /// [`SupportStore::start`]; chunks beyond them keep their memory.
    pub(crate) fn finish(&mut self) {
        let chunks = self.points.div_ceil(CHUNK);
        self.base.clear();
        self.base.push(0);
        let mut total = 0;
        for store in &self.chunks[..chunks] {
            total += store.entries().len();
            self.base.push(total);
        }
        // Stores for points no longer held keep nothing.
        for store in &mut self.chunks[chunks..] {
            *store = Supports::new();
        }
    }

    /// Number of entries of all points.
    pub(crate) fn entry_count(&self) -> usize {
        *self.base.last().unwrap_or(&0)
    }

    /// The number of point `p`'s first entry, and its entries.
    #[inline(always)]
    pub(crate) fn point(&self, p: usize) -> (usize, &[NodeWeight<D>]) {
        let (c, local) = (p / CHUNK, p % CHUNK);
        let store = &self.chunks[c];
        (self.base[c] + store.offsets()[local], store.point(local))
    }

    /// The number of chunk `c`'s first entry, and its store (whose point
    /// `i` is point `c * CHUNK + i`).
    #[inline(always)]
    pub(crate) fn chunk_parts(&self, c: usize) -> (usize, &Supports<D>) {
        (self.base[c], &self.chunks[c])
    }

    /// The numbers of point `p`'s entries.
    #[inline(always)]
    pub(crate) fn range(&self, p: usize) -> Range<usize> {
        let (first, entries) = self.point(p);
        first..first + entries.len()
    }

    /// The numbers of chunk `c`'s entries.
    pub(crate) fn chunk_range(&self, c: usize) -> Range<usize> {
        self.base[c]..self.base[c + 1]
    }

    /// The chunks in use.
    pub(crate) fn chunks(&self) -> &[Supports<D>] {
        &self.chunks[..self.base.len() - 1]
    }

    /// Where each point's entries start, and the end, as one array (for the
    /// implicit step's pattern).
    pub(crate) fn offsets_into(&self, out: &mut Vec<usize>) {
        out.clear();
        out.reserve(self.points + 1);
        for (c, store) in self.chunks().iter().enumerate() {
            let base = self.base[c];
            let offsets = store.offsets();
            out.extend(offsets[..offsets.len() - 1].iter().map(|&o| base + o));
        }
        out.push(self.entry_count());
    }

    /// Heap memory held (bytes).
    pub(crate) fn allocated_bytes(&self) -> usize {
        self.chunks
            .iter()
            .map(Supports::allocated_bytes)
            .sum::<usize>()
            + self.chunks.capacity() * std::mem::size_of::<Supports<D>>()
            + self.base.capacity() * std::mem::size_of::<usize>()
    }
}

#[cfg(test)]
mod tests {
    use super::{SupportStore, CHUNK};
    use granmpm_grid::{Grid, ShapeFunction, Supports};
    use granmpm_math::{Tensor, Vector};

    /// The store's entries, numbered across its chunks, are those of one
    /// store holding every point, in order; after a refill with fewer
    /// points nothing of the longer fill is left.
    #[test]
    fn chunks_number_their_entries_as_one_array() {
        let grid = Grid::new(Vector::zeros(), 0.1, [40, 40]).unwrap();
        let point = |p: usize| {
            let x = Vector::new([0.3 + 0.0011 * p as f64, 0.5 + 0.0007 * (p % 13) as f64]);
            // Domains of 1 to 3 cells: supports of 9 to 25 entries.
            let l = 0.05 + 0.1 * (p % 3) as f64 / 2.0;
            (x, Tensor::from_diagonal(&Vector::new([l, 0.05])))
        };
        // One store refilled with fewer points each time.
        let mut store = SupportStore::<2>::new();
        for n in [2 * CHUNK + 77, CHUNK, 5] {
            let mut whole = Supports::new();
            let chunks = store.start(n, 9);
            for p in 0..n {
                let (x, r) = point(p);
                ShapeFunction::Cpgimp
                    .push_support(&grid, &x, &r, &mut whole)
                    .unwrap();
                ShapeFunction::Cpgimp
                    .push_support(&grid, &x, &r, &mut chunks[p / CHUNK])
                    .unwrap();
            }
            store.finish();
            assert_eq!(store.entry_count(), whole.entries().len());
            assert_eq!(store.chunks().len(), n.div_ceil(CHUNK));
            for p in 0..n {
                let (first, entries) = store.point(p);
                assert_eq!(first..first + entries.len(), whole.range(p));
                assert_eq!(entries, whole.point(p));
            }
            let mut offsets = Vec::new();
            store.offsets_into(&mut offsets);
            assert_eq!(offsets, whole.offsets());
            let c = n.div_ceil(CHUNK) - 1;
            assert_eq!(store.chunk_range(c).end, whole.entries().len());
        }
    }
}
