//! What the reader gives: a module's declared data and its routines, statement by statement
//! with their lines.

use crate::io::rapid::{Speed, Step, Target, Tool, Wobj, Zone};

/// A statement with its line.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// 1-based line number.
    pub line: usize,
    /// The statement (`Step::Move` names the tool and work object through the module's).
    pub step: Step,
    /// For moves: the tool and work object named.
    pub tool: Option<(String, String)>,
}

/// A routine as read.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadRoutine {
    /// Its name.
    pub name: String,
    /// Its line.
    pub line: usize,
    /// Its statements.
    pub body: Vec<Line>,
}

/// A module as read.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadModule {
    /// Its name.
    pub name: String,
    /// Declared tools.
    pub tools: Vec<Tool>,
    /// Declared work objects.
    pub wobjs: Vec<Wobj>,
    /// Declared targets, with their lines.
    pub targets: Vec<(usize, Target)>,
    /// Declared speeds (the predefined ones used are added).
    pub speeds: Vec<Speed>,
    /// Declared zones (the predefined ones used are added).
    pub zones: Vec<Zone>,
    /// Routines.
    pub routines: Vec<ReadRoutine>,
}

impl ReadModule {
    /// A declared target by name (case-insensitive).
    pub fn target(&self, name: &str) -> Option<&(usize, Target)> {
        self.targets
            .iter()
            .find(|t| t.1.name.eq_ignore_ascii_case(name))
    }
    /// A speed by name (declared or predefined).
    pub fn speed(&self, name: &str) -> Option<&Speed> {
        self.speeds
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))
    }
    /// A zone by name (declared or predefined; `fine` is radius 0).
    pub fn zone(&self, name: &str) -> Option<&Zone> {
        self.zones
            .iter()
            .find(|s| s.name.eq_ignore_ascii_case(name))
    }
}
