//! One rank's part of a run over MPI ranks (the `mpi` feature).
//!
//! A step on a rank:
//! 1. the largest reach of any point (an all-reduce), and from it the halo:
//!    twice that reach around each block, four times for USF and MUSL
//!    (their second pass reads what the first updated: `halo_width`);
//! 2. each rank sends copies of its points within another's halo to it
//!    (ghosts, with their whole state: an all-to-all of bincode bytes);
//! 3. it joins its own points and the ghosts in global-id order, the
//!    order of the one-rank run, and hands them to its [`Simulation`];
//! 4. velocity fields: its own split of those points, then the ties of the
//!    points it shares gathered from every rank and joined ([`crate::fields`]);
//! 5. the ordinary step; every slot a point of its own reads receives the
//!    same contributions in the same order as on one rank, so the same bits;
//! 6. the ghosts are dropped, and points that left the block go to their
//!    new owner (an all-to-all); the blocks are cut again when the largest
//!    rank holds more than `rebalance_above` times the mean.
//!
//! A failure on any rank stops every rank at the same collective: each
//! step's fallible part ends with an all-reduce of who failed.

use crate::{dense_labels, join, largest_reach, local_names, Decomposition, MpiError};
use granmpm_constitutive::{ConstitutiveModel, MaterialModel};
use granmpm_solver::{Integrator, MaterialPoints, Simulation, SolverError, UpdateScheme};
use mpi::collective::SystemOperation;
use mpi::datatype::Equivalence;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;
use std::cell::Cell;
use std::time::{Duration, Instant};

/// What a rank sent over the run (ghost copies and migrations; the
/// field ties and the reductions are small beside them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Traffic {
    /// Steps taken.
    pub steps: u64,
    /// Bytes of material points sent to other ranks.
    pub bytes_sent: u64,
    /// Non-empty messages of material points sent.
    pub messages_sent: u64,
    /// Ghost copies received, summed over the steps.
    pub ghosts_received: u64,
    /// Times the blocks were cut again.
    pub rebalances: u64,
    /// Points this rank handed to another as they left its block.
    pub migrated: u64,
    /// Wall time in MPI calls (waiting for the others included).
    pub communication: Duration,
}

/// One rank's points between steps: its own, in global-id order, with the
/// name of the velocity field each was in (the smallest global id in it).
struct Owned<const D: usize> {
    points: MaterialPoints<D>,
    ids: Vec<u64>,
    names: Vec<u64>,
}

/// A run over the ranks of `world`: this rank's blocks, points and
/// [`Simulation`].
pub struct RankSimulation<const D: usize, M = MaterialModel> {
    world: SimpleCommunicator,
    rank: usize,
    size: usize,
    decomposition: Decomposition<D>,
    sim: Simulation<D, M>,
    owned: Owned<D>,
    critical_density: Vec<Option<f64>>,
    rebalance_above: f64,
    /// The imbalance just after the blocks were last cut.
    imbalance_after_cut: f64,
    halo_scale: f64,
    traffic: Traffic,
    /// Time in MPI calls so far (the collectives take `&self`).
    in_mpi: Cell<Duration>,
}

/// The imbalance (largest rank's points over the mean) above which the
/// blocks are cut again, by default: a fifth more than the mean costs the
/// slowest rank a fifth of a step, one re-cut an all-gather of positions.
pub const REBALANCE_ABOVE: f64 = 1.2;

