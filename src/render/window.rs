//! The viewer window (see below).
