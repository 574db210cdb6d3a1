//! Every integration test, in one binary: one link instead of one per file, which keeps a
//! clean test build small (each binary carries the whole server) and quick to link. Each
//! module is one area, as its own file says; `common` is what they share.

// A test binary has no public surface: its modules' `pub` says "for the other tests".
#![allow(unreachable_pub)]

mod common;

mod access;
mod accounts_cli;
mod accounts_web;
mod audit;
mod big_jobs;
mod browser_access;
mod browser_cost_link;
mod browser_floor;
mod browser_hmi;
mod browser_layout;
mod browser_navigation;
mod browser_plant;
mod browser_review;
mod browser_station;
mod browser_workbench;
mod browser_workbench_drawing;
mod browser_workbench_forms;
mod cost_link;
mod crash_loop;
mod escaping;
mod floor;
mod formula_input;
mod fuzz;
mod jobfile;
mod live_bad_input;
mod live_cell;
mod live_policy;
mod live_presence;
mod live_restart;
mod live_robot;
mod media;
mod minimal_ways;
mod navigation;
mod planner;
mod plant_mqtt;
mod plant_orders;
mod properties;
mod review;
mod scenarios;
mod settings;
mod soak;
mod stations;
mod web_errors;
mod web_hardening;
mod workbench;
mod workbench_forms;
