//! The DEM stepper: velocity Verlet (kick-drift-kick) over contacts, walls and an external
//! acceleration hook, with the neighbour list rebuilt as parcels move.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::boundary::Domain;
use super::cell_list::{CHUNK, CellGrid, NeighbourList};
use super::contact::{ContactLaw, reduced_mass};
use super::forces::{PairLoops, accelerate, elastic_energy, pair_damping};
use super::forcing::{Accelerated, Damped, Forcing, Unforced};
use super::store::Parcels;

/// Largest overlap, relative to the smaller diameter, that a run accepts before it stops
/// as unstable (Δt too large for the stiffness, or parcels driven too hard).
pub const UNSTABLE_OVERLAP_REL: f64 = 0.5;

/// A run that went non-physical: when, where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    /// Time of the failed step (s).
    pub time: f64,
    /// Position of the offending parcel (or the worst overlap) (m).
    pub location: Vec<f64>,
    /// What went wrong.
    pub detail: String,
    /// Whether it was an overlap beyond the stable limit (a step too long for the
    /// contacts), rather than a non-finite velocity.
    pub overlap: bool,
}

/// Parcels in a domain under one contact law, advanced by velocity Verlet.
///
/// Serialised, it is the state of a run between two steps, as a checkpoint keeps it: the
/// parcels in their storage order, the box and walls, the neighbour list exactly as it was
/// (its pair order fixes the order of the force sums) and the counters. Left out: the
/// contact law (the case's, given again), the cell grid and the pair damping (recomputed
/// from the rest). So a deserialised one must go through [`Simulation::from_checkpoint`]
/// before it steps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Simulation<const D: usize> {
    /// The parcels (storage order changes at each neighbour rebuild).
    pub parcels: Parcels<D>,
    /// Box, periodic axes and walls.
    pub domain: Domain<D>,
    /// Normal contact law.
    #[serde(skip, default = "unset_law")]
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
    #[serde(skip, default = "unset_grid")]
    grid: CellGrid<D>,
    neighbours: NeighbourList,
    /// γ_n of each neighbour-list entry.
    #[serde(skip)]
    damping: Vec<f64>,
    /// Upper bound on how much any pair distance has shrunk since the last build (m).
    travelled: f64,
    /// Whether `parcels.acceleration` holds the accelerations of the current state (never
    /// after a restore: the first step evaluates them, as after any gas step).
    #[serde(skip)]
    forces_current: bool,
    /// Each parcel's pair loop (speed only: both give the same bits).
    #[serde(skip)]
    pair_loops: PairLoops,
}

/// The cell grid of the neighbour search: cells at least d_max + skin wide, at most
/// about four per parcel.
fn search_grid<const D: usize>(parcels: &Parcels<D>, domain: &Domain<D>, skin: f64) -> CellGrid<D> {
    let d_max = parcels.diameter.iter().fold(0.0f64, |a, &d| a.max(d));
    CellGrid::new(domain, d_max + skin, 4 * parcels.len() + 64)
}

/// Stand-in law of a deserialised [`Simulation`], replaced by [`Simulation::from_checkpoint`].
fn unset_law() -> ContactLaw {
    ContactLaw::new(0.0, 1.0)
}

