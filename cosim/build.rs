//! Compiles the FMI 2 logger shim (a variadic C function; see src/fmu/logger.c).
fn main() {
    println!("cargo:rerun-if-changed=src/fmu/logger.c");
    cc::Build::new()
        .file("src/fmu/logger.c")
        .warnings(true)
        .compile("cosim_fmi2_logger");
}
