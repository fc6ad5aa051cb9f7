//! The FMU runs in a child process that the master supervises, so that an FMU which
//! crashes or hangs never takes the log with it (the way fmpy's remoting and OMSimulator's
//! out-of-process mode isolate FMUs).
//!
//! The child does the whole run (unpacking, loading and stepping the FMUs, encoding the
//! messages) and hands every MCAP record to this process through a ring of shared memory;
//! this process writes the file. Whatever the child handed over before it died is in the
//! ring, so a crash loses only the step it crashed in: the file is finished with the
//! reason and the time. A hang ends on SIGINT/SIGTERM (the child is stopped after a grace
//! period) or on `--step-timeout`.

use super::mcap_writer::Writer;
use super::ros2;
use dynfts_core::error::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, AtomicPtr, AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Bytes of the ring the child writes records into.
const RING: usize = 16 << 20;
/// Bytes of a reply from this process to the child (an error text).
const REPLY_TEXT: usize = 4096;
/// How long a child that got SIGTERM may take to finish its step before it is stopped.
const GRACE: Duration = Duration::from_millis(1500);

/// How a run is supervised.
#[derive(Clone, Copy, Debug)]
pub struct Supervision {
    /// Run the FMU in a child process (the default); false runs it in this process.
    pub isolate: bool,
    /// End the run when one FMU call takes longer than this \[s\].
    pub step_timeout: Option<f64>,
}

impl Default for Supervision {
    fn default() -> Self {
        Supervision {
            isolate: true,
            step_timeout: None,
        }
    }
}

/// The FMI calls the watch tells apart (a hang or crash message names the one it was in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum Call {
    /// Unpacking and `dlopen` of the binary.
    Load,
    /// fmi2Instantiate.
    Instantiate,
    /// fmi2SetupExperiment.
    SetupExperiment,
    /// fmi2EnterInitializationMode.
    EnterInitializationMode,
    /// fmi2ExitInitializationMode.
    ExitInitializationMode,
    /// fmi2DoStep.
    DoStep,
    /// Any fmi2Set* of values.
    Set,
    /// Any fmi2Get* of values (and fmi2GetTypesPlatform).
    Get,
    /// fmi2Terminate.
    Terminate,
    /// fmi2FreeInstance.
    FreeInstance,
    /// fmi2SetRealInputDerivatives.
    SetRealInputDerivatives,
}

/// The calls' names, in [`Call`]'s order.
const CALLS: &[&str] = &[
    "loading the FMU",
    "fmi2Instantiate",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2DoStep",
    "fmi2Set*",
    "fmi2Get*",
    "fmi2Terminate",
    "fmi2FreeInstance",
    "fmi2SetRealInputDerivatives",
];

/// The name of the call stored as `index` in the shared page.
fn call_name(index: u32) -> &'static str {
    CALLS[(index as usize).min(CALLS.len() - 1)]
}

/// The shared page's fixed part.
#[repr(C)]
struct Shared {
    /// Bytes the child has written into the ring.
    head: AtomicU64,
    /// Bytes this process has taken out.
    tail: AtomicU64,
    /// FMU calls entered plus left: odd while the child is inside one.
    calls: AtomicU64,
    /// The latest [`Call`] entered, as its discriminant.
    call: AtomicU32,
    /// The reply to a synchronous record: 0 none yet, 1 ok, 2 error (text below).
    reply: AtomicU32,
    reply_value: AtomicU64,
    reply_len: AtomicU32,
    /// Written by the supervisor before it sets `reply`, read by the child after.
    reply_text: std::cell::UnsafeCell<[u8; REPLY_TEXT]>,
}

/// The child's end: set once in the child, read by the FMU call watch and the log.
static CHILD: AtomicPtr<Shared> = AtomicPtr::new(std::ptr::null_mut());

fn shared() -> Option<&'static Shared> {
    let p = CHILD.load(Ordering::Relaxed);
    // SAFETY: set once in the child to the shared map, which lives until the child exits.
    (!p.is_null()).then(|| unsafe { &*p })
}

