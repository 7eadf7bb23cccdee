//! YAML configuration loading: a config struct with serde defaults, overridden by a file.
use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// Load `T` from a YAML file; fields missing from the file take `T`'s serde defaults.
pub fn load_yaml<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_yaml::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Parse YAML text (for parameters handed over as a string).
pub fn from_yaml_str<T: DeserializeOwned>(text: &str) -> Result<T> {
    Ok(serde_yaml::from_str(text)?)
}

/// A config file that documents the defaults (`config/*.yaml`): it must parse as `T` and equal
/// `T::default()`; Err says how to regenerate it. For the tests that keep the files true.
pub fn check_documents_defaults<T: DeserializeOwned + Default + PartialEq + std::fmt::Debug>(path: &Path, regenerate: &str) -> Result<(), String> {
    let file: T = load_yaml(path).map_err(|e| format!("{e:#}"))?;
    if file == T::default() {
        Ok(())
    } else {
        Err(format!("{} is out of date: regenerate it with `{regenerate}`\n file: {file:?}\n code: {:?}", path.display(), T::default()))
    }
}
