//! The multi-field nodal store: one set of nodal values per (grid node,
//! velocity field) pair in use.

use crate::support_store::{with_chunks, Chunks, SupportStore};
use granmpm_grid::{NodeWeight, PointSupports};
use granmpm_math::Vector;
use rayon::prelude::*;

/// The values of one (grid node, velocity field) pair, side by side in memory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct NodalValues<const D: usize> {
    /// Nodal mass `m_if`.
    pub(crate) mass: f64,
    /// Nodal momentum `P_if`.
    pub(crate) momentum: Vector<D>,
    /// Nodal force `F_if`.
    pub(crate) force: Vector<D>,
    /// `1 / m_if` where the mass is above the gather's threshold, NaN
    /// elsewhere: set before each gather ([`NodalFields::prepare_inverse_mass`]).
    pub(crate) inverse_mass: f64,
}

/// Nodal mass, momentum and force per (grid node, velocity field) pair.
///
/// A *slot* is one such pair. Slots are made each step from the supports and
/// the field labels: points are visited grouped by field, and a grid node
/// gets a new slot the first time a point of the current field reaches it.
/// With a single field the slot of a grid node is the node itself. Memory is
/// two arrays the size of the grid plus arrays the size of the slots in use;
/// never nodes x fields.
#[derive(Clone, Debug, Default)]
pub struct NodalFields<const D: usize> {
    /// Slot of every support entry, in the order of [`Supports::entries`]:
    /// made for several fields, or when the build is asked to list them
    /// (the implicit step's system); empty otherwise, the slot of an entry
    /// then being its grid node ([`NodalFields::entry_slots`]).
    pub(crate) entry_slot: Vec<u32>,
    listed: bool,
    /// Grid node of each slot.
    pub(crate) slot_node: Vec<u32>,
    /// Velocity field of each slot.
    pub(crate) slot_field: Vec<u32>,
    /// Nodal mass, momentum and force of each slot.
    pub(crate) values: Vec<NodalValues<D>>,
    /// Per chunk of points (of the chunk size the last build was given):
    /// the least slot its entries reach and one past the greatest; made only
    /// for a build on the pool (empty otherwise).
    pub(crate) chunk_slots: Vec<(u32, u32)>,
    // Per grid node: the mark of the last field that reached it and that
    // field's slot there, side by side (one cache line per visit).
    last: Vec<LastField>,
    epoch: u64,
    // Points grouped by field (counting sort, stable).
    by_field: Vec<u32>,
    field_start: Vec<u32>,
    cursor: Vec<u32>,
}

impl<const D: usize> NodalFields<D> {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of (grid node, velocity field) pairs in use.
    pub fn slot_count(&self) -> usize {
        self.slot_node.len()
    }

    /// The grid node and velocity field of slot `s`.
    pub fn slot(&self, s: usize) -> (usize, u32) {
        (self.slot_node[s] as usize, self.slot_field[s])
    }

