//! `gmlmpc-vdrives`: virtual CiA 402 drives on the simulated plant ([`gmlmpc_vdrives::cli`]).

fn main() -> std::process::ExitCode {
    gmlmpc_vdrives::cli::main()
}
