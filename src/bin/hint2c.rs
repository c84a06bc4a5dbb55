//! The `hint2c` binary: see [`hint2::cli::hint2c`].

fn main() {
    std::process::exit(hint2::cli::hint2c::main());
}
