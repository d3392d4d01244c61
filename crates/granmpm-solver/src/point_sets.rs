//! Subsets and unions of material-point stores: what a run split over
//! processes sends (the points a neighbour needs) and joins (its own and the
//! neighbours' points, in one order).

use crate::{MaterialPoints, SolverError};

impl<const D: usize> MaterialPoints<D> {
    /// The points `indices` of this store, in that order (an index may
    /// repeat), with every quantity they carry: a store of their own (of
    /// this one's internal variables per point, for no points too).
    /// An index not in the store is [`SolverError::NoSuchPoint`].
    pub fn select(&self, indices: &[usize]) -> Result<Self, SolverError> {
        let mut out = Self::new();
        out.extend_from(self, indices)?;
        Ok(out)
    }

    /// No points, keeping the arrays' room (to be filled again without
    /// allocating) and the internal variables per point.
    pub fn clear(&mut self) {
        self.position.clear();
        self.initial_position.clear();
        self.velocity.clear();
        self.body_acceleration.clear();
        self.mass.clear();
        self.initial_volume.clear();
        self.volume.clear();
        self.deformation_gradient.clear();
        self.initial_domain.clear();
        self.domain.clear();
        self.state.clear();
        self.internal.clear();
        self.material.clear();
        self.field.clear();
        self.affine.clear();
    }

    /// Whether points of `other` may join this store: the same internal
    /// variables per point and affine velocities on both or neither (an
    /// empty store takes any, and `other`'s width).
    fn joinable(&mut self, other: &Self) -> Result<(), SolverError> {
        if self.is_empty() {
            self.internal_width = other.internal_width;
            return Ok(());
        }
        if other.is_empty() {
            return Ok(());
        }
        if self.internal_width != other.internal_width {
            return Err(SolverError::MismatchedPoints(
                "they keep different numbers of internal variables per point",
            ));
        }
        if self.affine.is_empty() != other.affine.is_empty() {
            return Err(SolverError::MismatchedPoints(
                "one carries affine velocities (APIC) and the other does not",
            ));
        }
        Ok(())
    }

    /// Add the points `indices` of `other` after this store's, in that
    /// order ([`Self::append`]'s conditions; an index not in `other` is
    /// [`SolverError::NoSuchPoint`]).
    pub fn extend_from(&mut self, other: &Self, indices: &[usize]) -> Result<(), SolverError> {
        let count = other.len();
        if let Some(&point) = indices.iter().find(|&&p| p >= count) {
            return Err(SolverError::NoSuchPoint { point, count });
        }
        // Checked (and an empty store given `other`'s width) even for no
        // points: a selection of none keeps the internal variables' width.
        self.joinable(other)?;
        if indices.is_empty() {
            return Ok(());
        }
        fn pick<T: Copy>(to: &mut Vec<T>, from: &[T], indices: &[usize]) {
            to.extend(indices.iter().map(|&p| from[p]));
        }
        pick(&mut self.position, &other.position, indices);
        pick(&mut self.initial_position, &other.initial_position, indices);
        pick(&mut self.velocity, &other.velocity, indices);
        pick(
            &mut self.body_acceleration,
            &other.body_acceleration,
            indices,
        );
        pick(&mut self.mass, &other.mass, indices);
        pick(&mut self.initial_volume, &other.initial_volume, indices);
        pick(&mut self.volume, &other.volume, indices);
        pick(
            &mut self.deformation_gradient,
            &other.deformation_gradient,
            indices,
        );
        pick(&mut self.initial_domain, &other.initial_domain, indices);
        pick(&mut self.domain, &other.domain, indices);
        pick(&mut self.state, &other.state, indices);
        let w = other.internal_width;
        for &p in indices {
            self.internal
                .extend_from_slice(&other.internal[p * w..(p + 1) * w]);
        }
        pick(&mut self.material, &other.material, indices);
        pick(&mut self.field, &other.field, indices);
        if !other.affine.is_empty() {
            pick(&mut self.affine, &other.affine, indices);
        }
        Ok(())
    }

