//! The `towerwse` command.
fn main() -> std::process::ExitCode {
    towerwse::cli::main()
}
