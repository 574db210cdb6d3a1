//! `cargo bench --bench pages`: the pages of a big job, on dense generated jobs up to the
//! largest the intake takes (docs/job-files.md: 2,000 tasks, 16,000 task ids in the
//! formulas). First the drawing's layout, the straightforward version the server first had
//! (`layout::reference`, before) and the server's (after) side by side with the ratio; the
//! before side is left out at 2,000 tasks unless `PAGES_FULL=1`, as it takes minutes there.
//! Then each heavy page as a browser gets it from a live server (the job page, the version
//! page, the drawing, a trial), with the time per task against the smallest job measured
//! in the same run (about 1.0: the page grows linearly). Each figure is a median.
//!
//! Under `cargo test` (no `--bench`) it is a smoke run on small jobs.

use std::time::{Duration, Instant};

use tandem::core::generate::dense;
use tandem::core::intake::{MAX_PRECEDENCE_IDS, MAX_TASKS};
use tandem::core::jobfile;
use tandem::export::layout::{layout, reference};
use tandem::settings::Settings;
use tandem::web::app::Application;

fn median(runs: usize, mut work: impl FnMut()) -> Duration {
    let mut times: Vec<Duration> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed()
        })
        .collect();
    times.sort();
    times[times.len() / 2]
}

fn ms(d: Duration) -> String {
    format!("{:9.1} ms", d.as_secs_f64() * 1000.0)
}

fn main() {
    let benching = std::env::args().any(|a| a == "--bench");
    let full = std::env::var("PAGES_FULL").is_ok_and(|v| v == "1");
    let ids = MAX_PRECEDENCE_IDS / MAX_TASKS;
    let (sizes, runs): (&[usize], usize) = if benching {
        (&[250, 500, 1000, MAX_TASKS], 3)
    } else {
        (&[20, 60], 1)
    };
    println!("layout of a dense job ({ids} task ids a formula), before and after:");
    println!(
        "{:>6} {:>12} {:>12} {:>8}",
        "tasks", "before", "after", "ratio"
    );
    for &tasks in sizes {
        let job = dense(tasks, ids);
        let after = median(runs, || drop(layout(&job)));
        if tasks < MAX_TASKS || full || !benching {
            let before = median(1, || drop(reference::layout(&job)));
            let ratio = before.as_secs_f64() / after.as_secs_f64();
            println!("{tasks:>6} {} {} {ratio:7.0}x", ms(before), ms(after));
        } else {
            println!("{tasks:>6} {:>12} {}", "(skipped)", ms(after));
        }
    }
    let runtime = tokio::runtime::Runtime::new().expect("a runtime");
    runtime.block_on(pages(sizes, ids, runs));
}

const PAGES: [(&str, &str); 4] = [
    ("job page", ""),
    ("version page", "/versions/1"),
    ("drawing", "/versions/1/drawing.svg"),
    ("trial", "?try=1&level=1&robot=present"),
];

/// Each heavy page of a dense job of each size, from a live server.
async fn pages(sizes: &[usize], ids: usize, runs: usize) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let settings = Settings {
        bind: "127.0.0.1:0".into(),
        database: format!("sqlite://{}", dir.path().join("pages.db").display()),
        ..Settings::default()
    };
    let app = Application::build(&settings).await.expect("the app builds");
    let base = format!("http://{}", app.address());
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until(async {
        let _ = stopped.await;
    }));
    let client = reqwest::Client::builder()
        .redirect(reqwest::redirect::Policy::none())
        .build()
        .expect("a client");
    println!("\neach page of a dense job from a live server, median of {runs}:");
    print!("{:>6}", "tasks");
    PAGES.iter().for_each(|(name, _)| print!(" {name:>14}"));
    println!();
    let mut smallest: Option<(usize, Vec<Duration>)> = None;
    for &tasks in sizes {
        let text = jobfile::write(&dense(tasks, ids));
        let form = reqwest::multipart::Form::new().text("source", text);
        let reply = client
            .post(format!("{base}/jobs/import"))
            .multipart(form)
            .send()
            .await
            .expect("the import is answered");
        let job = reply
            .headers()
            .get("location")
            .and_then(|l| l.to_str().ok())
            .expect("the job's page")
            .to_string();
        let mut times = Vec::new();
        for (_, path) in PAGES {
            let url = format!("{base}{job}{path}");
            let mut each = Vec::new();
            for _ in 0..runs {
                let start = Instant::now();
                let reply = client.get(&url).send().await.expect("the page answers");
                assert!(reply.status().is_success(), "{url}: {}", reply.status());
                reply.bytes().await.expect("the page is read");
                each.push(start.elapsed());
            }
            each.sort();
            times.push(each[each.len() / 2]);
        }
        print!("{tasks:>6}");
        times.iter().for_each(|t| print!(" {}", ms(*t)));
        if let Some((base_tasks, base_times)) = &smallest {
            let per_task: Vec<String> = times
                .iter()
                .zip(base_times)
                .map(|(t, b)| {
                    let ratio =
                        (t.as_secs_f64() / tasks as f64) / (b.as_secs_f64() / *base_tasks as f64);
                    format!("{ratio:.1}")
                })
                .collect();
            print!("   per task vs {base_tasks}: {}", per_task.join(" "));
        } else {
            smallest = Some((tasks, times));
        }
        println!();
    }
    let _ = stop.send(());
    let _ = server.await;
}
