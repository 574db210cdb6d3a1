//! The Gantt timeline of a run as SVG, made on the server: a lane per actor, a bar per task
//! execution labelled with its task id, failed executions and inserted recovery tasks
//! marked, and the functional delay (an actor ready and waiting for another's task) shaded.

use super::markup::{D1, Markup, Svg};
use crate::core::fluency::{self, Execution};
use crate::core::job::ActorKind;

const LANE_H: f64 = 44.0;
const LABEL_W: f64 = 110.0;
const MARGIN: f64 = 20.0;
const AXIS_H: f64 = 28.0;

/// The timeline of `executions`, with a lane for each of `actors` (in that order).
pub(crate) fn gantt(
    actors: &[(String, ActorKind)],
    executions: &[Execution],
    width: f64,
) -> Markup {
    let t0 = executions
        .iter()
        .map(|e| e.start)
        .fold(f64::INFINITY, f64::min);
    let t0 = if t0.is_finite() { t0 } else { 0.0 };
    let end = executions.iter().map(|e| e.end - t0).fold(1.0, f64::max);
    let plot = (width - LABEL_W - 2.0 * MARGIN).max(100.0);
    let x = |t: f64| MARGIN + LABEL_W + (t - t0) / end * plot;
    let height = 2.0 * MARGIN + AXIS_H + LANE_H * actors.len().max(1) as f64 + 24.0;
    let mut svg = Svg::new(
        width,
        height,
        &[
            ("class", &"gantt"),
            ("font-family", &"sans-serif"),
            ("font-size", &11),
        ],
    );
    svg.open("defs", &[])
        .open(
            "pattern",
            &[
                ("id", &"waiting"),
                ("width", &6),
                ("height", &6),
                ("patternUnits", &"userSpaceOnUse"),
                ("patternTransform", &"rotate(45)"),
            ],
        )
        .leaf(
            "rect",
            &[("width", &3), ("height", &6), ("fill", &"#d9d9d9")],
        )
        .close()
        .close();
    svg.leaf(
        "rect",
        &[("width", &"100%"), ("height", &"100%"), ("fill", &"#fff")],
    );
    // Time axis: a tick about every tenth of the run, on a round number of seconds.
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0]
        .into_iter()
        .find(|s| end / s <= 12.0)
        .unwrap_or(1800.0);
    let mut tick = 0.0;
    while tick <= end + 1e-9 {
        let tx = D1(x(t0 + tick));
        svg.leaf(
            "line",
            &[
                ("x1", &tx),
                ("y1", &D1(MARGIN + AXIS_H - 6.0)),
                ("x2", &tx),
                ("y2", &D1(height - MARGIN - 24.0)),
                ("stroke", &"#eee"),
            ],
        );
        svg.element(
            "text",
            &[
                ("x", &tx),
                ("y", &D1(MARGIN + 12.0)),
                ("text-anchor", &"middle"),
                ("fill", &"#666"),
            ],
            format_args!("{tick} s"),
        );
        tick += step;
    }
    for (lane, (actor, kind)) in actors.iter().enumerate() {
        let top = MARGIN + AXIS_H + LANE_H * lane as f64;
        svg.open("g", &[("class", &"lane"), ("data-actor", actor)]);
        svg.element(
            "text",
            &[
                ("x", &MARGIN),
                ("y", &D1(top + 18.0)),
                ("font-weight", &"bold"),
            ],
            actor,
        );
        svg.element(
            "text",
            &[("x", &MARGIN), ("y", &D1(top + 32.0)), ("fill", &"#777")],
            kind.as_str(),
        );
        svg.leaf(
            "line",
            &[
                ("x1", &D1(MARGIN + LABEL_W)),
                ("y1", &D1(top + LANE_H)),
                ("x2", &D1(width - MARGIN)),
                ("y2", &D1(top + LANE_H)),
                ("stroke", &"#ccc"),
            ],
        );
        let mut mine: Vec<&Execution> = executions.iter().filter(|e| &e.actor == actor).collect();
        mine.sort_by(|a, b| a.start.total_cmp(&b.start));
        for (free, e) in fluency::waits(&mine, t0) {
            svg.open(
                "rect",
                &[
                    ("class", &"waiting"),
                    ("x", &D1(x(free))),
                    ("y", &D1(top + 6.0)),
                    ("width", &D1(x(e.start) - x(free))),
                    ("height", &D1(LANE_H - 12.0)),
                    ("fill", &"url(#waiting)"),
                ],
            );
            svg.element(
                "title",
                &[],
                format_args!("{actor} waits {:.1} s for {}", e.start - free, e.task),
            );
            svg.close();
        }
        for e in &mine {
            let recovery = e.task.contains("/restore-") || e.task.contains("/correct-");
            let (class, fill) = match (e.failed, recovery, kind) {
                (true, _, _) => ("bar failed", "#d62728"),
                (false, true, _) => ("bar recovery", "#9467bd"),
                (false, false, ActorKind::Human) => ("bar", "#4e79a7"),
                (false, false, ActorKind::Robot) => ("bar", "#f28e2b"),
            };
            let (bx, bw) = (x(e.start), (x(e.end) - x(e.start)).max(1.0));
            svg.open("g", &[("class", &class), ("data-task", &e.task)]);
            svg.leaf(
                "rect",
                &[
                    ("x", &D1(bx)),
                    ("y", &D1(top + 8.0)),
                    ("width", &D1(bw)),
                    ("height", &D1(LANE_H - 16.0)),
                    ("rx", &3),
                    ("fill", &fill),
                    ("stroke", &"#333"),
                ],
            );
            svg.element(
                "title",
                &[],
                format_args!(
                    "{} {:.1}-{:.1} s{}",
                    e.task,
                    e.start - t0,
                    e.end - t0,
                    if e.failed { ", failed" } else { "" }
                ),
            );
            if bw > 7.0 * e.task.chars().count() as f64 * 0.8 {
                svg.element(
                    "text",
                    &[
                        ("x", &D1(bx + 4.0)),
                        ("y", &D1(top + LANE_H / 2.0 + 4.0)),
                        ("fill", &"#fff"),
                    ],
                    format_args!("{}{}", if e.failed { "✗ " } else { "" }, e.task),
                );
            }
            svg.close();
        }
        svg.close();
    }
    svg.element(
        "text",
        &[
            ("x", &MARGIN),
            ("y", &D1(height - MARGIN + 4.0)),
            ("fill", &"#444"),
        ],
        "Bars: tasks (red: failed, purple: inserted recovery); hatched: waiting, ready, for another actor's task.",
    );
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;
    use crate::core::sim::{self, Scenario};

    #[test]
    fn a_run_has_a_lane_per_actor_and_a_bar_per_execution() {
        let job = jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap();
        let scenario = Scenario {
            level: 1,
            failures: vec![("T4".into(), None)],
            ..Scenario::default()
        };
        let outcome = sim::simulate(&job, &scenario).unwrap();
        let actors: Vec<(String, ActorKind)> =
            job.actors.iter().map(|a| (a.id.clone(), a.kind)).collect();
        let svg = gantt(&actors, &outcome.executions, 900.0);
        let svg = svg.into_string();
        assert_eq!(svg.matches(r#"<g class="lane""#).count(), 2);
        assert_eq!(
            svg.matches(r#"<g class="bar"#).count(),
            outcome.executions.len()
        );
        assert_eq!(
            svg.matches(r#"<g class="bar failed" data-task="T4""#)
                .count(),
            1
        );
        assert_eq!(svg.matches(r#"<g class="bar recovery""#).count(), 2);
        assert!(
            svg.contains(r#"class="waiting""#),
            "the operator waits for the robot's connectors"
        );
    }
}
