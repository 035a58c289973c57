fn main() {
    std::process::exit(fisx::cli::main());
}
