//! The broad phase: every pair of overlapping axis-aligned boxes, by uniform
//! binning, at a cost linear in the number of boxes.

use granmpm_math::Vector;
use std::cmp::Ordering;

/// An axis-aligned box `[lower, upper]`: what the broad phase sees of a
/// domain (its [`bounds`](crate::DomainOfInteraction::bounds)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds<const D: usize> {
    /// Lower corner.
    pub lower: Vector<D>,
    /// Upper corner.
    pub upper: Vector<D>,
}

impl<const D: usize> Bounds<D> {
    /// Whether the open boxes overlap on every axis (touching is not overlapping).
    #[inline(always)]
    pub fn overlaps(&self, other: &Self) -> bool {
        (0..D).all(|k| self.lower[k] < other.upper[k] && other.lower[k] < self.upper[k])
    }

    /// The largest side `max_k (upper_k - lower_k)`.
    #[inline]
    pub fn extent(&self) -> f64 {
        (0..D).fold(0.0_f64, |m, k| m.max(self.upper[k] - self.lower[k]))
    }

    /// Whether both corners are finite.
    pub fn is_finite(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

/// Finds every pair of overlapping boxes, each pair once, keeping its scratch
/// memory between calls.
///
/// The boxes are binned on a uniform lattice of cells of side `s`, 2.5 times
/// their mean largest side, by their lower corners, and sorted by cell
/// (the last axis most significant; the order of the previous call seeds an
/// insertion sort, so that boxes that barely moved since cost `O(N)`). Two
/// boxes no larger than `s / 1.25` that overlap lie in the same or in
/// neighbouring cells, so each box is tested against the boxes of its own
/// cell and of the neighbouring cells that follow it (`(3^D - 1) / 2` of
/// them), found by cursors that only move forward. A box larger than that
/// (few, in practice) is tested against the cells it reaches. The cost is
/// `O(N + K)` for `K` pairs found, for sizes within a bounded spread. Cell
/// indices are computed relative to the lowest corner; when the boxes spread
/// over more than `2^46` cells the test falls back to a sweep along the
/// first axis, exact at any coordinate.
#[derive(Clone, Debug, Default)]
pub struct BroadPhase<const D: usize> {
    entries: Vec<Entry<D>>,
    large: Vec<u32>,
    order: Vec<u32>,
}

#[derive(Clone, Copy, Debug)]
struct Entry<const D: usize> {
    cell: [i64; D],
    bounds: Bounds<D>,
    index: u32,
}

/// Cells with indices beyond this would lose the one-cell margin to round-off.
const MAX_CELL: f64 = (1u64 << 46) as f64;

/// Lexicographic order of cells, the last axis most significant.
#[inline(always)]
fn cell_cmp<const D: usize>(a: &[i64; D], b: &[i64; D]) -> Ordering {
    for k in (0..D).rev() {
        match a[k].cmp(&b[k]) {
            Ordering::Equal => continue,
            o => return o,
        }
    }
    Ordering::Equal
}

/// Whether two cells lie in the same row (equal on every axis but the first).
#[inline(always)]
fn same_row<const D: usize>(a: &[i64; D], b: &[i64; D]) -> bool {
    (1..D).all(|k| a[k] == b[k])
}

/// The offsets `(-1, d_1, .., d_{D-1})` to the start of every neighbouring
/// row that follows a cell's own, `d in {-1, 0, 1}^{D-1}` with `d > 0`.
fn forward_rows<const D: usize>() -> Vec<[i64; D]> {
    let rows = 3usize.pow(D.saturating_sub(1) as u32);
    let mut out = Vec::new();
    for r in 0..rows {
        let mut offset = [-1i64; D];
        let mut x = r;
        for o in offset.iter_mut().skip(1) {
            *o = (x % 3) as i64 - 1;
            x /= 3;
        }
        let mut zero = [0i64; D];
        zero[0] = -1;
        if cell_cmp(&offset, &zero) == Ordering::Greater {
            out.push(offset);
        }
    }
    out.sort_by(cell_cmp);
    out
}

impl<const D: usize> BroadPhase<D> {
    /// A fresh broad phase.
    pub fn new() -> Self {
        Self {
            entries: Vec::new(),
            large: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Heap memory held as scratch (bytes).
    pub fn allocated_bytes(&self) -> usize {
        self.entries.capacity() * std::mem::size_of::<Entry<D>>()
            + 4 * (self.large.capacity() + self.order.capacity())
    }

    /// Call `visit(a, b)` with `a < b` for every pair of `boxes` whose open
    /// boxes overlap ([`Bounds::overlaps`]), each pair exactly once, in an
    /// order that depends only on `boxes` and on the previous calls' boxes.
    /// Every box must be finite, and there must be fewer than `u32::MAX`.
    pub fn for_each_pair(&mut self, boxes: &[Bounds<D>], mut visit: impl FnMut(usize, usize)) {
        let n = boxes.len();
        if n < 2 {
            return;
        }
        let mut origin = boxes[0].lower;
        let mut extent_sum = 0.0;
        let mut extent_max: f64 = 0.0;
        for b in boxes {
            for k in 0..D {
                origin[k] = origin[k].min(b.lower[k]);
            }
            let e = b.extent();
            extent_sum += e;
            extent_max = extent_max.max(e);
        }
        if extent_max <= 0.0 {
            return; // Boxes without interior overlap nothing.
        }
        let mean = extent_sum / n as f64;
        let mut side = (2.5 * mean).min(1.25 * extent_max);
        let mut large = boxes.iter().filter(|b| 1.25 * b.extent() > side).count();
        if large * large > n + 64 {
            // Too many large boxes to test them one by one: cells for the largest.
            side = 1.25 * extent_max;
            large = 0;
        }
        let inv = 1.0 / side;
        let cell_of = |b: &Bounds<D>| -> Option<[i64; D]> {
            let mut cell = [0i64; D];
            for k in 0..D {
                let x = (b.lower[k] - origin[k]) * inv;
                if x.is_nan() || x > MAX_CELL {
                    return None;
                }
                cell[k] = x.floor() as i64;
            }
            Some(cell)
        };
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n as u32);
        }
        self.entries.clear();
        self.large.clear();
        for &i in &self.order {
            let b = boxes[i as usize];
            let Some(cell) = cell_of(&b) else {
                return self.sweep(boxes, visit);
            };
            if large > 0 && 1.25 * b.extent() > side {
                self.large.push(i);
            } else {
                self.entries.push(Entry {
                    cell,
                    bounds: b,
                    index: i,
                });
            }
        }
        sort_nearly_sorted(&mut self.entries);
        // Seed the next call's sort; the large boxes go last.
        self.order.clear();
        self.order.extend(self.entries.iter().map(|e| e.index));
        self.order.extend_from_slice(&self.large);
        let entries = &self.entries[..];
        let mut report = |a: u32, b: u32| {
            let (a, b) = (a.min(b) as usize, a.max(b) as usize);
            visit(a, b);
        };
        scan_cells(entries, &mut report);
        for (k, &l) in self.large.iter().enumerate() {
            let bl = &boxes[l as usize];
            query_box(entries, bl, origin, inv, |e| {
                if e.bounds.overlaps(bl) {
                    report(e.index, l);
                }
            });
            for &m in &self.large[k + 1..] {
                if boxes[m as usize].overlaps(bl) {
                    report(l, m);
                }
            }
        }
    }

    /// The fallback for boxes spread over too many cells: a sweep along the
    /// first axis, sorted by lower bound, with the boxes still open there.
    fn sweep(&mut self, boxes: &[Bounds<D>], mut visit: impl FnMut(usize, usize)) {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        order.sort_unstable_by(|&a, &b| {
            boxes[a as usize].lower[0].total_cmp(&boxes[b as usize].lower[0])
        });
        let mut active: Vec<u32> = Vec::new();
        for &j in &order {
            let bj = &boxes[j as usize];
            active.retain(|&a| boxes[a as usize].upper[0] > bj.lower[0]);
            for &a in &active {
                if boxes[a as usize].overlaps(bj) {
                    visit(a.min(j) as usize, a.max(j) as usize);
                }
            }
            active.push(j);
        }
    }
}

/// Insertion sort by cell, fast on the nearly sorted order of the previous
/// step; after too many moves, a full sort.
fn sort_nearly_sorted<const D: usize>(entries: &mut [Entry<D>]) {
    let budget = 8 * entries.len() + 64;
    let mut moves = 0usize;
    for i in 1..entries.len() {
        let mut j = i;
        while j > 0 && cell_cmp(&entries[j - 1].cell, &entries[j].cell) == Ordering::Greater {
            entries.swap(j - 1, j);
            j -= 1;
            moves += 1;
        }
        if moves > budget {
            entries.sort_unstable_by(|a, b| cell_cmp(&a.cell, &b.cell).then(a.index.cmp(&b.index)));
            return;
        }
    }
}

/// Every pair of entries in the same or in neighbouring cells, once each.
fn scan_cells<const D: usize>(entries: &[Entry<D>], report: &mut impl FnMut(u32, u32)) {
    let rows = forward_rows::<D>();
    let mut cursors = vec![0usize; rows.len()];
    let n = entries.len();
    for i in 0..n {
        let e = &entries[i];
        let last = e.cell[0] + 1;
        // This cell (the entries after e) and the next one in the row.
        let mut j = i + 1;
        while j < n && same_row(&entries[j].cell, &e.cell) && entries[j].cell[0] <= last {
            if entries[j].bounds.overlaps(&e.bounds) {
                report(e.index, entries[j].index);
            }
            j += 1;
        }
        // The three cells of each following neighbouring row.
        for (offset, cursor) in rows.iter().zip(cursors.iter_mut()) {
            let start: [i64; D] = std::array::from_fn(|k| e.cell[k] + offset[k]);
            while *cursor < n && cell_cmp(&entries[*cursor].cell, &start) == Ordering::Less {
                *cursor += 1;
            }
            let mut j = *cursor;
            while j < n && same_row(&entries[j].cell, &start) && entries[j].cell[0] <= last {
                if entries[j].bounds.overlaps(&e.bounds) {
                    report(e.index, entries[j].index);
                }
                j += 1;
            }
        }
    }
}

/// Every entry in the cells that a box `b` larger than the cells can reach:
/// lower corners from one cell below `b`'s to the cell of its upper corner.
/// When those cells outnumber the entries, every entry.
fn query_box<const D: usize>(
    entries: &[Entry<D>],
    b: &Bounds<D>,
    origin: Vector<D>,
    inv: f64,
    mut each: impl FnMut(&Entry<D>),
) {
    let lo: [i64; D] = std::array::from_fn(|k| ((b.lower[k] - origin[k]) * inv).floor() as i64 - 1);
    let hi: [i64; D] = std::array::from_fn(|k| ((b.upper[k] - origin[k]) * inv).floor() as i64);
    let rows: f64 = (1..D).map(|k| (hi[k] - lo[k] + 1) as f64).product();
    if rows > entries.len() as f64 {
        entries.iter().for_each(each);
        return;
    }
    let mut row = lo;
    loop {
        let first = entries.partition_point(|e| cell_cmp(&e.cell, &row) == Ordering::Less);
        for e in &entries[first..] {
            if !same_row(&e.cell, &row) || e.cell[0] > hi[0] {
                break;
            }
            each(e);
        }
        // Next row prefix (axes 1..D), odometer style.
        let mut k = 1;
        loop {
            if k >= D {
                return;
            }
            row[k] += 1;
            if row[k] <= hi[k] {
                break;
            }
            row[k] = lo[k];
            k += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forward_rows_are_half_the_neighbouring_rows() {
        assert!(forward_rows::<1>().is_empty());
        assert_eq!(forward_rows::<2>(), vec![[-1, 1]]);
        assert_eq!(
            forward_rows::<3>(),
            vec![[-1, 1, 0], [-1, -1, 1], [-1, 0, 1], [-1, 1, 1]]
        );
    }
}
