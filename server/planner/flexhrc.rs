//! Placeholder
use std::path::Path;
pub fn import_file(_f: &Path) -> Result<super::Instance, String> {
    Err("todo".into())
}