impl<const D: usize, M: ConstitutiveModel<D>> RankSimulation<D, M> {
    /// Share `sim` out over the ranks of `world`: every rank passes the same
    /// simulation (set up from the same scenario, or resumed from the same
    /// state); each keeps the points its block owns. The explicit step only
    /// (an implicit integrator is [`MpiError::Unsupported`]), and no rigid
    /// body free to move (its load is a sum over every rank).
    pub fn new(world: SimpleCommunicator, mut sim: Simulation<D, M>) -> Result<Self, MpiError> {
        let rank = world.rank() as usize;
        let size = world.size() as usize;
        if sim.config().integrator != Integrator::Explicit {
            return Err(MpiError::Unsupported {
                what: "an implicit integrator",
                instead: "run it on one rank, or use integrator = \"explicit\"",
            });
        }
        if sim.rigid_bodies().iter().any(|b| b.motion.free.is_some()) {
            return Err(MpiError::Unsupported {
                what: "a rigid body free to move (a `mass`)",
                instead: "run it on one rank, or prescribe the body's motion",
            });
        }
        let largest_mass = {
            let p = sim.points();
            (0..p.len()).map(|i| p.mass(i)).fold(0.0, f64::max)
        };
        let solver = |source| MpiError::Solver {
            rank,
            error: source,
            point_id: None,
        };
        sim.set_largest_point_mass(largest_mass).map_err(solver)?;
        let critical_density = sim
            .materials()
            .iter()
            .map(|m| {
                if sim.config().velocity_fields {
                    m.critical_density()
                } else {
                    None
                }
            })
            .collect();
        let all = sim.replace_points(MaterialPoints::new()).map_err(solver)?;
        let decomposition = Decomposition::bisect(sim.grid(), all.positions(), size)?;
        let mine: Vec<usize> = (0..all.len())
            .filter(|&p| decomposition.owner(&all.position(p)) == rank)
            .collect();
        let points = all.select(&mine).map_err(solver)?;
        let ids: Vec<u64> = mine.iter().map(|&p| p as u64).collect();
        let names = ids.clone();
        tracing::debug!(rank, points = ids.len(), "rank set up");
        Ok(Self {
            world,
            rank,
            size,
            decomposition,
            sim,
            owned: Owned { points, ids, names },
            critical_density,
            rebalance_above: REBALANCE_ABOVE,
            imbalance_after_cut: 1.0,
            halo_scale: 1.0,
            traffic: Traffic::default(),
            in_mpi: Cell::new(Duration::ZERO),
        })
    }

    /// Cut the blocks again when the largest rank holds more than `ratio`
    /// times the mean (infinite: never) and a tenth more than just after
    /// the last cut (cuts on cell boundaries cannot always reach the bound:
    /// without the second rule they would be made again every step).
    pub fn set_rebalance_above(&mut self, ratio: f64) {
        self.rebalance_above = ratio;
    }

    /// Take ghosts within `scale` times the halo that gives one rank's bits
    /// (twice the largest reach; 1 by default). Below 1 a rank misses
    /// contributions and its points drift from one rank's: the rank tests
    /// take 0.5 to show that their comparison can fail.
    pub fn set_halo_scale(&mut self, scale: f64) {
        self.halo_scale = scale;
    }

    /// This rank's number.
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The blocks, rank by rank.
    pub fn decomposition(&self) -> &Decomposition<D> {
        &self.decomposition
    }

    /// The points this rank owns, in global-id order.
    pub fn owned_points(&self) -> &MaterialPoints<D> {
        &self.owned.points
    }

    /// Their global ids (their indices in the one-rank run).
    pub fn owned_ids(&self) -> &[u64] {
        &self.owned.ids
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.sim.step_count()
    }

    /// What this rank sent so far, and its time in MPI calls.
    pub fn traffic(&self) -> Traffic {
        Traffic {
            communication: self.in_mpi.get(),
            ..self.traffic
        }
    }

    /// Run `f` (an MPI call), adding its wall time to the communication's.
    fn mpi<T>(&self, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = f();
        self.in_mpi.set(self.in_mpi.get() + t.elapsed());
        out
    }

