fn main() {
    eprintln!("emss-sim: not built yet");
    std::process::exit(2);
}
