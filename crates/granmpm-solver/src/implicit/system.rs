//! The global tangent system of an implicit step: its sparsity pattern over
//! the (grid node, velocity field) slots, its assembly, and its solution by
//! faer's sparse Cholesky when the tangent is symmetric positive definite
//! and its sparse LU otherwise, the symbolic factorisations reused while the
//! pattern holds.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::linalg::solvers::Solve;
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Par, Side};

/// Why the linear solve failed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SolveFailure {
    /// faer could not factorise the matrix (structurally singular, or out of memory).
    Factorisation(String),
    /// The solution is not finite (a numerically singular matrix).
    NonFinite,
}

/// The tangent `K` of one step, `D` degrees of freedom per slot (dof
/// `slot * D + axis`), stored column by column (compressed sparse columns).
///
/// Slots `i` and `j` are coupled when a material point's support holds
/// both; the blocks of the coupled pairs are stored whole (`D x D`), so
/// the column of dof `(j, b)` holds rows `(i, a)` for every neighbour `i` of
/// `j` (sorted) and every axis `a`. Slots of different velocity fields are
/// never coupled: each field is its own system.
#[derive(Clone, Debug, Default)]
pub(crate) struct TangentSystem {
    dim: usize,
    /// Neighbours of each slot (itself included), sorted: `nbr[nbr_start[j]..nbr_start[j + 1]]`.
    nbr_start: Vec<usize>,
    nbr: Vec<u32>,
    /// The dof-level pattern handed to faer.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// The values, in the order of `row_idx`.
    pub(crate) values: Vec<f64>,
    symbolic: Option<SymbolicLu<usize>>,
    symbolic_llt: Option<std::sync::Arc<SymbolicCholesky<usize>>>,
    /// The Cholesky factor's values.
    llt_values: Vec<f64>,
    /// A Cholesky factorisation failed on this pattern (the tangent is not
    /// positive definite): LU until the pattern changes.
    llt_failed: bool,
    /// The pattern the symbolic factorisations were made for.
    symbolic_pattern: (Vec<usize>, Vec<usize>),
    /// Symbolic factorisations made (the others were reused), LU and Cholesky.
    pub(crate) symbolic_count: u64,
    /// Numeric factorisations made, LU and Cholesky.
    pub(crate) numeric_count: u64,
    /// Of them, Cholesky factorisations.
    pub(crate) cholesky_count: u64,
    /// Multiplications and subtractions of a numeric Cholesky factorisation
    /// of the current pattern (AMD's count for its ordering).
    pattern_flops: f64,
    /// Their sum over the Cholesky factorisations made.
    pub(crate) cholesky_flops: f64,
    // Scratch of the pattern build.
    incidence_start: Vec<usize>,
    incidence: Vec<u32>,
    mark: Vec<u32>,
}

