//! luz's integration tests: the `luz` binary run as its users run it.

mod bad_input;
mod cli;
mod common;
mod error_spans;
mod fileio;
mod functions;
mod includes;
mod media;
mod objects;
mod path;
mod patterns;
mod photons;
mod radiosity;
mod reference;
mod reliability;
