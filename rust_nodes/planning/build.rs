//! Compiles the C shim over Debian's libompl (libompl-dev, in scripts/setup.sh's apt list) and
//! links libompl (and Boost's serialization/filesystem/system it needs through its headers).
fn main() {
    println!("cargo:rerun-if-changed=cpp/ompl_shim.cpp");
    cc::Build::new()
        .cpp(true)
        .file("cpp/ompl_shim.cpp")
        .include("/usr/include/ompl-1.5")
        .include("/usr/include/eigen3")
        .flag_if_supported("-std=c++17")
        .flag_if_supported("-O2")
        .warnings(false)
        .compile("snow_ompl_shim");
    println!("cargo:rustc-link-lib=dylib=ompl");
}
