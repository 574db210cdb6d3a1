//! The dexterity index D(w, a) (docs/capabilities.md, the indices): of 100 tool poses spread evenly
//! on a 25 mm sphere around the action's position, each pointing at the centre, the share
//! the agent's inverse kinematics can reach, each pose given six tries rotated 60 degrees
//! about its axis. A model with several end links (a human's two hands) keeps the best.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock, PoisonError};

use super::kinematics::{Arm, Target};
use super::math::{Pose, Rot, Vec3, add, cross, norm, scale, sub, unit};
use super::urdf::Model;

pub(crate) const POINTS: usize = 100;
pub(crate) const RADIUS: f64 = 0.025;
const TRIES: usize = 6;
/// The most places a cache keeps (some hundreds of bytes each): a full cache starts again.
const MOST_KNOWN: usize = 20_000;

/// How well one agent reaches one position, and with which end link.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// D in [0, 1].
    pub dexterity: f64,
    /// The end link (chain) that reaches best.
    pub chain: usize,
    /// Joint angles putting that end at the position itself, for static torques; None when
    /// it cannot get there.
    pub posture: Option<Vec<f64>>,
}

/// The model's name and the bits of its base and of the point.
type Key = (String, [u64; 15]);

/// What one agent is asked to reach: its model, where the model stands, the point.
pub type Asked<'a> = (&'a Model, &'a Pose, Vec3);

/// Reachability is a property of the model, its base and the point, and it is expensive:
/// each is worked out once per cache. One cache serves several tables at once, from several
/// threads: the map is locked only to find or add a place's cell, and the first that needs
/// a cell works it out outside the lock while another that needs the same one waits for
/// it, and only for it.
#[derive(Default)]
pub struct ReachCache {
    known: Mutex<Known>,
}

/// Each place's cell, worked out or not yet.
type Known = HashMap<Key, Arc<OnceLock<Reach>>>;

impl ReachCache {
    pub fn reach(&self, model: &Model, base: &Pose, position: Vec3) -> Reach {
        let place = cell(&mut self.known(), key(model, base, position));
        place.get_or_init(|| reach(model, base, position)).clone()
    }

    /// The reach of each of `asked`, in its order. Those not known yet are worked out on
    /// up to `threads` threads (this one among them): each is independent of the others,
    /// and together they are nearly all of a table's work. A place asked twice is worked
    /// out once.
    pub fn reach_all(&self, asked: &[Asked], threads: usize) -> Vec<Reach> {
        let mut first: HashMap<Key, usize> = HashMap::new();
        let mut distinct = Vec::new();
        let which: Vec<usize> = asked
            .iter()
            .map(|&(model, base, position)| {
                let key = key(model, base, position);
                *first.entry(key).or_insert_with_key(|key| {
                    distinct.push((model, base, position, key.clone()));
                    distinct.len() - 1
                })
            })
            .collect();
        let cells: Vec<_> = {
            let mut known = self.known();
            distinct
                .iter()
                .map(|d| cell(&mut known, d.3.clone()))
                .collect()
        };
        let work_out = |i: usize| {
            let (model, base, position, _) = distinct[i];
            cells[i].get_or_init(|| reach(model, base, position))
        };
        let missing: Vec<usize> = (0..cells.len())
            .filter(|&i| cells[i].get().is_none())
            .collect();
        let next = AtomicUsize::new(0);
        let work = || {
            while let Some(&i) = missing.get(next.fetch_add(1, Ordering::Relaxed)) {
                work_out(i);
            }
        };
        std::thread::scope(|scope| {
            for _ in 1..threads.min(missing.len()) {
                scope.spawn(work);
            }
            work();
        });
        which.into_iter().map(|i| work_out(i).clone()).collect()
    }

