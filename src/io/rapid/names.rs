//! The names of one export: case-insensitively unique, a letter first, at most 32 characters,
//! never a RAPID keyword or an instruction we write.

/// Names used in one export (case-insensitively unique, letter first, at most 32 characters).
#[derive(Default)]
pub(super) struct Names(pub(super) Vec<String>);

impl Names {
    /// A RAPID identifier from `text`: letters, digits and `_`, a letter first (`prefix` when
    /// the text starts otherwise), at most 32 characters, unique in this export.
    pub(super) fn unique(&mut self, prefix: &str, text: &str) -> String {
        let mut base: String = text
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        while base.contains("__") {
            base = base.replace("__", "_");
        }
        let base = base.trim_matches('_').to_string();
        let mut base = if base.starts_with(|c: char| c.is_ascii_alphabetic()) {
            base
        } else {
            format!("{prefix}{base}")
        };
        base.truncate(32);
        let taken = |n: &str, v: &[String]| v.iter().any(|x| x.eq_ignore_ascii_case(n));
        let mut name = base.clone();
        let mut k = 2;
        while taken(&name, &self.0) || RESERVED.iter().any(|r| r.eq_ignore_ascii_case(&name)) {
            let suffix = format!("_{k}");
            let mut b = base.clone();
            b.truncate(32 - suffix.len());
            name = format!("{b}{suffix}");
            k += 1;
        }
        self.0.push(name.clone());
        name
    }
}

/// Words a name must not be (RAPID keywords and the instructions we write).
const RESERVED: &[&str] = &[
    "MODULE",
    "ENDMODULE",
    "PROC",
    "ENDPROC",
    "CONST",
    "PERS",
    "VAR",
    "LOCAL",
    "TRUE",
    "FALSE",
    "MoveL",
    "MoveJ",
    "SetDO",
    "WaitTime",
    "AccSet",
    "PathAccLim",
    "ConfL",
    "ConfJ",
    "main",
    "fine",
    "tool0",
    "wobj0",
    "IF",
    "FOR",
    "WHILE",
    "RETURN",
    "FUNC",
    "TRAP",
    "RECORD",
    "ENDRECORD",
];