fn ring_ptr(s: &Shared) -> *mut u8 {
    // SAFETY: the ring follows the header in the same map.
    unsafe { (s as *const Shared as *mut u8).add(std::mem::size_of::<Shared>()) }
}

/// Marks the start of FMU call `call`; a no-op when not supervised.
#[inline]
pub fn enter(call: Call) {
    if let Some(s) = shared() {
        s.call.store(call as u32, Ordering::Relaxed);
        s.calls.fetch_add(1, Ordering::Release);
    }
}

/// Marks the end of the FMU call entered last.
#[inline]
pub fn leave() {
    if let Some(s) = shared() {
        s.calls.fetch_add(1, Ordering::Release);
    }
}

/// Whether this process is a supervised child (its log records go to the supervisor).
pub fn in_child() -> bool {
    shared().is_some()
}

/// Record kinds, child to supervisor.
mod op {
    pub const CREATE: u8 = 1;
    pub const SCHEMA: u8 = 2;
    pub const CHANNEL: u8 = 3;
    pub const MESSAGE: u8 = 4;
    pub const METADATA: u8 = 5;
    pub const ATTACH: u8 = 6;
    pub const FLUSH: u8 = 7;
    pub const FINISH: u8 = 8;
    pub const DISCARD: u8 = 9;
    pub const RESULT: u8 = 10;
}

/// Appends `parts` as one record to the ring, waiting for room.
fn send(code: u8, parts: &[&[u8]]) {
    let Some(s) = shared() else { return };
    let len: usize = parts.iter().map(|p| p.len()).sum();
    let mut head_bytes = [0u8; 5];
    head_bytes[0] = code;
    head_bytes[1..].copy_from_slice(&(len as u32).to_le_bytes());
    let ring = ring_ptr(s);
    let mut head = s.head.load(Ordering::Relaxed);
    let mut full_spins = 0u32;
    for part in std::iter::once(&head_bytes[..]).chain(parts.iter().copied()) {
        let mut rest = part;
        while !rest.is_empty() {
            let tail = s.tail.load(Ordering::Acquire);
            let free = RING - (head - tail) as usize;
            if free == 0 {
                s.head.store(head, Ordering::Release);
                // The supervisor is behind: let it run (it frees room within microseconds).
                full_spins += 1;
                if full_spins < 64 {
                    std::thread::yield_now();
                } else {
                    wait_a_little();
                }
                continue;
            }
            full_spins = 0;
            let at = (head % RING as u64) as usize;
            let n = rest.len().min(free).min(RING - at);
            // SAFETY: [at, at + n) is free ring space that only the child writes.
            unsafe { std::ptr::copy_nonoverlapping(rest.as_ptr(), ring.add(at), n) };
            head += n as u64;
            rest = &rest[n..];
        }
    }
    s.head.store(head, Ordering::Release);
}

fn wait_a_little() {
    std::thread::sleep(Duration::from_micros(50));
}

/// Sends a record and waits for this process's answer: Ok(value) or Err(text).
fn call(code: u8, parts: &[&[u8]]) -> std::result::Result<u64, String> {
    let Some(s) = shared() else {
        return Err("not supervised".into());
    };
    s.reply.store(0, Ordering::Release);
    send(code, parts);
    let parent = unsafe { libc::getppid() };
    loop {
        match s.reply.load(Ordering::Acquire) {
            0 => {
                if unsafe { libc::getppid() } != parent {
                    unsafe { libc::_exit(70) };
                }
                wait_a_little();
            }
            1 => return Ok(s.reply_value.load(Ordering::Relaxed)),
            _ => {
                let n = (s.reply_len.load(Ordering::Relaxed) as usize).min(REPLY_TEXT);
                // SAFETY: the supervisor wrote the text before it set the reply (Release,
                // read here with Acquire) and does not touch it until the next call.
                let text = unsafe { &(&*s.reply_text.get())[..n] };
                return Err(String::from_utf8_lossy(text).into_owned());
            }
        }
    }
}

fn str_part(s: &str) -> [u8; 4] {
    (s.len() as u32).to_le_bytes()
}

/// The child's side of an MCAP file: the records go to the supervisor, which writes them.
pub struct Remote {
    next_schema: u16,
    next_channel: u16,
    done: bool,
}

