//! `ir`: quasi-Monte Carlo points, discrepancy measures and Instant Radiosity from the shell.

use clap::Parser;
use instant_radiosity::{Cli, clap_error_line, error_line, install_interrupt_handler, run};
use std::process::ExitCode;

/// Notes whether standard output was closed when the process started (`ir … >&-`). Rust's
/// runtime reopens a closed descriptor 0–2 on `/dev/null` before `main`, after which every
/// byte printed would vanish and the command exit 0; an ELF constructor runs before that
/// initialisation and still sees the closed descriptor.
#[cfg(target_os = "linux")]
#[used]
#[unsafe(link_section = ".init_array")]
static NOTE_STDOUT: extern "C" fn() = {
    extern "C" fn note() {
        instant_radiosity::note_stdout_at_start();
    }
    note
};

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print as usual; usage errors become one `ir: error:` line.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            eprintln!("ir: error: {}", clap_error_line(&e));
            return ExitCode::from(2);
        }
    };
    // SAFETY: no other thread exists yet (the interrupt handler's starts below).
    unsafe { instant_radiosity::quiet_vulkan_device_select() };
    install_interrupt_handler();
    let code = match run(cli.command) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("ir: error: {}", error_line(&e));
            1
        }
    };
    exit_without_teardown(code)
}

/// Ends the process without the C library's exit-time teardown (`atexit` handlers, shared
/// libraries' destructors). Mesa's software Vulkan driver (lavapipe, with LLVM) can corrupt
/// the heap in its exit-time destructors while its worker threads still run: "double free or
/// corruption" after every output had been written, in 5 of 570 small GPU renders run six at
/// a time, and in none of 450 that ended here. Every file `ir` writes is closed or committed
/// by now, and the standard streams are flushed first.
fn exit_without_teardown(code: i32) -> ExitCode {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    // SAFETY: `_exit` only ends the process; nothing of this program runs after it.
    unsafe { libc::_exit(code) }
}
