//! The per-agent packing bound of `step-max` (docs/planner.md, bound 2). An agent does at
//! most one action per step and each of its actions fits in its step, so the i-th longest
//! step is at least the i-th longest action of every agent. The cost is therefore at least
//! the least, over ways of giving the actions to agents, of the sum over i of the longest
//! i-th action of any agent. A branch and bound over the ways finds that least, or, when
//! its budget runs out, a lower bound on it. It owns this bound only; `bounds` decides
//! which actions it packs.

use super::problem::Problem;

/// Nodes one branch and bound may visit before it settles for a lower bound.
const BUDGET: u32 = 4096;

/// Most duration bands kept: each node of the branch and bound costs one pass over them.
const MOST_BANDS: usize = 256;

/// The duration bands and, per subassembly and agent, how many bands its action fills.
///
/// The distinct positive durations t_1 < t_2 < ... < t_L cut time into bands of width
/// t_j - t_(j-1); a duration t_r fills bands 1..=r. The sum over i of the longest i-th
/// action of any agent equals the sum over bands of width x the most actions any one
/// agent has filling that band, which turns the packing into counting.
pub struct AgentPacking {
    agents: usize,
    widths: Vec<f64>,
    /// Per subassembly: (agent, bands its least duration building it fills) for each
    /// agent able to, fewest bands first.
    choices: Vec<Box<[(u16, u16)]>>,
}

impl AgentPacking {
    /// Each subassembly's item is its least duration per agent over its producers; a
    /// subassembly with one producer is exactly that action.
    pub fn new(problem: &Problem, action_duration: &[f64]) -> AgentPacking {
        let agents = problem.agents.len();
        let n = problem.subassemblies.len();
        let mut least = vec![f64::INFINITY; n * agents];
        for (a, action) in problem.actions.iter().enumerate() {
            if !action_duration[a].is_finite() {
                continue;
            }
            for (w, effort) in problem.efforts(a) {
                let slot = &mut least[action.output * agents + w];
                *slot = slot.min(effort.duration);
            }
        }
        let mut times: Vec<f64> = least
            .iter()
            .copied()
            .filter(|d| d.is_finite() && *d > 0.0)
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup();
        if times.len() > MOST_BANDS {
            // Keep every few times, always the largest: a duration then fills only the bands
            // up to the kept time at or below it, as if rounded down, which only lowers
            // the bound.
            let every = times.len().div_ceil(MOST_BANDS);
            let last = times.len() - 1;
            times = (0..times.len())
                .filter(|i| (last - i).is_multiple_of(every))
                .map(|i| times[i])
                .collect();
        }
        let widths = times
            .iter()
            .scan(0.0, |below, &t| {
                let width = t - *below;
                *below = t;
                Some(width)
            })
            .collect();
        let choices = least
            .chunks(agents.max(1))
            .map(|per_agent| {
                let mut able: Vec<(u16, u16)> = (0..agents)
                    .filter(|&w| per_agent[w].is_finite())
                    // The bands at or below d: the count of distinct times up to d.
                    .map(|w| {
                        (
                            w as u16,
                            times.partition_point(|&t| t <= per_agent[w]) as u16,
                        )
                    })
                    .collect();
                able.sort_by_key(|&(w, fill)| (fill, w));
                able.into()
            })
            .collect();
        AgentPacking {
            agents,
            widths,
            choices,
        }
    }

    /// A lower bound on the sum of step lengths holding one action for each of `items`
    /// (distinct subassemblies), each step at most one action per agent.
    pub fn bound(&self, items: &[u32]) -> f64 {
        let mut options: Vec<&[(u16, u16)]> = Vec::with_capacity(items.len());
        for &v in items {
            match &self.choices[v as usize] {
                c if c.is_empty() => return f64::INFINITY,
                c => options.push(c),
            }
        }
        // Decide first the actions whose agents differ most: a wrong choice there costs
        // most, so the incumbent is good early and prunes the rest.
        options.sort_by_key(|c| {
            let (least, most) = (c[0].1, c[c.len() - 1].1);
            std::cmp::Reverse((most - least, most))
        });
        let mut search = Search::new(&self.widths, self.agents, options.len());
        for c in &options {
            for j in 0..usize::from(c[0].1) {
                search.sums[j] += 1;
            }
        }
        search.lower = search.exact_lower();
        search.descend(&options);
        search.best
    }
}

