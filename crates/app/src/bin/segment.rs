//! `segment`: decompose meshes into meaningful parts from the command line; see
//! `segment --help` and [`meshseg::cli`].

fn main() -> std::process::ExitCode {
    meshseg::cli::main()
}
