//! The team-level planner, from the outside: on random small instances of every family and
//! objective its cost equals an exhaustive search written here independently, its plans are
//! valid and cost what they say; bad instances are refused naming the culprit; and the
//! `tandem plan` command line behaves as issue 6 describes.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::process::Command;

use proptest::prelude::*;
use tandem::planner::generate::{Family, SplitMix64, generate};
use tandem::planner::instance::{ActionSpec, NodeSpec};
use tandem::planner::{Instance, Objective, Options, solve};

// ---------------------------------------------------------------------------------------
// The exhaustive search: every choice of producing actions, every agent and helper for
// each, and then every order (makespan), every split into steps (step-max), or none (total).

struct Brute<'a> {
    instance: &'a Instance,
    node: HashMap<&'a str, usize>,
}

/// (action, doer, helper, doer's time, helper's time)
type Pick = (usize, usize, Option<usize>, f64, f64);

impl<'a> Brute<'a> {
    fn new(instance: &'a Instance) -> Self {
        let node = instance
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.id.as_str(), i))
            .collect();
        Brute { instance, node }
    }

    fn atomic(&self, id: &str) -> bool {
        self.instance.nodes[self.node[id]].parts.len() == 1
    }

    fn best(&self, objective: Objective) -> f64 {
        let mut best = f64::INFINITY;
        let root = self.instance.root.as_str();
        self.select(
            vec![root],
            &mut BTreeMap::new(),
            &mut |chosen: &[usize]| {
                self.assign(chosen, &mut Vec::new(), &mut |picks: &[Pick]| {
                    best = best.min(self.cost(picks, objective));
                });
            },
        );
        best
    }

    /// Every way to pick one producing action for each subassembly the root needs.
    fn select(
        &self,
        mut todo: Vec<&'a str>,
        chosen: &mut BTreeMap<&'a str, usize>,
        visit: &mut dyn FnMut(&[usize]),
    ) {
        let Some(node) = todo.pop() else {
            visit(&chosen.values().copied().collect::<Vec<_>>());
            return;
        };
        if self.atomic(node) || chosen.contains_key(node) {
            return self.select(todo, chosen, visit);
        }
        for (a, action) in self
            .instance
            .actions
            .iter()
            .enumerate()
            .filter(|(_, a)| a.output == node)
        {
            chosen.insert(node, a);
            let mut next = todo.clone();
            next.extend(action.inputs.iter().map(String::as_str));
            self.select(next, chosen, visit);
            chosen.remove(node);
        }
    }

    fn assign(&self, chosen: &[usize], picks: &mut Vec<Pick>, visit: &mut dyn FnMut(&[Pick])) {
        let Some((&a, rest)) = chosen.split_first() else {
            return visit(picks);
        };
        let action = &self.instance.actions[a];
        for (w, name) in self.instance.agents.iter().enumerate() {
            let Some(Some(cost)) = action.cost.get(name) else {
                continue;
            };
            match action.handover.get(name) {
                None => {
                    picks.push((a, w, None, *cost, 0.0));
                    self.assign(rest, picks, visit);
                    picks.pop();
                }
                Some(&h) => {
                    for helper in (0..self.instance.agents.len()).filter(|&x| x != w) {
                        picks.push((a, w, Some(helper), cost + h, h));
                        self.assign(rest, picks, visit);
                        picks.pop();
                    }
                }
            }
        }
    }

    /// Indices of the picks whose outputs pick `i` consumes.
    fn inputs_of(&self, picks: &[Pick], i: usize) -> Vec<usize> {
        let inputs = &self.instance.actions[picks[i].0].inputs;
        (0..picks.len())
            .filter(|&j| inputs.contains(&self.instance.actions[picks[j].0].output))
            .collect()
    }

    fn cost(&self, picks: &[Pick], objective: Objective) -> f64 {
        let n = picks.len();
        let needs: Vec<Vec<usize>> = (0..n).map(|i| self.inputs_of(picks, i)).collect();
        match objective {
            Objective::Total => picks.iter().map(|p| p.3 + p.4).sum(),
            Objective::Makespan => {
                let release: Vec<f64> = self
                    .instance
                    .agents
                    .iter()
                    .map(|a| self.instance.release.get(a).copied().unwrap_or(0.0))
                    .collect();
                let mut best = f64::INFINITY;
                orders(n, &needs, &mut Vec::new(), &mut |order: &[usize]| {
                    let (mut free, mut end) = (release.clone(), vec![0.0f64; n]);
                    for &i in order {
                        let (_, w, helper, d, h) = picks[i];
                        let mut start = needs[i].iter().map(|&j| end[j]).fold(free[w], f64::max);
                        if let Some(x) = helper {
                            start = start.max(free[x]);
                            free[x] = start + h;
                        }
                        end[i] = start + d;
                        free[w] = end[i];
                    }
                    best = best.min(end.iter().copied().fold(0.0, f64::max));
                });
                best
            }
            Objective::StepMax => {
                let mut memo = HashMap::new();
                steps(picks, &needs, 0, &mut memo)
            }
        }
    }
}

