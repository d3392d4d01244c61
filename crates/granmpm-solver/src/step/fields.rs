//! Phase: velocity fields from the domains of interaction.

use crate::{CodePath, MaterialPoints};
use granmpm_connectivity::{
    critical_half_side, scaled_half_lengths, Bounds, ConnectivityError, DomainOfInteraction,
    FieldAssigner, Periodicity,
};
use granmpm_grid::{Grid, ShapeFunction};
use granmpm_math::{Tensor, Vector};

/// The velocity fields phase: what it derives once from the set-up (per
/// point the critical volume and what follows from it), its scratch (the
/// assigner's broad phase and union-find, CPDI's domains) and its result,
/// the number of fields (the labels are the points' own).
#[derive(Clone, Debug)]
pub(crate) struct VelocityFields<const D: usize> {
    /// Whether the points are split into fields at all (else one field).
    enabled: bool,
    /// `m_p / rho_c` per point (constant: masses are), when enabled.
    critical_volume: Vec<f64>,
    /// `(V_c / 2^D)^(1/D)` per point: the half side of its cube of volume `V_c`.
    critical_half_side: Vec<f64>,
    /// Original MPM and uGIMP: each point's domain of interaction's
    /// half-lengths, constant (the initial particle domain scaled to `V_c`).
    fixed_interaction: Vec<Vector<D>>,
    assigner: FieldAssigner<D>,
    domains: Vec<DomainOfInteraction<D>>,
    /// Fields of the last assignment.
    pub(crate) count: usize,
    /// Whether the next assignment's labels were given from outside
    /// ([`crate::Simulation::set_next_field_labels`]): it keeps them.
    pub(crate) given: bool,
}

impl<const D: usize> VelocityFields<D> {
    /// The phase for points of these critical volumes (`m_p / rho_c`; none
    /// when `enabled` is off) and initial particle domains, on `grid`, its
    /// pair search that of `code_path`.
    pub(crate) fn new(
        enabled: bool,
        critical_volume: Vec<f64>,
        initial_domain: &[Tensor<D>],
        shape: ShapeFunction,
        grid: &Grid<D>,
        code_path: CodePath,
    ) -> Self {
        let mut fields = Self {
            enabled,
            critical_volume: Vec::new(),
            critical_half_side: Vec::new(),
            fixed_interaction: Vec::new(),
            assigner: field_assigner(grid, code_path),
            domains: Vec::new(),
            count: 0,
            given: false,
        };
        fields.reset_points(critical_volume, initial_domain, shape);
        fields
    }

    /// Take new points (the set-up's, or a subdomain's:
    /// [`crate::Simulation::replace_points`]): their critical volumes and
    /// initial particle domains, keeping the pair search's scratch.
    pub(crate) fn reset_points(
        &mut self,
        critical_volume: Vec<f64>,
        initial_domain: &[Tensor<D>],
        shape: ShapeFunction,
    ) {
        // The points of a block share their mass and initial domain, and
        // come in runs: each value is taken again from the point before
        // when its inputs are the same (the same bits, a root less).
        self.critical_half_side.clear();
        let mut last: Option<(f64, f64)> = None;
        self.critical_half_side
            .extend(critical_volume.iter().map(|&v| {
                let side = match last {
                    Some((was, side)) if was == v => side,
                    _ => critical_half_side::<D>(v),
                };
                last = Some((v, side));
                side
            }));
        self.fixed_interaction.clear();
        if !shape.domain_follows_deformation() {
            let mut last: Option<(f64, Tensor<D>, Vector<D>)> = None;
            let half_side = &self.critical_half_side;
            self.fixed_interaction
                .extend(half_side.iter().zip(initial_domain).map(|(&side, r0)| {
                    let l = match last {
                        Some((s, r, l)) if s == side && r == *r0 => l,
                        _ => scaled_half_lengths(r0.diagonal(), side),
                    };
                    last = Some((side, *r0, l));
                    l
                }));
        }
        self.critical_volume = critical_volume;
        self.count = usize::from(!initial_domain.is_empty());
        self.given = false;
    }

    /// Search pairs as `code_path` does from now on (the same fields).
    pub(crate) fn set_code_path(&mut self, grid: &Grid<D>, code_path: CodePath) {
        self.assigner = field_assigner(grid, code_path);
    }

    /// Step 1: the points' field labels (`points.field`, the one thing
    /// written) from their domains of interaction, built from the positions
    /// and particle domains (`shape` says how), or one field when the phase
    /// is off; `pool` runs the proof that the last fields hold on the rayon
    /// pool (exact: the fields are those of the pass in storage order).
    /// Called after the supports succeeded, so positions are finite.
    pub(crate) fn assign(
        &mut self,
        shape: ShapeFunction,
        points: &mut MaterialPoints<D>,
        pool: bool,
    ) -> Result<(), ConnectivityError> {
        let n = points.len();
        if std::mem::take(&mut self.given) {
            return Ok(());
        }
        let labels = &mut points.field;
        if !self.enabled {
            labels.clear();
            labels.resize(n, 0);
            self.count = usize::from(n > 0);
            return Ok(());
        }
        self.assigner.set_pool(pool);
        let (x, domain) = (&points.position, &points.domain);
        let count = match shape {
            // The initial particle domain: the domain of interaction keeps its size.
            ShapeFunction::Mpm | ShapeFunction::Ugimp => {
                let l = &self.fixed_interaction;
                self.assigner.assign_boxes_with(
                    n,
                    |p| Bounds {
                        lower: x[p] - l[p],
                        upper: x[p] + l[p],
                    },
                    labels,
                )
            }
            // The current box, half-lengths r0_i F_ii.
            ShapeFunction::Cpgimp => {
                let side = &self.critical_half_side;
                self.assigner.assign_boxes_with(
                    n,
                    |p| {
                        let l = scaled_half_lengths(domain[p].diagonal(), side[p]);
                        Bounds {
                            lower: x[p] - l,
                            upper: x[p] + l,
                        }
                    },
                    labels,
                )
            }
            // The current parallelepiped, half-axes F R0.
            ShapeFunction::Cpdi => {
                let volume = &self.critical_volume;
                self.domains.clear();
                self.domains.extend((0..n).map(|p| {
                    DomainOfInteraction::scaled_parallelepiped(x[p], domain[p], volume[p])
                }));
                self.assigner.assign(&self.domains, labels)
            }
        };
        self.count = count?;
        Ok(())
    }

    /// Bytes held (its allocations).
    pub(crate) fn allocated_bytes(&self) -> usize {
        use std::mem::size_of;
        self.assigner.allocated_bytes()
            + (self.critical_volume.capacity() + self.critical_half_side.capacity())
                * size_of::<f64>()
            + self.fixed_interaction.capacity() * size_of::<Vector<D>>()
            + self.domains.capacity() * size_of::<DomainOfInteraction<D>>()
    }
}

/// The field assigner of a simulation on `grid`, with the pair search of `code_path`.
fn field_assigner<const D: usize>(grid: &Grid<D>, code_path: CodePath) -> FieldAssigner<D> {
    let mut a = FieldAssigner::with_search(code_path.pair_search());
    a.set_periodicity(Periodicity {
        lower: grid.origin(),
        period: std::array::from_fn(|k| grid.period(k)),
    });
    a
}
