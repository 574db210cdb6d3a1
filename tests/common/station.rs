//! A scripted station: what an operator at an enrolled station does, as a program. It is
//! enrolled by a one-time link and its operator signs in by badge, over HTTP as a browser
//! does (`enrolment::sign_in`); then it works runs of a job over the station's socket: starts one,
//! presses Done on each instruction twice (a double press must count once), now and then
//! reports a problem ("retry possible") instead, and starts the next run when one ends.
//! When the connection breaks (the server was killed) it connects again and goes on from
//! what the server shows, pressing again what the server does not show as taken. It keeps
//! what it saw ([`Tally`]): each press the server took (to look for in the log afterwards),
//! errors, reconnects, and the time from Done to the next instruction, split into the
//! server's answer and the wait for the robot. The crash loop and the soak drive it.

use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tandem::core::status::RunStatus;
use tandem::db::states::ExecutionOutcome;
use tandem::protocol::{self, FromHmi, Snapshot, ToHmi};
use tokio::sync::watch;
use tokio::time::{Instant, sleep, sleep_until};
use tokio_tungstenite::tungstenite::Message;

use super::Socket;
use super::hmi::open;

/// What the station does.
#[derive(Debug, Clone)]
pub struct Script {
    /// The job it runs, again and again.
    pub job: i64,
    /// How long the operator takes before pressing.
    pub think: Duration,
    /// Every n-th instruction gets a problem report instead of Done (0: never).
    pub problem_every: usize,
}

/// What the station is told to do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Work runs, starting a new one when one ends.
    Work,
    /// Finish the run under way, start none.
    Finish,
}

/// A press the server took: the station saw the instruction go.
#[derive(Debug, Clone)]
pub struct Press {
    pub run: i64,
    pub instruction: String,
    /// Done, or failed for a problem report.
    pub outcome: ExecutionOutcome,
}

/// What a station saw.
#[derive(Debug, Default, Clone)]
pub struct Tally {
    pub accepted: Vec<Press>,
    pub runs_started: usize,
    pub runs_finished: Vec<i64>,
    pub errors: Vec<String>,
    pub reconnects: usize,
    /// Done to the server's answer (the instruction gone), ms.
    pub server_ms: Vec<f64>,
    /// The answer to the next instruction, when it waited for the robot's work, ms (0 when
    /// the answer held it).
    pub robot_ms: Vec<f64>,
}

/// A press not yet seen taken.
struct Pressed {
    press: Press,
    at: Instant,
    /// The connection broke since: no latency sample.
    crossed: bool,
}

pub struct Station {
    url: String,
    cookie: String,
    script: Script,
    pub tally: Arc<Mutex<Tally>>,
    pressed: Option<Pressed>,
    /// The instruction taken, and when, until the next one shows.
    answered: Option<(String, Instant)>,
    /// When to press the instruction on screen.
    due: Option<Instant>,
    instructions: usize,
    started: bool,
}

impl Station {
    /// The station of `cell` whose browser sends `cookie`, on the server at `address`.
    pub fn new(address: SocketAddr, cell: i64, cookie: String, script: Script) -> Station {
        Station {
            url: format!("ws://{address}/ws/hmi/{cell}"),
            cookie,
            script,
            tally: Arc::default(),
            pressed: None,
            answered: None,
            due: None,
            instructions: 0,
            started: false,
        }
    }

    fn tally(&self) -> std::sync::MutexGuard<'_, Tally> {
        self.tally.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Works until told to finish and the run under way has ended.
    pub async fn work(mut self, mut mode: watch::Receiver<Mode>) {
        let mut first = true;
        loop {
            let Some(mut socket) = open(&self.url, &self.cookie).await else {
                sleep(Duration::from_millis(50)).await;
                continue;
            };
            if !first {
                self.tally().reconnects += 1;
            }
            first = false;
            if let Some(p) = &mut self.pressed {
                p.crossed = true;
            }
            self.answered = None;
            self.started = false;
            if self.connection(&mut socket, &mut mode).await {
                return;
            }
        }
    }