    /// Overwrite point `at` with point `from` of `other`, every quantity
    /// ([`Self::append`]'s conditions; a point not in either store is
    /// [`SolverError::NoSuchPoint`]).
    pub fn copy_point(&mut self, at: usize, other: &Self, from: usize) -> Result<(), SolverError> {
        if at >= self.len() {
            return Err(SolverError::NoSuchPoint {
                point: at,
                count: self.len(),
            });
        }
        if from >= other.len() {
            return Err(SolverError::NoSuchPoint {
                point: from,
                count: other.len(),
            });
        }
        self.joinable(other)?;
        self.position[at] = other.position[from];
        self.initial_position[at] = other.initial_position[from];
        self.velocity[at] = other.velocity[from];
        self.body_acceleration[at] = other.body_acceleration[from];
        self.mass[at] = other.mass[from];
        self.initial_volume[at] = other.initial_volume[from];
        self.volume[at] = other.volume[from];
        self.deformation_gradient[at] = other.deformation_gradient[from];
        self.initial_domain[at] = other.initial_domain[from];
        self.domain[at] = other.domain[from];
        self.state[at] = other.state[from];
        let w = self.internal_width;
        self.internal[at * w..(at + 1) * w]
            .copy_from_slice(&other.internal[from * w..(from + 1) * w]);
        self.material[at] = other.material[from];
        self.field[at] = other.field[from];
        if !self.affine.is_empty() {
            self.affine[at] = other.affine[from];
        }
        Ok(())
    }

    /// Name the points' velocity fields `labels`, one per point (what a
    /// run split over processes gathers its points with: the fields as one
    /// process numbers them). Refused if their number is not the points'.
    pub fn set_field_labels(&mut self, labels: &[u32]) -> Result<(), SolverError> {
        if labels.len() != self.len() {
            return Err(SolverError::BadFieldLabels {
                what: "one per point is needed",
                points: self.len(),
            });
        }
        self.field.clear();
        self.field.extend_from_slice(labels);
        Ok(())
    }

    /// Add the points of `other` after this store's, in their order. The two
    /// must keep the same internal variables per point and both carry
    /// affine velocities or neither (an empty store joins any):
    /// [`SolverError::MismatchedPoints`] otherwise.
    pub fn append(&mut self, other: &Self) -> Result<(), SolverError> {
        let all: Vec<usize> = (0..other.len()).collect();
        self.extend_from(other, &all)
    }
}

#[cfg(test)]
mod tests {
    use crate::{MaterialPoint, MaterialPoints, SolverError};

    fn store(xs: &[f64]) -> MaterialPoints<2> {
        let mut s = MaterialPoints::new();
        for (i, &x) in xs.iter().enumerate() {
            let p = MaterialPoint::new([x, 0.5], [0.1, 0.2], 1000.0 + i as f64, [i as f64, 0.0], 0);
            s.push(p).unwrap();
        }
        s
    }

    #[test]
    fn select_then_append_rebuilds_the_store() {
        let s = store(&[0.0, 1.0, 2.0, 3.0]);
        let mut joined = s.select(&[0, 1]).unwrap();
        joined.append(&s.select(&[2, 3]).unwrap()).unwrap();
        assert_eq!(joined, s);
        let reversed = s.select(&[3, 2, 1, 0]).unwrap();
        assert_eq!(reversed.position(0), s.position(3));
        assert_eq!(reversed.velocity(3), s.velocity(0));
        assert_eq!(reversed.mass(1), s.mass(2));
    }

    #[test]
    fn copy_point_overwrites_every_quantity() {
        let s = store(&[0.0, 1.0, 2.0]);
        let mut t = s.clone();
        t.copy_point(0, &s, 2).unwrap();
        assert_eq!(t.select(&[0]).unwrap(), s.select(&[2]).unwrap());
        let mut cleared = s.clone();
        cleared.clear();
        assert!(cleared.is_empty());
        cleared.extend_from(&s, &[1, 2]).unwrap();
        assert_eq!(cleared, s.select(&[1, 2]).unwrap());
        assert!(matches!(
            t.copy_point(3, &s, 0),
            Err(SolverError::NoSuchPoint { point: 3, count: 3 })
        ));
    }

    #[test]
    fn select_refuses_an_index_past_the_end() {
        let s = store(&[0.0, 1.0]);
        assert!(matches!(
            s.select(&[1, 2]),
            Err(SolverError::NoSuchPoint { point: 2, count: 2 })
        ));
    }

    #[test]
    fn append_refuses_stores_that_differ_in_internal_width() {
        let mut a = store(&[0.0]);
        let mut b = store(&[1.0]);
        b.reset_internal(2).unwrap();
        assert!(matches!(
            a.append(&b),
            Err(SolverError::MismatchedPoints(_))
        ));
        a.reset_internal(2).unwrap();
        a.append(&b).unwrap();
        assert_eq!(a.len(), 2);
    }
}
