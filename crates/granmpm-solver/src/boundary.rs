//! The grid's boundary conditions on the nodal fields: fixed axes of grid
//! nodes and frictional walls, applied to every velocity field's slots.

use crate::nodal::NodalFields;
use crate::walls::{Wall, WallIndex};
use crate::SolverError;

/// Walls are contact of the explicit step; the implicit integrators refuse them.
pub(crate) const IMPLICIT_WALLS: SolverError = SolverError::NotImplicit {
    what: "walls",
    instead: "fix the grid nodes instead",
};

/// Fixed axes per grid node and the walls, with the index that finds a
/// node's walls: what the grid update (and the implicit step's free dofs)
/// read of the boundary. Checkpointed as its masks and walls.
#[derive(Clone, Debug)]
pub(crate) struct Boundary {
    /// Bit mask of fixed axes per grid node (bit k: axis k fixed).
    pub(crate) fixed: Vec<u8>,
    /// Whether any node has a fixed axis.
    has_fixed: bool,
    /// The frictional walls.
    pub(crate) walls: Vec<Wall>,
    /// Per grid node, the walls at it.
    wall_index: WallIndex,
}

impl Boundary {
    /// The boundary of a grid of `node_count` nodes with these masks and
    /// walls, checked: one mask per node, every wall's normal along one of
    /// the `D` axes, its friction `>= 0` and its nodes in the grid.
    pub(crate) fn new<const D: usize>(
        node_count: usize,
        fixed: Vec<u8>,
        walls: Vec<Wall>,
    ) -> Result<Self, SolverError> {
        if fixed.len() != node_count {
            return Err(SolverError::FixedMask {
                len: fixed.len(),
                nodes: node_count,
            });
        }
        for w in &walls {
            check_wall::<D>(node_count, &w.nodes, w.axis, w.friction)?;
        }
        Ok(Self {
            has_fixed: fixed.iter().any(|&m| m != 0),
            wall_index: WallIndex::new(node_count, &walls),
            fixed,
            walls,
        })
    }

    /// Fix the given axes of grid node `node`.
    pub(crate) fn fix_node<const D: usize>(
        &mut self,
        node: usize,
        axes: [bool; D],
    ) -> Result<(), SolverError> {
        let count = self.fixed.len();
        let mask = self
            .fixed
            .get_mut(node)
            .ok_or(SolverError::NoSuchNode { node, count })?;
        for (k, &on) in axes.iter().enumerate() {
            if on {
                *mask |= 1 << k;
            }
        }
        // Bits are only ever added, so this is the same as scanning every node.
        self.has_fixed |= *mask != 0;
        Ok(())
    }

    /// Add a wall, checked as in [`Boundary::new`].
    pub(crate) fn add_wall<const D: usize>(&mut self, wall: Wall) -> Result<(), SolverError> {
        let count = self.fixed.len();
        check_wall::<D>(count, &wall.nodes, wall.axis, wall.friction)?;
        self.walls.push(wall);
        self.wall_index = WallIndex::new(count, &self.walls);
        Ok(())
    }

    /// Whether anything holds the grid: a fixed axis or a wall.
    pub(crate) fn acts(&self) -> bool {
        self.has_fixed || !self.walls.is_empty()
    }

    /// `P_if = 0` (with `force`, `F_if = 0` too) along the fixed axes of
    /// every slot, then every wall's contact on the slots at its nodes (with
    /// `force`, the nodal force takes the change over the step, `dt`, too).
    pub(crate) fn apply<const D: usize>(&self, nodal: &mut NodalFields<D>, dt: f64, force: bool) {
        if self.has_fixed {
            for (v, &node) in nodal.values.iter_mut().zip(&nodal.slot_node) {
                let mask = self.fixed[node as usize];
                for k in 0..D {
                    if mask >> k & 1 == 1 {
                        v.momentum[k] = 0.0;
                        if force {
                            v.force[k] = 0.0;
                        }
                    }
                }
            }
        }
        if self.wall_index.is_empty() {
            return;
        }
        let inv_dt = 1.0 / dt;
        for (v, &node) in nodal.values.iter_mut().zip(&nodal.slot_node) {
            for &w in self.wall_index.at(node as usize) {
                let p = self.walls[w as usize].contact(&v.momentum);
                if force {
                    v.force += (p - v.momentum) * inv_dt;
                }
                v.momentum = p;
            }
        }
    }
}

/// A wall's normal is along one of the `D` axes, its friction is `>= 0` (or
/// infinite) and its nodes are among the grid's `node_count`.
fn check_wall<const D: usize>(
    node_count: usize,
    nodes: &[u32],
    axis: usize,
    friction: f64,
) -> Result<(), SolverError> {
    if axis >= D {
        return Err(SolverError::Unsupported(
            "a wall normal to an axis beyond the dimension",
        ));
    }
    if friction.is_nan() || friction < 0.0 {
        return Err(SolverError::BadFriction(friction));
    }
    if let Some(&node) = nodes.iter().find(|&&n| n as usize >= node_count) {
        return Err(SolverError::NoSuchNode {
            node: node as usize,
            count: node_count,
        });
    }
    Ok(())
}
