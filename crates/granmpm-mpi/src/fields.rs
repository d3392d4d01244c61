//! Velocity fields across ranks. Each rank splits the points it holds (its
//! own and its ghosts) into fields by their domains of interaction, as one
//! rank does; a field is named by the smallest global point id in it. A
//! point held by more than one rank ties the fields it is in on each of
//! them together. Joining those ties over every rank gives each field one
//! global name, the smallest global id in the whole field, and so the same
//! partition as one rank: every overlap of two domains of interaction is
//! seen by the rank owning either point (the other is its ghost), and a
//! field seen in pieces on several ranks is joined through the points the
//! pieces share.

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

/// Global field names from ties `(point id, its field's name on one rank)`
/// gathered from every rank: a map from every id and name in them to the
/// smallest id joined to it. Any order of the ties gives the same map.
pub fn join(ties: &[(u64, u64)]) -> HashMap<u64, u64> {
    let mut parent: HashMap<u64, u64> = HashMap::with_capacity(2 * ties.len());
    fn find(parent: &mut HashMap<u64, u64>, x: u64) -> u64 {
        let mut root = x;
        while let Some(&p) = parent.get(&root) {
            if p == root {
                break;
            }
            root = p;
        }
        // Compress the path.
        let mut y = x;
        while y != root {
            let next = parent[&y];
            parent.insert(y, root);
            y = next;
        }
        root
    }
    for &(a, b) in ties {
        parent.entry(a).or_insert(a);
        parent.entry(b).or_insert(b);
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        // The smaller name is the root: the result is the component's minimum.
        if ra < rb {
            parent.insert(rb, ra);
        } else if rb < ra {
            parent.insert(ra, rb);
        }
    }
    let keys: Vec<u64> = parent.keys().copied().collect();
    for k in keys {
        find(&mut parent, k);
    }
    parent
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
    let mut number: HashMap<u64, u32> = HashMap::new();
    let of_label: Vec<u32> = names
        .iter()
        .map(|n| {
            let next = number.len() as u32;
            *number.entry(*n).or_insert(next)
        })
        .collect();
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
    fn a_chain_over_three_ranks_joins_into_one_field() {
        // Rank 0 sees 1-2 joined (name 1), rank 1 sees 2-7 (name 2),
        // rank 2 sees 7-9 (name 7): one field, named 1.
        let ties = [(1, 1), (2, 1), (2, 2), (7, 2), (7, 7), (9, 7)];
        let m = join(&ties);
        for id in [1, 2, 7, 9] {
            assert_eq!(m[&id], 1);
        }
    }

    #[test]
    fn dense_labels_number_by_first_appearance() {
        assert_eq!(dense_labels(&[7, 3, 7, 9, 3]), vec![0, 1, 0, 2, 1]);
    }

    proptest! {
        /// The join is a union-find: every id maps to the smallest id of
        /// its component, whatever the order of the ties.
        #[test]
        fn join_gives_each_component_its_smallest_id(
            ties in prop::collection::vec((0u64..40, 0u64..40), 0..60),
            seed in 0u64..1000,
        ) {
            let m = join(&ties);
            // Components by brute force: repeated relaxation to the minimum.
            let mut label: HashMap<u64, u64> = HashMap::new();
            for &(a, b) in &ties {
                label.insert(a, a);
                label.insert(b, b);
            }
            loop {
                let mut changed = false;
                for &(a, b) in &ties {
                    let l = label[&a].min(label[&b]);
                    for x in [a, b] {
                        if label[&x] != l {
                            label.insert(x, l);
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            prop_assert_eq!(&m, &label);
            let mut shuffled = ties.clone();
            let n = shuffled.len();
            for i in 0..n {
                shuffled.swap(i, (seed as usize * 7 + i * 13) % n);
            }
            prop_assert_eq!(join(&shuffled), m);
        }
    }
}
