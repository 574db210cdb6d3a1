//! Instance validation: every refusal names its culprit.

use tandem::planner::instance::NodeSpec;
use tandem::planner::{Instance, Objective, Options, Problem, solve};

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

/// The instance's text as written (agents and nodes first: each action is resolved as it
/// is read) and with its keys sorted (actions first: resolved after reading).
fn texts(instance: &Instance) -> [String; 2] {
    let sorted = serde_json::to_value(instance).expect("an instance is JSON");
    let sorted = serde_json::to_string(&sorted).expect("a value is JSON");
    assert!(sorted.starts_with(r#"{"actions""#), "{sorted}");
    [instance.to_json(), sorted]
}

/// What validation says of the edited example, the same from a parsed instance and from
/// both texts.
fn refusal(edit: impl FnOnce(&mut Instance)) -> String {
    let mut instance = small_instance();
    edit(&mut instance);
    let said = |result: Result<Problem, _>| {
        result
            .err()
            .map(|e: tandem::planner::instance::InstanceError| e.to_string())
            .unwrap_or_else(|| "accepted".into())
    };
    let parsed = said(instance.validate());
    for text in texts(&instance) {
        assert_eq!(said(Instance::problem_from_json(&text)), parsed, "{text}");
    }
    parsed
}

#[test]
fn a_text_gives_the_problem_its_parsed_instance_gives_whichever_comes_first() {
    use tandem::planner::generate::{Family, generate};
    let instance = generate(Family::StronglyConnected, 4, 2, 1).expect("generated");
    let parsed = format!("{:?}", instance.validate().expect("valid"));
    for text in texts(&instance) {
        let read = Instance::problem_from_json(&text).expect("valid");
        assert_eq!(format!("{read:?}"), parsed);
    }
}

#[test]
fn a_text_with_a_field_unknown_missing_or_twice_is_refused_naming_it() {
    let refused = |text: &str| {
        Instance::problem_from_json(text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let unknown = refused(r#"{"agents": ["h"], "colour": "red"}"#);
    assert!(unknown.contains("unknown field `colour`"), "{unknown}");
    let missing = refused(r#"{"agents": ["h"], "nodes": [], "root": "A"}"#);
    assert!(missing.contains("missing field `actions`"), "{missing}");
    let twice = refused(r#"{"agents": ["h"], "agents": ["r"]}"#);
    assert!(twice.contains("duplicate field `agents`"), "{twice}");
    let late = refused(r#"{"agents": ["h"], "nodes": [], "root": "A", "actions": [], "x": 1}"#);
    assert!(
        late.contains("unknown field `x`") && late.contains("line 1"),
        "{late}"
    );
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
        r#"there is no way to build the root "AB" with finite cost: "AB" is made only by actions no agent can do"#
    );
}

#[test]
fn a_root_that_waits_on_a_subassembly_nothing_makes_names_that_subassembly() {
    let instance = Instance::from_json(
        r#"{"agents": ["r"],
            "nodes": [{"id": "A", "parts": ["A"]}, {"id": "B", "parts": ["B"]},
                      {"id": "C", "parts": ["C"]}, {"id": "AB", "parts": ["A", "B"]},
                      {"id": "ABC", "parts": ["A", "B", "C"]}],
            "root": "ABC",
            "actions": [{"id": "top", "output": "ABC", "inputs": ["AB", "C"], "cost": {"r": 3}}]}"#,
    )
    .expect("JSON");
    assert_eq!(
        instance.validate().err().map(|e| e.to_string()).as_deref(),
        Some(
            r#"there is no way to build the root "ABC" with finite cost: "AB" is made by no action"#
        )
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
fn a_hand_over_of_no_time_is_refused_naming_the_action_and_the_agent() {
    let message = refusal(|i| {
        i.actions[0].handover.insert("h".into(), 0.0);
    });
    assert_eq!(
        message,
        r#"action "a1" gives agent "h" a hand-over of 0 seconds; a hand-over takes time, leave it out if there is none"#
    );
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