    /// Take one step on every rank (collective: every rank calls it).
    pub fn step(&mut self) -> Result<(), MpiError> {
        let step = self.sim.step_count();
        let h = self.sim.grid().spacing();
        let crit = &self.critical_density;
        let local_reach = largest_reach(&self.owned.points, h, |m| crit.get(m).copied().flatten());
        let mut reach = 0.0;
        self.mpi(|| {
            self.world
                .all_reduce_into(&local_reach, &mut reach, SystemOperation::max())
        });
        let halo = halo_width(self.sim.config().scheme, reach) * self.halo_scale;

        // Ghosts: copies of the points within another block's halo.
        let mut sends: Vec<Vec<usize>> = vec![Vec::new(); self.size];
        let mut shared = vec![false; self.owned.ids.len()];
        for p in 0..self.owned.ids.len() {
            let x = self.owned.points.position(p);
            for (r, to) in sends.iter_mut().enumerate() {
                if r != self.rank && self.decomposition.distance(r, &x) <= halo {
                    to.push(p);
                    shared[p] = true;
                }
            }
        }
        let received = self.exchange(&sends, step)?;

        // This rank's points and the ghosts, in global-id order.
        let (mut all, mut ids) = (
            std::mem::take(&mut self.owned.points),
            std::mem::take(&mut self.owned.ids),
        );
        let mut is_shared = shared;
        let own_count = ids.len();
        let mut joined = Ok(());
        for (ghost_ids, _names, ghosts) in &received {
            self.traffic.ghosts_received += ghost_ids.len() as u64;
            ids.extend_from_slice(ghost_ids);
            is_shared.extend(std::iter::repeat_n(true, ghost_ids.len()));
            if joined.is_ok() {
                joined = all.append(ghosts);
            }
        }
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_unstable_by_key(|&i| ids[i]);
        let ordered = joined.and_then(|()| all.select(&order));
        let local_ids: Vec<u64> = order.iter().map(|&i| ids[i]).collect();
        let owned_here: Vec<bool> = order.iter().map(|&i| i < own_count).collect();
        let shared_here: Vec<bool> = order.iter().map(|&i| is_shared[i]).collect();
        drop(all);

        let rank = self.rank;
        let ids_here = &local_ids;
        let solver = move |error: SolverError| MpiError::Solver {
            rank,
            point_id: error.point().and_then(|p| ids_here.get(p).copied()),
            error,
        };
        let names = ordered
            .and_then(|points| self.sim.replace_points(points).map(drop))
            .and_then(|()| self.local_field_names(&local_ids))
            .map_err(solver);
        let names = self.agree(names, step)?;
        let names = if self.critical_density.iter().any(Option::is_some) {
            self.resolve_fields(&local_ids, names, &shared_here)
        } else {
            vec![0; local_ids.len()]
        };
        let labels = dense_labels(&names);
        let stepped = self
            .sim
            .set_next_field_labels(&labels)
            .and_then(|()| self.sim.step())
            .map_err(solver);
        self.agree(stepped, step)?;

        // Keep this rank's own points; the ghosts go.
        let local = self
            .sim
            .replace_points(MaterialPoints::new())
            .map_err(solver)?;
        let keep: Vec<usize> = (0..local_ids.len()).filter(|&i| owned_here[i]).collect();
        self.owned = Owned {
            points: local.select(&keep).map_err(solver)?,
            ids: keep.iter().map(|&i| local_ids[i]).collect(),
            names: keep.iter().map(|&i| names[i]).collect(),
        };
        self.migrate(step)?;
        self.rebalance(step)?;
        self.traffic.steps += 1;
        Ok(())
    }

    /// Each local point's field name from this rank's own split.
    fn local_field_names(&mut self, ids: &[u64]) -> Result<Vec<u64>, SolverError> {
        let labels = self.sim.assign_velocity_fields()?;
        Ok(local_names(ids, labels))
    }

    /// Global field names: the ties of every shared point, from every rank,
    /// joined.
    fn resolve_fields(&self, ids: &[u64], names: Vec<u64>, shared: &[bool]) -> Vec<u64> {
        let mut ties: Vec<u64> = Vec::new();
        for i in 0..ids.len() {
            if shared[i] {
                ties.extend_from_slice(&[ids[i], names[i]]);
            }
        }
        let all = self.all_gather(&ties);
        let pairs: Vec<(u64, u64)> = all.chunks_exact(2).map(|c| (c[0], c[1])).collect();
        let joined = join(&pairs);
        names
            .into_iter()
            .map(|n| joined.get(&n).copied().unwrap_or(n))
            .collect()
    }

