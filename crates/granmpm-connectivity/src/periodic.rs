//! Periodic axes: domains of interaction that interact across the seam.

use crate::{Bounds, ConnectivityError, DomainOfInteraction};
use granmpm_math::Vector;

/// Periodic axes of the space the domains live in: along a periodic axis
/// `a`, positions `x` and `x + k L_a` are the same point, and the centres
/// lie in `[lower_a, lower_a + L_a)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodicity<const D: usize> {
    /// The lower end of the periodic range, per axis.
    pub lower: Vector<D>,
    /// The period `L_a` of each periodic axis; `None` for the others.
    pub period: [Option<f64>; D],
}

impl<const D: usize> Default for Periodicity<D> {
    fn default() -> Self {
        Self {
            lower: Vector::zeros(),
            period: [None; D],
        }
    }
}

impl<const D: usize> Periodicity<D> {
    /// No periodic axis.
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether any axis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.period.iter().any(Option::is_some)
    }

    /// The images of a box of bounds `b` across the seams it reaches past:
    /// `b` shifted by `-L_a` along each periodic axis where it reaches past
    /// the upper end, by `+L_a` where it reaches below the lower end, and by
    /// every combination of those shifts. Calls `image` with each shift
    /// (never the zero one).
    ///
    /// Every overlap across a seam is then one between two of the boxes and
    /// images. Two boxes `A` and `B`, centres in the range and each narrower
    /// than a period, that overlap once `B` is shifted by `s` (each `s_a` is
    /// then one of `0, +-L_a`) have, along every axis with `s_a != 0`, one
    /// of the two reaching past the seam between them (if `A`'s upper end
    /// passes `B`'s lower end plus `L_a`, one of them passes `lower_a + L_a`
    /// or `lower_a`). Shift each along the axes it reaches past: `A - s'`
    /// and `B + s''` with `s' + s'' = s` are both among the images (or
    /// the boxes themselves), and they overlap.
    pub(crate) fn for_each_shift(&self, b: &Bounds<D>, mut image: impl FnMut(Vector<D>)) {
        // Per axis, up to one shift besides zero (a box narrower than the
        // period reaches past one end at most).
        let mut shift = [0.0; D];
        let mut any = false;
        for a in 0..D {
            if let Some(l) = self.period[a] {
                if b.upper[a] > self.lower[a] + l {
                    shift[a] = -l;
                    any = true;
                } else if b.lower[a] < self.lower[a] {
                    shift[a] = l;
                    any = true;
                }
            }
        }
        if !any {
            return;
        }
        // Every non-empty subset of the axes with a shift.
        let axes: Vec<usize> = (0..D).filter(|&a| shift[a] != 0.0).collect();
        for mask in 1..1usize << axes.len() {
            let mut s = Vector::zeros();
            for (i, &a) in axes.iter().enumerate() {
                if mask >> i & 1 == 1 {
                    s[a] = shift[a];
                }
            }
            image(s);
        }
    }

    /// Check that every box is narrower than the period along each periodic
    /// axis (a wider one would meet itself).
    pub(crate) fn check(&self, bounds: &[Bounds<D>]) -> Result<(), ConnectivityError> {
        for (point, b) in bounds.iter().enumerate() {
            for axis in 0..D {
                if let Some(l) = self.period[axis] {
                    let width = b.upper[axis] - b.lower[axis];
                    if width >= l {
                        return Err(ConnectivityError::WiderThanPeriod {
                            point,
                            axis,
                            width,
                            period: l,
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// `d` moved by `shift`.
pub(crate) fn translated<const D: usize>(
    d: &DomainOfInteraction<D>,
    shift: Vector<D>,
) -> DomainOfInteraction<D> {
    match *d {
        DomainOfInteraction::AlignedBox {
            centre,
            half_lengths,
        } => DomainOfInteraction::AlignedBox {
            centre: centre + shift,
            half_lengths,
        },
        DomainOfInteraction::Parallelepiped { centre, half_axes } => {
            DomainOfInteraction::Parallelepiped {
                centre: centre + shift,
                half_axes,
            }
        }
    }
}