/// One branch and bound: actions still to give out, the bands each agent has filled, and
/// the best value seen (a complete assignment's, or a cut-off node's lower bound).
struct Search<'a> {
    widths: &'a [f64],
    bands: usize,
    /// `counts[w * bands + j]`: actions given to agent w that fill band j.
    counts: Vec<u16>,
    /// Per band: the most actions any agent has filling it.
    most: Vec<u16>,
    /// Per band: actions certain to fill it, given out or filling it whichever agent does
    /// them.
    sums: Vec<u16>,
    /// `share[s]`: s actions spread evenly over the agents, the most one agent gets.
    share: Vec<u16>,
    /// Sum over bands of width x (the band's most, or its sum spread over the agents):
    /// every completion costs at least this.
    lower: f64,
    best: f64,
    nodes: u32,
    /// Bands whose `most` an assignment raised by one, lowered again when it is undone.
    raised: Vec<u16>,
}

impl<'a> Search<'a> {
    fn new(widths: &'a [f64], agents: usize, actions: usize) -> Search<'a> {
        let bands = widths.len();
        Search {
            widths,
            bands,
            counts: vec![0; agents * bands],
            most: vec![0; bands],
            sums: vec![0; bands],
            share: (0..=actions).map(|s| s.div_ceil(agents) as u16).collect(),
            lower: 0.0,
            best: f64::INFINITY,
            nodes: 0,
            raised: Vec::new(),
        }
    }

    fn term(&self, j: usize) -> u16 {
        self.most[j].max(self.share[usize::from(self.sums[j])])
    }

    /// `lower` from scratch, without the rounding of its running updates.
    fn exact_lower(&self) -> f64 {
        (0..self.bands)
            .map(|j| self.widths[j] * f64::from(self.term(j)))
            .sum()
    }

    /// Gives an action filling `least` bands whoever does it to agent `w`, filling `fill`;
    /// returns how many bands' `most` it raised.
    fn give(&mut self, w: usize, least: usize, fill: usize) -> usize {
        let row = w * self.bands;
        let mut raised = 0;
        for j in 0..fill {
            let before = self.term(j);
            self.counts[row + j] += 1;
            if self.counts[row + j] > self.most[j] {
                self.most[j] += 1;
                self.raised.push(j as u16);
                raised += 1;
            }
            self.sums[j] += u16::from(j >= least);
            let after = self.term(j);
            if after > before {
                self.lower += self.widths[j] * f64::from(after - before);
            }
        }
        raised
    }

    fn take_back(&mut self, w: usize, least: usize, fill: usize, raised: usize) {
        let row = w * self.bands;
        for j in 0..fill {
            self.counts[row + j] -= 1;
            self.sums[j] -= u16::from(j >= least);
        }
        for _ in 0..raised {
            if let Some(j) = self.raised.pop() {
                self.most[usize::from(j)] -= 1;
            }
        }
    }

    fn descend(&mut self, options: &[&[(u16, u16)]]) {
        // Whatever lies below is at least `lower`, so it cannot improve on `best`.
        if self.lower >= self.best {
            return;
        }
        self.nodes += 1;
        let Some((first, rest)) = options.split_first() else {
            self.best = self.exact_lower();
            return;
        };
        if self.nodes > BUDGET {
            // Out of budget: this node's bound stands for all its completions.
            self.best = self.exact_lower();
            return;
        }
        let least = usize::from(first[0].1);
        for &(w, fill) in first.iter() {
            let (lower, w, fill) = (self.lower, usize::from(w), usize::from(fill));
            let raised = self.give(w, least, fill);
            self.descend(rest);
            self.take_back(w, least, fill, raised);
            self.lower = lower;
        }
    }
}