/// Stand-in grid of a deserialised [`Simulation`] (one cell), replaced by
/// [`Simulation::from_checkpoint`].
fn unset_grid<const D: usize>() -> CellGrid<D> {
    CellGrid::new(&Domain::with_walls([1.0; D], [false; D]), 1.0, 1)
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
        let grid = search_grid(&parcels, &domain, skin);
        let (neighbours, _) = NeighbourList::build(&mut parcels, &domain, &grid, skin);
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
            pair_loops: PairLoops::default(),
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
        self.rebuild_with(&mut Forcing::None);
    }

    /// [`Simulation::rebuild`], reordering a per-parcel `forcing` with the parcels.
    fn rebuild_with(&mut self, forcing: &mut Forcing<D>) {
        let (neighbours, order) = NeighbourList::build(
            &mut self.parcels,
            &self.domain,
            &self.grid,
            self.neighbours.skin,
        );
        forcing.permute(&order);
        self.pair_loops.permute(&order);
        self.neighbours = neighbours;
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

    /// Advances `steps` velocity-Verlet steps under `forcing` besides the contacts and
    /// walls. The closing half kick of one step and the opening half kick of the next are
    /// merged (the same acceleration), so the velocities are at integer times only on
    /// return.
    ///
    /// A [`Forcing::Gas`] must hold one entry per parcel in storage order; it is reordered
    /// with the parcels at every neighbour rebuild. Its sums count each evaluation over the
    /// kicks that use it within this call: h/2 for the first (when the accelerations are
    /// not current, see [`Simulation::refresh_forces`]) and the last, h between.
    pub fn advance(&mut self, steps: u64, forcing: &mut Forcing<D>) -> Result<(), Instability> {
        if steps == 0 {
            return Ok(());
        }
        let h = self.dt;
        if !self.forces_current {
            self.evaluate(forcing, 0.5 * h)?;
        }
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
                    overlap: false,
                });
            }
            self.domain.move_walls(h);
            self.time += h;
            self.steps += 1;
            self.travelled += 2.0 * speed2.sqrt() * h;
            if self.travelled > self.neighbours.skin {
                self.rebuild_with(forcing);
            }
            self.evaluate(forcing, if s + 1 == steps { 0.5 * h } else { h })?;
        }
        kick_only(&mut self.parcels, 0.5 * h);
        Ok(())
    }

    /// Accelerations at the current positions and velocities: contacts, walls and
    /// `forcing`, counted over `tau`.
    fn evaluate(&mut self, forcing: &mut Forcing<D>, tau: f64) -> Result<(), Instability> {
        let chunks = self.parcels.len().div_ceil(CHUNK);
        let parcels = &mut self.parcels;
        let (neighbours, damping, law, domain, loops) = (
            &self.neighbours,
            &self.damping,
            &self.law,
            &self.domain,
            &mut self.pair_loops,
        );
        // one monomorphic pass per kind of forcing
        macro_rules! pass {
            ($forcing:expr) => {
                accelerate(
                    parcels, neighbours, damping, law, domain, $forcing, tau, loops,
                )
            };
        }
        self.max_overlap_rel = match forcing {
            Forcing::None => pass!(rayon::iter::repeat_n(Unforced, chunks)),
            Forcing::Damping(rate) => pass!(rayon::iter::repeat_n(Damped(*rate), chunks)),
            Forcing::Constant(g) => pass!(rayon::iter::repeat_n(Accelerated(*g), chunks)),
            Forcing::Gas(each) => {
                debug_assert_eq!(each.len(), parcels.len(), "one forcing per parcel");
                pass!(each.par_chunks_mut(CHUNK))
            }
        };
        self.forces_current = true;
        if self.max_overlap_rel.is_nan() || self.max_overlap_rel > UNSTABLE_OVERLAP_REL {
            return Err(Instability {
                time: self.time,
                location: self.worst_overlap_location(),
                detail: format!(
                    "overlap of {:.3} of a parcel diameter exceeds {UNSTABLE_OVERLAP_REL}",
                    self.max_overlap_rel
                ),
                overlap: true,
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

    /// A deserialised simulation made ready to continue: checks that the saved parcels and
    /// neighbour list fit together (the stepper indexes by both), takes `law` (the case's)
    /// and rebuilds the cell grid and the pair damping from the saved state (both
    /// deterministic), so the next step does exactly what the saved run's next step would
    /// have done. An error says what does not fit.
    pub fn from_checkpoint(saved: Self, law: ContactLaw) -> Result<Self, String> {
        saved.parcels.check()?;
        if !saved.neighbours.fits(saved.parcels.len()) {
            return Err("neighbour list does not fit the parcels".into());
        }
        if saved.domain.walls.iter().any(|w| w.axis >= D) {
            return Err("a wall on an axis beyond the dimension".into());
        }
        let grid = search_grid(&saved.parcels, &saved.domain, saved.neighbours.skin);
        let damping = pair_damping(&saved.parcels, &saved.neighbours, &law);
        Ok(Self {
            law,
            grid,
            damping,
            forces_current: false,
            ..saved
        })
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
