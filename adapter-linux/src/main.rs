//! `gmlmpc`: the hardware link's command line (see [`gmlmpc_adapter_linux::cli`]).

fn main() -> std::process::ExitCode {
    gmlmpc_adapter_linux::cli::main()
}
