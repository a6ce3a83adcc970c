//! Canonical inertia-weight particle swarm optimisation (docs/method.md §3, conventions of
//! §4), in ask/tell style so the caller can evaluate the swarm in parallel
//! batches:
//!
//! ```text
//! let mut swarm = ParticleSwarm::new(settings, bounds, rng);  // uniform in the box, v = 0
//! loop {
//!     costs = evaluate(swarm.positions());
//!     swarm.tell(&costs);                 // personal / global bests, strict improvement
//!     if swarm.finished() { break }
//!     swarm.advance();                    // synchronous velocity and position update
//! }
//! ```
//!
//! Per particle `n`, dimension `d`, with fresh `r1, r2 ~ U[0, 1)`:
//! `v <- w v + c1 r1 (pbest - x) + c2 r2 (best - x)`, `x <- clip(x + v)` (the
//! velocity is left as is). `best` is the global best (GBEST) or the best
//! personal best among the particle and its two ring neighbours (LBEST).

use rand::Rng;
use thiserror::Error;

/// Which best a particle is attracted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Topology {
    /// The best of the whole swarm.
    Global,
    /// The best of the particle and its two neighbours on a ring.
    Ring,
}

impl Topology {
    /// `gbest` or `lbest`, as written in experiment files.
    pub fn name(self) -> &'static str {
        match self {
            Topology::Global => "gbest",
            Topology::Ring => "lbest",
        }
    }
}

/// Swarm settings; [`Default`] gives the paper's values (docs/method.md §3.8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwarmSettings {
    /// Number of particles.
    pub particles: usize,
    /// Updates after the initial evaluation (`iterations + 1` evaluations in all).
    pub iterations: usize,
    /// Inertia weight `w` on the previous velocity.
    pub inertia: f64,
    /// Cognitive coefficient `c1` (pull towards the particle's best).
    pub cognitive: f64,
    /// Social coefficient `c2` (pull towards the neighbourhood's best).
    pub social: f64,
    /// Whose best a particle follows.
    pub topology: Topology,
}

impl Default for SwarmSettings {
    fn default() -> Self {
        SwarmSettings {
            particles: 30,
            iterations: 20,
            inertia: 0.9,
            cognitive: 1.9,
            social: 2.0,
            topology: Topology::Global,
        }
    }
}

/// The search box.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower corner, one value per dimension.
    pub lower: Vec<f64>,
    /// Upper corner, one value per dimension.
    pub upper: Vec<f64>,
}

#[derive(Debug, Error, PartialEq)]
/// Why a swarm cannot be set up.
pub enum SwarmError {
    #[error("lower and upper bounds have {lower} and {upper} values")]
    /// The corners have different lengths.
    BoundsLength {
        /// Values of the lower corner.
        lower: usize,
        /// Values of the upper corner.
        upper: usize,
    },
    #[error("bound {dimension} is empty or not finite: [{lower}, {upper}]")]
    /// A dimension's interval is empty or not finite.
    BadBound {
        /// The dimension, from 0.
        dimension: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    #[error("the swarm needs at least one particle")]
    /// Zero particles were asked for.
    NoParticles,
}

impl Bounds {
    /// The box `[lower, upper]`; every interval must be finite and not empty.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, SwarmError> {
        if lower.len() != upper.len() {
            return Err(SwarmError::BoundsLength {
                lower: lower.len(),
                upper: upper.len(),
            });
        }
        for (d, (&l, &u)) in lower.iter().zip(&upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l <= u) {
                return Err(SwarmError::BadBound {
                    dimension: d,
                    lower: l,
                    upper: u,
                });
            }
        }
        Ok(Bounds { lower, upper })
    }

    /// Number of dimensions.
    pub fn dimensions(&self) -> usize {
        self.lower.len()
    }
}