impl TangentSystem {
    /// Make the pattern for `slots` slots, `dim` dofs each, from the slots
    /// of each point's support (`entry_slot[offsets[p]..offsets[p + 1]]`).
    pub(crate) fn build_pattern(
        &mut self,
        dim: usize,
        slots: usize,
        offsets: &[usize],
        entry_slot: &[u32],
    ) {
        self.dim = dim;
        let points = offsets.len().saturating_sub(1);
        // Slot -> points incidence (compressed rows).
        self.incidence_start.clear();
        self.incidence_start.resize(slots + 1, 0);
        for &s in entry_slot {
            self.incidence_start[s as usize + 1] += 1;
        }
        for s in 0..slots {
            self.incidence_start[s + 1] += self.incidence_start[s];
        }
        self.incidence.clear();
        self.incidence.resize(entry_slot.len(), 0);
        let mut cursor = self.incidence_start[..slots].to_vec();
        for p in 0..points {
            for &s in &entry_slot[offsets[p]..offsets[p + 1]] {
                self.incidence[cursor[s as usize]] = p as u32;
                cursor[s as usize] += 1;
            }
        }
        // Neighbours of each slot: the slots of the points that reach it.
        self.mark.clear();
        self.mark.resize(slots, u32::MAX);
        self.nbr_start.clear();
        self.nbr.clear();
        self.nbr_start.push(0);
        for j in 0..slots {
            let start = self.nbr.len();
            // Every slot holds its diagonal, also one no point reaches
            // (an identity row then).
            self.mark[j] = j as u32;
            self.nbr.push(j as u32);
            for &p in &self.incidence[self.incidence_start[j]..self.incidence_start[j + 1]] {
                let p = p as usize;
                for &i in &entry_slot[offsets[p]..offsets[p + 1]] {
                    if self.mark[i as usize] != j as u32 {
                        self.mark[i as usize] = j as u32;
                        self.nbr.push(i);
                    }
                }
            }
            self.nbr[start..].sort_unstable();
            self.nbr_start.push(self.nbr.len());
        }
        // The dof-level pattern: column (j, b) holds (i, a) for i in nbr(j), a < dim.
        self.col_ptr.clear();
        self.row_idx.clear();
        self.col_ptr.push(0);
        for j in 0..slots {
            let nbrs = &self.nbr[self.nbr_start[j]..self.nbr_start[j + 1]];
            for _b in 0..dim {
                for &i in nbrs {
                    for a in 0..dim {
                        self.row_idx.push(i as usize * dim + a);
                    }
                }
                self.col_ptr.push(self.row_idx.len());
            }
        }
        self.values.clear();
        self.values.resize(self.row_idx.len(), 0.0);
    }

    /// Number of degrees of freedom.
    pub(crate) fn dofs(&self) -> usize {
        self.col_ptr.len() - 1
    }

