//! The effort index V(w, a) (docs/capabilities.md, the indices): each joint tires while its static
//! torque is at or above the agent's threshold and recovers below it, by the closed forms of
//! the first-order fatigue-recovery model. An agent's fatigue carries over from action to
//! action and recovers while it is idle.

/// The constants of one agent's fatigue model.
#[derive(Clone, Debug, PartialEq)]
pub struct Endurance {
    /// Joint endurance capacity C: one value for every joint, or one per joint of each end
    /// link's chain.
    pub capacity: Capacity,
    /// Recovery rate r.
    pub recovery: f64,
    /// Torques below this (N m) do not tire a joint.
    pub threshold: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Capacity {
    All(f64),
    PerJoint(Vec<f64>),
}

impl Capacity {
    fn of(&self, joint: usize) -> f64 {
        match self {
            Capacity::All(c) => *c,
            Capacity::PerJoint(cs) => cs[joint],
        }
    }
}

/// The fatigue V of each joint of each of an agent's chains, in [0, 1).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Fatigue {
    chains: Vec<Vec<f64>>,
}

impl Fatigue {
    /// A rested agent with chains of these joint counts.
    pub(crate) fn rested(joints: impl IntoIterator<Item = usize>) -> Fatigue {
        Fatigue {
            chains: joints.into_iter().map(|n| vec![0.0; n]).collect(),
        }
    }

    /// `seconds` of work by chain `chain` under `torques` (one per joint); the agent's other
    /// chains rest meanwhile.
    pub(crate) fn work(
        &mut self,
        endurance: &Endurance,
        chain: usize,
        torques: &[f64],
        seconds: f64,
    ) {
        self.pass(endurance, Some((chain, torques)), seconds);
    }

    /// `seconds` idle: every joint recovers.
    pub(crate) fn rest(&mut self, endurance: &Endurance, seconds: f64) {
        self.pass(endurance, None, seconds);
    }

    /// `seconds` with at most one chain under load: a joint at or above the threshold tires,
    /// every other joint recovers.
    fn pass(&mut self, endurance: &Endurance, working: Option<(usize, &[f64])>, seconds: f64) {
        for (c, joints) in self.chains.iter_mut().enumerate() {
            let torques = working.filter(|(w, _)| *w == c).map(|(_, t)| t);
            for (i, v) in joints.iter_mut().enumerate() {
                let capacity = endurance.capacity.of(i);
                let tau = torques.map_or(0.0, |t| t[i].abs());
                *v = if tau > 0.0 && tau >= endurance.threshold {
                    1.0 - (1.0 - *v) * (-tau * seconds / capacity).exp()
                } else {
                    *v * (-endurance.recovery * seconds / capacity).exp()
                };
            }
        }
    }

    /// V of a chain: the mean over its joints.
    pub(crate) fn index(&self, chain: usize) -> f64 {
        let joints = &self.chains[chain];
        joints.iter().sum::<f64>() / joints.len().max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn endurance(threshold: f64) -> Endurance {
        Endurance {
            capacity: Capacity::All(50.0),
            recovery: 5.0,
            threshold,
        }
    }

    #[test]
    fn a_joint_tires_by_the_closed_form_and_recovers_by_it() {
        let e = endurance(1.0);
        let mut fatigue = Fatigue::rested([2]);
        fatigue.work(&e, 0, &[-10.0, 0.5], 5.0);
        let tired = 1.0 - (-10.0f64 * 5.0 / 50.0).exp();
        // The second joint is under the threshold, so only the first tires.
        assert!((fatigue.index(0) - tired / 2.0).abs() < 1e-12);
        fatigue.rest(&e, 20.0);
        let rested = tired * (-5.0f64 * 20.0 / 50.0).exp();
        assert!((fatigue.index(0) - rested / 2.0).abs() < 1e-12);
        // Tiring again starts from what was left.
        fatigue.work(&e, 0, &[10.0, 0.0], 5.0);
        let again = 1.0 - (1.0 - rested) * (-1.0f64).exp();
        assert!((fatigue.index(0) - again / 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_idle_hand_rests_while_the_other_works() {
        let e = endurance(0.0);
        let mut fatigue = Fatigue::rested([1, 1]);
        fatigue.work(&e, 1, &[4.0], 10.0);
        assert!(fatigue.index(1) > 0.5 && fatigue.index(0) == 0.0);
        fatigue.work(&e, 0, &[4.0], 10.0);
        assert!(fatigue.index(1) < 0.5 && fatigue.index(0) > 0.5);
    }
}