/// State of the swarm between evaluations.
#[derive(Clone, Debug)]
pub struct ParticleSwarm<G> {
    settings: SwarmSettings,
    bounds: Bounds,
    rng: G,
    positions: Vec<Vec<f64>>,
    velocities: Vec<Vec<f64>>,
    personal_best: Vec<Vec<f64>>,
    personal_best_cost: Vec<f64>,
    global_best: Vec<f64>,
    global_best_cost: f64,
    /// Completed evaluations (`tell` calls).
    evaluations: usize,
}

impl<G: Rng> ParticleSwarm<G> {
    /// Positions uniform in the box, zero velocities, no bests yet.
    pub fn new(settings: SwarmSettings, bounds: Bounds, mut rng: G) -> Result<Self, SwarmError> {
        if settings.particles == 0 {
            return Err(SwarmError::NoParticles);
        }
        let positions: Vec<Vec<f64>> = (0..settings.particles)
            .map(|_| {
                (0..bounds.dimensions())
                    .map(|d| {
                        bounds.lower[d] + (bounds.upper[d] - bounds.lower[d]) * rng.random::<f64>()
                    })
                    .collect()
            })
            .collect();
        let zero = vec![0.0; bounds.dimensions()];
        Ok(ParticleSwarm {
            settings,
            rng,
            velocities: vec![zero; settings.particles],
            personal_best: positions.clone(),
            personal_best_cost: vec![f64::INFINITY; settings.particles],
            global_best: positions[0].clone(),
            global_best_cost: f64::INFINITY,
            positions,
            bounds,
            evaluations: 0,
        })
    }

    /// The swarm's settings.
    pub fn settings(&self) -> &SwarmSettings {
        &self.settings
    }
    /// Current particle positions, one row per particle.
    pub fn positions(&self) -> &[Vec<f64>] {
        &self.positions
    }
    /// Current particle velocities, one row per particle.
    pub fn velocities(&self) -> &[Vec<f64>] {
        &self.velocities
    }
    /// Each particle's best cost so far (`+inf` before its first finite one).
    pub fn personal_best_costs(&self) -> &[f64] {
        &self.personal_best_cost
    }
    /// The best position found so far.
    pub fn global_best(&self) -> &[f64] {
        &self.global_best
    }
    /// `+inf` until some particle had a finite cost.
    pub fn global_best_cost(&self) -> f64 {
        self.global_best_cost
    }
    /// Index of the update that produced the current positions (0 = initial).
    pub fn iteration(&self) -> usize {
        self.evaluations
    }
    /// Whether every update has been evaluated.
    pub fn finished(&self) -> bool {
        self.evaluations > self.settings.iterations
    }

    /// Costs of the current positions (`+inf` for failed candidates). Personal
    /// and global bests move on strict improvement, particles in index order.
    pub fn tell(&mut self, costs: &[f64]) {
        assert_eq!(costs.len(), self.positions.len(), "one cost per particle");
        for (n, &cost) in costs.iter().enumerate() {
            if cost < self.personal_best_cost[n] {
                self.personal_best_cost[n] = cost;
                self.personal_best[n].clone_from(&self.positions[n]);
            }
            if cost < self.global_best_cost {
                self.global_best_cost = cost;
                self.global_best.clone_from(&self.positions[n]);
            }
        }
        self.evaluations += 1;
    }

    /// The best personal best among particle `n` and its ring neighbours
    /// (strictly better than the particle's own wins; left before right).
    fn ring_best(&self, n: usize) -> usize {
        let count = self.positions.len();
        let left = (n + count - 1) % count;
        let right = (n + 1) % count;
        let mut best = n;
        for other in [left, right] {
            if self.personal_best_cost[other] < self.personal_best_cost[best] {
                best = other;
            }
        }
        best
    }