    /// Stored entries.
    pub(crate) fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    /// Bytes held (pattern, values, scratch, and the Cholesky factor's
    /// values, kept for the next factorisation; not faer's symbolic
    /// structures, nor its LU, freed after each solve).
    pub(crate) fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.nbr_start.capacity()
            + self.col_ptr.capacity()
            + self.row_idx.capacity()
            + self.incidence_start.capacity()
            + self.symbolic_pattern.0.capacity()
            + self.symbolic_pattern.1.capacity())
            * size_of::<usize>()
            + (self.nbr.capacity() + self.incidence.capacity() + self.mark.capacity())
                * size_of::<u32>()
            + (self.values.capacity() + self.llt_values.capacity()) * size_of::<f64>()
    }

    /// Zero the values.
    pub(crate) fn clear_values(&mut self) {
        self.values.iter_mut().for_each(|v| *v = 0.0);
    }

    /// Where the block of rows `i` and columns `j` starts: entry `(i, a), (j,
    /// b)` is at `start + b * dim * n_j + a`, with `n_j` the neighbours of
    /// `j` ([`TangentSystem::block_stride`]). `None` if `i` and `j` are not
    /// coupled.
    #[inline]
    pub(crate) fn block(&self, i: u32, j: u32) -> Option<usize> {
        let (lo, hi) = (self.nbr_start[j as usize], self.nbr_start[j as usize + 1]);
        let k = self.nbr[lo..hi].binary_search(&i).ok()?;
        Some(self.dim * self.dim * lo + k * self.dim)
    }

    /// `dim * n_j`: the distance between the columns `(j, b)` and `(j, b + 1)`.
    #[inline]
    pub(crate) fn block_stride(&self, j: u32) -> usize {
        let j = j as usize;
        self.dim * (self.nbr_start[j + 1] - self.nbr_start[j])
    }

    /// The diagonal entry of dof `(s, a)`.
    #[inline]
    pub(crate) fn diagonal(&self, s: u32, a: usize) -> usize {
        let start = self.block(s, s).expect("a slot is its own neighbour");
        start + a * self.block_stride(s) + a
    }

    /// faer's approximate minimum degree ordering of `K`'s pattern (forward:
    /// new to old; inverse), and the multiplications and subtractions of
    /// the Cholesky factorisation in that order.
    fn minimum_degree(
        &self,
        pattern: SymbolicSparseColMatRef<'_, usize>,
    ) -> Result<(Vec<usize>, Vec<usize>, f64), SolveFailure> {
        let n = self.dofs();
        let (mut fwd, mut inv) = (vec![0; n], vec![0; n]);
        let mut buffer = MemBuffer::try_new(amd::order_maybe_unsorted_scratch::<usize>(
            n,
            self.row_idx.len(),
        ))
        .map_err(|e| SolveFailure::Factorisation(format!("{e:?}")))?;
        let flops = amd::order_maybe_unsorted(
            &mut fwd,
            &mut inv,
            pattern,
            amd::Control::default(),
            MemStack::new(&mut buffer),
        )
        .map_err(|e| SolveFailure::Factorisation(format!("{e:?}")))?;
        Ok((fwd, inv, flops.n_mult_subs_ldl))
    }

    /// Whether `K` is symmetric: every entry within `1e-12` of the largest
    /// of its transpose's (the pattern is symmetric by construction; a
    /// symmetric tangent assembled in two orders differs by round-off, far
    /// below this, and a non-symmetric one, such as the Jaumann rate's
    /// rotation of a stressed point or a plastic model's finite
    /// differences, far above it).
    pub(crate) fn is_symmetric(&self) -> bool {
        let largest = self.values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let tolerance = 1e-12 * largest;
        let d = self.dim;
        let slots = self.nbr_start.len().saturating_sub(1);
        for j in 0..slots as u32 {
            let stride_j = self.block_stride(j);
            for &i in &self.nbr[self.nbr_start[j as usize]..self.nbr_start[j as usize + 1]] {
                if i < j {
                    continue;
                }
                let (Some(ij), Some(ji)) = (self.block(i, j), self.block(j, i)) else {
                    return false;
                };
                let stride_i = self.block_stride(i);
                for a in 0..d {
                    for b in 0..d {
                        let k_ij = self.values[ij + b * stride_j + a];
                        let k_ji = self.values[ji + a * stride_i + b];
                        if (k_ij - k_ji).abs() > tolerance {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }

    /// Solve `K x = rhs` in place: by Cholesky (`K = L L^T`, faer's AMD
    /// ordering) when `K` is symmetric and positive definite, by LU
    /// (partial pivoting, COLAMD ordering) otherwise. The symbolic
    /// factorisations are reused while the pattern is the one they were
    /// made for.
    pub(crate) fn solve(&mut self, rhs: &mut [f64]) -> Result<(), SolveFailure> {
        let n = self.dofs();
        let pattern =
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        let same =
            self.symbolic_pattern.0 == self.col_ptr && self.symbolic_pattern.1 == self.row_idx;
        if !same {
            self.symbolic = None;
            self.symbolic_llt = None;
            self.llt_failed = false;
            self.symbolic_pattern = (self.col_ptr.clone(), self.row_idx.clone());
        }
        let factorised = |e: &dyn std::fmt::Debug| SolveFailure::Factorisation(format!("{e:?}"));
        let matrix = SparseColMatRef::new(pattern, &self.values);
        let rhs_mat = faer::MatMut::from_column_major_slice_mut(rhs, n, 1);
        let mut solved = false;
        if !self.llt_failed && self.is_symmetric() {
            if self.symbolic_llt.is_none() {
                // The ordering faer's own default would make; made here
                // for its flop count.
                let (fwd, inv, flops) = self.minimum_degree(pattern)?;
                self.pattern_flops = flops;
                let ordering = SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, n));
                let symbolic =
                    factorize_symbolic_cholesky(pattern, Side::Lower, ordering, Default::default())
                        .map_err(|e| factorised(&e))?;
                self.symbolic_llt = Some(std::sync::Arc::new(symbolic));
                self.symbolic_count += 1;
            }
            let symbolic = self.symbolic_llt.as_ref().expect("made above");
            self.llt_values.clear();
            self.llt_values.resize(symbolic.len_val(), 0.0);
            let par = Par::Seq;
            let scratch = symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default())
                .or(symbolic.solve_in_place_scratch::<f64>(1, par));
            let mut buffer = MemBuffer::try_new(scratch).map_err(|e| factorised(&e))?;
            let stack = MemStack::new(&mut buffer);
            self.numeric_count += 1;
            match symbolic.factorize_numeric_llt(
                &mut self.llt_values,
                matrix,
                Side::Lower,
                LltRegularization::default(),
                par,
                stack,
                Default::default(),
            ) {
                Ok(_) => {
                    self.cholesky_count += 1;
                    self.cholesky_flops += self.pattern_flops;
                    LltRef::new(symbolic, &self.llt_values).solve_in_place_with_conj(
                        Conj::No,
                        rhs_mat,
                        par,
                        stack,
                    );
                    solved = true;
                }
                // Not positive definite: LU, and no more Cholesky on this pattern.
                Err(_) => self.llt_failed = true,
            }
        }
        if !solved {
            if self.symbolic.is_none() {
                self.symbolic = Some(SymbolicLu::try_new(pattern).map_err(|e| factorised(&e))?);
                self.symbolic_count += 1;
            }
            let symbolic = self.symbolic.clone().expect("made above");
            let lu = Lu::try_new_with_symbolic(symbolic, matrix).map_err(|e| factorised(&e))?;
            self.numeric_count += 1;
            lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(rhs, n, 1));
        }
        if rhs.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(SolveFailure::NonFinite)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three slots in a chain (two "points" coupling slots 0-1 and 1-2), 2
    /// dofs each, with `value(row, col)` written into every stored entry;
    /// the solve of `K x = K 1` against `x = 1`.
    fn solved(value: impl Fn(usize, usize) -> f64) -> (TangentSystem, Vec<f64>) {
        let mut system = TangentSystem::default();
        system.build_pattern(2, 3, &[0, 2, 4], &[0, 1, 1, 2]);
        let mut rhs = vec![0.0; 6];
        for col in 0..6 {
            for e in system.col_ptr[col]..system.col_ptr[col + 1] {
                let row = system.row_idx[e];
                system.values[e] = value(row, col);
                rhs[row] += system.values[e];
            }
        }
        system.solve(&mut rhs).unwrap();
        (system, rhs)
    }

    /// A symmetric tridiagonal-by-blocks matrix, `4` on the diagonal and
    /// `-1` or `-0.5` off it.
    fn spd(row: usize, col: usize) -> f64 {
        if row == col {
            4.0
        } else if (row + col).is_multiple_of(2) {
            -1.0
        } else {
            -0.5
        }
    }

    /// The solution is `1` to round-off (the matrices are well conditioned:
    /// 1e-14 is a hundred times the unit round-off).
    fn assert_ones(x: &[f64]) {
        for (k, v) in x.iter().enumerate() {
            assert!((v - 1.0).abs() < 1e-14, "dof {k}: {v}");
        }
    }

    #[test]
    fn a_symmetric_positive_definite_tangent_is_solved_by_cholesky() {
        let (system, x) = solved(spd);
        assert_ones(&x);
        assert_eq!((system.cholesky_count, system.numeric_count), (1, 1));
    }

    #[test]
    fn a_non_symmetric_tangent_is_solved_by_lu() {
        let (system, x) = solved(|r, c| spd(r, c) + if r < c { 0.3 } else { 0.0 });
        assert_ones(&x);
        assert_eq!((system.cholesky_count, system.numeric_count), (0, 1));
    }

    #[test]
    fn a_symmetric_indefinite_tangent_falls_back_to_lu() {
        let (system, x) = solved(|r, c| if r == c && r == 3 { -4.0 } else { spd(r, c) });
        assert_ones(&x);
        // The Cholesky attempt and the LU after it.
        assert_eq!((system.cholesky_count, system.numeric_count), (0, 2));
        assert!(system.llt_failed);
    }
}
