//! Forward kinematics, the geometric Jacobian and inverse kinematics of one chain placed at
//! a base pose in the cell. Inverse kinematics is damped least squares from a few seeds,
//! within the joint limits: a numerical solver, so "no solution" means none was found from
//! those seeds, which for a point near the edge of the workspace can be a miss.

use super::math::{Pose, Rot, Vec3, cross, dot, norm, scale, solve_spd, sub};
use super::urdf::Chain;

/// Position within a millimetre, orientation within about half a degree.
const POSITION_TOLERANCE: f64 = 1e-3;
const ORIENTATION_TOLERANCE: f64 = 1e-2;
const ITERATIONS: usize = 60;
/// Iterations without progress after which a descent is abandoned.
const STALL: usize = 8;
/// Damping squared: keeps steps small near singular poses.
const DAMPING: f64 = 2.5e-3;

/// A chain at a base pose: what the inverse kinematics works on.
pub(crate) struct Arm<'a> {
    pub chain: &'a Chain,
    pub base: Pose,
}

/// The world frame of each joint and of the end, at one set of joint angles.
pub(crate) struct Frames {
    /// Each joint's origin and axis, in the cell frame.
    pub joints: Vec<(Vec3, Vec3)>,
    pub end: Pose,
}

impl Frames {
    /// Room for a chain of `joints` joints, to be placed.
    fn room(joints: usize) -> Frames {
        Frames {
            joints: Vec::with_capacity(joints),
            end: Pose::IDENTITY,
        }
    }
}

/// What a tool must match: a position, and optionally the whole orientation.
#[derive(Clone, Copy)]
pub(crate) struct Target {
    pub position: Vec3,
    pub rotation: Option<Rot>,
}

impl Arm<'_> {
    pub(crate) fn frames(&self, q: &[f64]) -> Frames {
        let mut frames = Frames::room(q.len());
        self.place(q, &mut frames);
        frames
    }

    /// [`Arm::frames`] into `frames`, reusing its storage: the inverse kinematics does this
    /// at every iteration.
    fn place(&self, q: &[f64], frames: &mut Frames) {
        let mut pose = self.base;
        frames.joints.clear();
        for (joint, &angle) in self.chain.joints.iter().zip(q) {
            pose = pose.then(&joint.origin);
            let axis = pose.rotation.apply(joint.axis);
            frames.joints.push((pose.translation, axis));
            // The joint turns its frame about its origin: the translation stays.
            pose.rotation = pose.rotation.then(&Rot::about(joint.axis, angle));
        }
        frames.end = pose.then(&self.chain.tip);
    }

    /// Where the chain's first joint sits in the cell: no point farther from it than the
    /// chain's reach can be reached.
    pub(crate) fn shoulder(&self) -> Vec3 {
        let first = self
            .chain
            .joints
            .first()
            .map_or([0.0; 3], |j| j.origin.translation);
        self.base.apply(first)
    }

    /// The middle of each joint's range: the first seed.
    pub(crate) fn middle(&self) -> Vec<f64> {
        self.chain
            .joints
            .iter()
            .map(|j| (j.lower + j.upper) / 2.0)
            .collect()
    }

    /// Joint angles that put the end on `target`, trying each seed in turn.
    pub(crate) fn solve(&self, target: Target, seeds: &[&[f64]]) -> Option<Vec<f64>> {
        // The whole pose is six rows of the Jacobian, the position alone three.
        match target.rotation {
            Some(_) => seeds
                .iter()
                .find_map(|seed| self.descend::<6>(target, seed)),
            None => seeds
                .iter()
                .find_map(|seed| self.descend::<3>(target, seed)),
        }
    }

    /// Damped least squares from `seed` on the first `N` rows of the pose error (position,
    /// then orientation). What it allocates, it allocates once, not per iteration.
    fn descend<const N: usize>(&self, target: Target, seed: &[f64]) -> Option<Vec<f64>> {
        let mut q = seed.to_vec();
        let mut frames = Frames::room(q.len());
        let mut jacobian: Vec<[f64; N]> = Vec::with_capacity(q.len());
        let mut best = (f64::INFINITY, 0);
        for iteration in 0..ITERATIONS {
            self.place(&q, &mut frames);
            let dp = sub(target.position, frames.end.translation);
            let dw = target
                .rotation
                .map(|r| r.then(&frames.end.rotation.transpose()).log());
            let settled =
                norm(dp) < POSITION_TOLERANCE && dw.is_none_or(|w| norm(w) < ORIENTATION_TOLERANCE);
            if settled {
                return Some(q);
            }
            // A descent that has stopped getting closer is pinned at a limit or a
            // singularity: give up on this seed rather than spin. (A radian of turn counts
            // as 10 cm of distance.)
            let error = norm(dp) + dw.map_or(0.0, |w| norm(w) * 0.1);
            if error < best.0 * 0.99 {
                best = (error, iteration);
            } else if iteration - best.1 >= STALL {
                return None;
            }
            // Long errors are walked in bounded steps, where the linearisation holds.
            let mut e = [0.0; N];
            e[..3].copy_from_slice(&clamp_length(dp, 0.1));
            if let Some(w) = dw {
                e[3..].copy_from_slice(&clamp_length(w, 0.5));
            }
            jacobian.clear();
            jacobian.extend(columns(&frames).map(|(linear, angular)| {
                let mut row = [0.0; N];
                row[..3].copy_from_slice(&linear);
                row[3..].copy_from_slice(&angular[..N - 3]);
                row
            }));
            if !step(&jacobian, &mut e) {
                return None;
            }
            for ((angle, c), joint) in q.iter_mut().zip(&jacobian).zip(&self.chain.joints) {
                let delta: f64 = c.iter().zip(&e).map(|(a, b)| a * b).sum();
                *angle = (*angle + delta).clamp(joint.lower, joint.upper);
            }
        }
        None
    }
}

