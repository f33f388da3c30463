//! The subcommands of `table-gen`, one module each.

pub mod simulate;
