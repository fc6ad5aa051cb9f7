//! Quoting a user's input in a message, safely.

/// A piece of an input fit to quote in a message: at most 120 characters, with control
/// characters (terminal escapes) shown escaped.
pub fn excerpt(text: &str) -> String {
    let mut out = String::new();
    for (i, c) in text.chars().enumerate() {
        if i == 120 {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}