    /// One connection, until it breaks (false) or the work is over (true).
    async fn connection(&mut self, socket: &mut Socket, mode: &mut watch::Receiver<Mode>) -> bool {
        // What this connection has shown (nothing until its first snapshot).
        let mut last: Option<Snapshot> = None;
        loop {
            let due = self.due;
            tokio::select! {
                message = socket.next() => {
                    let Some(Ok(Message::Text(text))) = message else {
                        match message {
                            Some(Ok(_)) => continue,
                            _ => return false,
                        }
                    };
                    match protocol::parse::<ToHmi>(text.as_str()) {
                        Ok(ToHmi::Snapshot(s)) => {
                            let s = last.insert(*s);
                            let now = *mode.borrow();
                            if self.seen(s, now) {
                                return true;
                            }
                            if !self.start_if_idle(socket, s, now).await {
                                return false;
                            }
                        }
                        Ok(ToHmi::Error { message }) => {
                            self.tally().errors.push(message);
                            // Whatever was refused is tried again in a while.
                            self.started = false;
                            if let Some(p) = &mut self.pressed {
                                p.crossed = true;
                            }
                            self.due = Some(Instant::now() + Duration::from_millis(200));
                        }
                        Ok(ToHmi::IdleWarning { .. }) => {
                            if send(socket, &FromHmi::StillHere).await.is_err() { return false; }
                        }
                        Ok(ToHmi::SignedOut { .. }) => {
                            self.tally().errors.push("the operator was signed out".into());
                        }
                        // The only station of its cell: it confirms.
                        Ok(ToHmi::Heartbeat | ToHmi::Confirms { .. }) => {}
                        Err(err) => self.tally().errors.push(err),
                    }
                }
                () = wait(due) => {
                    self.due = None;
                    let now = *mode.borrow();
                    let Some(s) = &last else { continue };
                    let going = if self.pressed.as_ref().is_some_and(|p| !p.crossed) {
                        true
                    } else {
                        self.start_if_idle(socket, s, now).await && self.press(socket, s).await
                    };
                    if !going { return false; }
                }
                changed = mode.changed() => {
                    // Nobody left to tell the station anything: the work is over.
                    if changed.is_err() { return true; }
                    let now = *mode.borrow();
                    if last.as_ref().is_some_and(|s| self.seen(s, now)) { return true; }
                }
            }
        }
    }

    /// Takes in a snapshot: presses taken, the next instruction's wait, a run ended, and
    /// when to press next. True when the work is over.
    fn seen(&mut self, s: &Snapshot, mode: Mode) -> bool {
        // A run asked for and not shown yet is the run under way.
        let Some(run) = &s.run else {
            return mode == Mode::Finish && !self.started;
        };
        let now = Instant::now();
        let shown = run.instruction.as_ref().map(|i| i.id.as_str());
        if let Some(p) = self.pressed.take() {
            if p.press.run == run.id && shown != Some(p.press.instruction.as_str()) {
                if p.press.outcome == ExecutionOutcome::Done && !p.crossed {
                    self.tally().server_ms.push(ms(now - p.at));
                    self.answered = Some((p.press.instruction.clone(), now));
                }
                self.tally().accepted.push(p.press);
            } else {
                self.pressed = Some(p);
            }
        }
        if let (Some((before, at)), Some(next)) = (&self.answered, shown) {
            if next != before {
                let waited = ms(now - *at);
                self.tally().robot_ms.push(waited);
                self.answered = None;
            }
        }
        let ended = matches!(run.status, RunStatus::Finished | RunStatus::Aborted);
        if ended {
            self.answered = None;
            let mut tally = self.tally();
            if !tally.runs_finished.contains(&run.id) {
                tally.runs_finished.push(run.id);
            }
            return mode == Mode::Finish && !self.started;
        }
        let waiting = self
            .pressed
            .as_ref()
            .is_some_and(|p| !p.crossed && Some(p.press.instruction.as_str()) == shown);
        if shown.is_some() && !waiting && self.due.is_none() {
            self.due = Some(now + self.script.think);
        }
        false
    }

    /// Starts a run when none is under way and the station is to work; false when the
    /// connection broke.
    async fn start_if_idle(&mut self, socket: &mut Socket, s: &Snapshot, mode: Mode) -> bool {
        let idle = s
            .run
            .as_ref()
            .is_none_or(|r| matches!(r.status, RunStatus::Finished | RunStatus::Aborted));
        if !idle {
            self.started = false;
            return true;
        }
        if mode != Mode::Work || self.started {
            return true;
        }
        self.started = true;
        self.tally().runs_started += 1;
        send(
            socket,
            &FromHmi::StartRun {
                job: self.script.job,
            },
        )
        .await
        .is_ok()
    }

    /// Presses the instruction on screen: Done twice, or a problem report; false when the
    /// connection broke.
    async fn press(&mut self, socket: &mut Socket, s: &Snapshot) -> bool {
        let Some((run, instruction)) = s
            .run
            .as_ref()
            .and_then(|r| Some((r.id, r.instruction.clone()?)))
        else {
            return true;
        };
        self.instructions += 1;
        let every = self.script.problem_every;
        let problem = every > 0 && self.instructions.is_multiple_of(every);
        let id = instruction.id.clone();
        let (messages, outcome) = if problem {
            let report = FromHmi::Problem {
                instruction_id: id.clone(),
                retry: true,
                note: Some("a scripted problem".into()),
            };
            (vec![report], ExecutionOutcome::Failed)
        } else {
            let done = FromHmi::Done {
                instruction_id: id.clone(),
            };
            (vec![done.clone(), done], ExecutionOutcome::Done)
        };
        self.pressed = Some(Pressed {
            press: Press {
                run,
                instruction: id,
                outcome,
            },
            at: Instant::now(),
            crossed: false,
        });
        for message in &messages {
            if send(socket, message).await.is_err() {
                return false;
            }
        }
        true
    }
}

async fn send(socket: &mut Socket, message: &FromHmi) -> Result<(), ()> {
    let text = protocol::encode(message);
    socket
        .send(Message::Text(text.into()))
        .await
        .map_err(|_| ())
}

async fn wait(due: Option<Instant>) {
    match due {
        Some(due) => sleep_until(due).await,
        None => std::future::pending().await,
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}