impl Remote {
    /// Asks the supervisor to create the file at `path` (the user's path), chunks of
    /// `chunk_size` bytes; its refusal comes back as the error text.
    pub fn create(
        path: &Path,
        library: &str,
        chunk_size: usize,
    ) -> std::result::Result<Remote, String> {
        let p = path.as_os_str().as_encoded_bytes();
        call(
            op::CREATE,
            &[
                &(chunk_size as u64).to_le_bytes(),
                &(p.len() as u32).to_le_bytes(),
                p,
                &str_part(library),
                library.as_bytes(),
            ],
        )?;
        Ok(Remote {
            next_schema: 0,
            next_channel: 0,
            done: false,
        })
    }

    /// As [`Writer::add_schema`]: the id (from 1) is the one the writer gives.
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> u16 {
        self.next_schema += 1;
        send(
            op::SCHEMA,
            &[
                &str_part(name),
                name.as_bytes(),
                &str_part(encoding),
                encoding.as_bytes(),
                data,
            ],
        );
        self.next_schema
    }

    /// As [`Writer::add_channel`] without channel metadata: the id (from 0).
    pub fn add_channel(&mut self, schema: u16, topic: &str, encoding: &str) -> u16 {
        let id = self.next_channel;
        self.next_channel += 1;
        send(
            op::CHANNEL,
            &[
                &schema.to_le_bytes(),
                &str_part(topic),
                topic.as_bytes(),
                &str_part(encoding),
                encoding.as_bytes(),
            ],
        );
        id
    }

    /// As [`Writer::message`].
    #[inline]
    pub fn message(
        &mut self,
        channel: u16,
        sequence: u32,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) {
        let mut head = [0u8; 22];
        head[0..2].copy_from_slice(&channel.to_le_bytes());
        head[2..6].copy_from_slice(&sequence.to_le_bytes());
        head[6..14].copy_from_slice(&log_time.to_le_bytes());
        head[14..22].copy_from_slice(&publish_time.to_le_bytes());
        send(op::MESSAGE, &[&head, data]);
    }

    /// As [`Writer::metadata`].
    pub fn metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) {
        let mut body = Vec::new();
        put_str(&mut body, name);
        body.extend_from_slice(&(entries.len() as u32).to_le_bytes());
        for (k, v) in entries {
            put_str(&mut body, k);
            put_str(&mut body, v);
        }
        send(op::METADATA, &[&body]);
    }

    /// As [`Writer::attach`] (log and create time 0).
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) {
        let mut body = Vec::new();
        put_str(&mut body, name);
        put_str(&mut body, media_type);
        send(op::ATTACH, &[&body, data]);
    }

    /// Closes the open chunk and has it written.
    pub fn flush(&mut self) {
        send(op::FLUSH, &[]);
    }

    /// Has the file finished and made the output; its size \[bytes\] or the error text.
    pub fn finish(mut self) -> std::result::Result<u64, String> {
        self.done = true;
        call(op::FINISH, &[])
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        if !self.done {
            send(op::DISCARD, &[]);
        }
    }
}

fn put_str(b: &mut Vec<u8>, s: &str) {
    b.extend_from_slice(&(s.len() as u32).to_le_bytes());
    b.extend_from_slice(s.as_bytes());
}

/// Reads the fields of one record body.
struct Fields<'a>(&'a [u8]);

impl<'a> Fields<'a> {
    fn bytes(&mut self, n: usize) -> &'a [u8] {
        let n = n.min(self.0.len());
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        a
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes(2).try_into().unwrap_or([0; 2]))
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes(4).try_into().unwrap_or([0; 4]))
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.bytes(8).try_into().unwrap_or([0; 8]))
    }
    fn str(&mut self) -> String {
        let n = self.u32() as usize;
        String::from_utf8_lossy(self.bytes(n)).into_owned()
    }
    fn rest(&mut self) -> &'a [u8] {
        self.bytes(self.0.len())
    }
}

