//! Compressed storage of the supports of many material points.

use granmpm_math::Vector;

/// The weight `S_ip` and weight gradient `G_ip` of one material point at one grid node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeWeight<const D: usize> {
    /// Flat index of the grid node.
    pub node: u32,
    /// The weight `S_ip`.
    pub weight: f64,
    /// The weight gradient `G_ip`.
    pub gradient: Vector<D>,
}

/// The supports of a sequence of material points, back to back: the entries
/// of point `p` are `entries[offsets[p]..offsets[p + 1]]`.
#[derive(Clone, Debug)]
pub struct Supports<const D: usize> {
    offsets: Vec<usize>,
    entries: Vec<NodeWeight<D>>,
}

impl<const D: usize> Supports<D> {
    /// Empty storage.
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            entries: Vec::new(),
        }
    }

    /// Make room for `points` supports of `entries` entries in all.
    pub fn reserve(&mut self, points: usize, entries: usize) {
        self.offsets
            .reserve(points.saturating_add(1).saturating_sub(self.offsets.len()));
        self.entries
            .reserve(entries.saturating_sub(self.entries.len()));
    }

    /// Forget every support, keeping the allocations.
    pub fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.entries.clear();
    }

    /// Heap memory held (bytes).
    pub fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        self.offsets.capacity() * size_of::<usize>()
            + self.entries.capacity() * size_of::<NodeWeight<D>>()
    }

    /// Number of points stored.
    pub fn point_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The support of point `p` (in the order points were pushed).
    #[inline]
    pub fn point(&self, p: usize) -> &[NodeWeight<D>] {
        &self.entries[self.offsets[p]..self.offsets[p + 1]]
    }

    /// The range of `p`'s entries in [`Supports::entries`].
    #[inline]
    pub fn range(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p]..self.offsets[p + 1]
    }

    /// Where each point's entries start, and the end: `offsets()[p]..offsets()[p + 1]`.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// All entries, point after point.
    pub fn entries(&self) -> &[NodeWeight<D>] {
        &self.entries
    }

    /// Append an entry to the point being built (see [`Supports::finish_point`]).
    #[inline]
    pub(crate) fn push_entry(&mut self, e: NodeWeight<D>) {
        self.entries.push(e);
    }

    /// Entries of the point being built.
    #[inline]
    pub(crate) fn open_entries_mut(&mut self) -> &mut [NodeWeight<D>] {
        let start = *self.offsets.last().unwrap_or(&0);
        &mut self.entries[start..]
    }

    /// Close the point being built.
    #[inline]
    pub(crate) fn finish_point(&mut self) {
        self.offsets.push(self.entries.len());
    }

    /// Drop the entries of the point being built (after an error).
    #[inline]
    pub(crate) fn abandon_point(&mut self) {
        let start = *self.offsets.last().unwrap_or(&0);
        self.entries.truncate(start);
    }
}

impl<const D: usize> Default for Supports<D> {
    fn default() -> Self {
        Self::new()
    }
}
