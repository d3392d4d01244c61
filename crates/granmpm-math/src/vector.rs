//! `Vector<D>`: a point or direction in `D` dimensions.

use std::ops::{Add, AddAssign, Index, IndexMut, Mul, MulAssign, Neg, Sub, SubAssign};

/// A `D`-dimensional vector of `f64`, stored as `[f64; D]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vector<const D: usize>(pub [f64; D]);

impl<const D: usize> Default for Vector<D> {
    fn default() -> Self {
        Self::zeros()
    }
}

impl<const D: usize> Vector<D> {
    /// The vector with the given components.
    pub const fn new(components: [f64; D]) -> Self {
        Self(components)
    }

    /// The zero vector.
    pub const fn zeros() -> Self {
        Self([0.0; D])
    }

    /// Every component equal to `value`.
    pub const fn splat(value: f64) -> Self {
        Self([value; D])
    }

    /// The `axis`-th unit vector `e_axis`. Panics if `axis >= D` (a programming error).
    pub fn unit(axis: usize) -> Self {
        let mut e = Self::zeros();
        e.0[axis] = 1.0;
        e
    }

    /// The components as an array.
    pub const fn as_array(&self) -> &[f64; D] {
        &self.0
    }

    /// Dot product `a . b = sum_k a_k b_k`.
    #[inline]
    pub fn dot(&self, other: &Self) -> f64 {
        let mut s = 0.0;
        for k in 0..D {
            s += self.0[k] * other.0[k];
        }
        s
    }

    /// Euclidean norm `|a|`.
    #[inline]
    pub fn norm(&self) -> f64 {
        self.dot(self).sqrt()
    }

    /// Largest absolute component `max_k |a_k|`.
    #[inline]
    pub fn max_abs(&self) -> f64 {
        self.0.iter().fold(0.0_f64, |m, c| m.max(c.abs()))
    }

    /// Product of the components (the volume of a box with these side lengths).
    #[inline]
    pub fn product(&self) -> f64 {
        self.0.iter().product()
    }

    /// Component-wise product `(a_k b_k)_k`.
    #[inline]
    pub fn component_mul(&self, other: &Self) -> Self {
        Self(std::array::from_fn(|k| self.0[k] * other.0[k]))
    }

    /// Component-wise map.
    #[inline]
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Self(std::array::from_fn(|k| f(self.0[k])))
    }

    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|c| c.is_finite())
    }
}

impl<const D: usize> From<[f64; D]> for Vector<D> {
    fn from(a: [f64; D]) -> Self {
        Self(a)
    }
}

impl<const D: usize> Index<usize> for Vector<D> {
    type Output = f64;
    #[inline]
    fn index(&self, k: usize) -> &f64 {
        &self.0[k]
    }
}

impl<const D: usize> IndexMut<usize> for Vector<D> {
    #[inline]
    fn index_mut(&mut self, k: usize) -> &mut f64 {
        &mut self.0[k]
    }
}

impl<const D: usize> Add for Vector<D> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self(std::array::from_fn(|k| self.0[k] + rhs.0[k]))
    }
}

impl<const D: usize> AddAssign for Vector<D> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        for k in 0..D {
            self.0[k] += rhs.0[k];
        }
    }
}

impl<const D: usize> Sub for Vector<D> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self(std::array::from_fn(|k| self.0[k] - rhs.0[k]))
    }
}

impl<const D: usize> SubAssign for Vector<D> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        for k in 0..D {
            self.0[k] -= rhs.0[k];
        }
    }
}

impl<const D: usize> Neg for Vector<D> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self(std::array::from_fn(|k| -self.0[k]))
    }
}

impl<const D: usize> Mul<f64> for Vector<D> {
    type Output = Self;
    #[inline]
    fn mul(self, s: f64) -> Self {
        Self(std::array::from_fn(|k| self.0[k] * s))
    }
}

impl<const D: usize> Mul<Vector<D>> for f64 {
    type Output = Vector<D>;
    #[inline]
    fn mul(self, v: Vector<D>) -> Vector<D> {
        v * self
    }
}

impl<const D: usize> MulAssign<f64> for Vector<D> {
    #[inline]
    fn mul_assign(&mut self, s: f64) {
        for k in 0..D {
            self.0[k] *= s;
        }
    }
}
