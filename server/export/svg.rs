//! The drawing of a job's AND/OR graph as SVG, made on the server: tasks as boxes coloured
//! by actor in layered columns; each alternative of a task's precedence enters it at its own
//! point, and an arc joins the edges of an AND (as in the papers' figures); a task with
//! several alternatives is marked OR; final tasks have a double border; the first tasks of
//! competing alternatives (the equivalent tasks) share a dashed outline of their group.

use super::layout::{Layout, layout};
use super::markup::{D1, Markup, Svg};
use crate::core::analysis;
use crate::core::graph::Graph;
use crate::core::job::{ActorKind, Job};

const NODE_W: f64 = 150.0;
const NODE_H: f64 = 46.0;
const COL_W: f64 = 210.0;
const ROW_H: f64 = 70.0;
const MARGIN: f64 = 30.0;
const HEADER: f64 = 34.0;
/// Room for the actors' line and one line per mark the drawing uses.
const LEGEND: f64 = 40.0 + 16.0 * MARKS.len() as f64;
/// The legend's lines, each short enough for the narrowest drawing ([`MIN_WIDTH`]).
const MARKS: [&str; 4] = [
    "An arc joins the edges of an AND.",
    "OR marks a task with alternatives.",
    "A double border marks a final task.",
    "A dashed box groups the first tasks of competing alternatives.",
];
/// The legend's longest line at 12 px, so it is never cut off.
const MIN_WIDTH: f64 = 480.0;
const HUMAN_COLOURS: [&str; 4] = ["#4e79a7", "#59a14f", "#76b7b2", "#b07aa1"];
const ROBOT_COLOURS: [&str; 4] = ["#f28e2b", "#e15759", "#edc948", "#9c755f"];

/// The drawing of a job, a standalone SVG document.
pub(crate) fn draw(job: &Job) -> Markup {
    let l = layout(job);
    let width = (MARGIN * 2.0 + COL_W * l.columns.max(1) as f64 - (COL_W - NODE_W)).max(MIN_WIDTH);
    let height = MARGIN * 2.0 + HEADER + ROW_H * l.rows.max(1) as f64 + LEGEND;
    let mut svg = Svg::new(
        width,
        height,
        &[
            ("class", &"job-graph"),
            ("font-family", &"sans-serif"),
            ("font-size", &12),
        ],
    );
    svg.open("defs", &[])
        .open(
            "marker",
            &[
                ("id", &"arrow"),
                ("viewBox", &"0 0 10 10"),
                ("refX", &10),
                ("refY", &5),
                ("markerWidth", &7),
                ("markerHeight", &7),
                ("orient", &"auto"),
            ],
        )
        .leaf("path", &[("d", &"M0,0 L10,5 L0,10 z"), ("fill", &"#555")])
        .close()
        .close();
    svg.leaf(
        "rect",
        &[
            ("width", &"100%"),
            ("height", &"100%"),
            ("fill", &"#ffffff"),
        ],
    );
    for c in 0..l.columns {
        let x = MARGIN + COL_W * c as f64 - 16.0;
        if c % 2 == 1 {
            svg.leaf(
                "rect",
                &[
                    ("x", &D1(x)),
                    ("y", &MARGIN),
                    ("width", &COL_W),
                    ("height", &D1(height - 2.0 * MARGIN - LEGEND)),
                    ("fill", &"#f4f6f8"),
                ],
            );
        }
        svg.element(
            "text",
            &[
                ("x", &D1(x + 16.0)),
                ("y", &D1(MARGIN + 16.0)),
                ("fill", &"#777"),
            ],
            format_args!("step {}", c + 1),
        );
    }
    groups(&mut svg, job, &l);
    edges(&mut svg, &l);
    for (t, task) in job.tasks.iter().enumerate() {
        let (x, y) = corner(&l, t);
        let colour = colour(job, &task.actor);
        let class = if task.is_final { "task final" } else { "task" };
        svg.open(
            "g",
            &[
                ("class", &class),
                ("data-id", &task.id),
                ("data-actor", &task.actor),
                // Reachable by keyboard: its title (the whole description) on focus.
                ("tabindex", &0),
            ],
        );
        svg.element(
            "title",
            &[],
            format_args!(
                "{}: {} ({}, {} s)",
                task.id, task.description, task.actor, task.duration
            ),
        );
        if task.is_final {
            svg.leaf(
                "rect",
                &[
                    ("x", &D1(x - 4.0)),
                    ("y", &D1(y - 4.0)),
                    ("width", &D1(NODE_W + 8.0)),
                    ("height", &D1(NODE_H + 8.0)),
                    ("rx", &9),
                    ("fill", &"none"),
                    ("stroke", &"#222"),
                    ("stroke-width", &2),
                ],
            );
        }
        svg.leaf(
            "rect",
            &[
                ("x", &D1(x)),
                ("y", &D1(y)),
                ("width", &NODE_W),
                ("height", &NODE_H),
                ("rx", &6),
                ("fill", &colour),
                ("stroke", &"#333"),
            ],
        );
        svg.element(
            "text",
            &[
                ("x", &D1(x + 8.0)),
                ("y", &D1(y + 18.0)),
                ("fill", &"#fff"),
                ("font-weight", &"bold"),
            ],
            &task.id,
        );
        svg.element(
            "text",
            &[("x", &D1(x + 8.0)), ("y", &D1(y + 36.0)), ("fill", &"#fff")],
            short(&task.description, 22),
        );
        if task.level > 1
            && job
                .actor(&task.actor)
                .is_some_and(|a| a.kind == ActorKind::Human)
        {
            svg.element(
                "text",
                &[
                    ("class", &"level"),
                    ("x", &D1(x + NODE_W - 8.0)),
                    ("y", &D1(y + 18.0)),
                    ("fill", &"#fff"),
                    ("text-anchor", &"end"),
                ],
                format_args!("L{}", task.level),
            );
        }
        svg.close();
    }
    legend(&mut svg, job, height - LEGEND);
    svg.finish()
}

