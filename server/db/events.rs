//! The run events as they are logged: a serde mirror of the core's `Event`, so the log
//! format is ours to keep stable while the core stays free of serialization concerns.

use serde::{Deserialize, Serialize};

use crate::core::hold::Resume;
use crate::core::recovery::ErrorKind;
use crate::core::scheduler::Event;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LoggedEvent {
    Done {
        task: String,
    },
    Failed {
        task: String,
        #[serde(default)]
        error: Option<ErrorKind>,
    },
    ActorLeft {
        actor: String,
    },
    ActorJoined {
        actor: String,
    },
    LevelChanged {
        level: u32,
    },
    Abort {
        reason: String,
    },
    Resume {
        task: String,
        #[serde(flatten)]
        how: Resume,
    },
}

impl From<&Event> for LoggedEvent {
    fn from(event: &Event) -> LoggedEvent {
        match event.clone() {
            Event::Done { task } => LoggedEvent::Done { task },
            Event::Failed { task, error } => LoggedEvent::Failed { task, error },
            Event::ActorLeft { actor } => LoggedEvent::ActorLeft { actor },
            Event::ActorJoined { actor } => LoggedEvent::ActorJoined { actor },
            Event::LevelChanged { level } => LoggedEvent::LevelChanged { level },
            Event::Abort { reason } => LoggedEvent::Abort { reason },
            Event::Resume { task, how } => LoggedEvent::Resume { task, how },
        }
    }
}

impl From<LoggedEvent> for Event {
    fn from(event: LoggedEvent) -> Event {
        match event {
            LoggedEvent::Done { task } => Event::Done { task },
            LoggedEvent::Failed { task, error } => Event::Failed { task, error },
            LoggedEvent::ActorLeft { actor } => Event::ActorLeft { actor },
            LoggedEvent::ActorJoined { actor } => Event::ActorJoined { actor },
            LoggedEvent::LevelChanged { level } => Event::LevelChanged { level },
            LoggedEvent::Abort { reason } => Event::Abort { reason },
            LoggedEvent::Resume { task, how } => Event::Resume { task, how },
        }
    }
}

/// The event as a line of the log.
pub(crate) fn encode(event: &Event) -> String {
    serde_json::to_string(&LoggedEvent::from(event)).unwrap_or_default()
}

/// A line of the log as an event.
pub(crate) fn decode(text: &str) -> Result<Event, serde_json::Error> {
    serde_json::from_str::<LoggedEvent>(text).map(Event::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_event_reads_back_as_written() {
        let events = [
            Event::Done { task: "T1".into() },
            Event::Failed {
                task: "T4".into(),
                error: Some(ErrorKind::NonRestorable),
            },
            Event::ActorLeft {
                actor: "panda".into(),
            },
            Event::Abort {
                reason: "safety".into(),
            },
            Event::Resume {
                task: "T4/correct-1/3".into(),
                how: Resume::DoneByHand {
                    note: "fitted by the supervisor".into(),
                },
            },
            Event::Resume {
                task: "T2".into(),
                how: Resume::Retry,
            },
        ];
        for event in events {
            assert_eq!(decode(&encode(&event)).unwrap(), event);
        }
    }
}
