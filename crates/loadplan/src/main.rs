//! `loadplan`: plans and proves the motions of industrial loading arms (see the library
//! crate for the commands).

fn main() -> std::process::ExitCode {
    loadplan::main()
}