/// Every order of `n` picks with each after the picks it needs.
fn orders(n: usize, needs: &[Vec<usize>], order: &mut Vec<usize>, visit: &mut dyn FnMut(&[usize])) {
    if order.len() == n {
        return visit(order);
    }
    for i in 0..n {
        if !order.contains(&i) && needs[i].iter().all(|j| order.contains(j)) {
            order.push(i);
            orders(n, needs, order, visit);
            order.pop();
        }
    }
}

/// Least sum of step maxima to do the picks not in `done`, each step using distinct agents.
fn steps(picks: &[Pick], needs: &[Vec<usize>], done: u32, memo: &mut HashMap<u32, f64>) -> f64 {
    let n = picks.len();
    if done == (1u32 << n) - 1 {
        return 0.0;
    }
    if let Some(&c) = memo.get(&done) {
        return c;
    }
    let ready: Vec<usize> = (0..n)
        .filter(|&i| done & (1 << i) == 0 && needs[i].iter().all(|&j| done & (1 << j) != 0))
        .collect();
    let mut best = f64::INFINITY;
    for subset in 1u32..(1 << ready.len()) {
        let members: Vec<usize> = (0..ready.len())
            .filter(|&k| subset & (1 << k) != 0)
            .map(|k| ready[k])
            .collect();
        let mut agents: Vec<usize> = members
            .iter()
            .flat_map(|&i| std::iter::once(picks[i].1).chain(picks[i].2))
            .collect();
        let count = agents.len();
        agents.sort_unstable();
        agents.dedup();
        if agents.len() < count {
            continue;
        }
        let length = members.iter().map(|&i| picks[i].3).fold(0.0, f64::max);
        let mask = members.iter().fold(done, |m, &i| m | 1 << i);
        best = best.min(length + steps(picks, needs, mask, memo));
    }
    memo.insert(done, best);
    best
}

// ---------------------------------------------------------------------------------------
// Random small instances: a family, then random hand-overs, gaps and release times.

fn roughen(mut instance: Instance, seed: u64) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let agents = instance.agents.clone();
    for action in &mut instance.actions {
        for agent in &agents {
            match rng.between(0, 9) {
                0 => {
                    action.cost.insert(agent.clone(), None);
                }
                1 | 2 => {
                    action
                        .handover
                        .insert(agent.clone(), rng.between(1, 8) as f64);
                }
                _ => {}
            }
        }
    }
    for agent in &agents {
        if rng.between(0, 2) == 0 {
            instance
                .release
                .insert(agent.clone(), rng.between(1, 10) as f64);
        }
    }
    instance
}

/// A job-like graph where one subassembly feeds two actions: S is needed by T1 and T2.
fn shared_instance(seed: u64, agents: usize) -> Instance {
    let mut rng = SplitMix64::new(seed);
    let names: Vec<String> = (1..=agents).map(|k| format!("w{k}")).collect();
    let node = |id: &str, parts: &[&str]| NodeSpec {
        id: id.into(),
        parts: parts.iter().map(|p| p.to_string()).collect(),
    };
    let mut action = |id: &str, output: &str, inputs: &[&str]| ActionSpec {
        id: id.into(),
        output: output.into(),
        inputs: inputs.iter().map(|i| i.to_string()).collect(),
        cost: names
            .iter()
            .map(|w| (w.clone(), Some(rng.between(1, 20) as f64)))
            .collect(),
        handover: BTreeMap::new(),
    };
    let actions = vec![
        action("s", "S", &["A", "B"]),
        action("t1", "T1", &["S", "C"]),
        action("t2", "T2", &["S", "D"]),
        action("t2b", "T2", &["B", "D"]),
        action("r", "R", &["T1", "T2"]),
    ];
    Instance {
        agents: names.clone(),
        nodes: vec![
            node("A", &["A"]),
            node("B", &["B"]),
            node("C", &["C"]),
            node("D", &["D"]),
            node("S", &["A", "B"]),
            node("T1", &["A", "B", "C"]),
            node("T2", &["A", "B", "D"]),
            node("R", &["A", "B", "C", "D"]),
        ],
        root: "R".into(),
        actions,
        release: BTreeMap::new(),
    }
}

