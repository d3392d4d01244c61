//! The uniform background grid.

use crate::GridError;
use granmpm_math::Vector;
use serde::{Deserialize, Serialize};

/// A uniform Cartesian grid: nodes at `origin + spacing * k` for
/// `k_a = 0..=cells[a]` on each axis `a`.
///
/// Grid nodes are numbered with the first axis fastest:
/// `node = k_0 + (cells[0] + 1) * (k_1 + (cells[1] + 1) * k_2 ...)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GridSpec<D>", into = "GridSpec<D>")]
pub struct Grid<const D: usize> {
    origin: Vector<D>,
    spacing: f64,
    inv_spacing: f64,
    cells: [usize; D],
    strides: [usize; D],
    node_count: usize,
}

/// The serialised form of a grid (its defining fields only).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct GridSpec<const D: usize> {
    origin: Vector<D>,
    spacing: f64,
    #[serde(with = "cells_serde")]
    cells: [usize; D],
}

mod cells_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer, const D: usize>(
        c: &[usize; D],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        c.as_slice().serialize(s)
    }
    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<[usize; D], De::Error> {
        let v = Vec::<usize>::deserialize(d)?;
        let n = v.len();
        v.try_into()
            .map_err(|_| serde::de::Error::custom(format!("expected {D} cell counts, got {n}")))
    }
}

impl<const D: usize> TryFrom<GridSpec<D>> for Grid<D> {
    type Error = GridError;
    fn try_from(s: GridSpec<D>) -> Result<Self, GridError> {
        Grid::new(s.origin, s.spacing, s.cells)
    }
}

impl<const D: usize> From<Grid<D>> for GridSpec<D> {
    fn from(g: Grid<D>) -> Self {
        GridSpec {
            origin: g.origin,
            spacing: g.spacing,
            cells: g.cells,
        }
    }
}

impl<const D: usize> Grid<D> {
    /// A grid with its first node at `origin`, cell size `spacing` and
    /// `cells[a]` cells along axis `a`.
    pub fn new(origin: Vector<D>, spacing: f64, cells: [usize; D]) -> Result<Self, GridError> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(GridError::BadSpacing(spacing));
        }
        for axis in 0..D {
            if !origin[axis].is_finite() {
                return Err(GridError::BadOrigin {
                    axis,
                    value: origin[axis],
                });
            }
            if cells[axis] == 0 {
                return Err(GridError::NoCells { axis });
            }
        }
        let mut magnitude: f64 = 0.0;
        for axis in 0..D {
            let upper = origin[axis] + spacing * cells[axis] as f64;
            magnitude = magnitude.max(origin[axis].abs()).max(upper.abs());
        }
        if !(magnitude.is_finite() && spacing > 1e-9 * magnitude) {
            return Err(GridError::Unresolvable { spacing, magnitude });
        }
        let total: u128 = cells.iter().map(|&c| c as u128 + 1).product();
        if total > u32::MAX as u128 {
            return Err(GridError::TooManyNodes(total));
        }
        let mut strides = [0; D];
        let mut s = 1;
        for axis in 0..D {
            strides[axis] = s;
            s *= cells[axis] + 1;
        }
        Ok(Self {
            origin,
            spacing,
            inv_spacing: 1.0 / spacing,
            cells,
            strides,
            node_count: s,
        })
    }

    /// The position of the first grid node.
    pub fn origin(&self) -> Vector<D> {
        self.origin
    }

    /// The cell size `h`.
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// `1 / h`.
    pub fn inv_spacing(&self) -> f64 {
        self.inv_spacing
    }

    /// Cells along each axis.
    pub fn cells(&self) -> [usize; D] {
        self.cells
    }

    /// Total number of grid nodes.
    pub fn node_count(&self) -> usize {
        self.node_count
    }

    /// The position of the last grid node (the upper corner of the grid).
    pub fn upper(&self) -> Vector<D> {
        Vector::new(std::array::from_fn(|a| {
            self.origin[a] + self.spacing * self.cells[a] as f64
        }))
    }

    /// The flat index of the grid node with per-axis indices `k`, if it exists.
    pub fn node_index(&self, k: [usize; D]) -> Option<usize> {
        let mut n = 0;
        for axis in 0..D {
            if k[axis] > self.cells[axis] {
                return None;
            }
            n += k[axis] * self.strides[axis];
        }
        Some(n)
    }

    /// The per-axis indices of grid node `node`.
    pub fn node_multi_index(&self, node: usize) -> [usize; D] {
        let mut r = node;
        let mut k = [0; D];
        for axis in 0..D {
            k[axis] = r % (self.cells[axis] + 1);
            r /= self.cells[axis] + 1;
        }
        k
    }

    /// The position of grid node `node`.
    pub fn node_position(&self, node: usize) -> Vector<D> {
        let k = self.node_multi_index(node);
        Vector::new(std::array::from_fn(|a| {
            self.origin[a] + self.spacing * k[a] as f64
        }))
    }

    /// The grid nodes on a face: the lower (`upper = false`) or upper face
    /// normal to `axis` (none for an axis beyond the dimension).
    pub fn face_nodes(&self, axis: usize, upper: bool) -> Vec<u32> {
        if axis >= D {
            return Vec::new();
        }
        let k_face = if upper { self.cells[axis] } else { 0 };
        (0..self.node_count)
            .filter(|&n| self.node_multi_index(n)[axis] == k_face)
            .map(|n| n as u32)
            .collect()
    }

    /// Index stride of each axis in the flat numbering.
    pub(crate) fn strides(&self) -> [usize; D] {
        self.strides
    }

    /// Whether `position` lies in the closed box spanned by the grid.
    pub fn contains(&self, position: &Vector<D>) -> bool {
        let up = self.upper();
        (0..D).all(|a| position[a] >= self.origin[a] && position[a] <= up[a])
    }
}
