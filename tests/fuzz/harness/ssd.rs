//! The SSD reader on arbitrary bytes: a system or an error, never a panic or a hang (the
//! replay runs it against a deadline).

pub fn run(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let _ = dynfts::logger::system::ssd::Ssd::parse(&text);
}
