//! The `lustre` binary: see `lustre --help`.

fn main() {
    std::process::exit(lustre::cli::main());
}
