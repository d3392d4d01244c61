//! Subsets and unions of material-point stores: what a run split over
//! processes sends (the points a neighbour needs) and joins (its own and the
//! neighbours' points, in one order).

use crate::{MaterialPoints, SolverError};

impl<const D: usize> MaterialPoints<D> {
    /// The points `indices` of this store, in that order (an index may
    /// repeat), with every quantity they carry: a store of their own.
    /// An index not in the store is [`SolverError::NoSuchPoint`].
    pub fn select(&self, indices: &[usize]) -> Result<Self, SolverError> {
        let count = self.len();
        if let Some(&point) = indices.iter().find(|&&p| p >= count) {
            return Err(SolverError::NoSuchPoint { point, count });
        }
        fn pick<T: Copy>(from: &[T], indices: &[usize]) -> Vec<T> {
            indices.iter().map(|&p| from[p]).collect()
        }
        let w = self.internal_width;
        let mut internal = Vec::with_capacity(indices.len() * w);
        for &p in indices {
            internal.extend_from_slice(&self.internal[p * w..(p + 1) * w]);
        }
        Ok(Self {
            position: pick(&self.position, indices),
            initial_position: pick(&self.initial_position, indices),
            velocity: pick(&self.velocity, indices),
            body_acceleration: pick(&self.body_acceleration, indices),
            mass: pick(&self.mass, indices),
            initial_volume: pick(&self.initial_volume, indices),
            volume: pick(&self.volume, indices),
            deformation_gradient: pick(&self.deformation_gradient, indices),
            initial_domain: pick(&self.initial_domain, indices),
            domain: pick(&self.domain, indices),
            state: pick(&self.state, indices),
            internal,
            internal_width: w,
            material: pick(&self.material, indices),
            field: pick(&self.field, indices),
            affine: if self.affine.is_empty() {
                Vec::new()
            } else {
                pick(&self.affine, indices)
            },
        })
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
        if other.is_empty() {
            return Ok(());
        }
        if self.is_empty() {
            *self = other.clone();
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
        self.position.extend_from_slice(&other.position);
        self.initial_position
            .extend_from_slice(&other.initial_position);
        self.velocity.extend_from_slice(&other.velocity);
        self.body_acceleration
            .extend_from_slice(&other.body_acceleration);
        self.mass.extend_from_slice(&other.mass);
        self.initial_volume.extend_from_slice(&other.initial_volume);
        self.volume.extend_from_slice(&other.volume);
        self.deformation_gradient
            .extend_from_slice(&other.deformation_gradient);
        self.initial_domain.extend_from_slice(&other.initial_domain);
        self.domain.extend_from_slice(&other.domain);
        self.state.extend_from_slice(&other.state);
        self.internal.extend_from_slice(&other.internal);
        self.material.extend_from_slice(&other.material);
        self.field.extend_from_slice(&other.field);
        self.affine.extend_from_slice(&other.affine);
        Ok(())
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