/// The supervisor's file: the writer and what it has seen.
struct Replay<'l> {
    /// The live sink, which the file's writer takes.
    live: &'l super::live::LiveView,
    file: Option<(Writer, dynfts_io::output::Pending, PathBuf)>,
    log_channel: Option<u16>,
    next_channel: u16,
    log_sequence: u32,
    last_log_time: u64,
    /// The child's own result, when it sent one.
    result: Option<std::result::Result<(), String>>,
    /// A write error here (the disk is full): the run stops.
    write_error: Option<Error>,
    /// The file was finished (or discarded) at the child's request.
    closed: bool,
}

impl Replay<'_> {
    fn reply(&self, s: &Shared, r: std::result::Result<u64, String>) {
        match r {
            Ok(v) => {
                s.reply_value.store(v, Ordering::Relaxed);
                s.reply.store(1, Ordering::Release);
            }
            Err(text) => {
                let b = text.as_bytes();
                let n = b.len().min(REPLY_TEXT);
                // SAFETY: the child reads the text only after the reply flag is set.
                unsafe {
                    std::ptr::copy_nonoverlapping(b.as_ptr(), s.reply_text.get() as *mut u8, n)
                };
                s.reply_len.store(n as u32, Ordering::Relaxed);
                s.reply.store(2, Ordering::Release);
            }
        }
    }

    fn io_error(&mut self, e: std::io::Error) {
        if self.write_error.is_some() {
            return;
        }
        if let Some((_, pending, _)) = self.file.as_mut() {
            pending.keep_on_drop();
            let path = pending.writing_to().to_path_buf();
            self.write_error = Some(super::mcap_writer::write_error(&path, &e));
        }
    }

    /// Applies one record from the child.
    fn apply(&mut self, s: &Shared, code: u8, body: &[u8]) {
        let mut f = Fields(body);
        if code == op::RESULT {
            let ok = f.bytes(1) == [1];
            let text = String::from_utf8_lossy(f.rest()).into_owned();
            self.result = Some(if ok { Ok(()) } else { Err(text) });
            return;
        }
        if code == op::CREATE {
            let chunk = f.u64() as usize;
            let n = f.u32() as usize;
            // SAFETY: the bytes came from OsStr::as_encoded_bytes in the child, the same build.
            let path =
                PathBuf::from(unsafe { std::ffi::OsStr::from_encoded_bytes_unchecked(f.bytes(n)) });
            let library = f.str();
            let r = dynfts_io::output::create(&path).and_then(|(file, pending)| {
                // Chunks are compressed on this thread: the child, this loop and a
                // compressing thread would be three on the cores.
                let mut w = Writer::with_thread(file, &library, chunk, false)
                    .map_err(|e| super::mcap_writer::write_error(pending.writing_to(), &e))?;
                if let Some(sink) = self.live.take_sink() {
                    w.set_live(sink);
                }
                Ok((w, pending))
            });
            match r {
                Ok((w, pending)) => {
                    self.file = Some((w, pending, path));
                    self.reply(s, Ok(0));
                }
                Err(e) => self.reply(s, Err(e.to_string())),
            }
            return;
        }
        if code == op::FINISH || code == op::DISCARD {
            self.closed = true;
            let Some((w, mut pending, _)) = self.file.take() else {
                if code == op::FINISH {
                    self.reply(s, Err("the MCAP file is not open".into()));
                }
                return;
            };
            if code == op::DISCARD {
                // A refused run: its temporary file goes (unless a write error keeps it).
                return;
            }
            if let Some(e) = &self.write_error {
                let text = e.to_string();
                return self.reply(s, Err(text));
            }
            let r = match w.finish() {
                Ok(file) => {
                    dynfts_io::output::sync(&file);
                    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
                    drop(file);
                    pending.commit().map(|()| size).map_err(|e| e.to_string())
                }
                Err(e) => {
                    pending.keep_on_drop();
                    let err = super::mcap_writer::write_error(pending.writing_to(), &e);
                    let text = err.to_string();
                    self.write_error = Some(err);
                    Err(text)
                }
            };
            return self.reply(s, r);
        }
        let Some((w, _, _)) = self.file.as_mut() else {
            return;
        };
        if self.write_error.is_some() {
            return;
        }
        let r = match code {
            op::SCHEMA => {
                let name = f.str();
                let enc = f.str();
                w.add_schema(&name, &enc, f.rest()).map(|_| ())
            }
            op::CHANNEL => {
                let schema = f.u16();
                let topic = f.str();
                let enc = f.str();
                let id = self.next_channel;
                self.next_channel += 1;
                if topic == "/fmu/log" {
                    self.log_channel = Some(id);
                }
                w.add_channel(schema, &topic, &enc, &BTreeMap::new())
                    .map(|_| ())
            }
            op::MESSAGE => {
                let channel = f.u16();
                let sequence = f.u32();
                let log_time = f.u64();
                let publish = f.u64();
                self.last_log_time = self.last_log_time.max(log_time);
                if Some(channel) == self.log_channel {
                    self.log_sequence = sequence.wrapping_add(1);
                }
                w.message(channel, sequence, log_time, publish, f.rest())
            }
            op::METADATA => {
                let name = f.str();
                let n = f.u32();
                let mut entries = BTreeMap::new();
                for _ in 0..n {
                    let k = f.str();
                    entries.insert(k, f.str());
                }
                w.metadata(&name, &entries)
            }
            op::ATTACH => {
                let name = f.str();
                let media = f.str();
                w.attach(0, 0, &name, &media, f.rest())
            }
            op::FLUSH => w.flush(),
            _ => Ok(()),
        };
        if let Err(e) = r {
            self.io_error(e);
        }
    }

    /// Finishes the file the child left open, with `why` logged and as the status;
    /// the path written, if a file was open.
    fn finish_for_child(&mut self, why: &str) -> Option<std::result::Result<PathBuf, Error>> {
        let (mut w, mut pending, path) = self.file.take()?;
        if let Some(e) = self.write_error.take() {
            return Some(Err(e));
        }
        let r = (|| -> std::io::Result<()> {
            if let Some(ch) = self.log_channel {
                let mut buf = Vec::new();
                let t = self.last_log_time;
                ros2::encode_log(&mut buf, t, ros2::level::FATAL, "dynfts", why, "supervisor");
                w.message(ch, self.log_sequence, t, t, &buf)?;
            }
            let mut summary = BTreeMap::new();
            summary.insert("status".to_string(), why.to_string());
            summary.insert(
                "simulatedEnd".to_string(),
                format!("{:?}", self.last_log_time as f64 * 1e-9),
            );
            w.metadata("dynfts.summary", &summary)
        })();
        let finished = r.and_then(|()| w.finish());
        Some(match finished {
            Ok(file) => {
                dynfts_io::output::sync(&file);
                drop(file);
                pending.commit().map(|()| path)
            }
            Err(e) => {
                pending.keep_on_drop();
                Err(super::mcap_writer::write_error(pending.writing_to(), &e))
            }
        })
    }
}