fn corner(l: &Layout, t: usize) -> (f64, f64) {
    (
        MARGIN + COL_W * l.column[t] as f64,
        MARGIN + HEADER + ROW_H * l.row[t] as f64,
    )
}

/// Edges: from each task an alternative waits for to the alternative's own entry point.
fn edges(svg: &mut Svg, l: &Layout) {
    for (t, alternatives) in l.alternatives.iter().enumerate() {
        let (tx, ty) = corner(l, t);
        let k = alternatives.len();
        let is_or = k > 1;
        if is_or {
            svg.open("g", &[("class", &"or"), ("data-task", &t)]);
        }
        for (i, members) in alternatives.iter().enumerate() {
            let ey = ty + NODE_H * (i + 1) as f64 / (k + 1) as f64;
            let junction = (tx - 26.0, ey);
            let dash = if is_or && i % 2 == 1 { "5 3" } else { "none" };
            svg.open("g", &[("class", &"alternative")]);
            let mut angles = Vec::new();
            for &p in members {
                let (px, py) = corner(l, p);
                let mut points = vec![(px + NODE_W, py + NODE_H / 2.0)];
                for &bend in l.bends.get(&(p, t)).into_iter().flatten() {
                    let (bx, by) = corner(l, bend);
                    points.push((bx, by + NODE_H / 2.0));
                    points.push((bx + NODE_W, by + NODE_H / 2.0));
                }
                let last = points[points.len() - 1];
                points.push(junction);
                let d: Vec<String> = points
                    .iter()
                    .map(|(x, y)| format!("{x:.1},{y:.1}"))
                    .collect();
                svg.leaf(
                    "polyline",
                    &[
                        ("class", &"edge"),
                        ("points", &d.join(" ")),
                        ("fill", &"none"),
                        ("stroke", &"#555"),
                        ("stroke-dasharray", &dash),
                    ],
                );
                angles.push((last.1 - junction.1).atan2(last.0 - junction.0));
            }
            svg.leaf(
                "line",
                &[
                    ("x1", &D1(junction.0)),
                    ("y1", &D1(junction.1)),
                    ("x2", &D1(tx)),
                    ("y2", &D1(ey)),
                    ("stroke", &"#555"),
                    ("marker-end", &"url(#arrow)"),
                    ("stroke-dasharray", &dash),
                ],
            );
            if members.len() > 1 {
                // The AND arc across the joined edges, on the side they come from.
                let normalise = |a: f64| {
                    if a < 0.0 {
                        a + std::f64::consts::TAU
                    } else {
                        a
                    }
                };
                let (lo, hi) = angles
                    .iter()
                    .map(|&a| normalise(a))
                    .fold((f64::MAX, f64::MIN), |(lo, hi), a| (lo.min(a), hi.max(a)));
                let r = 14.0;
                let (x1, y1) = (junction.0 + r * lo.cos(), junction.1 + r * lo.sin());
                let (x2, y2) = (junction.0 + r * hi.cos(), junction.1 + r * hi.sin());
                let d = format!("M{x1:.1},{y1:.1} A{r},{r} 0 0 1 {x2:.1},{y2:.1}");
                svg.leaf(
                    "path",
                    &[
                        ("class", &"and"),
                        ("d", &d),
                        ("fill", &"none"),
                        ("stroke", &"#222"),
                        ("stroke-width", &2),
                    ],
                );
            }
            svg.close();
        }
        if is_or {
            svg.element(
                "text",
                &[
                    ("x", &D1(tx - 24.0)),
                    ("y", &D1(ty - 3.0)),
                    ("fill", &"#222"),
                    ("font-size", &10),
                    ("font-weight", &"bold"),
                ],
                "OR",
            );
            svg.close();
        }
    }
}

