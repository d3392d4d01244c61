//! The background grid and the shape functions of the four MPM variants.
//!
//! A [`Grid`] is a uniform Cartesian grid in `D` dimensions. A [`ShapeFunction`]
//! gives, for a material point and its particle domain, the weight `S_ip` and
//! the weight gradient `G_ip` at every grid node `i` of the point's support:
//!
//! * original MPM: linear hats `N_i` at the point;
//! * uGIMP and cpGIMP: the hat averaged over the particle domain (an
//!   axis-aligned box; in 1D `S_ip = (h / 2l) [Phi((x_p + l - x_i)/h) - Phi((x_p - l - x_i)/h)]`,
//!   `G_ip = [N_i(x_p + l) - N_i(x_p - l)] / 2l`, any `l`, also `l > h`);
//! * CPDI: the hats at the corners of the particle domain (a parallelepiped),
//!   `S_ip = mean_c N_i(x_c)`, `G_ip = R^-T g` with `g_k = 2^-D sum_c s_k N_i(x_c)`,
//!   where `x_c = x_p + R s`, `s in {-1, 1}^D` and `R` holds the half-axis vectors.
//!
//! Supports of many points are stored back to back in [`Supports`] (compressed
//! rows, every entry), or, for the tensor-product variants (MPM, uGIMP,
//! cpGIMP), as their per-axis factors in [`FactorSupports`], or, for original
//! MPM, as each point's cell in [`CellSupports`]; the last two form their
//! entries where they are read. All three are read through [`PointSupports`],
//! the same entries bit for bit.
//!
//! [`bisect`] splits the grid's cells into rectangular [`CellBlock`]s, one
//! per part, balanced by a weight per cell (recursive coordinate bisection):
//! the decomposition a distributed run's ranks take their cells from.
//!
//! **Depends on:** `granmpm-math`, `serde`, `thiserror`. Never on the
//! constitutive, connectivity, solver or I/O crates.
//!
//! ```
//! use granmpm_grid::{Grid, ShapeFunction, Supports};
//! use granmpm_math::{Tensor, Vector};
//! let grid = Grid::<1>::new(Vector::new([-0.2]), 0.01, [40]).unwrap();
//! let mut supports = Supports::new();
//! // A uGIMP point of length 1 cm (half-length 0.005) centred at 0.0295.
//! let half_axes = Tensor::new([[0.005]]);
//! ShapeFunction::Ugimp
//!     .push_support(&grid, &Vector::new([0.0295]), &half_axes, &mut supports)
//!     .unwrap();
//! let total: f64 = supports.point(0).iter().map(|e| e.weight).sum();
//! assert!((total - 1.0).abs() < 1e-14);
//! ```

mod cells;
mod cpdi;
mod decomposition;
mod error;
mod factors;
mod gimp;
mod grid;
mod shape;
mod supports;

pub use cells::CellSupports;
pub use decomposition::{bisect, imbalance, CellBlock, DecompositionError};
pub use error::{GridError, SupportError};
pub use factors::{EntryVisitor, FactorSupports, PointSupports};
pub use grid::Grid;
pub use shape::{hat, hat_antiderivative, ShapeFunction, MAX_DOMAIN_CELLS};
pub use supports::{NodeWeight, Supports};
