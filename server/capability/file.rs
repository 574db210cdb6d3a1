//! Capability files: the TOML an engineer writes to describe a cell's agents and a job's
//! actions (docs/capabilities.md). Owns reading one into [`Capabilities`] with every problem
//! found, each with its line and column. Pure: URDF models other than the built-in ones come
//! through the caller's `load` (the command line reads them beside the file).

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::cost::{Action, Agent, AgentKind, Capabilities, Skill, Weights};
use super::effort::{Capacity, Endurance};
use super::math::{Pose, Rot};
use super::urdf::{self, Model};
use crate::core::jobfile::line_column;
use crate::core::precedence::is_id_char;
use crate::core::validate::Problem;

/// The models shipped with Tandem, by the name a file gives in `model`.
pub(crate) const BUILT_IN: [(&str, &str); 2] = [
    ("panda", include_str!("models/panda.urdf")),
    ("human-arm", include_str!("models/human-arm.urdf")),
];

/// The built-in models' names, for messages: "panda, human-arm".
pub(crate) fn built_in_names() -> String {
    BUILT_IN.map(|(name, _)| name).join(", ")
}

/// The text of a built-in model.
pub fn built_in(name: &str) -> Option<&'static str> {
    BUILT_IN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

pub const MOST_AGENTS: usize = 16;
pub const MOST_ACTIONS: usize = 500;
/// Agents times the distinct places the actions name: each such reach is a few hundred
/// inverse-kinematics solves, some milliseconds (docs/capabilities.md gives the figures).
pub const MOST_REACHES: usize = 1000;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    agent: Vec<RawAgent>,
    #[serde(default)]
    action: Vec<RawAction>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgent {
    id: Spanned<String>,
    kind: AgentKind,
    model: Spanned<String>,
    skills: Vec<Skill>,
    #[serde(default)]
    base: [f64; 3],
    /// Degrees about the vertical.
    #[serde(default)]
    yaw: f64,
    endurance: Option<Spanned<RawCapacity>>,
    recovery: Option<Spanned<f64>>,
    torque_threshold: Option<Spanned<f64>>,
    weights: Option<Spanned<RawWeights>>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawCapacity {
    All(f64),
    PerJoint(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWeights {
    #[serde(default = "one")]
    complexity: f64,
    #[serde(default = "one")]
    dexterity: f64,
    #[serde(default = "one")]
    effort: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAction {
    id: Spanned<String>,
    skill: Skill,
    position: [f64; 3],
    from: Option<[f64; 3]>,
    load: Option<Spanned<f64>>,
    time: Spanned<f64>,
}

/// The fatigue constants an agent gets when its file says nothing: the paper's capacities
/// (100 for the cobot, 50 for the human); a cobot's motors shed fatigue faster than a
/// person's muscles and tire only under a larger torque.
pub(crate) fn default_endurance(kind: AgentKind) -> Endurance {
    match kind {
        AgentKind::Robot => Endurance {
            capacity: Capacity::All(100.0),
            recovery: 10.0,
            threshold: 0.5,
        },
        AgentKind::Human => Endurance {
            capacity: Capacity::All(50.0),
            recovery: 2.0,
            threshold: 0.1,
        },
    }
}

/// Reads a capability file. On failure, all problems, in file order.
pub fn read(
    text: &str,
    mut load: impl FnMut(&str) -> Result<String, String>,
) -> Result<Capabilities, Vec<Problem>> {
    let raw: RawFile = toml::from_str(text).map_err(|err| {
        let mut problem = Problem::new(None, None, err.message().trim().to_string());
        problem.at = err.span().map(|s| line_column(text, s.start));
        vec![problem]
    })?;
    // Each agent and place is hundreds of inverse-kinematics solves: a cell is a few agents
    // and a job some dozens of actions, and a file far beyond that is a mistake.
    for (what, count, most) in [
        ("agent", raw.agent.len(), MOST_AGENTS),
        ("action", raw.action.len(), MOST_ACTIONS),
    ] {
        if count > most {
            let message = format!("the file has {count} [[{what}]]; at most {most} are worked out");
            return Err(vec![Problem::new(None, Some(what), message)]);
        }
    }
    let mut report = Report {
        text,
        problems: Vec::new(),
        seen: Vec::new(),
    };
    let agents: Vec<Agent> = raw
        .agent
        .into_iter()
        .filter_map(|raw| agent(raw, &mut load, &mut report))
        .collect();
    report.seen.clear();
    let actions: Vec<Action> = raw
        .action
        .into_iter()
        .map(|raw| action(raw, &mut report))
        .collect();
    let mut problems = report.problems;
    problems.extend(too_many_reaches(agents.len(), &actions));
    if agents.is_empty() && problems.is_empty() {
        problems.push(Problem::new(
            None,
            Some("agent"),
            "the file has no [[agent]]".into(),
        ));
    }
    if actions.is_empty() {
        problems.push(Problem::new(
            None,
            Some("action"),
            "the file has no [[action]]".into(),
        ));
    }
    if problems.is_empty() {
        Ok(Capabilities { agents, actions })
    } else {
        problems.sort_by_key(|p| p.at.unwrap_or((usize::MAX, 0)));
        Err(problems)
    }
}

/// The problem of a file that asks for more reaches than are worked out, if it does.
fn too_many_reaches(agents: usize, actions: &[Action]) -> Option<Problem> {
    let mut places: Vec<[u64; 3]> = actions
        .iter()
        .flat_map(|a| [Some(a.position), a.from])
        .flatten()
        .map(|p| p.map(f64::to_bits))
        .collect();
    places.sort_unstable();
    places.dedup();
    let reaches = agents * places.len();
    (reaches > MOST_REACHES).then(|| {
        let message = format!(
            "{agents} agents at {} distinct places are {reaches} reaches; at most \
             {MOST_REACHES} are worked out (let actions share places, or split the file)",
            places.len()
        );
        Problem::new(None, Some("reaches"), message)
    })
}

/// The problems found so far, and the ids of the current section.
struct Report<'t> {
    text: &'t str,
    problems: Vec<Problem>,
    seen: Vec<String>,
}

impl Report<'_> {
    fn say(&mut self, id: &str, field: &'static str, span: Range<usize>, message: String) {
        let mut problem = Problem::new(Some(id), Some(field), message);
        problem.at = Some(line_column(self.text, span.start));
        self.problems.push(problem);
    }

    /// The number given, or `default`; said to be wrong when `good` refuses it.
    fn number(
        &mut self,
        id: &str,
        field: &'static str,
        given: Option<Spanned<f64>>,
        default: f64,
        good: fn(f64) -> bool,
        message: &str,
    ) -> f64 {
        let Some(given) = given else {
            return default;
        };
        let value = *given.get_ref();
        if !(value.is_finite() && good(value)) {
            self.say(id, field, given.span(), message.into());
        }
        value
    }

    fn id(&mut self, id: &Spanned<String>, what: &str) -> String {
        let (span, id) = (id.span(), id.get_ref().clone());
        if id.is_empty() || !id.chars().all(is_id_char) {
            let message = format!("{what} id {id:?} may hold only letters, digits and - _ . / :");
            self.say(&id, "id", span, message);
        } else if self.seen.contains(&id) {
            self.say(&id, "id", span, format!("a second {what} has id {id}"));
        }
        self.seen.push(id.clone());
        id
    }
}

/// An agent, or None when its model cannot be had (the problem is reported).
fn agent(
    raw: RawAgent,
    load: &mut impl FnMut(&str) -> Result<String, String>,
    report: &mut Report,
) -> Option<Agent> {
    let id = report.id(&raw.id, "agent");
    let name = raw.model.get_ref();
    let source = built_in(name).map_or_else(|| load(name), |text| Ok(text.to_string()));
    let model = source.and_then(|text| urdf::read(&text).map_err(|err| format!("{name}: {err}")));
    let mut model: Model = match model {
        Ok(model) => model,
        Err(message) => {
            report.say(&id, "model", raw.model.span(), message);
            return None;
        }
    };
    // Reachability is cached by model name; the file's own name for it is unique per file.
    model.name = name.clone();
    let defaults = default_endurance(raw.kind);
    let mut endurance = Endurance {
        capacity: defaults.capacity,
        recovery: report.number(
            &id,
            "recovery",
            raw.recovery,
            defaults.recovery,
            |r| r >= 0.0,
            "must be 0 or more",
        ),
        threshold: report.number(
            &id,
            "torque_threshold",
            raw.torque_threshold,
            defaults.threshold,
            |t| t >= 0.0,
            "must be 0 or more newton metres",
        ),
    };
    if let Some(capacity) = raw.endurance {
        let span = capacity.span();
        let values = match capacity.into_inner() {
            RawCapacity::All(c) => {
                endurance.capacity = Capacity::All(c);
                vec![c]
            }
            RawCapacity::PerJoint(cs) => {
                let joints = model.chains.iter().map(|c| c.joints.len());
                if let Some(n) = joints.clone().find(|&n| n != cs.len()) {
                    let message = format!(
                        "gives {} values; model {} has {n} joints per end link",
                        cs.len(),
                        model.name
                    );
                    report.say(&id, "endurance", span.clone(), message);
                }
                endurance.capacity = Capacity::PerJoint(cs.clone());
                cs
            }
        };
        if values.iter().any(|c| !(c.is_finite() && *c > 0.0)) {
            report.say(&id, "endurance", span, "must be above 0".into());
        }
    }
    let weights = match raw.weights {
        None => Weights::default(),
        Some(w) => {
            let span = w.span();
            let w = w.into_inner();
            if [w.complexity, w.dexterity, w.effort]
                .iter()
                .any(|b| !(b.is_finite() && *b >= 0.0))
            {
                report.say(&id, "weights", span, "each weight must be 0 or more".into());
            }
            Weights {
                complexity: w.complexity,
                dexterity: w.dexterity,
                effort: w.effort,
            }
        }
    };
    if raw.base.iter().chain([&raw.yaw]).any(|x| !x.is_finite()) {
        report.say(
            &id,
            "base",
            raw.id.span(),
            "base and yaw must be finite numbers".into(),
        );
    }
    Some(Agent {
        id,
        kind: raw.kind,
        skills: raw.skills,
        model,
        base: Pose::new(raw.base, Rot::from_rpy([0.0, 0.0, raw.yaw.to_radians()])),
        endurance,
        weights,
    })
}

fn action(raw: RawAction, report: &mut Report) -> Action {
    let id = report.id(&raw.id, "action");
    let load = report.number(
        &id,
        "load",
        raw.load,
        0.0,
        |l| l >= 0.0,
        "must be 0 or more kilograms",
    );
    let time = report.number(
        &id,
        "time",
        Some(raw.time),
        0.0,
        |t| t > 0.0,
        "must be more than 0 seconds",
    );
    let mut points = raw.position.iter().chain(raw.from.iter().flatten());
    if points.any(|x| !x.is_finite()) {
        report.say(
            &id,
            "position",
            raw.id.span(),
            "positions must be finite numbers".into(),
        );
    }
    Action {
        id,
        skill: raw.skill,
        position: raw.position,
        from: raw.from,
        load,
        time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AGENT: &str =
        "[[agent]]\nid = \"panda\"\nkind = \"robot\"\nmodel = \"panda\"\nskills = [\"hold\"]\n";

    fn no_files(name: &str) -> Result<String, String> {
        Err(format!("no file {name}"))
    }

    fn problems(text: &str) -> Vec<String> {
        match read(text, no_files) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(problems) => problems.iter().map(ToString::to_string).collect(),
        }
    }

    #[test]
    fn the_reference_file_reads_with_the_defaults_filled_in() {
        let text = include_str!("../../examples/aluminium-structure.capabilities.toml");
        let cell = read(text, no_files).expect("valid");
        assert_eq!(cell.agents.len(), 2);
        assert_eq!(cell.actions.len(), 8);
        let operator = &cell.agents[1];
        assert_eq!(operator.kind, AgentKind::Human);
        assert_eq!(operator.endurance.capacity, Capacity::All(50.0));
        assert_eq!(
            operator.endurance.recovery,
            default_endurance(AgentKind::Human).recovery
        );
        assert_eq!(operator.weights, Weights::default());
        // Yaw 180: the operator's right shoulder is on the cell's +y side.
        let right = operator
            .base
            .apply(operator.model.chains[0].joints[0].origin.translation);
        assert!((right[1] - 0.19).abs() < 1e-9 && (right[0] - 0.85).abs() < 1e-9);
        assert_eq!(cell.actions[0].from, Some([0.05, -0.55, 0.95]));
        assert_eq!(cell.actions[3].load, 0.0, "no load given is none");
    }

    #[test]
    fn every_problem_is_named_with_its_line() {
        let text = format!(
            "{AGENT}recovery = -1\n\n[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\nload = -2\ntime = 0\n\n[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n"
        );
        assert_eq!(
            problems(&text),
            [
                "6:12: panda: recovery: must be 0 or more",
                "12:8: a: load: must be 0 or more kilograms",
                "13:8: a: time: must be more than 0 seconds",
                "16:6: a: id: a second action has id a",
            ]
        );
    }

    #[test]
    fn unknown_skills_keys_and_models_are_refused() {
        let weld = AGENT.replace("\"hold\"", "\"weld\"");
        let said = problems(&format!(
            "{weld}[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n"
        ));
        assert!(
            said[0].starts_with("5:") && said[0].contains("unknown variant `weld`"),
            "{said:?}"
        );
        let typo = format!("{AGENT}[[action]]\nid = \"a\"\nskil = \"hold\"\n");
        assert!(problems(&typo)[0].contains("unknown field `skil`"));
        let elsewhere = AGENT.replace("model = \"panda\"", "model = \"ur5.urdf\"");
        let said = problems(&format!(
            "{elsewhere}[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n"
        ));
        assert_eq!(said[0], "4:9: panda: model: no file ur5.urdf");
        let joints = format!(
            "{AGENT}endurance = [100, 100]\n[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n"
        );
        assert_eq!(
            problems(&joints),
            ["6:13: panda: endurance: gives 2 values; model panda has 7 joints per end link"]
        );
        assert_eq!(problems(AGENT), ["action: the file has no [[action]]"]);
        let action = "[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n";
        let crowded = format!("{AGENT}{}", action.repeat(501));
        assert_eq!(
            problems(&crowded),
            ["action: the file has 501 [[action]]; at most 500 are worked out"]
        );
    }

    #[test]
    fn a_model_beside_the_file_comes_through_the_loader() {
        let own = AGENT.replace("model = \"panda\"", "model = \"mine.urdf\"");
        let text = format!(
            "{own}[[action]]\nid = \"a\"\nskill = \"hold\"\nposition = [0, 0, 0]\ntime = 1\n"
        );
        let cell = read(&text, |name| {
            assert_eq!(name, "mine.urdf");
            Ok(built_in("panda").expect("built in").to_string())
        })
        .expect("valid");
        assert_eq!(cell.agents[0].model.name, "mine.urdf");
    }
}

#[cfg(test)]
mod mangled {
    use proptest::prelude::*;

    use super::read;

    const REFERENCE: &str = include_str!("../../examples/aluminium-structure.capabilities.toml");

    /// The reference file with one stretch replaced: an engineer's typo, a pasted fragment.
    fn mangled() -> impl Strategy<Value = String> {
        let pieces = prop_oneof![
            Just(String::new()),
            Just("-".to_string()),
            Just("nan".to_string()),
            Just("inf".to_string()),
            Just("1e400".to_string()),
            Just("[[action]]".to_string()),
            Just("\"".to_string()),
            Just("[1, 2]".to_string()),
            "[ -~]{0,12}",
        ];
        (0..REFERENCE.len(), 0usize..12, pieces).prop_map(|(at, cut, piece)| {
            let start = (0..=at)
                .rev()
                .find(|&i| REFERENCE.is_char_boundary(i))
                .unwrap_or(0);
            let end = (start + cut).min(REFERENCE.len());
            let end = (end..=REFERENCE.len())
                .find(|&i| REFERENCE.is_char_boundary(i))
                .unwrap_or(REFERENCE.len());
            format!("{}{piece}{}", &REFERENCE[..start], &REFERENCE[end..])
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

        /// Whatever the typo, the file is read or refused with problems that say where,
        /// never a panic; a file that reads has only finite, sensible numbers in it.
        #[test]
        fn a_mangled_file_is_read_or_refused_with_its_place(text in mangled()) {
            match read(&text, |name| Err(format!("no file {name}"))) {
                Ok(cell) => {
                    for action in &cell.actions {
                        prop_assert!(action.time > 0.0 && action.time.is_finite());
                        prop_assert!(action.load >= 0.0 && action.load.is_finite());
                        prop_assert!(action.position.iter().all(|x| x.is_finite()));
                    }
                }
                Err(problems) => {
                    prop_assert!(!problems.is_empty());
                    for problem in &problems {
                        let whole_file = problem.task.is_none() && problem.message.starts_with("the file has no");
                        prop_assert!(problem.at.is_some() || whole_file, "{problem}");
                    }
                }
            }
        }
    }
}