/// The Jacobian's column of each joint: how the end's position and orientation move per
/// radian of that joint.
pub(crate) fn columns(frames: &Frames) -> impl Iterator<Item = (Vec3, Vec3)> + '_ {
    frames
        .joints
        .iter()
        .map(|&(origin, axis)| (cross(axis, sub(frames.end.translation, origin)), axis))
}

/// One damped least-squares step: y = (J J^T + damping I)^-1 e in place of `error`, so that
/// dq = J^T y; `jacobian` holds each joint's column. False where the system is singular.
fn step<const N: usize>(jacobian: &[[f64; N]], error: &mut [f64; N]) -> bool {
    // Each entry sums over the joints in their order (as an iterator's sum would, from
    // -0.0), one joint at a time, which the compiler turns into vector arithmetic.
    let mut a = [[-0.0; N]; N];
    for c in jacobian {
        for (row, ci) in a.iter_mut().zip(c) {
            for (cell, ck) in row.iter_mut().zip(c) {
                *cell += ci * ck;
            }
        }
    }
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += DAMPING;
    }
    solve_spd(a, error)
}

fn clamp_length(v: Vec3, most: f64) -> Vec3 {
    let n = norm(v);
    if n > most { scale(v, most / n) } else { v }
}

/// The torque on each joint from a force (newtons, cell frame) at the end: J_v^T f.
pub(crate) fn static_torques(frames: &Frames, force: Vec3) -> Vec<f64> {
    columns(frames)
        .map(|(linear, _)| dot(linear, force))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::file::built_in;
    use crate::capability::math::norm;
    use crate::capability::urdf::{self, Model};

    fn panda() -> Model {
        urdf::read(built_in("panda").expect("built in")).expect("panda")
    }

    #[test]
    fn the_panda_at_zero_has_its_flange_where_franka_says() {
        let model = panda();
        let arm = Arm {
            chain: &model.chains[0],
            base: Pose::IDENTITY,
        };
        let end = arm.frames(&[0.0; 7]).end;
        // Flange at (0.088, 0, 0.926), the hand's centre point 0.1034 below, pointing down.
        assert!(norm(sub(end.translation, [0.088, 0.0, 0.926 - 0.1034])) < 1e-6);
        assert!(norm(sub(end.rotation.column(2), [0.0, 0.0, -1.0])) < 1e-6);
    }

    #[test]
    fn the_jacobian_is_how_the_end_moves() {
        let model = panda();
        let arm = Arm {
            chain: &model.chains[0],
            base: Pose::new([0.2, -0.1, 0.9], Rot::about([0.0, 0.0, 1.0], 0.7)),
        };
        let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.6, -0.3];
        let frames = arm.frames(&q);
        for (i, (linear, _)) in columns(&frames).enumerate() {
            let mut nudged = q;
            nudged[i] += 1e-6;
            let moved = scale(
                sub(arm.frames(&nudged).end.translation, frames.end.translation),
                1e6,
            );
            assert!(norm(sub(moved, linear)) < 1e-4, "joint {i}");
        }
    }

    #[test]
    fn inverse_kinematics_finds_a_pose_the_arm_can_take() {
        let model = panda();
        let arm = Arm {
            chain: &model.chains[0],
            base: Pose::IDENTITY,
        };
        for q in [
            [0.3, -0.5, 0.2, -2.0, 0.4, 1.6, -0.3],
            [-1.0, 0.4, -0.3, -1.2, -0.6, 2.2, 0.8],
        ] {
            let goal = arm.frames(&q).end;
            let target = Target {
                position: goal.translation,
                rotation: Some(goal.rotation),
            };
            let middle = arm.middle();
            let found = arm.solve(target, &[&middle]).expect("a solution");
            let end = arm.frames(&found).end;
            assert!(norm(sub(end.translation, goal.translation)) < POSITION_TOLERANCE);
            assert!(
                norm(goal.rotation.then(&end.rotation.transpose()).log()) < ORIENTATION_TOLERANCE
            );
            let joints = &model.chains[0].joints;
            assert!(
                found
                    .iter()
                    .zip(joints)
                    .all(|(a, j)| (j.lower..=j.upper).contains(a))
            );
        }
        // Two metres away is out of reach.
        let far = Target {
            position: [2.0, 0.0, 0.5],
            rotation: None,
        };
        assert!(arm.solve(far, &[&arm.middle()]).is_none());
    }

    #[test]
    fn a_load_held_out_loads_the_shoulder_not_the_vertical_axis() {
        let model = panda();
        let arm = Arm {
            chain: &model.chains[0],
            base: Pose::IDENTITY,
        };
        let frames = arm.frames(&[0.0; 7]);
        let torques = static_torques(&frames, [0.0, 0.0, -9.81]);
        assert!(torques[0].abs() < 1e-9, "joint 1 turns about the vertical");
        // The hand is 0.088 m out from joint 2's axis.
        assert!((torques[1].abs() - 9.81 * 0.088).abs() < 1e-6);
    }
}