    /// The slot of each support entry, as the hot loops read it.
    #[inline]
    pub(crate) fn entry_slots(&self) -> EntrySlots<'_> {
        EntrySlots {
            listed: self.listed.then_some(&self.entry_slot[..]),
        }
    }

    /// [`NodalFields::entry_slots`] beside the values to scatter to and
    /// [`NodalFields::chunk_slots`].
    #[inline]
    pub(crate) fn scatter_parts(
        &mut self,
    ) -> (EntrySlots<'_>, &mut [NodalValues<D>], &[(u32, u32)]) {
        let slots = EntrySlots {
            listed: self.listed.then_some(&self.entry_slot[..]),
        };
        (slots, &mut self.values, &self.chunk_slots)
    }

    /// Nodal mass `m_if` of slot `s`.
    pub fn mass(&self, s: usize) -> f64 {
        self.values[s].mass
    }

    /// Nodal momentum `P_if` of slot `s`.
    pub fn momentum(&self, s: usize) -> Vector<D> {
        self.values[s].momentum
    }

    /// Nodal force `F_if` of slot `s`.
    pub fn force(&self, s: usize) -> Vector<D> {
        self.values[s].force
    }

    /// Bytes held by the store (its allocations).
    pub fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        let u = size_of::<u32>();
        (self.entry_slot.capacity()
            + self.slot_node.capacity()
            + self.slot_field.capacity()
            + 4 * self.last.capacity()
            + self.by_field.capacity()
            + self.field_start.capacity()
            + self.cursor.capacity()
            + 2 * self.chunk_slots.capacity())
            * u
            + self.values.capacity() * size_of::<NodalValues<D>>()
    }

    /// Make the slots for `supports` (one support per point) and the field
    /// labels `fields` (`field_count` fields), zero their values, and bound
    /// the slots of each chunk of `chunk` points ([`NodalFields::chunk_slots`]).
    /// With `pool`, the parts that are each point's own run on the rayon
    /// pool; the slots are the same either way. With one field the slot of
    /// an entry is its grid node, listed in [`NodalFields::entry_slot`] only
    /// with `list`, and the chunks' bounds are `chunk_nodes`, the supports'
    /// node bounds per chunk (made with them).
    pub(crate) fn build(
        &mut self,
        node_count: usize,
        (supports, chunk_nodes): (&SupportStore<D>, &[(u32, u32)]),
        (fields, field_count): (&[u32], usize),
        (pool, list): (bool, bool),
    ) -> Result<(), crate::SolverError> {
        use crate::memory::try_resize;
        self.entry_slot.clear();
        self.slot_node.clear();
        self.slot_field.clear();
        self.listed = list || field_count > 1;
        if field_count <= 1 {
            // One field: the slot of a grid node is the node itself.
            if list {
                try_resize(
                    &mut self.entry_slot,
                    supports.entry_count(),
                    0,
                    "slots of the supports",
                )?;
                with_chunks!(supports, |chunks| entry_nodes(
                    chunks,
                    &mut self.entry_slot,
                    pool
                ));
            }
            crate::memory::try_room(&mut self.slot_node, node_count, "nodal slots")?;
            self.slot_node.extend(0..node_count as u32);
            try_resize(&mut self.slot_field, node_count, 0, "nodal slots' fields")?;
        } else {
            try_resize(
                &mut self.entry_slot,
                supports.entry_count(),
                0,
                "slots of the supports",
            )?;
            with_chunks!(supports, |chunks| self.build_fields(
                node_count,
                chunks,
                fields,
                field_count
            ))?;
        }
        self.values.clear();
        let slots = self.slot_node.len();
        try_resize(
            &mut self.values,
            slots,
            NodalValues::default(),
            "nodal values",
        )?;
        self.chunk_slots.clear();
        if pool && field_count <= 1 {
            self.chunk_slots.extend_from_slice(chunk_nodes);
        } else if pool {
            with_chunks!(supports, |chunks| self.bound_chunks(chunks));
        }
        Ok(())
    }

    /// Each slot's [`NodalValues::inverse_mass`] from its current mass:
    /// `1 / m_if` where `m_if > threshold` (never NaN there), NaN elsewhere;
    /// one division a slot rather than one a support entry in the gather,
    /// the same numbers. With `pool`, on the rayon pool.
    pub(crate) fn prepare_inverse_mass(&mut self, threshold: f64, pool: bool) {
        let inverse = |v: &mut NodalValues<D>| {
            v.inverse_mass = if crate::transfer::is_heavy(v.mass, threshold) {
                1.0 / v.mass
            } else {
                f64::NAN
            };
        };
        if pool {
            self.values.par_iter_mut().for_each(inverse);
        } else {
            self.values.iter_mut().for_each(inverse);
        }
    }

    /// [`NodalFields::chunk_slots`] for the chunks of `supports`, on the
    /// pool, from the listed slots of the entries visited (several fields;
    /// a product of zero weight and gradient in the factors layout has a
    /// number but no slot, and is left out).
    fn bound_chunks<S: PointSupports<D> + Sync>(&mut self, supports: Chunks<'_, D, S>) {
        let entry_slot = &self.entry_slot;
        let bounds = |c: usize| {
            let mut bounds = (u32::MAX, 0);
            let (base, store) = supports.chunk(c);
            for p in 0..store.point_count() {
                store.visit_from(p, base, &mut |e, _: &NodeWeight<D>| {
                    let s = entry_slot[e];
                    bounds = (bounds.0.min(s), bounds.1.max(s + 1));
                });
            }
            bounds
        };
        self.chunk_slots
            .par_extend((0..supports.count()).into_par_iter().map(bounds));
    }

    /// Several fields: visit the points grouped by field; a grid node gets a
    /// new slot the first time a point of the current field reaches it.
    /// When every field's points are contiguous in storage order (a cloud of
    /// one point per field, a few separate bodies) the storage order is
    /// already grouped, and the points are visited in it.
    fn build_fields<S: PointSupports<D>>(
        &mut self,
        node_count: usize,
        supports: Chunks<'_, D, S>,
        fields: &[u32],
        field_count: usize,
    ) -> Result<(), crate::SolverError> {
        // `last[node].mark` holds `epoch + field` of the last field that
        // reached the node; the epoch grows by the field count every build,
        // so stale marks never match and the array is never cleared.
        if self.last.len() != node_count || self.epoch.checked_add(2 * field_count as u64).is_none()
        {
            self.last.clear();
            let unmarked = LastField {
                mark: u64::MAX,
                slot: 0,
            };
            crate::memory::try_resize(&mut self.last, node_count, unmarked, "fields' node marks")?;
            self.epoch = 0;
        }
        let mut slots = Slots {
            epoch: self.epoch,
            last: &mut self.last,
            slot_node: &mut self.slot_node,
            slot_field: &mut self.slot_field,
            entry_slot: &mut self.entry_slot,
        };
        if fields.windows(2).all(|w| w[0] <= w[1]) {
            for (p, &f) in fields.iter().enumerate() {
                let alone = (p == 0 || fields[p - 1] != f) && fields.get(p + 1) != Some(&f);
                if alone {
                    slots.visit_alone(&supports, p, f);
                } else {
                    slots.visit(&supports, p, f);
                }
            }
        } else {
            // Counting sort of the points by field; stable, so storage order
            // is kept within a field.
            let n = fields.len();
            self.field_start.clear();
            self.field_start.resize(field_count + 1, 0);
            for &f in fields {
                self.field_start[f as usize + 1] += 1;
            }
            for f in 0..field_count {
                self.field_start[f + 1] += self.field_start[f];
            }
            self.by_field.clear();
            self.by_field.resize(n, 0);
            self.cursor.clear();
            self.cursor
                .extend_from_slice(&self.field_start[..field_count]);
            for (p, &f) in fields.iter().enumerate() {
                let c = &mut self.cursor[f as usize];
                self.by_field[*c as usize] = p as u32;
                *c += 1;
            }
            for f in 0..field_count {
                let (lo, hi) = (
                    self.field_start[f] as usize,
                    self.field_start[f + 1] as usize,
                );
                for &p in &self.by_field[lo..hi] {
                    slots.visit(&supports, p as usize, f as u32);
                }
            }
        }
        self.epoch += field_count as u64;
        Ok(())
    }
}