    /// Points that left this rank's block go to their new owners.
    fn migrate(&mut self, step: u64) -> Result<(), MpiError> {
        let mut sends: Vec<Vec<usize>> = vec![Vec::new(); self.size];
        let mut stay = Vec::with_capacity(self.owned.ids.len());
        for p in 0..self.owned.ids.len() {
            let r = self.decomposition.owner(&self.owned.points.position(p));
            if r == self.rank {
                stay.push(p);
            } else {
                sends[r].push(p);
                self.traffic.migrated += 1;
            }
        }
        // A collective even when nothing leaves: others may send here.
        let received = self.exchange(&sends, step)?;
        self.join_arrivals(stay, received)
    }

    /// Send the points `sends[r]` of this rank's own to rank `r` (each with
    /// its global id and field name) and receive what the others send here.
    #[allow(clippy::type_complexity)]
    fn exchange(
        &mut self,
        sends: &[Vec<usize>],
        step: u64,
    ) -> Result<Vec<(Vec<u64>, Vec<u64>, MaterialPoints<D>)>, MpiError> {
        let encoded: Result<Vec<Vec<u8>>, MpiError> = sends
            .iter()
            .map(|to| {
                if to.is_empty() {
                    return Ok(Vec::new());
                }
                let pts = self
                    .owned
                    .points
                    .select(to)
                    .map_err(|source| MpiError::Solver {
                        rank: self.rank,
                        error: source,
                        point_id: None,
                    })?;
                let ids: Vec<u64> = to.iter().map(|&p| self.owned.ids[p]).collect();
                let names: Vec<u64> = to.iter().map(|&p| self.owned.names[p]).collect();
                bincode::serialize(&(ids, names, pts)).map_err(|e| MpiError::Exchange {
                    rank: self.rank,
                    from: self.rank,
                    message: e.to_string(),
                })
            })
            .collect();
        let encoded = self.agree(encoded, step)?;
        let bytes = self.agree(self.all_to_all_bytes(&encoded), step)?;
        self.traffic.bytes_sent += encoded.iter().map(|b| b.len() as u64).sum::<u64>();
        self.traffic.messages_sent += encoded.iter().filter(|b| !b.is_empty()).count() as u64;
        let decoded: Result<Vec<_>, MpiError> = bytes
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.is_empty())
            .map(|(from, b)| {
                bincode::deserialize::<(Vec<u64>, Vec<u64>, MaterialPoints<D>)>(b).map_err(|e| {
                    MpiError::Exchange {
                        rank: self.rank,
                        from,
                        message: e.to_string(),
                    }
                })
            })
            .collect();
        self.agree(decoded, step)
    }

    /// This rank's points `stay` and the arrivals, in global-id order.
    fn join_arrivals(
        &mut self,
        stay: Vec<usize>,
        arrivals: Vec<(Vec<u64>, Vec<u64>, MaterialPoints<D>)>,
    ) -> Result<(), MpiError> {
        let solver = |source| MpiError::Solver {
            rank: self.rank,
            error: source,
            point_id: None,
        };
        if arrivals.is_empty() && stay.len() == self.owned.ids.len() {
            return Ok(());
        }
        let mut pts = self.owned.points.select(&stay).map_err(solver)?;
        let mut ids: Vec<u64> = stay.iter().map(|&p| self.owned.ids[p]).collect();
        let mut names: Vec<u64> = stay.iter().map(|&p| self.owned.names[p]).collect();
        for (i, n, p) in &arrivals {
            ids.extend_from_slice(i);
            names.extend_from_slice(n);
            pts.append(p).map_err(solver)?;
        }
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_unstable_by_key(|&i| ids[i]);
        self.owned = Owned {
            points: pts.select(&order).map_err(solver)?,
            ids: order.iter().map(|&i| ids[i]).collect(),
            names: order.iter().map(|&i| names[i]).collect(),
        };
        Ok(())
    }

    /// Cut the blocks again if the ranks' counts are out of balance.
    fn rebalance(&mut self, step: u64) -> Result<(), MpiError> {
        let imbalance = Decomposition::<D>::imbalance(&self.counts());
        if !(imbalance > self.rebalance_above && imbalance > 1.1 * self.imbalance_after_cut) {
            return Ok(());
        }
        let mut mine = Vec::with_capacity(self.owned.ids.len() * D);
        for p in 0..self.owned.ids.len() {
            mine.extend_from_slice(&self.owned.points.position(p).0);
        }
        let all = self.all_gather(&mine);
        let positions: Vec<granmpm_math::Vector<D>> = all
            .chunks_exact(D)
            .map(|c| granmpm_math::Vector::new(std::array::from_fn(|k| c[k])))
            .collect();
        self.decomposition = Decomposition::bisect(self.sim.grid(), &positions, self.size)?;
        self.traffic.rebalances += 1;
        self.migrate(step)?;
        self.imbalance_after_cut = Decomposition::<D>::imbalance(&self.counts());
        tracing::debug!(
            rank = self.rank,
            step,
            before = imbalance,
            after = self.imbalance_after_cut,
            "blocks cut again"
        );
        Ok(())
    }

    /// Every rank's count of its own points, rank by rank. Collective.
    pub fn counts(&self) -> Vec<usize> {
        let count = self.owned.ids.len() as u64;
        let mut counts = vec![0u64; self.size];
        self.mpi(|| self.world.all_gather_into(&count, &mut counts[..]));
        counts.iter().map(|&c| c as usize).collect()
    }

    /// The most ranks whose own points share one velocity field (1 when no
    /// field crosses a block's boundary). Collective.
    pub fn widest_field_span(&self) -> usize {
        let mut names = self.owned.names.clone();
        names.sort_unstable();
        names.dedup();
        let all = self.all_gather(&names);
        let mut count: std::collections::HashMap<u64, usize> = Default::default();
        for n in all {
            *count.entry(n).or_insert(0) += 1;
        }
        count.values().copied().max().unwrap_or(0)
    }

    /// Every rank's points, in global-id order, on rank 0 (`None` on the
    /// others), with the fields numbered as one rank numbers them (by first
    /// appearance). Collective.
    pub fn gather(&self) -> Result<Option<MaterialPoints<D>>, MpiError> {
        let solver = |source| MpiError::Solver {
            rank: self.rank,
            error: source,
            point_id: None,
        };
        let bytes = bincode::serialize(&(&self.owned.ids, &self.owned.names, &self.owned.points))
            .map_err(|e| MpiError::Exchange {
            rank: self.rank,
            from: self.rank,
            message: e.to_string(),
        })?;
        let count = Count::try_from(bytes.len()).map_err(|_| MpiError::MessageTooLarge {
            rank: self.rank,
            bytes: bytes.len(),
        })?;
        let root = self.world.process_at_rank(0);
        if self.rank != 0 {
            root.gather_into(&count);
            root.gather_varcount_into(&bytes[..]);
            return Ok(None);
        }
        let mut counts = vec![0 as Count; self.size];
        root.gather_into_root(&count, &mut counts[..]);
        let displs = displacements(&counts, self.rank)?;
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total];
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            root.gather_varcount_into_root(&bytes[..], &mut part);
        }
        let (mut ids, mut names, mut pts) = (Vec::new(), Vec::new(), MaterialPoints::new());
        for r in 0..self.size {
            let from = &buf[displs[r] as usize..][..counts[r] as usize];
            let (i, n, p): (Vec<u64>, Vec<u64>, MaterialPoints<D>) = bincode::deserialize(from)
                .map_err(|e| MpiError::Exchange {
                    rank: self.rank,
                    from: r,
                    message: e.to_string(),
                })?;
            ids.extend(i);
            names.extend(n);
            pts.append(&p).map_err(solver)?;
        }
        let mut order: Vec<usize> = (0..ids.len()).collect();
        order.sort_unstable_by_key(|&i| ids[i]);
        let mut all = pts.select(&order).map_err(solver)?;
        let names: Vec<u64> = order.iter().map(|&i| names[i]).collect();
        all.set_field_labels(&dense_labels(&names))
            .map_err(solver)?;
        Ok(Some(all))
    }

    /// `local` if every rank succeeded; this rank's error if it failed;
    /// [`MpiError::OtherRank`] naming the lowest failed rank otherwise.
    /// Collective.
    fn agree<T>(&self, local: Result<T, MpiError>, step: u64) -> Result<T, MpiError> {
        let flag: u32 = if local.is_err() {
            self.rank as u32
        } else {
            u32::MAX
        };
        let mut lowest = u32::MAX;
        self.mpi(|| {
            self.world
                .all_reduce_into(&flag, &mut lowest, SystemOperation::min())
        });
        match local {
            Err(e) => {
                tracing::debug!(rank = self.rank, step, "{e}");
                Err(e)
            }
            Ok(_) if lowest != u32::MAX => Err(MpiError::OtherRank {
                rank: self.rank,
                failed: lowest as usize,
                step,
            }),
            Ok(v) => Ok(v),
        }
    }

    /// An all-to-all of byte buffers, one per rank.
    fn all_to_all_bytes(&self, send: &[Vec<u8>]) -> Result<Vec<Vec<u8>>, MpiError> {
        let counts: Vec<Count> = send
            .iter()
            .map(|b| {
                Count::try_from(b.len()).map_err(|_| MpiError::MessageTooLarge {
                    rank: self.rank,
                    bytes: b.len(),
                })
            })
            .collect::<Result<_, _>>()?;
        let mut recv_counts = vec![0 as Count; self.size];
        self.world
            .all_to_all_into(&counts[..], &mut recv_counts[..]);
        let displs = displacements(&counts, self.rank)?;
        let recv_displs = displacements(&recv_counts, self.rank)?;
        // Never empty: two empty buffers share Rust's dangling pointer, and
        // MPI refuses a send buffer that is the receive buffer.
        let mut flat: Vec<u8> = send.concat();
        flat.push(0);
        let total: usize = recv_counts.iter().map(|&c| c as usize).sum();
        let mut buf = vec![0u8; total + 1];
        {
            let part = Partition::new(&flat[..], &counts[..], &displs[..]);
            let mut recv = PartitionMut::new(&mut buf[..], &recv_counts[..], &recv_displs[..]);
            self.mpi(|| self.world.all_to_all_varcount_into(&part, &mut recv));
        }
        Ok((0..self.size)
            .map(|r| buf[recv_displs[r] as usize..][..recv_counts[r] as usize].to_vec())
            .collect())
    }

    /// Every rank's `mine`, concatenated in rank order. Collective.
    fn all_gather<T: Equivalence + Copy + Default>(&self, mine: &[T]) -> Vec<T> {
        let count = mine.len() as Count;
        let mut counts = vec![0 as Count; self.size];
        self.mpi(|| self.world.all_gather_into(&count, &mut counts[..]));
        let displs: Vec<Count> = counts
            .iter()
            .scan(0, |at, &c| {
                let d = *at;
                *at += c;
                Some(d)
            })
            .collect();
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        // Never empty (see all_to_all_bytes).
        let mut buf = vec![T::default(); total + 1];
        let mut send = mine.to_vec();
        send.push(T::default());
        {
            let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
            self.mpi(|| {
                self.world
                    .all_gather_varcount_into(&send[..mine.len()], &mut part)
            });
        }
        buf.truncate(total);
        buf
    }
}

