//! Where the app saves what a user keeps (approved plans, RAPID modules): the user's documents
//! folder, else their data folder, never a temporary folder that a reboot empties.

use std::path::PathBuf;

/// The folder's name inside the user's documents folder.
const DOCUMENTS_NAME: &str = "Pivot Planner";

/// The folder's path inside the user's data folder.
const DATA_NAME: &str = "pivot-planner/plans";

/// The default folder for saved plans and exported modules: `~/Documents/Pivot Planner` where
/// the platform names a documents folder, else `pivot-planner/plans` in the user's data folder
/// (`$XDG_DATA_HOME` or `~/.local/share` on Linux), else `pivot-plans` in the working folder.
pub fn default_save_folder() -> PathBuf {
    if let Some(docs) = dirs::document_dir() {
        return docs.join(DOCUMENTS_NAME);
    }
    if let Some(data) = dirs::data_dir() {
        return data.join(DATA_NAME);
    }
    PathBuf::from("pivot-plans")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[expect(
        clippy::disallowed_methods,
        reason = "the test compares against the temporary folder"
    )]
    fn the_default_folder_is_the_users_not_a_temporary_one() {
        let f = default_save_folder();
        assert!(!f.starts_with(std::env::temp_dir()), "{}", f.display());
        assert!(
            f.ends_with(DOCUMENTS_NAME) || f.ends_with(DATA_NAME) || f.ends_with("pivot-plans"),
            "{}",
            f.display()
        );
    }
}