/// The last SIGINT/SIGTERM this process received during a run (0: none): the
/// supervisor's, or the stepping loop's that stops between steps.
pub static INTERRUPTED: AtomicI32 = AtomicI32::new(0);

/// The handler [`SignalGuard::interrupts`] installs: notes the signal.
extern "C" fn on_signal(sig: libc::c_int) {
    INTERRUPTED.store(sig, Ordering::SeqCst);
}

/// The pending SIGINT/SIGTERM's name, if one arrived.
pub fn interrupted() -> Option<&'static str> {
    match INTERRUPTED.load(Ordering::Relaxed) {
        0 => None,
        libc::SIGINT => Some("SIGINT"),
        _ => Some("SIGTERM"),
    }
}

/// SIGINT and SIGTERM handlers for the duration of a run, the caller's restored after
/// (a Python interpreter keeps its Ctrl-C).
pub struct SignalGuard {
    old: [(libc::c_int, libc::sigaction); 2],
}

impl SignalGuard {
    /// Clears [`INTERRUPTED`] and notes SIGINT and SIGTERM in it until dropped.
    pub fn interrupts() -> SignalGuard {
        INTERRUPTED.store(0, Ordering::SeqCst);
        SignalGuard::install(on_signal)
    }

    /// Installs `handler` for SIGINT and SIGTERM.
    pub fn install(handler: extern "C" fn(libc::c_int)) -> SignalGuard {
        let mut old: [(libc::c_int, libc::sigaction); 2] =
            // SAFETY: sigaction is plain data; zero is a valid empty value.
            unsafe { std::mem::zeroed() };
        for (slot, sig) in old.iter_mut().zip([libc::SIGINT, libc::SIGTERM]) {
            // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
            unsafe {
                let mut sa: libc::sigaction = std::mem::zeroed();
                sa.sa_sigaction = handler as *const () as usize;
                libc::sigemptyset(&mut sa.sa_mask);
                slot.0 = sig;
                libc::sigaction(sig, &sa, &mut slot.1);
            }
        }
        SignalGuard { old }
    }
}

