//! Serde by hand: a `Vector<D>` is a sequence of `D` numbers, a `Tensor<D>` a
//! sequence of `D` rows (serde's derive does not cover `[T; D]` for a generic `D`).

use crate::{Tensor, Vector};
use serde::de::{Error, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::marker::PhantomData;

impl<const D: usize> Serialize for Vector<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(D)?;
        for c in &self.0 {
            t.serialize_element(c)?;
        }
        t.end()
    }
}

struct ArrayVisitor<T, const D: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de> + Copy + Default, const D: usize> Visitor<'de>
    for ArrayVisitor<T, D>
{
    type Value = [T; D];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a sequence of {D} elements")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; D], A::Error> {
        let mut out = [T::default(); D];
        for (k, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element()?
                .ok_or_else(|| A::Error::invalid_length(k, &self))?;
        }
        if seq.next_element::<T>()?.is_some() {
            return Err(A::Error::invalid_length(D + 1, &self));
        }
        Ok(out)
    }
}

impl<'de, const D: usize> Deserialize<'de> for Vector<D> {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        d.deserialize_tuple(D, ArrayVisitor::<f64, D>(PhantomData))
            .map(Vector)
    }
}

impl<const D: usize> Serialize for Tensor<D> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(D)?;
        for r in &self.0 {
            t.serialize_element(&Vector(*r))?;
        }
        t.end()
    }
}

impl<'de, const D: usize> Deserialize<'de> for Tensor<D> {
    fn deserialize<De: Deserializer<'de>>(d: De) -> Result<Self, De::Error> {
        let rows = d.deserialize_tuple(D, ArrayVisitor::<Vector<D>, D>(PhantomData))?;
        Ok(Tensor(rows.map(|r| r.0)))
    }
}
