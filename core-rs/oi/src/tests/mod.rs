//! OI tests against the spec's bytes (`shared/docs/create-oi.md`), plus properties of the decoders.

mod command_golden;
mod create2;
mod decoder;
mod fuzz;
mod link;
mod packet_golden;
mod query;
mod stream;
pub(crate) mod strategies;