impl Drop for SignalGuard {
    fn drop(&mut self) {
        for (sig, sa) in &self.old {
            // SAFETY: restores the disposition saved by `install`.
            unsafe { libc::sigaction(*sig, sa, std::ptr::null_mut()) };
        }
    }
}

fn signal_name(sig: libc::c_int) -> String {
    match sig {
        libc::SIGSEGV => "SIGSEGV (segmentation fault)".into(),
        libc::SIGBUS => "SIGBUS (bus error)".into(),
        libc::SIGABRT => "SIGABRT (abort)".into(),
        libc::SIGFPE => "SIGFPE (arithmetic exception)".into(),
        libc::SIGILL => "SIGILL (illegal instruction)".into(),
        libc::SIGKILL => "SIGKILL".into(),
        libc::SIGTERM => "SIGTERM".into(),
        libc::SIGINT => "SIGINT".into(),
        n => format!("signal {n}"),
    }
}

/// Removes what a dead child left in the temporary folder and beside `outputs`.
fn clean_after(child: u32, outputs: &[&Path]) {
    let prefixes = [
        format!("dynfts-fmu-{child}-"),
        format!("dynfts-ssp-{child}-"),
    ];
    if let Ok(entries) = std::fs::read_dir(std::env::temp_dir()) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if prefixes.iter().any(|p| name.starts_with(p.as_str())) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    for out in outputs {
        let Ok(dynfts_io::output::Target::Replace(p)) = dynfts_io::output::target(out) else {
            continue;
        };
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if dynfts_io::output::is_temp_of(&name, child) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
    }
}

/// The shared map: the header, then the ring.
struct Map {
    ptr: *mut libc::c_void,
    len: usize,
}

impl Map {
    fn new() -> Result<Map> {
        let len = std::mem::size_of::<Shared>() + RING;
        // SAFETY: an anonymous shared map, zero-filled (all atomics start at 0).
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED | libc::MAP_ANONYMOUS,
                -1,
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return Err(Error::Io(format!(
                "cannot map {len} bytes of shared memory for the FMU's process: {}",
                std::io::Error::last_os_error()
            )));
        }
        Ok(Map { ptr, len })
    }
    fn shared(&self) -> &Shared {
        // SAFETY: the map starts with a zeroed Shared, valid for its life.
        unsafe { &*(self.ptr as *const Shared) }
    }
}

impl Drop for Map {
    fn drop(&mut self) {
        // SAFETY: unmaps what `new` mapped, once.
        unsafe { libc::munmap(self.ptr, self.len) };
    }
}

