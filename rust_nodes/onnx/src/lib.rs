//! The one place that loads ONNX Runtime and opens sessions, for every model of the stack
//! (the road U-Net, the UGV detector).
//!
//! ONNX Runtime is loaded at run time (`ort`'s load-dynamic): `ort`'s default build downloads
//! prebuilt binaries, which cannot be reached here (see `../shared/STACK.md`), so the runtime
//! is the PyPI wheel `onnxruntime==1.32.0` that `scripts/setup.sh` puts in `.venv`. Its library
//! is found from `ORT_DYLIB_PATH` (set by `env.sh`), else in this checkout's `.venv`.
use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use ort;

/// Where the ONNX Runtime library is: `ORT_DYLIB_PATH`, else the versioned
/// `libonnxruntime.so.*` of the checkout's venv.
pub fn runtime_path() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH") {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(format!("ORT_DYLIB_PATH={} is not a file", p.display())) };
    }
    let lib = repo_root().join(".venv/lib");
    let found = std::fs::read_dir(&lib).ok().into_iter().flatten().flatten().find_map(|py| {
        let capi = py.path().join("site-packages/onnxruntime/capi");
        std::fs::read_dir(capi).ok()?.flatten().map(|e| e.path()).find(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("libonnxruntime.so.1"))
        })
    });
    found.ok_or_else(|| {
        format!("ONNX Runtime not found: set ORT_DYLIB_PATH (source env.sh) or run scripts/setup.sh, which installs onnxruntime into {}", lib.display())
    })
}

static ENV: OnceLock<Result<ort::environment::Environment, String>> = OnceLock::new();

/// Load the runtime once per process.
pub fn environment() -> Result<&'static ort::environment::Environment, String> {
    ENV.get_or_init(|| {
        let path = runtime_path()?;
        ort::init_from(&path)
            .map_err(|e| format!("loading ONNX Runtime from {}: {e}", path.display()))?
            .with_name("snow_nav")
            .build()
            .map_err(|e| format!("ONNX Runtime environment: {e}"))
    })
    .as_ref()
    .map_err(|e| e.clone())
}

/// Open a model for CPU inference with `threads` intra-op threads and every graph optimisation
/// (BatchNorm folded into the convolutions and so on). The pool's threads block between runs
/// instead of spinning (ONNX Runtime spins by default, which on a robot's few cores takes CPU
/// from every other node while a camera node waits for its next frame: docs/benchmarks.md,
/// "Where the running stack's CPU went").
pub fn session(model: &Path, threads: usize) -> Result<Session, String> {
    if !model.is_file() {
        return Err(format!("model {} not found", model.display()));
    }
    let env = environment()?;
    let err = |e: ort::Error| format!("{}: {e}", model.display());
    Session::builder(env)
        .map_err(err)?
        .with_optimization_level(GraphOptimizationLevel::Level3)
        .map_err(|e| err(e.into()))?
        .with_intra_threads(threads.max(1))
        .map_err(|e| err(e.into()))?
        .with_inter_threads(1)
        .map_err(|e| err(e.into()))?
        .with_intra_op_spinning(false)
        .map_err(|e| err(e.into()))?
        .with_inter_op_spinning(false)
        .map_err(|e| err(e.into()))?
        .commit_from_file(model)
        .map_err(err)
}

/// Shape of a model's first input as declared (-1 for a dynamic axis), and its name.
pub fn first_input(s: &Session) -> Option<(String, Vec<i64>)> {
    let i = s.inputs().first()?;
    let shape = i.dtype().tensor_shape().map(|s| s.to_vec()).unwrap_or_default();
    Some((i.name().to_string(), shape))
}

/// Repository root (for the models/ shipped with the checkout).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn missing_model_is_a_clear_error() {
        let e = session(Path::new("/nonexistent/model.onnx"), 1).unwrap_err();
        assert!(e.contains("not found"), "{e}");
    }
}