    /// One synchronous update of every velocity and position (all attractors
    /// are taken from the bests before the update).
    pub fn advance(&mut self) {
        let s = self.settings;
        let attractors: Vec<usize> = match s.topology {
            Topology::Global => Vec::new(),
            Topology::Ring => (0..self.positions.len())
                .map(|n| self.ring_best(n))
                .collect(),
        };
        for n in 0..self.positions.len() {
            for d in 0..self.bounds.dimensions() {
                let r1: f64 = self.rng.random();
                let r2: f64 = self.rng.random();
                let x = self.positions[n][d];
                let social_best = match s.topology {
                    Topology::Global => self.global_best[d],
                    Topology::Ring => self.personal_best[attractors[n]][d],
                };
                let v = s.inertia * self.velocities[n][d]
                    + s.cognitive * r1 * (self.personal_best[n][d] - x)
                    + s.social * r2 * (social_best - x);
                self.velocities[n][d] = v;
                self.positions[n][d] = (x + v).clamp(self.bounds.lower[d], self.bounds.upper[d]);
            }
        }
    }

    /// Runs the whole search with `evaluate(positions, costs)` filling one cost
    /// per particle, calling `after_each(swarm)` after every evaluation.
    pub fn minimise(
        &mut self,
        mut evaluate: impl FnMut(&[Vec<f64>], &mut [f64]),
        mut after_each: impl FnMut(&Self, &[f64]),
    ) {
        let mut costs = vec![f64::INFINITY; self.positions.len()];
        loop {
            evaluate(&self.positions, &mut costs);
            self.tell(&costs);
            after_each(self, &costs);
            if self.finished() {
                break;
            }
            self.advance();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn sphere(shift: &[f64]) -> impl Fn(&[Vec<f64>], &mut [f64]) + '_ {
        move |xs, costs| {
            for (x, c) in xs.iter().zip(costs.iter_mut()) {
                *c = x.iter().zip(shift).map(|(a, b)| (a - b) * (a - b)).sum();
            }
        }
    }

    fn box3() -> Bounds {
        Bounds::new(vec![0.0, 0.0, 0.0], vec![1.0, 0.5, 0.3]).unwrap()
    }

    #[test]
    fn initial_positions_are_uniform_in_the_box_with_zero_velocity() {
        let settings = SwarmSettings {
            particles: 2000,
            ..Default::default()
        };
        let swarm = ParticleSwarm::new(settings, box3(), ChaCha8Rng::seed_from_u64(7)).unwrap();
        let b = box3();
        for d in 0..3 {
            let xs: Vec<f64> = swarm.positions().iter().map(|x| x[d]).collect();
            assert!(xs.iter().all(|&x| x >= b.lower[d] && x <= b.upper[d]));
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            let width = b.upper[d] - b.lower[d];
            // mean of U[0, w] is w/2, standard error w / sqrt(12 n) ~ 0.0065 w
            assert!(
                (mean - width / 2.0).abs() < 0.03 * width,
                "dimension {d} mean {mean}"
            );
        }
        assert!(swarm.velocities().iter().flatten().all(|&v| v == 0.0));
    }

    #[test]
    fn finds_an_interior_minimum_and_counts_evaluations() {
        for topology in [Topology::Global, Topology::Ring] {
            let settings = SwarmSettings {
                topology,
                inertia: 0.7,
                cognitive: 1.5,
                social: 1.5,
                iterations: 60,
                ..Default::default()
            };
            let mut swarm =
                ParticleSwarm::new(settings, box3(), ChaCha8Rng::seed_from_u64(1)).unwrap();
            let mut evaluations = 0;
            let target = [0.3, 0.2, 0.1];
            swarm.minimise(sphere(&target), |_, _| evaluations += 1);
            assert_eq!(evaluations, 61);
            for (x, t) in swarm.global_best().iter().zip(target) {
                assert!(
                    (x - t).abs() < 1e-3,
                    "{topology:?}: {:?}",
                    swarm.global_best()
                );
            }
        }
    }

    #[test]
    fn positions_are_clipped_to_the_box_and_a_boundary_minimum_is_reached() {
        // minimum outside the box: best is the box corner
        let mut swarm = ParticleSwarm::new(
            SwarmSettings::default(),
            box3(),
            ChaCha8Rng::seed_from_u64(3),
        )
        .unwrap();
        let target = [2.0, -1.0, 0.3];
        let b = box3();
        swarm.minimise(sphere(&target), |s, _| {
            for x in s.positions() {
                for d in 0..3 {
                    assert!(x[d] >= b.lower[d] && x[d] <= b.upper[d]);
                }
            }
        });
        assert!((swarm.global_best()[0] - 1.0).abs() < 1e-9);
        assert!(swarm.global_best()[1].abs() < 1e-9);
    }

    #[test]
    fn first_update_follows_the_canonical_formula() {
        // After the first evaluation v = 0, so v' = c1 r1 (pbest - x) + c2 r2 (gbest - x)
        // with pbest = x: v' = c2 r2 (gbest - x). Replay the RNG to check.
        let settings = SwarmSettings {
            particles: 4,
            ..Default::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut swarm = ParticleSwarm::new(settings, box3(), rng.clone()).unwrap();
        // advance the replay RNG past the initial positions
        for _ in 0..4 * 3 {
            let _: f64 = rng.random();
        }
        let x0 = swarm.positions().to_vec();
        let costs = [3.0, 1.0, 2.0, f64::INFINITY];
        swarm.tell(&costs);
        assert_eq!(swarm.global_best(), x0[1].as_slice());
        assert_eq!(swarm.global_best_cost(), 1.0);
        swarm.advance();
        for n in 0..4 {
            for d in 0..3 {
                let _r1: f64 = rng.random();
                let r2: f64 = rng.random();
                let v = 2.0 * r2 * (x0[1][d] - x0[n][d]);
                assert_eq!(swarm.velocities()[n][d], 0.9 * 0.0 + 1.9 * _r1 * 0.0 + v);
                let clipped = (x0[n][d] + v).clamp(box3().lower[d], box3().upper[d]);
                assert_eq!(swarm.positions()[n][d], clipped);
            }
        }
    }

    #[test]
    fn ring_topology_attracts_to_the_best_neighbour_only() {
        let settings = SwarmSettings {
            particles: 5,
            topology: Topology::Ring,
            ..Default::default()
        };
        let mut swarm = ParticleSwarm::new(settings, box3(), ChaCha8Rng::seed_from_u64(5)).unwrap();
        swarm.tell(&[5.0, 4.0, 3.0, 2.0, 1.0]);
        assert_eq!(swarm.ring_best(0), 4); // ring: 4 is 0's left neighbour
        assert_eq!(swarm.ring_best(1), 2);
        assert_eq!(swarm.ring_best(2), 3);
        assert_eq!(swarm.ring_best(3), 4);
        assert_eq!(swarm.ring_best(4), 4);
    }

    #[test]
    fn same_seed_same_search_and_ties_or_infinities_do_not_move_bests() {
        let run = |seed| {
            let mut s = ParticleSwarm::new(
                SwarmSettings::default(),
                box3(),
                ChaCha8Rng::seed_from_u64(seed),
            )
            .unwrap();
            s.minimise(sphere(&[0.5, 0.1, 0.2]), |_, _| {});
            (s.global_best().to_vec(), s.global_best_cost())
        };
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
        let mut s = ParticleSwarm::new(
            SwarmSettings::default(),
            box3(),
            ChaCha8Rng::seed_from_u64(2),
        )
        .unwrap();
        let first = s.global_best().to_vec();
        s.tell(&[f64::INFINITY; 30]);
        assert_eq!(s.global_best_cost(), f64::INFINITY);
        assert_eq!(s.global_best(), first.as_slice());
        assert!(Bounds::new(vec![1.0], vec![0.0]).is_err());
        assert!(Bounds::new(vec![0.0], vec![1.0, 2.0]).is_err());
    }
}
