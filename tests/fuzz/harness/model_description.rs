//! The logger's modelDescription.xml parser on arbitrary bytes: an error or a
//! description, never a panic or a hang.

pub fn run(data: &[u8]) {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = dynfts::logger::import::description::ModelDescription::parse(text);
    }
}
