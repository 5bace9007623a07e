//! `gmlmpc-vdrives-collect`: a bank's training runs over the in-process bus
//! ([`gmlmpc_vdrives::collect_cli`]).

fn main() -> std::process::ExitCode {
    gmlmpc_vdrives::collect_cli::main()
}