/// Runs `work` (a whole logged run) under `sup`: in a child process that this one
/// supervises, or here. `outputs` are the run's other outputs (a CSV), whose temporary
/// files a dead child leaves behind.
pub fn run(
    sup: Supervision,
    live: &super::live::LiveView,
    outputs: &[&Path],
    work: impl FnOnce() -> Result<()>,
) -> Result<()> {
    if !sup.isolate || in_child() {
        return work();
    }
    let map = Map::new()?;
    // Flush what this process has buffered so the child does not print it again.
    use std::io::Write as _;
    let _ = std::io::stdout().flush();
    let parent = unsafe { libc::getpid() };
    // SAFETY: the child only runs `work` (Rust code and the FMU) and leaves with _exit.
    let pid = unsafe { libc::fork() };
    if pid < 0 {
        return Err(Error::Io(format!(
            "cannot start the FMU's process (fork): {}",
            std::io::Error::last_os_error()
        )));
    }
    if pid == 0 {
        // The child: dies with its supervisor, hands its records over the ring.
        unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) };
        if unsafe { libc::getppid() } != parent {
            unsafe { libc::_exit(70) };
        }
        CHILD.store(map.ptr as *mut Shared, Ordering::SeqCst);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
        let (ok, text) = match r {
            Ok(Ok(())) => (1u8, String::new()),
            Ok(Err(e)) => (0, e.to_string()),
            Err(_) => (
                0,
                "the run panicked (a defect in dynfts; please report it)".into(),
            ),
        };
        send(op::RESULT, &[&[ok], text.as_bytes()]);
        let _ = std::io::stdout().flush();
        let _ = std::io::stderr().flush();
        unsafe { libc::_exit(0) };
    }
    supervise(&map, pid, sup, live, outputs)
}

/// The supervisor's loop: writes the child's records until it ends, then reports.
fn supervise(
    map: &Map,
    pid: libc::pid_t,
    sup: Supervision,
    live: &super::live::LiveView,
    outputs: &[&Path],
) -> Result<()> {
    let s = map.shared();
    let ring = ring_ptr(s);
    let _guard = SignalGuard::interrupts();
    let mut replay = Replay {
        live,
        file: None,
        log_channel: None,
        next_channel: 0,
        log_sequence: 0,
        last_log_time: 0,
        result: None,
        write_error: None,
        closed: false,
    };
    let mut buf: Vec<u8> = Vec::with_capacity(1 << 20);
    let mut status: Option<libc::c_int> = None;
    let mut signalled_at: Option<(libc::c_int, Instant)> = None;
    let mut stopped: Option<String> = None;
    let mut watch = (s.calls.load(Ordering::Acquire), Instant::now());
    let mut idle = 0u32;
    loop {
        // Take what the child has written.
        let head = s.head.load(Ordering::Acquire);
        let tail = s.tail.load(Ordering::Relaxed);
        if head > tail {
            let mut at = tail;
            while at < head {
                let i = (at % RING as u64) as usize;
                let n = ((head - at) as usize).min(RING - i);
                // SAFETY: [i, i + n) holds bytes the child published with `head`.
                buf.extend_from_slice(unsafe { std::slice::from_raw_parts(ring.add(i), n) });
                at += n as u64;
            }
            s.tail.store(head, Ordering::Release);
            let mut used = 0;
            while buf.len() - used >= 5 {
                let code = buf[used];
                let len =
                    u32::from_le_bytes(buf[used + 1..used + 5].try_into().expect("4")) as usize;
                if buf.len() - used - 5 < len {
                    break;
                }
                replay.apply(s, code, &buf[used + 5..used + 5 + len]);
                used += 5 + len;
            }
            buf.drain(..used);
            idle = 0;
            if replay.write_error.is_some() && status.is_none() {
                // The disk is full: nothing more can be written; stop the child.
                unsafe { libc::kill(pid, libc::SIGKILL) };
            }
        } else if status.is_some() {
            // The child is gone and the ring is drained.
            break;
        }
        if status.is_none() {
            let mut st: libc::c_int = 0;
            // SAFETY: waits for our own child without blocking.
            let r = unsafe { libc::waitpid(pid, &mut st, libc::WNOHANG) };
            if r == pid {
                status = Some(st);
                continue; // drain what is left
            }
        } else {
            continue;
        }
        let sig = INTERRUPTED.load(Ordering::SeqCst);
        if sig != 0 {
            match signalled_at {
                None => {
                    // The child stops between steps on the same signal and finishes the file.
                    unsafe { libc::kill(pid, sig) };
                    signalled_at = Some((sig, Instant::now()));
                }
                Some((first, t)) if t.elapsed() > GRACE && stopped.is_none() => {
                    let c = call_name(s.call.load(Ordering::Relaxed));
                    stopped = Some(format!(
                        "interrupted by {}; the FMU did not return from {c} within {:.1} s and was stopped",
                        signal_name(first),
                        GRACE.as_secs_f64()
                    ));
                    unsafe { libc::kill(pid, libc::SIGKILL) };
                }
                _ => {}
            }
        }
        if let Some(limit) = sup.step_timeout {
            let calls = s.calls.load(Ordering::Acquire);
            if calls != watch.0 {
                watch = (calls, Instant::now());
            } else if calls % 2 == 1 && watch.1.elapsed().as_secs_f64() > limit && stopped.is_none()
            {
                let c = call_name(s.call.load(Ordering::Relaxed));
                stopped = Some(format!(
                    "the FMU did not return from {c} within {limit} s (--step-timeout) and was stopped"
                ));
                unsafe { libc::kill(pid, libc::SIGKILL) };
            }
        }
        if head > tail {
            continue;
        }
        // Nothing to write: give the child the core first, then sleep longer and longer.
        idle = (idle + 1).min(200);
        if idle < 64 {
            std::thread::yield_now();
        } else {
            std::thread::sleep(Duration::from_micros(if idle < 200 { 20 } else { 1000 }));
        }
    }
    // A child that the forwarded SIGINT/SIGTERM ended (it had no handler of its own).
    let stopped = stopped.or_else(|| {
        let st = status.unwrap_or(0);
        match signalled_at {
            Some((sig, _)) if libc::WIFSIGNALED(st) && libc::WTERMSIG(st) == sig => {
                Some(format!("interrupted by {}", signal_name(sig)))
            }
            _ => None,
        }
    });
    report(replay, s, status.unwrap_or(0), pid as u32, stopped, outputs)
}

