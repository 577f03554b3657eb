//! The design files turned into fixed-size data (`$OUT_DIR/designs.rs`, included by `nffirmware::designs`), and
//! on a bare-metal target the memory layout where the linker finds it and cortex-m-rt's linker script.

use std::{env, fs, path::PathBuf};

use nfcore::design_file::DesignFile;

/// The controller files the firmware runs, by the name of their data.
const DESIGNS: [(&str, &str); 2] = [("pendulum", "designs/pendulum.toml"), ("robot", "designs/robot.toml")];

fn main() {
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut rust = String::from("// Written by build.rs from the design files: do not edit.\n");
    for (name, path) in DESIGNS {
        println!("cargo:rerun-if-changed={path}");
        // The file is read and validated as the host reads it: a bad file fails the build, naming the key.
        let file = DesignFile::read(path).unwrap_or_else(|error| panic!("{error}"));
        rust += &file.to_rust(name).unwrap_or_else(|error| panic!("{path}: {error}"));
    }
    fs::write(out.join("designs.rs"), rust).expect("designs.rs is written to OUT_DIR");
    if env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("none") {
        return;
    }
    fs::copy("memory.x", out.join("memory.x")).expect("memory.x is copied to OUT_DIR");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rustc-link-arg-bins=--nmagic");
    println!("cargo:rustc-link-arg-bins=-Tlink.x");
}
