//! `segment`: decompose meshes into meaningful parts from the command line; see
//! `segment --help` and [`meshseg::cli`].

fn main() -> std::process::ExitCode {
    // SAFETY: first thing in `main`, before any other thread starts.
    unsafe { meshseg::render::quiet_vulkan_probes() };
    meshseg::cli::main()
}
