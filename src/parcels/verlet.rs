//! The DEM stepper: velocity Verlet (kick-drift-kick) over contacts, walls and an external
//! acceleration hook, with the neighbour list rebuilt as parcels move.

use rayon::prelude::*;

use super::boundary::Domain;
use super::cell_list::{CHUNK, CellGrid, NeighbourList};
use super::contact::{ContactLaw, reduced_mass};
use super::forces::{contact_accelerations, elastic_energy, pair_damping};
use super::store::Parcels;

/// Largest overlap, relative to the smaller diameter, that a run accepts before it stops
/// as unstable (Δt too large for the stiffness, or parcels driven too hard).
pub const UNSTABLE_OVERLAP_REL: f64 = 0.5;

/// Accelerations that are not contacts (drag and −∇P/ρ_p from CMP-PIC, gravity).
pub trait ExternalAcceleration<const D: usize> {
    /// Adds each parcel's external acceleration (m/s²) to `acceleration` (storage order),
    /// given the parcels at the new positions with their half-step velocities, at `time`
    /// (`parcels.acceleration` is empty during the call: use the argument).
    fn add(&mut self, parcels: &Parcels<D>, time: f64, acceleration: &mut [[f64; D]]);
}

/// No external acceleration.
pub struct NoExternal;

impl<const D: usize> ExternalAcceleration<D> for NoExternal {
    fn add(&mut self, _: &Parcels<D>, _: f64, _: &mut [[f64; D]]) {}
}

/// The same acceleration on every parcel (gravity).
pub struct ConstantAcceleration<const D: usize>(pub [f64; D]);

impl<const D: usize> ExternalAcceleration<D> for ConstantAcceleration<D> {
    fn add(&mut self, _: &Parcels<D>, _: f64, acceleration: &mut [[f64; D]]) {
        for a in acceleration {
            for k in 0..D {
                a[k] += self.0[k];
            }
        }
    }
}

/// A run that went non-physical: when, where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    /// Time of the failed step (s).
    pub time: f64,
    /// Position of the offending parcel (or the worst overlap) (m).
    pub location: Vec<f64>,
    /// What went wrong.
    pub detail: String,
}

/// What [`Simulation::from_checkpoint`] needs: the state of a run between two steps.
#[derive(Clone, Debug)]
pub struct SavedDem<const D: usize> {
    pub parcels: Parcels<D>,
    pub domain: Domain<D>,
    pub law: ContactLaw,
    pub dt: f64,
    pub time: f64,
    pub steps: u64,
    pub rebuilds: u64,
    pub max_overlap_rel: f64,
    /// The neighbour list of the saved storage order, exactly as it was.
    pub neighbours: NeighbourList,
    /// See [`Simulation::travelled`].
    pub travelled: f64,
}

/// Parcels in a domain under one contact law, advanced by velocity Verlet.
#[derive(Clone, Debug)]
pub struct Simulation<const D: usize> {
    /// The parcels (storage order changes at each neighbour rebuild).
    pub parcels: Parcels<D>,
    /// Box, periodic axes and walls.
    pub domain: Domain<D>,
    /// Normal contact law.
    pub law: ContactLaw,
    /// Time step Δt_DEM (s).
    pub dt: f64,
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Neighbour-list rebuilds so far.
    pub rebuilds: u64,
    /// Largest relative overlap at the last force evaluation.
    pub max_overlap_rel: f64,
    grid: CellGrid<D>,
    neighbours: NeighbourList,
    /// γ_n of each neighbour-list entry.
    damping: Vec<f64>,
    /// Upper bound on how much any pair distance has shrunk since the last build (m).
    travelled: f64,
    forces_current: bool,
}

impl<const D: usize> Simulation<D> {
    /// Sets up the neighbour search (cells ≥ d_max + skin) for the given parcels.
    pub fn new(
        mut parcels: Parcels<D>,
        domain: Domain<D>,
        law: ContactLaw,
        dt: f64,
        skin: f64,
    ) -> Self {
        let d_max = parcels.diameter.iter().fold(0.0f64, |a, &d| a.max(d));
        let grid = CellGrid::new(&domain, d_max + skin, 4 * parcels.len() + 64);
        let neighbours = NeighbourList::build(&mut parcels, &domain, &grid, skin);
        let damping = pair_damping(&parcels, &neighbours, &law);
        Self {
            parcels,
            domain,
            law,
            dt,
            time: 0.0,
            steps: 0,
            rebuilds: 1,
            max_overlap_rel: 0.0,
            grid,
            neighbours,
            damping,
            travelled: 0.0,
            forces_current: false,
        }
    }

