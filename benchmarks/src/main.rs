//! `hugbench`: see `hugbench --help` and `benchmarks::cli`.

fn main() -> std::process::ExitCode {
    benchmarks::cli::main_with(std::env::args_os())
}
