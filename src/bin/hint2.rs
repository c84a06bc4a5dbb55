//! The `hint2` binary: see [`hint2::cli::hint2`].

fn main() {
    std::process::exit(hint2::cli::hint2::main());
}
