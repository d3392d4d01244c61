//! The broad phase: every pair of overlapping axis-aligned boxes, by uniform
//! binning, at a cost linear in the number of boxes.

use granmpm_math::Vector;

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

/// What the broad phase calls with each pair it finds: any
/// `FnMut(usize, usize)`, or a type whose `pair` is inlined into the search.
pub trait PairVisitor {
    /// The boxes `a < b` overlap.
    fn pair(&mut self, a: usize, b: usize);
}

impl<F: FnMut(usize, usize)> PairVisitor for F {
    #[inline(always)]
    fn pair(&mut self, a: usize, b: usize) {
        self(a, b)
    }
}

/// Finds every pair of overlapping boxes, each pair once, keeping its scratch
/// memory between calls.
///
/// The boxes are binned on a uniform lattice of cells of side `s`, the
/// smaller of 1 + 1/64 times their largest side and 2.5 times their mean
/// largest side, by
/// their lower corners, and sorted by cell (the last axis most significant,
/// the cell's indices packed in one integer key; the order of the previous
/// call seeds an insertion sort, so that boxes that barely moved since cost
/// `O(N)`). Two boxes no larger than `s / (1 + 1/64)` that overlap lie in the
/// same or in neighbouring cells, so each box is tested against the boxes of
/// its own cell and of the neighbouring cells that follow it (`(3^D - 1) / 2`
/// of them), found by cursors that only move forward. A box larger than that
/// (few, in practice) is tested against the cells it reaches. The cost is
/// `O(N + K)` for `K` pairs found, for sizes within a bounded spread. Cell
/// indices are counted from the lowest corner; when the boxes spread over
/// more cells than the key holds (2^40 along an axis in 1D and 2D, 2^20 in
/// 3D) the search falls back to a sweep along the first axis, exact
/// at any coordinate.
#[derive(Clone, Debug, Default)]
pub struct BroadPhase<const D: usize> {
    entries: Vec<Entry>,
    large: Vec<u32>,
    order: Vec<u32>,
}

/// A box in its cell: the cell's packed key and the box's index.
#[derive(Clone, Copy, Debug)]
struct Entry {
    key: u64,
    index: u32,
}

/// `floor(x)` as an integer for finite `|x| <= 2^62`, without a libm call
/// (baseline x86-64 has no rounding instruction).
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// The bits of the key per axis.
const fn bits<const D: usize>() -> u32 {
    63 / D as u32
}

/// Cells are this much wider than the largest box they hold, a margin for
/// round-off: two such boxes that overlap have lower corners less than a
/// cell apart by at least 1/64 of a cell.
const MARGIN: f64 = 1.0 + 1.0 / 64.0;

/// The largest cell index an axis may have: `2^bits - 2` so that the
/// neighbour `+1` still fits, and at most 2^40 so that round-off of the
/// coordinates (a few units of 2^-53 of them, at most 2^-11 of a cell)
/// stays well inside the margin.
fn max_cell<const D: usize>() -> f64 {
    ((1u64 << bits::<D>()) - 2).min(1u64 << 40) as f64
}

/// The key of cell `c` (indices from 1, so that `c - 1` is never negative).
#[inline(always)]
fn pack<const D: usize>(c: [i64; D]) -> u64 {
    let mut key = 0u64;
    for (k, &ck) in c.iter().enumerate() {
        key |= (ck as u64) << (bits::<D>() * k as u32);
    }
    key
}

/// The key offsets from a cell to the first cell `(-1, d_1, .., d_{D-1})` of
/// every neighbouring row that follows its own, `d in {-1, 0, 1}^{D-1}`,
/// `d > 0` (the last axis most significant).
fn forward_rows<const D: usize>() -> Vec<i64> {
    let rows = 3usize.pow(D.saturating_sub(1) as u32);
    let mut out = Vec::new();
    for r in 0..rows {
        let mut d = [0i64; D];
        let mut x = r;
        for o in d.iter_mut().skip(1) {
            *o = (x % 3) as i64 - 1;
            x /= 3;
        }
        let positive = d.iter().rev().find(|&&v| v != 0).is_some_and(|&v| v > 0);
        if positive {
            d[0] = -1;
            let offset: i64 = d
                .iter()
                .enumerate()
                .map(|(k, &v)| v << (bits::<D>() * k as u32))
                .sum();
            out.push(offset);
        }
    }
    out.sort_unstable();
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
        self.entries.capacity() * std::mem::size_of::<Entry>()
            + 4 * (self.large.capacity() + self.order.capacity())
    }

    /// Call `visit(a, b)` with `a < b` for every pair of `boxes` whose open
    /// boxes overlap ([`Bounds::overlaps`]), each pair exactly once, in an
    /// order that depends only on `boxes` and on the previous calls' boxes.
    /// Every box must be finite, and there must be fewer than `u32::MAX`.
    pub fn for_each_pair(&mut self, boxes: &[Bounds<D>], mut visit: impl PairVisitor) {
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
        let mut side = (2.5 * extent_sum / n as f64).min(MARGIN * extent_max);
        let mut large = 0;
        if side < MARGIN * extent_max {
            large = boxes.iter().filter(|b| MARGIN * b.extent() > side).count();
            if large * large > n + 64 {
                // Too many large boxes to test them one by one: cells for the largest.
                side = MARGIN * extent_max;
                large = 0;
            }
        }
        let inv = 1.0 / side;
        let limit = max_cell::<D>();
        if self.order.len() != n {
            self.order.clear();
            self.order.extend(0..n as u32);
        }
        self.entries.clear();
        self.large.clear();
        for &i in &self.order {
            let b = &boxes[i as usize];
            if large > 0 && MARGIN * b.extent() > side {
                self.large.push(i);
                continue;
            }
            let mut cell = [0i64; D];
            for k in 0..D {
                let x = (b.lower[k] - origin[k]) * inv;
                if x.is_nan() || x > limit {
                    return self.sweep(boxes, visit);
                }
                cell[k] = floor_i64(x) + 1;
            }
            self.entries.push(Entry {
                key: pack(cell),
                index: i,
            });
        }
        sort_nearly_sorted(&mut self.entries);
        // Seed the next call's sort; the large boxes go last.
        self.order.clear();
        self.order.extend(self.entries.iter().map(|e| e.index));
        self.order.extend_from_slice(&self.large);
        let entries = &self.entries[..];
        scan_cells::<D, _>(entries, boxes, &mut visit);
        for (k, &l) in self.large.iter().enumerate() {
            let bl = &boxes[l as usize];
            query_box::<D>(entries, bl, origin, inv, |e| {
                if boxes[e.index as usize].overlaps(bl) {
                    report(&mut visit, e.index, l);
                }
            });
            for &m in &self.large[k + 1..] {
                if boxes[m as usize].overlaps(bl) {
                    report(&mut visit, l, m);
                }
            }
        }
    }

    /// The fallback for boxes spread over too many cells: a sweep along the
    /// first axis, sorted by lower bound, with the boxes still open there.
    fn sweep(&mut self, boxes: &[Bounds<D>], mut visit: impl PairVisitor) {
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
                    visit.pair(a.min(j) as usize, a.max(j) as usize);
                }
            }
            active.push(j);
        }
    }
}

