//! The simulated Franka Panda: a WebSocket client of `/ws/robot/{cell}` that behaves like a
//! real robot driver. It runs each goal by waiting its nominal duration times `speed` (with
//! some jitter), sends feedback, and reports the result, failing where told. It remembers
//! its goals across connections: a goal sent again after a reconnect is not run twice, and
//! if it had finished, its result is sent again. It reconnects with backoff when the
//! server goes away or refuses its hello, with the token it has then (an in-process Panda
//! follows its robot's token as an admin changes it: `tokens`).

use std::collections::{HashMap, VecDeque};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use tokio::sync::{mpsc, watch};
use tokio::task::JoinHandle;
use tokio::time::{Instant, interval, sleep};
use tokio_tungstenite::tungstenite::Message;

use crate::protocol::{self, FromRobot, GoalStatus, RobotError, ToRobot};

/// The skills the simulated Panda runs, as a real driver would list its own: a goal of
/// another skill fails, and the hello tells the server, which checks releases by it.
pub const SKILLS: &[&str] = &[
    "align",
    "dispense",
    "hold",
    "insert",
    "move_home",
    "pick_place",
    "place",
    "press_fit",
    "screw",
];

#[derive(Debug, Clone)]
pub struct PandaSettings {
    /// The server, e.g. ws://127.0.0.1:8080.
    pub url: String,
    pub cell: i64,
    pub actor: String,
    /// The token set for the robot on `/cells`, if any.
    pub token: Option<String>,
    /// Where the current token comes from, when it may change while the Panda runs (the
    /// in-process Panda's: `Application::in_process_robot`); it wins over `token`.
    pub tokens: Option<watch::Receiver<Option<String>>>,
    /// Factor on nominal durations: 1.0 real time, 0.01 a hundred times faster.
    pub speed: f64,
    /// Fail the next attempt of each task listed (repeat a task to fail later attempts).
    pub fail: Vec<(String, RobotError)>,
    /// Probability that any goal fails (restorable).
    pub fail_rate: f64,
    pub seed: u64,
    pub heartbeat: Duration,
}

impl Default for PandaSettings {
    fn default() -> Self {
        PandaSettings {
            url: "ws://127.0.0.1:8080".to_string(),
            cell: 1,
            actor: "panda".to_string(),
            token: None,
            tokens: None,
            speed: 1.0,
            fail: Vec::new(),
            fail_rate: 0.0,
            seed: 1,
            heartbeat: Duration::from_secs(5),
        }
    }
}

/// A small deterministic random source (xorshift64*), enough for jitter and failure draws
/// (and for the test harness's random moments).
#[derive(Debug, Clone)]
pub struct Dice(u64);

impl Dice {
    pub fn new(seed: u64) -> Dice {
        Dice(seed.max(1))
    }

