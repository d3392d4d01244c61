//! The multi-field nodal store: one set of nodal values per (grid node,
//! velocity field) pair in use.

use granmpm_grid::Supports;
use granmpm_math::Vector;

/// Nodal mass, momentum and force per (grid node, velocity field) pair.
///
/// A *slot* is one such pair. Slots are made each step from the supports and
/// the field labels: points are visited grouped by field, and a grid node
/// gets a new slot the first time a point of the current field reaches it.
/// Memory is two arrays the size of the grid plus arrays the size of the
/// slots in use; never nodes x fields.
#[derive(Clone, Debug, Default)]
pub struct NodalFields<const D: usize> {
    /// Slot of every support entry, in the order of [`Supports::entries`].
    pub(crate) entry_slot: Vec<u32>,
    /// Grid node of each slot.
    pub(crate) slot_node: Vec<u32>,
    /// Velocity field of each slot.
    pub(crate) slot_field: Vec<u32>,
    /// Nodal mass `m_if`.
    pub(crate) mass: Vec<f64>,
    /// Nodal momentum `P_if`.
    pub(crate) momentum: Vec<Vector<D>>,
    /// Nodal force `F_if`.
    pub(crate) force: Vec<Vector<D>>,
    // Per grid node: the last field that reached it and that field's slot there.
    last_field: Vec<u32>,
    last_slot: Vec<u32>,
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

    /// Nodal mass of slot `s`.
    pub fn mass(&self, s: usize) -> f64 {
        self.mass[s]
    }

    /// Nodal momentum of slot `s`.
    pub fn momentum(&self, s: usize) -> Vector<D> {
        self.momentum[s]
    }

    /// Bytes held by the store (its allocations).
    pub fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        let u = size_of::<u32>();
        (self.entry_slot.capacity()
            + self.slot_node.capacity()
            + self.slot_field.capacity()
            + self.last_field.capacity()
            + self.last_slot.capacity()
            + self.by_field.capacity()
            + self.field_start.capacity()
            + self.cursor.capacity())
            * u
            + self.mass.capacity() * size_of::<f64>()
            + (self.momentum.capacity() + self.force.capacity()) * size_of::<Vector<D>>()
    }

    /// Make the slots for `supports` (one support per point) and the field
    /// labels `fields` (`field_count` fields), and zero their values.
    pub(crate) fn build(&mut self, node_count: usize, supports: &Supports<D>, fields: &[u32], field_count: usize) {
        let n = fields.len();
        // Counting sort of the points by field; stable, so storage order is kept within a field.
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
        self.cursor.extend_from_slice(&self.field_start[..field_count]);
        for (p, &f) in fields.iter().enumerate() {
            let c = &mut self.cursor[f as usize];
            self.by_field[*c as usize] = p as u32;
            *c += 1;
        }
        self.last_field.clear();
        self.last_field.resize(node_count, u32::MAX);
        self.last_slot.clear();
        self.last_slot.resize(node_count, 0);
        self.entry_slot.clear();
        self.entry_slot.resize(supports.entries().len(), 0);
        self.slot_node.clear();
        self.slot_field.clear();
        let entries = supports.entries();
        for f in 0..field_count {
            let (lo, hi) = (self.field_start[f] as usize, self.field_start[f + 1] as usize);
            for k in lo..hi {
                let p = self.by_field[k] as usize;
                for e in supports.range(p) {
                    let node = entries[e].node as usize;
                    if self.last_field[node] != f as u32 {
                        self.last_field[node] = f as u32;
                        self.last_slot[node] = self.slot_node.len() as u32;
                        self.slot_node.push(node as u32);
                        self.slot_field.push(f as u32);
                    }
                    self.entry_slot[e] = self.last_slot[node];
                }
            }
        }
        let slots = self.slot_node.len();
        self.mass.clear();
        self.mass.resize(slots, 0.0);
        self.momentum.clear();
        self.momentum.resize(slots, Vector::zeros());
        self.force.clear();
        self.force.resize(slots, Vector::zeros());
    }
}