/// Insertion sort by key, fast on the nearly sorted order of the previous
/// step; after too many moves, a full sort.
fn sort_nearly_sorted(entries: &mut [Entry]) {
    let budget = 8 * entries.len() + 64;
    let mut moves = 0usize;
    for i in 1..entries.len() {
        let e = entries[i];
        let mut j = i;
        while j > 0 && entries[j - 1].key > e.key {
            entries[j] = entries[j - 1];
            j -= 1;
        }
        entries[j] = e;
        moves += i - j;
        if moves > budget {
            entries.sort_unstable_by_key(|e| (e.key, e.index));
            return;
        }
    }
}

/// Hand the pair of boxes `a` and `b` to `visit`, the smaller index first.
#[inline(always)]
fn report(visit: &mut impl PairVisitor, a: u32, b: u32) {
    visit.pair(a.min(b) as usize, a.max(b) as usize);
}

/// Every pair of entries in the same or in neighbouring cells, once each.
#[inline(always)]
fn scan_cells<const D: usize, V: PairVisitor>(
    entries: &[Entry],
    boxes: &[Bounds<D>],
    visit: &mut V,
) {
    let rows = forward_rows::<D>();
    let mut cursors = vec![0usize; rows.len()];
    let n = entries.len();
    for i in 0..n {
        let e = entries[i];
        let be = &boxes[e.index as usize];
        // This cell (the entries after e) and the next one in its row.
        let last = e.key + 1;
        let mut j = i + 1;
        while j < n && entries[j].key <= last {
            if boxes[entries[j].index as usize].overlaps(be) {
                report(visit, e.index, entries[j].index);
            }
            j += 1;
        }
        // The three cells of each following neighbouring row.
        for (&offset, cursor) in rows.iter().zip(cursors.iter_mut()) {
            let start = e.key.wrapping_add_signed(offset);
            let end = start + 2;
            while *cursor < n && entries[*cursor].key < start {
                *cursor += 1;
            }
            let mut j = *cursor;
            while j < n && entries[j].key <= end {
                if boxes[entries[j].index as usize].overlaps(be) {
                    report(visit, e.index, entries[j].index);
                }
                j += 1;
            }
        }
    }
}

/// Every entry in the cells that a box `b` larger than the cells can reach:
/// lower corners from one cell below `b`'s to the cell of its upper corner.
/// When those rows outnumber the entries, every entry.
fn query_box<const D: usize>(
    entries: &[Entry],
    b: &Bounds<D>,
    origin: Vector<D>,
    inv: f64,
    mut each: impl FnMut(&Entry),
) {
    let limit = max_cell::<D>() as i64;
    let cell = |x: f64, k: usize| floor_i64((x - origin[k]) * inv).clamp(-1, limit) + 1;
    let lo: [i64; D] = std::array::from_fn(|k| (cell(b.lower[k], k) - 1).max(0));
    let hi: [i64; D] = std::array::from_fn(|k| cell(b.upper[k], k));
    let rows: f64 = (1..D).map(|k| (hi[k] - lo[k] + 1) as f64).product();
    if rows > entries.len() as f64 {
        entries.iter().for_each(each);
        return;
    }
    let mut at = lo;
    loop {
        let (start, end) = (
            pack(at),
            pack::<D>({
                let mut c = at;
                c[0] = hi[0];
                c
            }),
        );
        let first = entries.partition_point(|e| e.key < start);
        for e in &entries[first..] {
            if e.key > end {
                break;
            }
            each(e);
        }
        // Next row (axes 1..D), odometer style.
        let mut k = 1;
        loop {
            if k >= D {
                return;
            }
            at[k] += 1;
            if at[k] <= hi[k] {
                break;
            }
            at[k] = lo[k];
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
        let b2 = 1i64 << bits::<2>();
        assert_eq!(forward_rows::<2>(), vec![b2 - 1]);
        let b = 1i64 << bits::<3>();
        let mut want = vec![b - 1, -b + b * b - 1, b * b - 1, b + b * b - 1];
        want.sort_unstable();
        assert_eq!(forward_rows::<3>(), want);
        // Keys order cells with the last axis most significant.
        assert!(pack([5, 1, 2]) < pack([0, 2, 2]));
        assert!(pack([5, 9]) < pack([0, 10]));
    }
}
