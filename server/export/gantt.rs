//! The Gantt timeline of a run as SVG, made on the server: a lane per actor, a bar per task
//! execution labelled with its task id, failed executions and inserted recovery tasks
//! marked, and the functional delay (an actor ready and waiting for another's task) shaded.

use std::fmt::Write;

use super::escape;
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
) -> String {
    let t0 = executions
        .iter()
        .map(|e| e.start)
        .fold(f64::INFINITY, f64::min);
    let t0 = if t0.is_finite() { t0 } else { 0.0 };
    let end = executions.iter().map(|e| e.end - t0).fold(1.0, f64::max);
    let plot = (width - LABEL_W - 2.0 * MARGIN).max(100.0);
    let x = |t: f64| MARGIN + LABEL_W + (t - t0) / end * plot;
    let height = 2.0 * MARGIN + AXIS_H + LANE_H * actors.len().max(1) as f64 + 24.0;
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" class="gantt" viewBox="0 0 {width:.0} {height:.0}" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="11">"#
    );
    svg += r##"<defs><pattern id="waiting" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="3" height="6" fill="#d9d9d9"/></pattern></defs><rect width="100%" height="100%" fill="#fff"/>"##;
    // Time axis: a tick about every tenth of the run, on a round number of seconds.
    let step = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0]
        .into_iter()
        .find(|s| end / s <= 12.0)
        .unwrap_or(1800.0);
    let mut tick = 0.0;
    while tick <= end + 1e-9 {
        let tx = x(t0 + tick);
        let _ = write!(
            svg,
            r##"<line x1="{tx:.1}" y1="{:.1}" x2="{tx:.1}" y2="{:.1}" stroke="#eee"/><text x="{tx:.1}" y="{:.1}" text-anchor="middle" fill="#666">{tick} s</text>"##,
            MARGIN + AXIS_H - 6.0,
            height - MARGIN - 24.0,
            MARGIN + 12.0
        );
        tick += step;
    }
    for (lane, (actor, kind)) in actors.iter().enumerate() {
        let top = MARGIN + AXIS_H + LANE_H * lane as f64;
        let _ = write!(svg, r#"<g class="lane" data-actor="{}">"#, escape(actor));
        let _ = write!(
            svg,
            r##"<text x="{MARGIN}" y="{:.1}" font-weight="bold">{}</text><text x="{MARGIN}" y="{:.1}" fill="#777">{}</text>"##,
            top + 18.0,
            escape(actor),
            top + 32.0,
            kind.as_str()
        );
        let _ = write!(
            svg,
            r##"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#ccc"/>"##,
            MARGIN + LABEL_W,
            top + LANE_H,
            width - MARGIN,
            top + LANE_H
        );
        let mut mine: Vec<&Execution> = executions.iter().filter(|e| &e.actor == actor).collect();
        mine.sort_by(|a, b| a.start.total_cmp(&b.start));
        for (free, e) in fluency::waits(&mine, t0) {
            let _ = write!(
                svg,
                r#"<rect class="waiting" x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="url(#waiting)"><title>{actor} waits {:.1} s for {}</title></rect>"#,
                x(free),
                top + 6.0,
                x(e.start) - x(free),
                LANE_H - 12.0,
                e.start - free,
                escape(&e.task)
            );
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
            let _ = write!(
                svg,
                r##"<g class="{class}" data-task="{}"><rect x="{bx:.1}" y="{:.1}" width="{bw:.1}" height="{:.1}" rx="3" fill="{fill}" stroke="#333"/><title>{} {:.1}-{:.1} s{}</title>"##,
                escape(&e.task),
                top + 8.0,
                LANE_H - 16.0,
                escape(&e.task),
                e.start - t0,
                e.end - t0,
                if e.failed { ", failed" } else { "" }
            );
            if bw > 7.0 * e.task.len() as f64 * 0.8 {
                let _ = write!(
                    svg,
                    r##"<text x="{:.1}" y="{:.1}" fill="#fff">{}{}</text>"##,
                    bx + 4.0,
                    top + LANE_H / 2.0 + 4.0,
                    if e.failed { "✗ " } else { "" },
                    escape(&e.task)
                );
            }
            svg += "</g>";
        }
        svg += "</g>";
    }
    let _ = write!(
        svg,
        r##"<text x="{MARGIN}" y="{:.1}" fill="#444">Bars: tasks (red: failed, purple: inserted recovery); hatched: waiting, ready, for another actor's task.</text>"##,
        height - MARGIN + 4.0
    );
    svg + "</svg>"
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