/// A dashed outline around each group of equivalent tasks.
fn groups(svg: &mut Svg, job: &Job, l: &Layout) {
    let graph = Graph::of_job(job);
    let points = analysis::or_points(&graph);
    for (g, group) in analysis::equivalent_groups(&points).iter().enumerate() {
        let members: Vec<usize> = group.iter().flatten().copied().collect();
        let corners: Vec<(f64, f64)> = members.iter().map(|&t| corner(l, t)).collect();
        let x0 = corners.iter().map(|c| c.0).fold(f64::MAX, f64::min) - 8.0;
        let y0 = corners.iter().map(|c| c.1).fold(f64::MAX, f64::min) - 8.0;
        let x1 = corners.iter().map(|c| c.0).fold(f64::MIN, f64::max) + NODE_W + 8.0;
        let y1 = corners.iter().map(|c| c.1).fold(f64::MIN, f64::max) + NODE_H + 8.0;
        let ids: Vec<&str> = members.iter().map(|&t| job.tasks[t].id.as_str()).collect();
        svg.open("g", &[("class", &"choice"), ("data-tasks", &ids.join(" "))]);
        svg.leaf(
            "rect",
            &[
                ("x", &D1(x0)),
                ("y", &D1(y0)),
                ("width", &D1(x1 - x0)),
                ("height", &D1(y1 - y0)),
                ("rx", &10),
                ("fill", &"#fff8e0"),
                ("stroke", &"#c9a227"),
                ("stroke-dasharray", &"6 4"),
            ],
        );
        svg.element(
            "text",
            &[
                ("x", &D1(x0 + 4.0)),
                ("y", &D1(y1 + 11.0)),
                ("fill", &"#9a7a10"),
                ("font-size", &10),
            ],
            format_args!("choice {}", g + 1),
        );
        svg.close();
    }
}

fn legend(svg: &mut Svg, job: &Job, top: f64) {
    let mut x = MARGIN;
    let y = top + 24.0;
    for actor in &job.actors {
        svg.leaf(
            "rect",
            &[
                ("x", &D1(x)),
                ("y", &D1(y - 11.0)),
                ("width", &14),
                ("height", &14),
                ("rx", &3),
                ("fill", &colour(job, &actor.id)),
            ],
        );
        svg.element(
            "text",
            &[("x", &D1(x + 18.0)), ("y", &D1(y))],
            format_args!("{} ({})", actor.id, actor.kind.as_str()),
        );
        x += 30.0 + 8.0 * (actor.id.chars().count() + actor.kind.as_str().len()) as f64;
    }
    for (n, mark) in MARKS.iter().enumerate() {
        svg.element(
            "text",
            &[
                ("x", &MARGIN),
                ("y", &D1(y + 22.0 + 16.0 * n as f64)),
                ("fill", &"#444"),
            ],
            *mark,
        );
    }
}

fn colour<'a>(job: &Job, actor: &str) -> &'a str {
    let Some(position) = job.actors.iter().position(|a| a.id == actor) else {
        return "#999";
    };
    let kind = job.actors[position].kind;
    let nth = job.actors[..position]
        .iter()
        .filter(|a| a.kind == kind)
        .count();
    match kind {
        ActorKind::Human => HUMAN_COLOURS[nth % HUMAN_COLOURS.len()],
        ActorKind::Robot => ROBOT_COLOURS[nth % ROBOT_COLOURS.len()],
    }
}

fn short(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        text.to_string()
    } else {
        text.chars().take(max - 1).collect::<String>() + "…"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::jobfile;

    #[test]
    fn the_reference_job_has_one_box_per_task_two_choices_and_its_or_and_and_marks() {
        let job = jobfile::read(include_str!("../../examples/connector-box.toml")).unwrap();
        let svg = draw(&job);
        let svg = svg.into_string();
        assert_eq!(svg.matches(r#"<g class="task"#).count(), job.tasks.len());
        assert_eq!(svg.matches(r#"class="task final""#).count(), 1);
        assert_eq!(
            svg.matches(r#"<g class="choice""#).count(),
            2,
            "robot or operator connectors; wiring one by one or at once"
        );
        assert_eq!(
            svg.matches(r#"<g class="or""#).count(),
            3,
            "T10, T14 and T15 wait for one of two"
        );
        assert!(svg.contains(r#"data-tasks="T3 T7""#) && svg.contains(r#"data-tasks="T10 T14""#));
        assert!(
            svg.contains(">L2</text>"),
            "the expert's task shows its level"
        );
    }

    #[test]
    fn an_and_of_two_tasks_is_joined_by_an_arc() {
        let job = jobfile::read(include_str!("../../examples/connector-box-x2.toml")).unwrap();
        let svg = draw(&job);
        let svg = svg.into_string();
        // B4 waits for B2 & A6, F for A15 & B15.
        assert_eq!(svg.matches(r#"<path class="and""#).count(), 2);
    }
}