    /// A draw in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

enum Goal {
    Running(JoinHandle<()>),
    Finished(FromRobot),
}

struct Panda {
    settings: PandaSettings,
    dice: Dice,
    failures: HashMap<String, VecDeque<RobotError>>,
    goals: HashMap<String, Goal>,
    /// Messages from running goals (feedback, results) to send.
    reports: mpsc::UnboundedSender<FromRobot>,
    /// The server welcomed this connection's hello.
    welcomed: bool,
}

/// Runs the simulated Panda until the task is dropped or aborted.
pub async fn run(settings: PandaSettings) {
    let (reports, mut incoming) = mpsc::unbounded_channel();
    let mut failures: HashMap<String, VecDeque<RobotError>> = HashMap::new();
    for (task, kind) in &settings.fail {
        failures.entry(task.clone()).or_default().push_back(*kind);
    }
    let mut panda = Panda {
        dice: Dice::new(settings.seed),
        settings,
        failures,
        goals: HashMap::new(),
        reports,
        welcomed: false,
    };
    let address = format!(
        "{}/ws/robot/{}",
        panda.settings.url.trim_end_matches('/'),
        panda.settings.cell
    );
    let mut backoff = Duration::from_millis(100);
    loop {
        if let Some(tokens) = &panda.settings.tokens {
            panda.settings.token = tokens.borrow().clone();
        }
        match tokio_tungstenite::connect_async_with_config(
            address.as_str(),
            Some(client_config()),
            true,
        )
        .await
        {
            Ok((socket, _)) => {
                tracing::info!(%address, "panda connected");
                // A hello refused again and again waits the longer backoff between tries.
                if panda.session(socket, &mut incoming).await {
                    backoff = Duration::from_millis(100);
                }
                tracing::warn!(%address, "panda disconnected; reconnecting");
            }
            Err(err) => tracing::debug!(%address, %err, "panda cannot connect yet"),
        }
        sleep(backoff).await;
        backoff = (backoff * 2).min(Duration::from_secs(2));
    }
}

impl Panda {
    /// One connection: hello, then goals in and reports out until it breaks, or until the
    /// server refuses the hello (an error before the welcome: a wrong or old token) or
    /// closes it. Whether the server welcomed it.
    async fn session<S>(
        &mut self,
        socket: S,
        incoming: &mut mpsc::UnboundedReceiver<FromRobot>,
    ) -> bool
    where
        S: StreamExt<Item = Result<Message, tokio_tungstenite::tungstenite::Error>>
            + SinkExt<Message>
            + Unpin,
    {
        let (mut sink, mut stream) = socket.split();
        let hello = FromRobot::Hello {
            actor: self.settings.actor.clone(),
            token: self.settings.token.clone(),
            skills: Some(SKILLS.iter().map(|s| s.to_string()).collect()),
        };
        self.welcomed = false;
        if send(&mut sink, &hello).await.is_err() {
            return false;
        }
        // Results the server may have missed go again when it sends their goals again.
        let mut beat = interval(self.settings.heartbeat);
        let mut heard = Instant::now();
        loop {
            tokio::select! {
                message = stream.next() => match message {
                    Some(Ok(Message::Text(text))) => {
                        heard = Instant::now();
                        let answers = match self.on_message(text.as_str()) {
                            Some(answers) => answers,
                            None => return false,
                        };
                        for answer in answers {
                            if send(&mut sink, &answer).await.is_err() { return self.welcomed; }
                        }
                    }
                    Some(Ok(Message::Close(_))) | None | Some(Err(_)) => return self.welcomed,
                    Some(Ok(_)) => heard = Instant::now(),
                },
                Some(report) = incoming.recv() => {
                    if let FromRobot::Result { goal_id, .. } = &report {
                        self.goals.insert(goal_id.clone(), Goal::Finished(report.clone()));
                    }
                    if send(&mut sink, &report).await.is_err() { return self.welcomed; }
                }
                _ = beat.tick() => {
                    if heard.elapsed() > self.settings.heartbeat * 3 { return self.welcomed; }
                    if send(&mut sink, &FromRobot::Heartbeat).await.is_err() { return self.welcomed; }
                }
            }
        }
    }

    /// The answers to a server message; `None` when it refused the hello.
    fn on_message(&mut self, text: &str) -> Option<Vec<FromRobot>> {
        Some(match protocol::parse::<ToRobot>(text) {
            Ok(ToRobot::Goal {
                goal_id,
                task,
                skill,
                nominal_duration,
                ..
            }) => match self.goals.get(&goal_id) {
                Some(Goal::Finished(result)) => vec![result.clone()],
                Some(Goal::Running(_)) => vec![FromRobot::Accepted { goal_id }],
                None if !SKILLS.contains(&skill.as_str()) => {
                    let result = FromRobot::Result {
                        goal_id: goal_id.clone(),
                        status: GoalStatus::Aborted,
                        error: Some(RobotError::NonRestorable),
                        message: Some(format!("the Panda has no skill '{skill}'")),
                    };
                    self.goals.insert(goal_id, Goal::Finished(result.clone()));
                    vec![result]
                }
                None => {
                    self.start(goal_id.clone(), &task, nominal_duration.unwrap_or(1.0));
                    vec![FromRobot::Accepted { goal_id }]
                }
            },
            Ok(ToRobot::Cancel { goal_id }) => {
                if let Some(Goal::Running(handle)) = self.goals.remove(&goal_id) {
                    handle.abort();
                }
                Vec::new()
            }
            Ok(ToRobot::Error { message }) if !self.welcomed => {
                tracing::warn!(%message, "the server refused the panda's hello");
                return None;
            }
            Ok(ToRobot::Error { message }) => {
                tracing::warn!(%message, "the server refused a panda message");
                Vec::new()
            }
            Ok(ToRobot::Welcome { .. }) => {
                self.welcomed = true;
                Vec::new()
            }
            Ok(ToRobot::Heartbeat) => Vec::new(),
            Err(err) => {
                tracing::warn!(%err, "the panda cannot read a server message");
                Vec::new()
            }
        })
    }