/// The run's end as the supervisor saw it: the child's own result, or the file finished
/// for a child that died (or was stopped) with the reason.
fn report(
    mut replay: Replay,
    s: &Shared,
    st: libc::c_int,
    child: u32,
    stopped: Option<String>,
    outputs: &[&Path],
) -> Result<()> {
    if let Some(e) = replay.write_error.take() {
        if let Some((_, mut pending, _)) = replay.file.take() {
            pending.keep_on_drop();
        }
        clean_after(child, outputs);
        return Err(e);
    }
    if let Some(result) = replay.result.take() {
        // The child ended its run itself: its result stands.
        clean_after(child, outputs);
        return result.map_err(Error::Refused);
    }
    // A child that died of SIGPIPE wrote to a closed pipe (`dynfts run ... | head -1`):
    // this process ends the same way, as the in-process run and any Unix filter would.
    if libc::WIFSIGNALED(st) && libc::WTERMSIG(st) == libc::SIGPIPE {
        clean_after(child, outputs);
        // SAFETY: raising a signal on this process, whose disposition main() set.
        unsafe { libc::raise(libc::SIGPIPE) };
    }
    // The child died without a result: a crash, or stopped here.
    let t = replay.last_log_time as f64 * 1e-9;
    let c = call_name(s.call.load(Ordering::Relaxed));
    let inside = s.calls.load(Ordering::Acquire) % 2 == 1;
    let why = match stopped {
        Some(m) => format!("{m}, after t = {t} s"),
        None if libc::WIFSIGNALED(st) => format!(
            "the FMU's process died of {}{} after t = {t} s",
            signal_name(libc::WTERMSIG(st)),
            if inside {
                format!(" in {c}")
            } else {
                String::new()
            }
        ),
        None => format!(
            "the FMU's process exited with status {}{} after t = {t} s without finishing the run",
            libc::WEXITSTATUS(st),
            if inside {
                format!(" in {c}")
            } else {
                String::new()
            }
        ),
    };
    let written = replay.finish_for_child(&why);
    clean_after(child, outputs);
    Err(Error::Refused(match written {
        Some(Ok(p)) => format!(
            "{why}; {} is finished with every step logged before it, and the reason in /fmu/log",
            p.display()
        ),
        Some(Err(e)) => format!("{why}; {e}"),
        None if replay.closed => {
            format!("{why}; the log had been finished and holds the whole run")
        }
        None => format!("{why}; no log had been opened, so nothing was written"),
    }))
}
