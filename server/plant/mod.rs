//! Tandem in the plant (docs/plant.md): work orders and the serial numbers runs build, a
//! product's trace, and the events published to the plant's MQTT broker.
//!
//! - [`orders`]: an order as the plant gives it, checked field by field; [`csv`]: orders
//!   from an uploaded file, each problem named by its line.
//! - [`messages`]: the topics and payloads (the contract docs/integration.md documents), built by
//!   the cell from what it logs; they wait in the outbox (`db::outbox`).
//! - [`publisher`]: the task that sends the outbox to the broker; [`settings`]: how to
//!   reach it.

pub mod csv;
pub mod messages;
pub mod orders;
pub mod publisher;
pub mod settings;
