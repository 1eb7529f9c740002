use clap::Parser;

fn main() {
    let cli = knotwork::cli::Cli::parse();
    if let Err(e) = knotwork::cli::run(cli) {
        eprintln!("{}", e.message);
        std::process::exit(e.code);
    }
}
