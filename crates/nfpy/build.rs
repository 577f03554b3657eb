//! Lets `cargo test` run the crate's test binaries, which link `libpython`, without `LD_LIBRARY_PATH`: an rpath to
//! the interpreter's library directory. Wheels built by maturin (`PYO3_BUILD_EXTENSION_MODULE` set) do not link
//! `libpython` and get no rpath.
fn main() {
    pyo3_build_config::add_libpython_rpath_link_args();
}
