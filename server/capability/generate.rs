//! Generated capability files for benchmarks and tests: the costliest file the documented
//! limits allow (docs/capabilities.md), so the time a table takes at those limits is
//! measured rather than guessed. It owns file generation only.

use std::fmt::Write;

use super::file::{MOST_ACTIONS, MOST_AGENTS, MOST_REACHES};

/// The skills of the taxonomy; each agent lacks two, so some entries are infinite as in a
/// real cell.
const SKILLS: [&str; 10] = [
    "align",
    "pickup",
    "insert",
    "slide",
    "retract",
    "transport",
    "place",
    "tool-action",
    "drill",
    "hold",
];

/// The costliest file within every limit: as many agents, actions and reaches as allowed.
pub fn at_the_limits() -> String {
    worst_case(MOST_AGENTS, MOST_ACTIONS, MOST_REACHES / MOST_AGENTS)
}

/// A capability file of `agents` people around one work table (two arms each, the costlier
/// built-in model) and `actions` actions over `places` distinct places, each action done
/// at one and fetching its part from the next. Every agent stands apart, so no two share a
/// reach, and the places lie where the agents can almost reach them, where the inverse
/// kinematics works hardest: many tool poses are tried six times before they are given
/// up. The same arguments give the same text.
pub fn worst_case(agents: usize, actions: usize, places: usize) -> String {
    let mut text = String::new();
    for a in 0..agents {
        // Around the table, each at its own place and turn, facing its middle.
        let angle = std::f64::consts::TAU * a as f64 / agents.max(1) as f64;
        let (sin, cos) = angle.sin_cos();
        let skills: Vec<String> = SKILLS
            .iter()
            .enumerate()
            .filter(|(s, _)| (s + a) % 5 != 0)
            .map(|(_, skill)| format!("{skill:?}"))
            .collect();
        let _ = write!(
            text,
            "[[agent]]\nid = \"person-{a}\"\nkind = \"human\"\nmodel = \"human-arm\"\n\
             base = [{:.4}, {:.4}, 0.0]\nyaw = {:.3}\nskills = [{}]\n\n",
            0.3 * cos,
            0.3 * sin,
            (angle.to_degrees() + 180.0) % 360.0,
            skills.join(", ")
        );
    }
    let places = places.max(1);
    for k in 0..actions {
        let _ = write!(
            text,
            "[[action]]\nid = \"a{k}\"\nskill = \"{}\"\nposition = {}\nfrom = {}\n\
             load = {:.3}\ntime = {}\n\n",
            SKILLS[k % SKILLS.len()],
            place(k % places),
            place((k + 1) % places),
            0.1 + 0.9 * fraction(k, 0.618_034),
            5 + k % 20,
        );
    }
    text
}

/// The `n`-th place over the table, spread evenly (an additive recurrence in each axis:
/// deterministic, no two alike) through the space the agents share.
fn place(n: usize) -> String {
    let x = -0.35 + 0.7 * fraction(n, 0.754_877_666);
    let y = -0.35 + 0.7 * fraction(n, 0.569_840_291);
    let z = 0.95 + 0.45 * fraction(n, 0.430_159_709);
    format!("[{x:.4}, {y:.4}, {z:.4}]")
}

fn fraction(n: usize, step: f64) -> f64 {
    (0.5 + n as f64 * step).fract()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capability::file;

    fn read(text: &str) -> Result<crate::capability::Capabilities, Vec<String>> {
        file::read(text, |name| Err(format!("no model {name}")))
            .map_err(|problems| problems.iter().map(ToString::to_string).collect())
    }

    #[test]
    fn the_file_at_the_limits_is_accepted_with_every_place_its_own() {
        let cell = read(&at_the_limits()).expect("within the limits");
        assert_eq!((cell.agents.len(), cell.actions.len()), (16, 500));
        let mut places: Vec<[u64; 3]> = cell
            .actions
            .iter()
            .flat_map(|a| [Some(a.position), a.from])
            .flatten()
            .map(|p| p.map(f64::to_bits))
            .collect();
        places.sort();
        places.dedup();
        assert_eq!(places.len(), MOST_REACHES / MOST_AGENTS);
        let bases: Vec<_> = cell.agents.iter().map(|a| a.base).collect();
        assert!(
            bases
                .iter()
                .enumerate()
                .all(|(i, b)| !bases[..i].contains(b)),
            "no two agents stand at one place"
        );
    }

    #[test]
    fn a_file_beyond_the_limits_is_refused_naming_the_reaches() {
        let places = MOST_REACHES / MOST_AGENTS + 1;
        let said = read(&worst_case(MOST_AGENTS, MOST_ACTIONS, places)).expect_err("too many");
        assert_eq!(
            said,
            [format!(
                "reaches: 16 agents at {places} distinct places are {} reaches; at most 1000 are \
                 worked out (let actions share places, or split the file)",
                16 * places
            )]
        );
        let said = read(&worst_case(MOST_AGENTS + 1, 1, 1)).expect_err("too many");
        assert_eq!(
            said,
            ["agent: the file has 17 [[agent]]; at most 16 are worked out"]
        );
    }
}