    fn start(&mut self, goal_id: String, task: &str, nominal: f64) {
        let jitter = 0.9 + 0.2 * self.dice.unit();
        let seconds = (nominal.max(0.0) * self.settings.speed.max(0.0) * jitter).min(3600.0);
        let planned = self.failures.get_mut(task).and_then(VecDeque::pop_front);
        let failure = planned.or_else(|| {
            (self.dice.unit() < self.settings.fail_rate).then_some(RobotError::Restorable)
        });
        let reports = self.reports.clone();
        let id = goal_id.clone();
        let handle = tokio::spawn(async move {
            let step = Duration::from_secs_f64(seconds / 4.0);
            for quarter in 1..=3 {
                sleep(step).await;
                let progress = f64::from(quarter) / 4.0;
                let _ = reports.send(FromRobot::Feedback {
                    goal_id: id.clone(),
                    progress,
                });
            }
            sleep(step).await;
            let result = match failure {
                None => FromRobot::Result {
                    goal_id: id,
                    status: GoalStatus::Succeeded,
                    error: None,
                    message: None,
                },
                Some(kind) => FromRobot::Result {
                    goal_id: id,
                    status: GoalStatus::Aborted,
                    error: Some(kind),
                    message: Some("simulated failure".to_string()),
                },
            };
            let _ = reports.send(result);
        });
        self.goals.insert(goal_id, Goal::Running(handle));
    }
}

async fn send<S>(sink: &mut S, message: &FromRobot) -> Result<(), S::Error>
where
    S: SinkExt<Message> + Unpin,
{
    sink.send(Message::Text(protocol::encode(message).into()))
        .await
}

/// Small messages: a small read buffer (see `protocol::READ_BUFFER_BYTES`).
pub fn client_config() -> tokio_tungstenite::tungstenite::protocol::WebSocketConfig {
    tokio_tungstenite::tungstenite::protocol::WebSocketConfig::default()
        .read_buffer_size(protocol::READ_BUFFER_BYTES)
        .max_message_size(Some(protocol::MAX_MESSAGE_BYTES))
        .max_frame_size(Some(protocol::MAX_MESSAGE_BYTES))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panda(settings: PandaSettings) -> (Panda, mpsc::UnboundedReceiver<FromRobot>) {
        let (reports, incoming) = mpsc::unbounded_channel();
        let mut failures: HashMap<String, VecDeque<RobotError>> = HashMap::new();
        for (task, kind) in &settings.fail {
            failures.entry(task.clone()).or_default().push_back(*kind);
        }
        let panda = Panda {
            dice: Dice(settings.seed),
            settings,
            failures,
            goals: HashMap::new(),
            reports,
            welcomed: true,
        };
        (panda, incoming)
    }

    fn goal(id: &str, task: &str) -> String {
        goal_of(id, task, "pick_place")
    }

    fn goal_of(id: &str, task: &str, skill: &str) -> String {
        protocol::encode(&ToRobot::Goal {
            goal_id: id.into(),
            task: task.into(),
            skill: skill.into(),
            params: serde_json::Map::new(),
            nominal_duration: Some(6.0),
        })
    }

    #[tokio::test]
    async fn a_goal_sent_again_is_not_run_twice_and_a_finished_one_is_reported_again() {
        let settings = PandaSettings {
            speed: 0.0,
            fail: vec![("T4".into(), RobotError::NonRestorable)],
            ..PandaSettings::default()
        };
        let (mut panda, mut incoming) = panda(settings);
        let accepted = FromRobot::Accepted {
            goal_id: "g1".into(),
        };
        assert_eq!(
            panda.on_message(&goal("g1", "T4")),
            Some(vec![accepted.clone()])
        );
        assert_eq!(panda.on_message(&goal("g1", "T4")), Some(vec![accepted]));
        let result = loop {
            match incoming.recv().await {
                Some(r @ FromRobot::Result { .. }) => break r,
                Some(_) => {}
                None => panic!("the goal should report"),
            }
        };
        assert!(matches!(
            result,
            FromRobot::Result {
                status: GoalStatus::Aborted,
                error: Some(RobotError::NonRestorable),
                ..
            }
        ));
        panda
            .goals
            .insert("g1".into(), Goal::Finished(result.clone()));
        assert_eq!(panda.on_message(&goal("g1", "T4")), Some(vec![result]));
        assert_eq!(panda.goals.len(), 1);
    }

    #[test]
    fn the_same_seed_gives_the_same_jitter() {
        let (mut a, mut b) = (Dice(42), Dice(42));
        let draws: Vec<f64> = (0..5).map(|_| a.unit()).collect();
        assert_eq!(draws, (0..5).map(|_| b.unit()).collect::<Vec<_>>());
        assert!(draws.iter().all(|d| (0.0..1.0).contains(d)));
    }

    #[test]
    fn a_goal_of_a_skill_the_panda_lacks_fails_at_once_and_says_which() {
        let (mut panda, _incoming) = panda(PandaSettings::default());
        let failed = FromRobot::Result {
            goal_id: "g1".into(),
            status: GoalStatus::Aborted,
            error: Some(RobotError::NonRestorable),
            message: Some("the Panda has no skill 'fly'".into()),
        };
        assert_eq!(
            panda.on_message(&goal_of("g1", "T4", "fly")),
            Some(vec![failed.clone()])
        );
        assert_eq!(
            panda.on_message(&goal_of("g1", "T4", "fly")),
            Some(vec![failed]),
            "asked again, it says the same"
        );
    }
}
