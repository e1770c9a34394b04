//! The end-to-end tests of `ir`, linked into one binary (one module per concern).

mod clamp_cli;
mod cli_bad_input;
mod cli_discrepancy;
mod cli_integrate;
mod cli_io;
mod cli_lattice;
mod cli_limits;
mod cli_messages;
mod cli_output_sets;
mod cli_points;
mod common;
mod converge_cli;
mod converge_shard;
mod converge_slopes;
mod docs_links;
mod fuzz_corpus;
mod library_render;
mod lightcuts_cli;
mod readme_examples;
mod readme_glance;
mod render_cli;
mod render_gpu_cli;
mod render_inputs;
mod render_shard;
mod scheduler_recipes;
mod vpls_out;
