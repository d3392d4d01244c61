//! The uniform background grid.

use crate::GridError;
use granmpm_math::Vector;
use serde::{Deserialize, Serialize};

/// A uniform Cartesian grid: nodes at `origin + spacing * k` for
/// `k_a = 0..=cells[a]` on each axis `a`, or `k_a = 0..cells[a]` on a
/// periodic axis, where node `cells[a]` is node 0 again and the grid's
/// length `L_a = cells[a] h` is the period.
///
/// Grid nodes are numbered with the first axis fastest:
/// `node = k_0 + n_0 * (k_1 + n_1 * k_2 ...)`, `n_a` the nodes along axis
/// `a` ([`Grid::nodes_along`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GridSpec<D>", into = "GridSpec<D>")]
pub struct Grid<const D: usize> {
    origin: Vector<D>,
    spacing: f64,
    inv_spacing: f64,
    cells: [usize; D],
    periodic: [bool; D],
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
    /// The periodic axes (empty: none).
    #[serde(default)]
    periodic: Vec<bool>,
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
        let grid = Grid::new(s.origin, s.spacing, s.cells)?;
        if s.periodic.is_empty() {
            return Ok(grid);
        }
        let given = s.periodic.len();
        let periodic: [bool; D] = s.periodic.try_into().map_err(|_| GridError::PeriodicAxes {
            given,
            dimension: D,
        })?;
        grid.with_periodic(periodic)
    }
}

impl<const D: usize> From<Grid<D>> for GridSpec<D> {
    fn from(g: Grid<D>) -> Self {
        GridSpec {
            origin: g.origin,
            spacing: g.spacing,
            cells: g.cells,
            periodic: if g.periodic.iter().any(|&p| p) {
                g.periodic.to_vec()
            } else {
                Vec::new()
            },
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
        Self::numbered(origin, spacing, cells, [false; D])
    }

    /// The grid with its node numbering for the `periodic` axes.
    fn numbered(
        origin: Vector<D>,
        spacing: f64,
        cells: [usize; D],
        periodic: [bool; D],
    ) -> Result<Self, GridError> {
        let along = |a: usize| cells[a] + usize::from(!periodic[a]);
        let total: u128 = (0..D).map(|a| along(a) as u128).product();
        if total > u32::MAX as u128 {
            return Err(GridError::TooManyNodes(total));
        }
        let mut strides = [0; D];
        let mut s = 1;
        for axis in 0..D {
            strides[axis] = s;
            s *= along(axis);
        }
        Ok(Self {
            origin,
            spacing,
            inv_spacing: 1.0 / spacing,
            cells,
            periodic,
            strides,
            node_count: s,
        })
    }

    /// The same grid with the `periodic` axes periodic (each needs at least
    /// two cells): the nodes are renumbered, the last layer of nodes along a
    /// periodic axis being the first.
    pub fn with_periodic(self, periodic: [bool; D]) -> Result<Self, GridError> {
        if let Some(axis) = (0..D).find(|&a| periodic[a] && self.cells[a] < 2) {
            return Err(GridError::PeriodTooShort {
                axis,
                cells: self.cells[axis],
            });
        }
        Self::numbered(self.origin, self.spacing, self.cells, periodic)
    }

    /// Whether axis `axis` is periodic.
    pub fn is_periodic(&self, axis: usize) -> bool {
        self.periodic.get(axis).copied().unwrap_or(false)
    }

    /// The periodic axes.
    pub fn periodic(&self) -> [bool; D] {
        self.periodic
    }

    /// The period `L_a = cells[a] h` of a periodic axis.
    pub fn period(&self, axis: usize) -> Option<f64> {
        self.is_periodic(axis)
            .then(|| self.spacing * self.cells[axis] as f64)
    }

    /// The nodes along axis `axis`: `cells + 1`, or `cells` if it is periodic.
    pub fn nodes_along(&self, axis: usize) -> usize {
        self.cells[axis] + usize::from(!self.periodic[axis])
    }

    /// The node index along `axis` of the (possibly unwrapped) index `k`:
    /// `k` itself if it is a node, `k mod cells` along a periodic axis,
    /// none beyond the ends of any other.
    #[inline]
    pub fn wrap_index(&self, axis: usize, k: i64) -> Option<usize> {
        if self.periodic[axis] {
            Some(k.rem_euclid(self.cells[axis] as i64) as usize)
        } else if k >= 0 && k as u64 <= self.cells[axis] as u64 {
            Some(k as usize)
        } else {
            None
        }
    }

    /// Bring `x` into `[origin_a, origin_a + L_a)` along every periodic
    /// axis: by one period when that is enough (a step moves a point less
    /// than a cell), else by the whole periods it is out (`rem_euclid`, a
    /// set-up's centre given several periods out); a position already there
    /// is left untouched, bit for bit.
    #[inline]
    pub fn wrap_position(&self, x: &mut Vector<D>) {
        for a in 0..D {
            if self.periodic[a] {
                let (lower, l) = (self.origin[a], self.spacing * self.cells[a] as f64);
                if x[a] < lower {
                    x[a] += l;
                } else if x[a] >= lower + l {
                    x[a] -= l;
                }
                if !(x[a] >= lower && x[a] < lower + l) && x[a].is_finite() {
                    let r = lower + (x[a] - lower).rem_euclid(l);
                    // The remainder of a value just below a period is the
                    // period itself, rounded: that is the lower end.
                    x[a] = if r < lower + l { r } else { lower };
                }
            }
        }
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
            if k[axis] >= self.nodes_along(axis) {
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
            k[axis] = r % self.nodes_along(axis);
            r /= self.nodes_along(axis);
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
    /// normal to `axis` (none for an axis beyond the dimension, or a
    /// periodic one, which has no face).
    pub fn face_nodes(&self, axis: usize, upper: bool) -> Vec<u32> {
        if axis >= D || self.periodic[axis] {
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
