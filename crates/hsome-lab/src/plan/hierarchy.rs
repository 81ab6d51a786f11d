//! Hierarchy configurations (`configs/*.toml`), checked when they are read.

use super::file::{ConfigFile, Override};
use anyhow::Result;
use hsome_core::{HierarchyConfig, HsomeError};
use std::path::Path;

/// Reads and validates a hierarchy configuration; errors name the file, line and key.
pub fn load_hierarchy_config(path: &Path, overrides: &[Override]) -> Result<HierarchyConfig> {
    let file = ConfigFile::read(path, overrides)?;
    let config: HierarchyConfig = file.deserialize()?;
    match config.validate() {
        Ok(()) => Ok(config),
        Err(HsomeError::Config { field, message }) => Err(file.key_error(&field, message).into()),
        Err(other) => Err(anyhow::Error::new(other).context(path.display().to_string())),
    }
}
