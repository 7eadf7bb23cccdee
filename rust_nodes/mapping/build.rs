//! Compiles the C shim over Debian's liboctomap (liboctomap-dev, in scripts/setup.sh's apt list)
//! and links liboctomap + liboctomath.
fn main() {
    println!("cargo:rerun-if-changed=cpp/octomap_shim.cpp");
    cc::Build::new()
        .cpp(true)
        .file("cpp/octomap_shim.cpp")
        .flag_if_supported("-std=c++14")
        .flag_if_supported("-O3")
        .warnings(false)
        .compile("snow_octomap_shim");
    println!("cargo:rustc-link-lib=dylib=octomap");
    println!("cargo:rustc-link-lib=dylib=octomath");
}
