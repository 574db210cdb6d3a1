//! The benchmark families of docs/planner.md (strongly connected, binary, chain),
//! generated from a seed with our own SplitMix64 so an instance never changes with a
//! crate version. It owns instance generation only; costs are integers 1..=20.

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use super::instance::{ActionSpec, Instance, NodeSpec};

/// A benchmark family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    StronglyConnected,
    Binary,
    Chain,
}

impl Family {
    pub const ALL: [Family; 3] = [Family::StronglyConnected, Family::Binary, Family::Chain];

    pub fn name(self) -> &'static str {
        match self {
            Family::StronglyConnected => "strongly-connected",
            Family::Binary => "binary",
            Family::Chain => "chain",
        }
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Family {
    type Err = String;
    fn from_str(s: &str) -> Result<Family, String> {
        Family::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| format!("unknown family {s:?} (strongly-connected, binary, chain)"))
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast and fixed forever.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `low..=high` (the modulo bias is below 2^-59 for small ranges).
    pub fn between(&mut self, low: u64, high: u64) -> u64 {
        low + self.next_u64() % (high - low + 1)
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GenerateError {
    #[error("--parts must be at least 2 (got {0})")]
    TooFewParts(usize),
    #[error("--parts must be at most {max} for the {family} family (got {parts})")]
    TooManyParts {
        family: Family,
        parts: usize,
        max: usize,
    },
    #[error("the binary family needs a power of two parts (got {0})")]
    NotPowerOfTwo(usize),
    #[error("--agents must be at least 1")]
    NoAgents,
}

/// Generates one instance of `family`.
pub fn generate(
    family: Family,
    parts: usize,
    agents: usize,
    seed: u64,
) -> Result<Instance, GenerateError> {
    let max = match family {
        // 3^N actions: 14 parts already make a 2.4 million action, gigabyte-sized file.
        Family::StronglyConnected => 14,
        Family::Binary | Family::Chain => 256,
    };
    if parts < 2 {
        return Err(GenerateError::TooFewParts(parts));
    }
    if parts > max {
        return Err(GenerateError::TooManyParts { family, parts, max });
    }
    if family == Family::Binary && !parts.is_power_of_two() {
        return Err(GenerateError::NotPowerOfTwo(parts));
    }
    if agents == 0 {
        return Err(GenerateError::NoAgents);
    }
    let names = PartNames { parts };
    let agent_names: Vec<String> = (1..=agents).map(|k| format!("w{k}")).collect();
    let mut builder = Builder {
        names,
        agents: &agent_names,
        rng: SplitMix64::new(seed),
        nodes: Vec::new(),
        actions: Vec::new(),
    };
    match family {
        Family::StronglyConnected => {
            for set in 1u32..(1 << parts) {
                builder.node(
                    &(0..parts)
                        .filter(|&p| set & (1 << p) != 0)
                        .collect::<Vec<_>>(),
                );
            }
            for set in 1u32..(1 << parts) {
                let low = set & set.wrapping_neg();
                // Each split once: the half holding the lowest part is a proper subset.
                let mut half = (set - 1) & set;
                while half > 0 {
                    if half & low != 0 {
                        let bits = |s: u32| (0..parts).filter(move |&p| s & (1 << p) != 0);
                        builder.action(
                            &bits(set).collect::<Vec<_>>(),
                            &[bits(half).collect(), bits(set ^ half).collect()],
                        );
                    }
                    half = (half - 1) & set;
                }
            }
        }
        Family::Binary => {
            let mut width = 1;
            while width <= parts {
                for start in (0..parts).step_by(width) {
                    builder.node(&(start..start + width).collect::<Vec<_>>());
                }
                width *= 2;
            }
            let mut width = 2;
            while width <= parts {
                for start in (0..parts).step_by(width) {
                    let half = width / 2;
                    builder.action(
                        &(start..start + width).collect::<Vec<_>>(),
                        &[
                            (start..start + half).collect(),
                            (start + half..start + width).collect(),
                        ],
                    );
                }
                width *= 2;
            }
        }
        Family::Chain => {
            for len in 1..=parts {
                for start in 0..=parts - len {
                    builder.node(&(start..start + len).collect::<Vec<_>>());
                }
            }
            for len in 2..=parts {
                for start in 0..=parts - len {
                    for cut in start + 1..start + len {
                        builder.action(
                            &(start..start + len).collect::<Vec<_>>(),
                            &[(start..cut).collect(), (cut..start + len).collect()],
                        );
                    }
                }
            }
        }
    }
    Ok(Instance {
        agents: agent_names.clone(),
        root: builder.names.node_id(&(0..parts).collect::<Vec<_>>()),
        nodes: builder.nodes,
        actions: builder.actions,
        release: BTreeMap::new(),
    })
}

/// Part names A..Z (node ids their concatenation), or p1, p2, ... joined by `+` beyond 26.
struct PartNames {
    parts: usize,
}

impl PartNames {
    fn part(&self, p: usize) -> String {
        match u8::try_from(p) {
            Ok(letter) if self.parts <= 26 => char::from(b'A' + letter).to_string(),
            _ => format!("p{}", p + 1),
        }
    }

    fn node_id(&self, parts: &[usize]) -> String {
        let names: Vec<String> = parts.iter().map(|&p| self.part(p)).collect();
        names.join(if self.parts <= 26 { "" } else { "+" })
    }
}

struct Builder<'a> {
    names: PartNames,
    agents: &'a [String],
    rng: SplitMix64,
    nodes: Vec<NodeSpec>,
    actions: Vec<ActionSpec>,
}

impl Builder<'_> {
    fn node(&mut self, parts: &[usize]) {
        self.nodes.push(NodeSpec {
            id: self.names.node_id(parts),
            parts: parts.iter().map(|&p| self.names.part(p)).collect(),
        });
    }

    fn action(&mut self, output: &[usize], inputs: &[Vec<usize>]) {
        let cost = self
            .agents
            .iter()
            .map(|w| (w.clone(), Some(self.rng.between(1, 20) as f64)))
            .collect();
        self.actions.push(ActionSpec {
            id: format!("a{}", self.actions.len() + 1),
            output: self.names.node_id(output),
            inputs: inputs.iter().map(|i| self.names.node_id(i)).collect(),
            cost,
            handover: BTreeMap::new(),
        });
    }
}