    /// Neighbour list of the current storage order.
    pub fn neighbours(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// The cell grid of the neighbour search.
    pub fn grid(&self) -> &CellGrid<D> {
        &self.grid
    }

    /// Records that pair gaps may have shrunk by `gap` (m) other than by motion (parcels
    /// grown by the packing generator), so that the list is rebuilt in time. The
    /// accelerations are not re-evaluated: the next step's first half kick uses those of
    /// the old diameters (enough for a relaxation, and it saves a force evaluation).
    pub fn note_gap_change(&mut self, gap: f64) {
        self.travelled += gap;
    }

    /// Rebuilds the neighbour list now (after the caller changed positions or diameters).
    pub fn rebuild(&mut self) {
        self.neighbours = NeighbourList::build(
            &mut self.parcels,
            &self.domain,
            &self.grid,
            self.neighbours.skin,
        );
        self.damping = pair_damping(&self.parcels, &self.neighbours, &self.law);
        self.travelled = 0.0;
        self.rebuilds += 1;
        self.forces_current = false;
    }

    /// Makes the next [`Simulation::advance`] evaluate the accelerations afresh (the
    /// external acceleration changed, e.g. a new gas state), instead of reusing the last.
    pub fn refresh_forces(&mut self) {
        self.forces_current = false;
    }

    /// Kinetic plus elastic energy (J).
    pub fn energy(&self) -> f64 {
        self.parcels.kinetic_energy()
            + elastic_energy(&self.parcels, &self.neighbours, &self.law, &self.domain)
    }

    /// Contact time of the lightest contact present, t_c(m*_min) (s).
    pub fn smallest_contact_time(&self) -> f64 {
        smallest_contact_time(&self.parcels.mass, &self.law)
    }

    /// Advances `steps` velocity-Verlet steps. The closing half kick of one step and the
    /// opening half kick of the next are merged (the same acceleration), so the velocities
    /// are at integer times only on return.
    pub fn advance(
        &mut self,
        steps: u64,
        external: &mut impl ExternalAcceleration<D>,
    ) -> Result<(), Instability> {
        if steps == 0 {
            return Ok(());
        }
        if !self.forces_current {
            self.evaluate(external)?;
        }
        let h = self.dt;
        for s in 0..steps {
            let kick = if s == 0 { 0.5 * h } else { h };
            let speed2 = kick_drift(&mut self.parcels, kick, h);
            if !speed2.is_finite() {
                let (location, detail) = self.worst_velocity();
                self.forces_current = false;
                return Err(Instability {
                    time: self.time + h,
                    location,
                    detail,
                });
            }
            self.domain.move_walls(h);
            self.time += h;
            self.steps += 1;
            self.travelled += 2.0 * speed2.sqrt() * h;
            if self.travelled > self.neighbours.skin {
                self.rebuild();
            }
            self.evaluate(external)?;
        }
        kick_only(&mut self.parcels, 0.5 * h);
        Ok(())
    }

    /// Accelerations at the current positions and velocities.
    fn evaluate(&mut self, external: &mut impl ExternalAcceleration<D>) -> Result<(), Instability> {
        self.max_overlap_rel = contact_accelerations(
            &mut self.parcels,
            &self.neighbours,
            &self.damping,
            &self.law,
            &self.domain,
        );
        // The hook reads the store while writing the accelerations: lend it them apart
        // (the store's own `acceleration` is empty during the call).
        let mut acceleration = std::mem::take(&mut self.parcels.acceleration);
        external.add(&self.parcels, self.time, &mut acceleration);
        self.parcels.acceleration = acceleration;
        self.forces_current = true;
        if self.max_overlap_rel.is_nan() || self.max_overlap_rel > UNSTABLE_OVERLAP_REL {
            return Err(Instability {
                time: self.time,
                location: self.worst_overlap_location(),
                detail: format!(
                    "overlap of {:.3} of a parcel diameter exceeds {UNSTABLE_OVERLAP_REL}: \
                     numerics.dt_fraction too large or parcels driven too hard",
                    self.max_overlap_rel
                ),
            });
        }
        Ok(())
    }

    fn worst_velocity(&self) -> (Vec<f64>, String) {
        let bad = self
            .parcels
            .velocity
            .iter()
            .position(|v| v.iter().any(|c| !c.is_finite()))
            .unwrap_or(0);
        (
            self.parcels
                .position
                .get(bad)
                .map(|p| p.to_vec())
                .unwrap_or_default(),
            format!(
                "non-finite velocity of parcel {}",
                self.parcels.id.get(bad).unwrap_or(&0)
            ),
        )
    }

    fn worst_overlap_location(&self) -> Vec<f64> {
        let mut worst = (0.0, 0);
        for (i, j) in self.neighbours.pairs() {
            let mut s = [0.0; D];
            for k in 0..D {
                s[k] = self.parcels.position[i][k] - self.parcels.position[j][k];
            }
            self.domain.minimum_image(&mut s);
            let distance = s.iter().map(|c| c * c).sum::<f64>().sqrt();
            let (di, dj) = (self.parcels.diameter[i], self.parcels.diameter[j]);
            let rel = (0.5 * (di + dj) - distance) / di.min(dj);
            if rel.is_nan() || rel > worst.0 {
                worst = (rel, i);
            }
        }
        self.parcels
            .position
            .get(worst.1)
            .map(|p| p.to_vec())
            .unwrap_or_default()
    }

    /// Upper bound on how much any pair distance has shrunk since the last neighbour
    /// build (m): part of the state a checkpoint keeps.
    pub fn travelled(&self) -> f64 {
        self.travelled
    }

    /// A simulation continued from a checkpoint: the saved parcels (in their storage
    /// order), neighbour list and counters are taken as they are; the cell grid and the
    /// pair damping are rebuilt from them (both deterministic), so the next step does
    /// exactly what the saved run's next step would have done.
    pub fn from_checkpoint(saved: SavedDem<D>) -> Self {
        let SavedDem {
            parcels,
            domain,
            law,
            dt,
            time,
            steps,
            rebuilds,
            max_overlap_rel,
            neighbours,
            travelled,
        } = saved;
        let d_max = parcels.diameter.iter().fold(0.0f64, |a, &d| a.max(d));
        let grid = CellGrid::new(&domain, d_max + neighbours.skin, 4 * parcels.len() + 64);
        let damping = pair_damping(&parcels, &neighbours, &law);
        Self {
            parcels,
            domain,
            law,
            dt,
            time,
            steps,
            rebuilds,
            max_overlap_rel,
            grid,
            neighbours,
            damping,
            travelled,
            forces_current: false,
        }
    }
}

/// Contact time of the lightest contact present: the two lightest parcels
/// (m* = m_1 m_2/(m_1 + m_2)), or a lone parcel against a wall (m* = m_1).
pub fn smallest_contact_time(masses: &[f64], law: &ContactLaw) -> f64 {
    let mut sorted: Vec<f64> = masses.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.as_slice() {
        [a, b, ..] => law.contact_time(reduced_mass(*a, *b)),
        [a] => law.contact_time(*a),
        [] => f64::INFINITY,
    }
}

/// v += kick · a, then x += h · v; returns max |v|² after the kick, or NaN when any
/// velocity is not finite.
fn kick_drift<const D: usize>(parcels: &mut Parcels<D>, kick: f64, h: f64) -> f64 {
    let Parcels {
        position,
        velocity,
        acceleration,
        ..
    } = parcels;
    let (speed2, sum) = position
        .par_chunks_mut(CHUNK)
        .zip(velocity.par_chunks_mut(CHUNK))
        .zip(acceleration.par_chunks(CHUNK))
        .map(|((x, v), a)| {
            let (mut speed2, mut sum) = (0.0f64, 0.0f64);
            for ((x, v), a) in x.iter_mut().zip(v.iter_mut()).zip(a) {
                let mut s2 = 0.0;
                for k in 0..D {
                    v[k] += kick * a[k];
                    x[k] += h * v[k];
                    s2 += v[k] * v[k];
                }
                speed2 = speed2.max(s2);
                // `max` drops NaN; the sum keeps it, so a blow-up is seen.
                sum += s2;
            }
            (speed2, sum)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1 + b.1));
    if sum.is_finite() { speed2 } else { f64::NAN }
}

/// v += kick · a.
fn kick_only<const D: usize>(parcels: &mut Parcels<D>, kick: f64) {
    let Parcels {
        velocity,
        acceleration,
        ..
    } = parcels;
    velocity
        .par_chunks_mut(CHUNK)
        .zip(acceleration.par_chunks(CHUNK))
        .for_each(|(v, a)| {
            for (v, a) in v.iter_mut().zip(a) {
                for k in 0..D {
                    v[k] += kick * a[k];
                }
            }
        });
}