/// How far beyond a block a rank needs ghosts, for points that reach at
/// most `reach`. A grid node an own point reads lies within `reach` of the
/// block, and its sum takes points within `reach` of the node: `2 reach`
/// for update stress last (USL), whose step reads the points' state only as
/// it was at the step's start. USF scatters the force from stresses the
/// step updated, and MUSL the momentum from velocities it updated: those
/// of the points within `2 reach`, each right only if the nodes it read
/// were, which takes points within `4 reach`. A margin of round-off: a
/// point exactly at the width is taken.
fn halo_width(scheme: UpdateScheme, reach: f64) -> f64 {
    let passes = match scheme {
        UpdateScheme::Usl => 1.0,
        UpdateScheme::Usf | UpdateScheme::Musl => 2.0,
    };
    2.0 * passes * reach * (1.0 + 1e-9)
}

/// Offsets of consecutive buffers of `counts` bytes.
fn displacements(counts: &[Count], rank: usize) -> Result<Vec<Count>, MpiError> {
    let mut at: usize = 0;
    let mut out = Vec::with_capacity(counts.len());
    for &c in counts {
        out.push(Count::try_from(at).map_err(|_| MpiError::MessageTooLarge { rank, bytes: at })?);
        at += c as usize;
    }
    Ok(out)
}
