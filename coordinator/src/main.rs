//! `lbsweep`: the command line. It parses, calls the library, and maps errors to exit
//! codes (0 success, 2 bad input, 1 internal failure); see [`lbsweep_coordinator::cli`].

fn main() -> std::process::ExitCode {
    lbsweep_coordinator::cli::main()
}