    fn known(&self) -> MutexGuard<'_, Known> {
        // Nothing under the lock can panic half way through (a panicking reach does so in
        // its cell, outside it), so a poisoned lock still holds a sound map.
        self.known.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The place's cell in `known`, added empty if it is new.
fn cell(known: &mut Known, key: Key) -> Arc<OnceLock<Reach>> {
    if known.len() >= MOST_KNOWN && !known.contains_key(&key) {
        // Tables being worked out keep the cells they hold.
        known.clear();
    }
    known.entry(key).or_default().clone()
}

fn key(model: &Model, base: &Pose, position: Vec3) -> Key {
    let mut bits = base
        .rotation
        .0
        .iter()
        .flatten()
        .chain(&base.translation)
        .chain(&position)
        .map(|x| x.to_bits());
    (
        model.name.clone(),
        std::array::from_fn(|_| bits.next().unwrap_or(0)),
    )
}

/// Works out the reach of every end link of `model` at `position` and keeps the best (the
/// first of equals).
pub(crate) fn reach(model: &Model, base: &Pose, position: Vec3) -> Reach {
    let arms: Vec<Arm> = model
        .chains
        .iter()
        .map(|chain| Arm { chain, base: *base })
        .collect();
    let (chain, dexterity) = arms
        .iter()
        .map(|arm| dexterity(arm, position))
        .enumerate()
        .fold(
            (0, 0.0),
            |best, (i, d)| if d > best.1 { (i, d) } else { best },
        );
    let arm = &arms[chain];
    let posture = (dexterity > 0.0)
        .then(|| {
            let middle = arm.middle();
            arm.solve(
                Target {
                    position,
                    rotation: None,
                },
                &[&middle],
            )
        })
        .flatten();
    Reach {
        dexterity,
        chain,
        posture,
    }
}

/// D for one end link.
pub(crate) fn dexterity(arm: &Arm, position: Vec3) -> f64 {
    if norm(sub(position, arm.shoulder())) > arm.chain.reach() + RADIUS {
        return 0.0;
    }
    let middle = arm.middle();
    let mut last: Option<Vec<f64>> = None;
    let mut reached = 0;
    for k in 0..POINTS {
        let outward = sphere_point(k);
        let point = add(position, scale(outward, RADIUS));
        let facing = frame_with_z(scale(outward, -1.0));
        for t in 0..TRIES {
            let turn = Rot::about([0.0, 0.0, 1.0], t as f64 * std::f64::consts::FRAC_PI_3);
            let target = Target {
                position: point,
                rotation: Some(facing.then(&turn)),
            };
            let solved = match &last {
                Some(previous) => arm.solve(target, &[previous, &middle]),
                None => arm.solve(target, &[&middle]),
            };
            if let Some(q) = solved {
                last = Some(q);
                reached += 1;
                break;
            }
        }
    }
    reached as f64 / POINTS as f64
}

/// The k-th of [`POINTS`] unit vectors spread evenly over the sphere (a Fibonacci lattice:
/// equal areas, deterministic).
pub(crate) fn sphere_point(k: usize) -> Vec3 {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let z = 1.0 - (2.0 * k as f64 + 1.0) / POINTS as f64;
    let r = (1.0 - z * z).sqrt();
    let phi = golden * k as f64;
    [r * phi.cos(), r * phi.sin(), z]
}

/// A right-handed frame whose z axis is `z` (unit), x chosen square to it.
fn frame_with_z(z: Vec3) -> Rot {
    let helper = if z[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let y = unit(cross(z, helper));
    let x = cross(y, z);
    Rot::from_columns(x, y, z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::file::built_in;
    use crate::capability::math::dot;
    use crate::capability::urdf;

    #[test]
    fn the_sphere_points_are_spread_evenly() {
        let points: Vec<Vec3> = (0..POINTS).map(sphere_point).collect();
        assert!(points.iter().all(|p| (norm(*p) - 1.0).abs() < 1e-12));
        let centre = points
            .iter()
            .fold([0.0; 3], |s, p| add(s, scale(*p, 1.0 / POINTS as f64)));
        assert!(norm(centre) < 0.02, "balanced: {centre:?}");
        let upper = points
            .iter()
            .filter(|p| dot(**p, [0.3, -0.5, 0.8]) > 0.0)
            .count();
        assert!(
            (45..=55).contains(&upper),
            "half on each side of a plane: {upper}"
        );
    }

    #[test]
    fn dexterity_is_high_in_the_middle_of_the_workspace_and_nil_outside_it() {
        let panda = urdf::read(built_in("panda").expect("built in")).expect("panda");
        let base = Pose::IDENTITY;
        let middle = reach(&panda, &base, [0.5, 0.0, 0.2]);
        assert!(middle.dexterity > 0.6, "{}", middle.dexterity);
        assert!(middle.posture.is_some());
        let edge = reach(&panda, &base, [0.0, 0.0, 1.15]);
        assert!(
            edge.dexterity < middle.dexterity,
            "straight up at the edge: {}",
            edge.dexterity
        );
        let away = reach(&panda, &base, [1.5, 0.0, 0.3]);
        assert_eq!(away.dexterity, 0.0);
        assert_eq!(away.posture, None);
    }

    #[test]
    fn a_person_reaches_with_the_better_hand() {
        let human = urdf::read(built_in("human-arm").expect("built in")).expect("human-arm");
        let base = Pose::IDENTITY;
        // In front of the left shoulder, low: the right hand barely gets there.
        let left = reach(&human, &base, [0.35, 0.30, 1.05]);
        assert_eq!(human.chains[left.chain].end, "left_hand");
        assert!(left.dexterity > 0.0);
        let right = reach(&human, &base, [0.35, -0.30, 1.05]);
        assert_eq!(human.chains[right.chain].end, "right_hand");
        assert!(
            (left.dexterity - right.dexterity).abs() < 0.1,
            "a mirror image"
        );
    }

    #[test]
    fn the_cache_answers_a_second_time_without_working_it_out_again() {
        let panda = urdf::read(built_in("panda").expect("built in")).expect("panda");
        let cache = ReachCache::default();
        let known = || cache.known().len();
        let first = cache.reach(&panda, &Pose::IDENTITY, [0.4, 0.1, 0.3]);
        let again = cache.reach(&panda, &Pose::IDENTITY, [0.4, 0.1, 0.3]);
        assert_eq!(first, again);
        assert_eq!(known(), 1);
        cache.reach(
            &panda,
            &Pose::new([0.1, 0.0, 0.0], Rot::IDENTITY),
            [0.4, 0.1, 0.3],
        );
        assert_eq!(known(), 2, "another base is another entry");
    }

    #[test]
    fn many_reaches_on_several_threads_are_each_what_one_thread_works_out() {
        let panda = urdf::read(built_in("panda").expect("built in")).expect("panda");
        let moved = Pose::new([0.1, 0.0, 0.0], Rot::about([0.0, 0.0, 1.0], 0.5));
        let places = [
            [0.5, 0.0, 0.2],
            [0.4, 0.2, 0.3],
            [0.5, 0.0, 0.2],
            [2.0, 0.0, 0.0],
        ];
        let asked: Vec<Asked> = places
            .iter()
            .flat_map(|&p| [(&panda, &Pose::IDENTITY, p), (&panda, &moved, p)])
            .collect();
        let cache = ReachCache::default();
        let together = cache.reach_all(&asked, 3);
        let alone: Vec<Reach> = asked.iter().map(|&(m, b, p)| reach(m, b, p)).collect();
        assert_eq!(together, alone);
        assert_ne!(together[0], together[1], "the base matters");
        let known = cache.known().len();
        assert_eq!(known, 6, "a place asked twice is worked out once");
    }

    #[test]
    fn a_full_cache_starts_again_so_a_server_keeps_it_bounded() {
        let panda = urdf::read(built_in("panda").expect("built in")).expect("panda");
        let cache = ReachCache::default();
        // Out of reach, so each is quick to work out.
        let far = |i: usize| [10.0 + i as f64, 0.0, 0.0];
        for i in 0..MOST_KNOWN {
            cache.reach(&panda, &Pose::IDENTITY, far(i));
        }
        let known = || cache.known().len();
        assert_eq!(known(), MOST_KNOWN);
        cache.reach(&panda, &Pose::IDENTITY, far(0));
        assert_eq!(known(), MOST_KNOWN, "one already known is kept");
        cache.reach(&panda, &Pose::IDENTITY, far(MOST_KNOWN));
        assert_eq!(known(), 1, "a new one starts the cache again");
    }

    #[test]
    fn a_cache_whose_lock_was_poisoned_still_answers() {
        let panda = urdf::read(built_in("panda").expect("built in")).expect("panda");
        let cache = ReachCache::default();
        let panicked = std::thread::scope(|s| {
            s.spawn(|| {
                let _known = cache.known.lock();
                panic!("a thread panics while holding the cache's lock");
            })
            .join()
        });
        assert!(panicked.is_err() && cache.known.is_poisoned());
        let got = cache.reach(&panda, &Pose::IDENTITY, [0.5, 0.0, 0.2]);
        assert_eq!(got, reach(&panda, &Pose::IDENTITY, [0.5, 0.0, 0.2]));
    }
}
