//! The logger's modelDescription.xml parser on arbitrary bytes: an error or a
//! description, never a panic or a hang. The crate root declares `mod description`.

pub fn run(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = crate::description::ModelDescription::parse(text);
    }
}
