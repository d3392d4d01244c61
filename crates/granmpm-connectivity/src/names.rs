//! Velocity fields named across a set of points split into parts (the
//! ranks of a run over MPI, the pieces of a checkpoint): a field is named
//! by the smallest global id of a point in it, whatever part holds which
//! points, and numbered `0..count` by first appearance in id order, as one
//! process's flood fill numbers it.

use std::collections::HashMap;

/// For each of this rank's fields (the points' global ids `ids`, and their
/// labels `labels`, `0..count`), its name: the smallest id in it.
pub fn local_names(ids: &[u64], labels: &[u32]) -> Vec<u64> {
    let count = labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
    let mut smallest = vec![u64::MAX; count];
    for (&id, &l) in ids.iter().zip(labels) {
        let s = &mut smallest[l as usize];
        *s = (*s).min(id);
    }
    smallest
}

/// Labels `0..count` numbered by first appearance, from names.
pub fn dense_labels(names: &[u64]) -> Vec<u32> {
    let mut number: HashMap<u64, u32> = HashMap::new();
    names
        .iter()
        .map(|n| {
            let next = number.len() as u32;
            *number.entry(*n).or_insert(next)
        })
        .collect()
}

/// The labels `0..count` by first appearance of points whose fields on
/// this rank are `labels` (numbered by first appearance, as the solver
/// numbers them) and whose fields' global names are `names` (one per label):
/// [`dense_labels`] of the points' names, with one lookup per field rather
/// than per point. The first point of a name is the first point of the
/// smallest label it names.
pub fn dense_labels_of(labels: &[u32], names: &[u64]) -> Vec<u32> {
    let of_label = dense_labels(names);
    labels.iter().map(|&l| of_label[l as usize]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn names_are_the_smallest_id_in_the_field() {
        assert_eq!(local_names(&[3, 5, 8, 9], &[0, 1, 0, 1]), vec![3, 5]);
    }

    proptest! {
        /// Labels from the fields' names are those from the points' names,
        /// for labels numbered by first appearance.
        #[test]
        fn dense_labels_of_fields_are_those_of_points(
            raw in prop::collection::vec(0u32..12, 0..80),
            merge in prop::collection::vec(0u64..6, 12),
        ) {
            // Labels by first appearance, as the solver numbers them.
            let labels = dense_labels(&raw.iter().map(|&l| u64::from(l)).collect::<Vec<_>>());
            let count = labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
            let names: Vec<u64> = (0..count).map(|l| merge[l]).collect();
            let per_point: Vec<u64> = labels.iter().map(|&l| names[l as usize]).collect();
            prop_assert_eq!(dense_labels_of(&labels, &names), dense_labels(&per_point));
        }
    }

    #[test]
    fn dense_labels_number_by_first_appearance() {
        assert_eq!(dense_labels(&[7, 3, 7, 9, 3]), vec![0, 1, 0, 2, 1]);
    }
}
