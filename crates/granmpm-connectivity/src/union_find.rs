//! A union-find (disjoint sets) over point indices.

/// Disjoint sets with path halving; the root of a set is its smallest
/// member, so that the sets come out labelled in storage order.
#[derive(Clone, Debug, Default)]
pub(crate) struct UnionFind {
    parent: Vec<u32>,
}

impl UnionFind {
    /// `n` singletons, reusing the allocation.
    pub(crate) fn reset(&mut self, n: usize) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
    }

    /// Heap memory held (bytes).
    pub(crate) fn allocated_bytes(&self) -> usize {
        4 * self.parent.capacity()
    }

    /// The representative of `x`'s set.
    #[inline(always)]
    pub(crate) fn find(&mut self, mut x: u32) -> u32 {
        // Most calls meet a root or a child of one.
        let p = self.parent[x as usize];
        if self.parent[p as usize] == p {
            return p;
        }
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    /// Merge the sets whose roots are `ra` and `rb`; the root of the merged
    /// set, the smaller of the two.
    #[inline(always)]
    pub(crate) fn link(&mut self, ra: u32, rb: u32) -> u32 {
        let (root, child) = (ra.min(rb), ra.max(rb));
        self.parent[child as usize] = root;
        root
    }

    /// Label the sets in storage order into `fields` (the set of member 0
    /// is 0, the set of the first member not in it is 1, ...); their number.
    pub(crate) fn label(&mut self, fields: &mut Vec<u32>) -> usize {
        let n = self.parent.len();
        fields.clear();
        fields.reserve(n);
        let mut count = 0u32;
        for p in 0..n as u32 {
            let root = self.find(p);
            // The root is the set's first member: labelled already unless it is p.
            let label = if root == p {
                count += 1;
                count - 1
            } else {
                fields[root as usize]
            };
            fields.push(label);
        }
        count as usize
    }
}