/// The slot of each support entry: listed, or (one field) the entry's grid
/// node. `Copy`, to be handed to the threads of a phase.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EntrySlots<'a> {
    listed: Option<&'a [u32]>,
}

impl EntrySlots<'_> {
    /// The slot of entry `e`, which is `w`.
    #[inline(always)]
    pub(crate) fn of<const D: usize>(self, e: usize, w: &NodeWeight<D>) -> usize {
        match self.listed {
            Some(slots) => slots[e] as usize,
            None => w.node as usize,
        }
    }
}

/// The last field that reached a grid node during a build, and its slot there.
#[derive(Clone, Copy, Debug)]
struct LastField {
    mark: u64,
    slot: u32,
}

/// The slot-making state of [`NodalFields::build_fields`], borrowed from it.
struct Slots<'a> {
    epoch: u64,
    last: &'a mut [LastField],
    slot_node: &'a mut Vec<u32>,
    slot_field: &'a mut Vec<u32>,
    entry_slot: &'a mut [u32],
}

impl Slots<'_> {
    /// [`Slots::visit`] for a point that is a field of its own: each of its
    /// support entries (distinct grid nodes) is a new slot.
    #[inline(always)]
    fn visit_alone<const D: usize, S: PointSupports<D>>(
        &mut self,
        supports: &Chunks<'_, D, S>,
        p: usize,
        f: u32,
    ) {
        supports.visit(p, &mut |e, w: &NodeWeight<D>| {
            self.entry_slot[e] = self.slot_node.len() as u32;
            self.slot_node.push(w.node);
            self.slot_field.push(f);
        });
    }

    /// Give each support entry of point `p`, of field `f`, its slot: the
    /// slot of `f` at the entry's node, made if `f` has none there yet
    /// (every point of `f` is visited before any point of a later field).
    #[inline(always)]
    fn visit<const D: usize, S: PointSupports<D>>(
        &mut self,
        supports: &Chunks<'_, D, S>,
        p: usize,
        f: u32,
    ) {
        let mark = self.epoch + f as u64;
        supports.visit(p, &mut |e, w: &NodeWeight<D>| {
            let node = w.node as usize;
            let last = &mut self.last[node];
            if last.mark != mark {
                *last = LastField {
                    mark,
                    slot: self.slot_node.len() as u32,
                };
                self.slot_node.push(node as u32);
                self.slot_field.push(f);
            }
            self.entry_slot[e] = last.slot;
        });
    }
}

/// `out[e]` = the grid node of entry `e`, every entry of `supports`, chunk
/// by chunk; with `pool`, on the rayon pool.
fn entry_nodes<const D: usize, S: PointSupports<D> + Sync>(
    supports: Chunks<'_, D, S>,
    out: &mut [u32],
    pool: bool,
) {
    let mut pieces = Vec::with_capacity(supports.count());
    let mut rest = out;
    for c in 0..supports.count() {
        let (piece, tail) = std::mem::take(&mut rest).split_at_mut(supports.chunk_range(c).len());
        pieces.push((c, piece));
        rest = tail;
    }
    let fill = |(c, out): (usize, &mut [u32])| {
        // The store numbers its entries from 0, as `out` is cut.
        let (_, store) = supports.chunk(c);
        for p in 0..store.point_count() {
            store.visit(p, &mut |e, w: &NodeWeight<D>| out[e] = w.node);
        }
    };
    if pool {
        pieces.into_par_iter().for_each(fill);
    } else {
        pieces.into_iter().for_each(fill);
    }
}
