//! Writes docs/errors.md from the diagnostic code table
//! (`cargo run --example gen_errors_doc > docs/errors.md`).
fn main() {
    print!("{}", hint2::diagnostic::codes::markdown());
}