fn assert_planner_matches_brute_force(instance: &Instance) -> Result<(), TestCaseError> {
    // Random gaps may leave no finite way to the root; such instances are refused.
    let Ok(problem) = instance.validate() else {
        return Ok(());
    };
    let brute = Brute::new(instance);
    for objective in Objective::ALL {
        let expected = brute.best(objective);
        for baseline in [false, true] {
            let outcome = solve(
                &problem,
                objective,
                Options {
                    baseline,
                    timeout: None,
                },
            );
            prop_assert!(outcome.optimal);
            let cost = outcome.cost.unwrap_or(f64::NAN);
            prop_assert_eq!(
                cost,
                expected,
                "{} (baseline {}) on {}",
                objective,
                baseline,
                instance.to_json()
            );
            prop_assert_eq!(outcome.plan.check(&problem, objective), Ok(()));
            prop_assert_eq!(outcome.plan.cost(objective), cost);
        }
    }
    Ok(())
}

fn small_family() -> impl Strategy<Value = (Family, usize, usize)> {
    prop_oneof![
        (3usize..=5, 1usize..=3).prop_map(|(n, k)| (Family::StronglyConnected, n, k)),
        (prop_oneof![Just(2usize), Just(4)], 1usize..=3).prop_map(|(n, k)| (Family::Binary, n, k)),
        (3usize..=5, 1usize..=3).prop_map(|(n, k)| (Family::Chain, n, k)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_planner_finds_the_exhaustive_optimum_with_a_valid_plan_on_every_family(
        (family, parts, agents) in small_family(), seed in any::<u64>(), rough in any::<u64>(), plain in any::<bool>(),
    ) {
        let instance = generate(family, parts, agents, seed).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let instance = if plain { instance } else { roughen(instance, rough) };
        assert_planner_matches_brute_force(&instance)?;
    }

    #[test]
    fn a_subassembly_feeding_two_actions_is_built_once_and_the_optimum_is_found(
        seed in any::<u64>(), agents in 1usize..=3, rough in any::<u64>(),
    ) {
        assert_planner_matches_brute_force(&roughen(shared_instance(seed, agents), rough))?;
    }
}

#[test]
fn binary_eight_parts_with_three_agents_matches_the_exhaustive_optimum() {
    for seed in 1..=2 {
        let instance = generate(Family::Binary, 8, 3, seed).expect("generated");
        assert_planner_matches_brute_force(&instance).expect("matches");
    }
}

// ---------------------------------------------------------------------------------------
// Instance validation: every refusal names its culprit.

fn small_instance() -> Instance {
    Instance::from_json(
        r#"{"agents": ["r1", "h"],
            "nodes": [{"id": "A", "parts": ["A"]}, {"id": "B", "parts": ["B"]},
                      {"id": "AB", "parts": ["A", "B"]}],
            "root": "AB",
            "actions": [{"id": "a1", "output": "AB", "inputs": ["A", "B"],
                         "cost": {"r1": null, "h": 20}, "handover": {"h": 8}}]}"#,
    )
    .expect("the example parses")
}

fn refusal(edit: impl FnOnce(&mut Instance)) -> String {
    let mut instance = small_instance();
    edit(&mut instance);
    instance
        .validate()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_else(|| "accepted".into())
}

#[test]
fn the_example_instance_is_accepted_and_its_hand_over_occupies_both_agents() {
    let problem = small_instance().validate().expect("valid");
    let outcome = solve(&problem, Objective::Makespan, Options::default());
    assert_eq!(outcome.cost, Some(28.0));
    let helper = outcome
        .plan
        .entries
        .iter()
        .find(|e| e.hands_to.is_some())
        .expect("a hand-over entry");
    assert_eq!((helper.agent, helper.start, helper.end), (0, 0.0, 8.0));
    assert_eq!(
        solve(&problem, Objective::Total, Options::default()).cost,
        Some(36.0)
    );
}

#[test]
fn an_unknown_node_is_refused_naming_the_action_and_the_node() {
    let message = refusal(|i| i.actions[0].inputs[1] = "Z".into());
    assert_eq!(message, r#"action "a1" names unknown node "Z""#);
}

#[test]
fn an_action_producing_an_atomic_node_is_refused() {
    let message = refusal(|i| i.actions[0].output = "A".into());
    assert!(
        message.contains(r#"action "a1" produces atomic node "A""#),
        "{message}"
    );
}

#[test]
fn a_cycle_is_refused_naming_a_node_on_it() {
    let message = refusal(|i| {
        let mut back = i.actions[0].clone();
        back.id = "a2".into();
        i.nodes.push(NodeSpec {
            id: "ABC".into(),
            parts: vec!["A".into(), "B".into(), "C".into()],
        });
        back.output = "ABC".into();
        back.inputs = vec!["AB".into()];
        i.actions[0].inputs = vec!["ABC".into()];
        i.actions.push(back);
    });
    assert!(
        message == r#"node "AB" is part of a cycle"#
            || message == r#"node "ABC" is part of a cycle"#,
        "{message}"
    );
}

#[test]
fn a_root_without_a_finite_way_to_build_it_is_refused() {
    let message = refusal(|i| {
        i.actions[0].cost.insert("h".into(), None);
    });
    assert_eq!(
        message,
        r#"there is no way to build the root "AB" with finite cost"#
    );
}

#[test]
fn an_unknown_agent_is_refused_naming_the_action_and_the_agent() {
    let message = refusal(|i| {
        i.actions[0].handover.insert("robot9".into(), 3.0);
    });
    assert_eq!(message, r#"action "a1" names unknown agent "robot9""#);
}

#[test]
fn an_unknown_root_duplicates_and_bad_json_are_refused() {
    assert_eq!(
        refusal(|i| i.root = "XY".into()),
        r#"the root "XY" is not a known node"#
    );
    assert_eq!(
        refusal(|i| i.agents.push("h".into())),
        r#"agent "h" is listed twice"#
    );
    assert_eq!(
        refusal(|i| i.actions.push(i.actions[0].clone())),
        r#"action "a1" is listed twice"#
    );
    let json = Instance::from_json(r#"{"agents": []}"#)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(json.starts_with("not a valid instance file"), "{json}");
}

// ---------------------------------------------------------------------------------------
// The command line, run as a user would.

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-planner-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn tandem(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(args)
        .output()
        .expect("tandem runs");
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    (
        out.status.code().unwrap_or(-1),
        text(out.stdout),
        text(out.stderr),
    )
}

fn generated(dir: &std::path::Path, family: &str, parts: &str, agents: &str) -> String {
    let (code, json, err) = tandem(&[
        "plan", "generate", "--family", family, "--parts", parts, "--agents", agents, "--seed", "3",
    ]);
    assert_eq!(code, 0, "{err}");
    let file = dir.join(format!("{family}-{parts}.json"));
    std::fs::write(&file, json).expect("written");
    file.to_string_lossy().into_owned()
}

#[test]
fn planning_a_generated_instance_prints_the_answer_object() {
    let dir = scratch("plan");
    let file = generated(&dir, "chain", "5", "2");
    let (code, out, err) = tandem(&["plan", &file, "--objective", "makespan"]);
    assert_eq!(code, 0, "{err}");
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert!(
        out.starts_with(r#"{"objective":"makespan","cost":"#),
        "{out}"
    );
    assert_eq!(answer["optimal"], true);
    assert!(answer["expanded"].as_u64().is_some() && answer["millis"].as_f64().is_some());
    let plan = answer["plan"].as_array().expect("plan");
    assert_eq!(plan.len(), 4, "a chain of 5 parts takes 4 joins");
    let last_end = plan
        .iter()
        .filter_map(|e| e["end"].as_f64())
        .fold(0.0, f64::max);
    assert_eq!(answer["cost"].as_f64(), Some(last_end));
    for key in ["action", "agent", "start", "end"] {
        assert!(plan[0].get(key).is_some(), "entry lacks {key}");
    }
}

#[test]
fn the_baseline_flag_gives_the_same_cost() {
    let dir = scratch("baseline");
    let file = generated(&dir, "strongly-connected", "5", "2");
    let cost = |extra: &[&str]| {
        let mut args = vec!["plan", file.as_str(), "--objective", "step-max"];
        args.extend(extra);
        let (code, out, err) = tandem(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).expect("JSON")["cost"].as_f64()
    };
    assert_eq!(cost(&[]), cost(&["--baseline"]));
}

#[test]
fn a_timeout_prints_the_best_plan_so_far_and_exits_4() {
    let dir = scratch("timeout");
    let file = generated(&dir, "binary", "16", "3");
    let (code, out, _) = tandem(&["plan", &file, "--objective", "step-max", "--timeout", "0"]);
    assert_eq!(code, 4);
    let answer: serde_json::Value = serde_json::from_str(&out).expect("JSON");
    assert_eq!(answer["optimal"], false);
    assert_eq!(
        answer["plan"].as_array().map(Vec::len),
        Some(15),
        "a plan is still printed"
    );
}

#[test]
fn bad_flags_and_bad_files_exit_1_with_a_message() {
    let dir = scratch("bad");
    let file = generated(&dir, "chain", "3", "1");
    let (code, _, err) = tandem(&["plan", &file, "--objective", "fastest"]);
    assert_eq!(code, 1);
    assert!(err.contains("fastest"), "{err}");
    let (code, _, err) = tandem(&["plan", "/nonexistent/job.json", "--objective", "total"]);
    assert_eq!(
        (code, err.contains("/nonexistent/job.json")),
        (1, true),
        "{err}"
    );
    let broken = dir.join("broken.json");
    std::fs::write(
        &broken,
        r#"{"agents":["w"],"nodes":[],"root":"R","actions":[]}"#,
    )
    .expect("written");
    let (code, _, err) = tandem(&["plan", &broken.to_string_lossy(), "--objective", "total"]);
    assert_eq!(
        (code, err.contains(r#"the root "R" is not a known node"#)),
        (1, true),
        "{err}"
    );
    let (code, _, err) = tandem(&["plan", "generate", "--family", "binary", "--parts", "6"]);
    assert_eq!((code, err.contains("power of two")), (1, true), "{err}");
}

#[test]
fn generating_twice_with_one_seed_gives_the_same_instance() {
    let args = [
        "plan",
        "generate",
        "--family",
        "strongly-connected",
        "--parts",
        "4",
        "--agents",
        "3",
        "--seed",
        "9",
    ];
    let (first, second) = (tandem(&args).1, tandem(&args).1);
    assert_eq!(first, second);
    let instance = Instance::from_json(&first).expect("an instance");
    assert_eq!((instance.nodes.len(), instance.actions.len()), (15, 25));
}

#[test]
fn importing_a_flexhrc_graph_with_a_subgraph_gives_a_plannable_instance() {
    let dir = scratch("flexhrc");
    std::fs::write(
        dir.join("table.txt"),
        "table 5 T\nT 1\nL 0\nP 0\nA 2\nB 3\narc1 2 T 4 -\nL\nP\narc2 2 L 5 legs.txt\nA\nB\n",
    )
    .expect("written");
    std::fs::write(
        dir.join("legs.txt"),
        "legs 3 LL\nLL 0\nA 0\nB 1\ns1 2 LL 2 -\nA\nB\n",
    )
    .expect("written");
    let (code, json, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("table.txt").to_string_lossy(),
    ]);
    assert_eq!(code, 0, "{err}");
    let instance = Instance::from_json(&json).expect("an instance");
    let problem = instance.validate().expect("valid");
    // arc1 costs 4 + T's 1; arc2 expands into s1: 2 + LL's 0, plus arc2's 5 + L's 0.
    assert_eq!(
        solve(&problem, Objective::Total, Options::default()).cost,
        Some(12.0)
    );
}

#[test]
fn a_broken_flexhrc_file_is_refused_naming_the_line() {
    let dir = scratch("flexhrc-bad");
    std::fs::write(dir.join("bad.txt"), "g 2 R\nR 1\nQ\n").expect("written");
    let (code, _, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("bad.txt").to_string_lossy(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.txt:3:"), "{err}");
    std::fs::write(dir.join("arc.txt"), "g 2 R\nR 1\nQ 0\nx 1 R 2 -\nZ\n").expect("written");
    let (_, _, err) = tandem(&[
        "plan",
        "import-flexhrc",
        &dir.join("arc.txt").to_string_lossy(),
    ]);
    assert!(
        err.contains(r#"arc.txt:5: hyper-arc "x" names unknown node "Z""#),
        "{err}"
    );
}
