//! The `ir` command line as a library: the argument definitions ([`Cli`]), the commands
//! ([`run`]) and the readers the commands use ([`pointfile`]), so that tests and the fuzz
//! targets (`fuzz/`) can call them in-process. The binary, `src/main.rs`, only prints.

use clap::{Parser, Subcommand};

pub mod cmd_converge;
pub mod cmd_discrepancy;
pub mod cmd_integrate;
pub mod cmd_lattice;
pub mod cmd_points;
pub mod cmd_reference;
pub mod cmd_render;
mod limits;
mod output;
pub use output::{INTERRUPTED_EXIT, install_interrupt_handler, note_stdout_at_start};
pub mod pointfile;

/// Quasi-Monte Carlo sampling and Keller's Instant Radiosity.
#[derive(Parser, Debug)]
#[command(name = "ir", version, about, propagate_version = true)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands of `ir`.
// Parsed once per process: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Print or save the points of a (quasi-)random sequence.
    Points(cmd_points::Args),
    /// Measure the discrepancy of a point set (CSV or .npy, as `ir points` writes).
    Discrepancy(cmd_discrepancy::Args),
    /// Render a scene with Instant Radiosity (default: the built-in Cornell box).
    Render(cmd_render::RenderArgs),
    /// Render an unbiased path-traced reference of a scene.
    Reference(cmd_reference::ReferenceArgs),
    /// Merge partial renders made with `--vpl-range` into one image.
    Merge(cmd_reference::MergeArgs),
    /// Integrate a test integrand to a tolerance (guaranteed net rule or RQMC).
    Integrate(cmd_integrate::Args),
    /// Construct rank-1 lattice rules (fast CBC).
    Lattice(cmd_lattice::Args),
    /// Measure convergence rates (error against N and against run time) and plot them.
    Converge(cmd_converge::Args),
}

/// Keeps the Vulkan driver's own messages off standard error where no display server can be
/// reached. Mesa's device-selection layer (an implicit Vulkan layer, loaded into every Vulkan
/// program) asks the Wayland compositor which GPU it runs on; without `XDG_RUNTIME_DIR`,
/// libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment." for
/// each attempt, however the render goes. The layer only reorders the devices, and the GPU
/// gather ranks the adapters itself, so there it is switched off by its documented variable,
/// `NODEVICE_SELECT=1`. A user's own choice (`NODEVICE_SELECT`, `MESA_VK_DEVICE_SELECT`,
/// `DRI_PRIME`) is left alone.
///
/// # Safety
///
/// Sets an environment variable: call it before the process starts any other thread.
pub unsafe fn quiet_vulkan_device_select() {
    let unset = |name: &str| std::env::var_os(name).is_none_or(|v| v.is_empty());
    let choices = ["NODEVICE_SELECT", "MESA_VK_DEVICE_SELECT", "DRI_PRIME"];
    if unset("XDG_RUNTIME_DIR") && choices.iter().all(|c| unset(c)) {
        // SAFETY: the caller guarantees no other thread exists yet.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// Runs one command.
pub fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Points(a) => cmd_points::run(a),
        Command::Discrepancy(a) => cmd_discrepancy::run(a),
        Command::Render(a) => cmd_render::run_render(a),
        Command::Reference(a) => cmd_reference::run_reference(a),
        Command::Merge(a) => cmd_reference::run_merge(a),
        Command::Converge(a) => cmd_converge::run(a),
        Command::Lattice(a) => cmd_lattice::run(a),
        Command::Integrate(a) => cmd_integrate::run(a),
    }
}

/// One clear line: the error and its causes, joined, leaving out a cause whose text the
/// message before it already ends with (errors that print their source as well as chaining it).
pub fn error_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        // A multi-line message (a TOML error with its source snippet): its first line and
        // its last, which says what is wrong.
        let full = cause.to_string();
        let lines: Vec<&str> = full
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        let text = match lines.as_slice() {
            [] => String::new(),
            [one] => (*one).to_string(),
            [first, .., last] => format!("{first}: {last}"),
        };
        if text.is_empty() || line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(text.trim_end());
    }
    shorten_numbers(&line)
}

/// Digits a number in a message may have before it is shown in exponent form: more than any
/// count of `u64` (20) and any `f64` printed in its shortest form (17 significant digits, a
/// sign and a point), so only a positional rendering of a huge or tiny number is rewritten.
const MAX_SHOWN_DIGITS: usize = 24;

/// `line` with every number of more than [`MAX_SHOWN_DIGITS`] digits in exponent form, as
/// `sampling::float::Shown` shows it: a cause that formats an `f64` positionally (serde's
/// "invalid type: floating point `1000…`", a `{}` of 1e300) gives `1e300`, not 301 digits.
fn shorten_numbers(line: &str) -> String {
    let mut out = String::with_capacity(line.len());
    let mut rest = line;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        let len = tail
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(tail.len());
        // A point that ends the run ends the sentence.
        let run = tail[..len].trim_end_matches('.');
        let digits = run.bytes().filter(u8::is_ascii_digit).count();
        match run.parse::<f64>() {
            Ok(x) if digits > MAX_SHOWN_DIGITS && x.is_finite() => {
                out.push_str(&sampling::float::Shown(x).to_string());
            }
            _ => out.push_str(run),
        }
        rest = &tail[run.len()..];
    }
    out.push_str(rest);
    out
}

/// The first paragraph of a clap usage error, on one line, without clap's `error: ` prefix;
/// a negative number where a value was expected (clap reads it as an unknown option) is named
/// as such.
pub fn clap_error_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        return "no command given (see 'ir --help')".to_string();
    }
    if e.kind() == ErrorKind::UnknownArgument
        && let Some(ContextValue::String(arg)) = e.get(ContextKind::InvalidArg)
        && arg.len() > 1
        && arg.starts_with('-')
        && arg[1..].parse::<f64>().is_ok()
    {
        return format!(
            "unexpected argument '{arg}': negative values are not accepted (counts, sizes, dimensions and settings are positive)"
        );
    }
    // The first paragraph (clap continues it on indented lines), joined into one line.
    let text = e.render().to_string();
    let para: Vec<&str> = text
        .lines()
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| !l.trim().is_empty())
        .map(str::trim)
        .collect();
    let line = para.join(" ");
    line.strip_prefix("error: ").unwrap_or(&line).to_string()
}

#[cfg(test)]
mod tests {
    use super::shorten_numbers;

    #[test]
    fn only_positional_huge_and_tiny_numbers_are_shortened() {
        let huge = format!("{}", 1e300);
        let tiny = format!("{}", -1e-300);
        assert_eq!(
            shorten_numbers(&format!("got {huge}, then {tiny}.")),
            "got 1e300, then -1e-300."
        );
        for kept in [
            "count 18446744073709551615 of 2^64",
            "x = 0.30000000000000004 and 1.2.3.4",
            "version 1.2.3 at line 12:",
        ] {
            assert_eq!(shorten_numbers(kept), kept);
        }
    }
}
