//! Puts `memory.x` where the linker finds it, and renders the ADC stand-in's recording of
//! each scenario (`signal::LEN` 16-bit codes, little-endian) into
//! `$OUT_DIR/signal-<name>.i16`, which the image keeps in flash: generating it on the MCU
//! (f64 `exp` and `sin` in software) would take longer than the samples last.

#[path = "src/signal.rs"]
#[allow(dead_code)]
mod signal;

fn main() {
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=src/signal.rs");

    for scenario in signal::Scenario::ALL {
        let bytes: Vec<u8> = signal::train(scenario)
            .samples()
            .take(signal::LEN)
            .flat_map(|x| signal::to_code(x).to_le_bytes())
            .collect();
        let name = format!("signal-{}.i16", scenario.name());
        std::fs::write(out.join(&name), bytes).expect(&name);
    }
}
