//! Hierarchy configurations (`configs/*.toml`), checked when they are read.

use super::file::{ConfigFile, Override};
use anyhow::Result;
use hsome_core::{HierarchyConfig, HsomeError};
use std::path::Path;

/// Reads and validates a hierarchy configuration; errors name the file, line and key.
pub fn load_hierarchy_config(path: &Path, overrides: &[Override]) -> Result<HierarchyConfig> {
    checked(ConfigFile::read(path, overrides)?)
}

/// Checks a configuration's text as if read from `path` (which names it in errors).
pub fn hierarchy_config_from_text(path: &Path, text: &str) -> Result<HierarchyConfig> {
    checked(ConfigFile::from_text(path, text, &[])?)
}

fn checked(file: ConfigFile) -> Result<HierarchyConfig> {
    let path = &file.path;
    let config: HierarchyConfig = file.deserialize()?;
    match config.validate() {
        Ok(()) => Ok(config),
        Err(HsomeError::Config { field, message }) => Err(file.key_error(&field, message).into()),
        Err(other) => Err(anyhow::Error::new(other).context(path.display().to_string())),
    }
}
