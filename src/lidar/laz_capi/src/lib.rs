//! C ABI over the `laz` crate for gnssray's LAS reader (see ../gnssray_laz.h).
//!
//! The C++ side owns the file and hands us a positional read callback; we keep the stream
//! position here, decompress whole point records, and never let a panic or an error cross the
//! ABI: every entry point returns an error code and leaves a message for
//! `gnssray_laz_last_error`.

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_int, c_void, CString};
use std::io::{self, BufReader, Read, Seek, SeekFrom};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use laz::{LasZipDecompressor, LazVlr};

pub type ReadFn = unsafe extern "C" fn(user: *mut c_void, offset: u64, buf: *mut u8, len: usize) -> i64;

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
    static IN_CALL: Cell<bool> = const { Cell::new(false) };
}

fn set_error(message: &str) {
    let clean: String = message.chars().filter(|&c| c != '\0').collect();
    LAST_ERROR.with(|e| *e.borrow_mut() = CString::new(clean).unwrap_or_default());
}

/// A panic inside our calls is reported through the error string, not printed: the library
/// never writes to stderr. Panics elsewhere in the process keep the previous hook.
fn install_quiet_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !IN_CALL.with(|c| c.get()) {
                previous(info);
            }
        }));
    });
}

/// Runs `f` with panics caught; returns None (error message set) on panic.
fn guarded<T>(f: impl FnOnce() -> T) -> Option<T> {
    install_quiet_panic_hook();
    IN_CALL.with(|c| c.set(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    IN_CALL.with(|c| c.set(false));
    match result {
        Ok(v) => Some(v),
        Err(payload) => {
            let what = if let Some(s) = payload.downcast_ref::<&str>() {
                (*s).to_string()
            } else if let Some(s) = payload.downcast_ref::<String>() {
                s.clone()
            } else {
                "unknown panic".to_string()
            };
            set_error(&format!("corrupt LAZ data (decoder panicked: {what})"));
            None
        }
    }
}

/// The file seen through the caller's positional read callback.
struct CallbackSource {
    user: *mut c_void,
    read: ReadFn,
    size: u64,
    pos: u64,
}

// The callback and its user pointer are used from one thread at a time (the decoder is not
// shared); the laz crate's bounds ask for Send + Sync nonetheless.
unsafe impl Send for CallbackSource {}
unsafe impl Sync for CallbackSource {}

impl Read for CallbackSource {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if buf.is_empty() || self.pos >= self.size {
            return Ok(0);
        }
        let want = buf.len().min((self.size - self.pos) as usize);
        let got = unsafe { (self.read)(self.user, self.pos, buf.as_mut_ptr(), want) };
        if got < 0 || got as usize > want {
            return Err(io::Error::new(io::ErrorKind::Other, "read error in the LAZ file"));
        }
        self.pos += got as u64;
        Ok(got as usize)
    }
}

impl Seek for CallbackSource {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        let target: i128 = match to {
            SeekFrom::Start(n) => i128::from(n),
            SeekFrom::Current(d) => i128::from(self.pos) + i128::from(d),
            SeekFrom::End(d) => i128::from(self.size) + i128::from(d),
        };
        if target < 0 || target > i128::from(u64::MAX) {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, "seek outside the LAZ file"));
        }
        self.pos = target as u64;
        Ok(self.pos)
    }
}

pub struct Decoder {
    inner: LasZipDecompressor<'static, BufReader<CallbackSource>>,
    record_size: usize,
    remaining: u64,
}

fn read_exact_at(src: &mut CallbackSource, offset: u64, buf: &mut [u8]) -> Result<(), String> {
    src.seek(SeekFrom::Start(offset)).map_err(|e| e.to_string())?;
    src.read_exact(buf)
        .map_err(|_| format!("file ends before byte {} (reading {} bytes)", offset + buf.len() as u64, buf.len()))
}

/// Checks the chunk table header before the crate reads it: the crate reserves memory for the
/// declared number of chunks, so a corrupt count must not reach it. With fixed-size chunks
/// (`chunk_size` points each, from the LASzip VLR) the table also bounds the number of points
/// the file can hold, so a header that claims more is refused here, before any decoding.
fn check_chunk_table(src: &mut CallbackSource, data_start: u64, point_count: u64, chunk_size: Option<u32>) -> Result<(), String> {
    let mut word = [0u8; 8];
    read_exact_at(src, data_start, &mut word).map_err(|e| format!("no chunk table offset: {e}"))?;
    let mut table = i64::from_le_bytes(word);
    if table <= data_start as i64 {
        // Writers that stream leave the offset at the end of the file instead.
        if src.size < 8 {
            return Ok(());
        }
        read_exact_at(src, src.size - 8, &mut word)?;
        table = i64::from_le_bytes(word);
        if table <= data_start as i64 {
            return Ok(()); // no table: the crate decodes sequentially without one
        }
    }
    let table = table as u64;
    let mut head = [0u8; 8];
    read_exact_at(src, table, &mut head)
        .map_err(|_| format!("chunk table offset {table} lies beyond the end of the file ({} bytes; truncated file?)", src.size))?;
    let chunks = u64::from(u32::from_le_bytes([head[4], head[5], head[6], head[7]]));
    // Each chunk takes at least one byte of compressed data and holds at least one point.
    let limit = point_count.max(1).min(src.size);
    if chunks > limit {
        return Err(format!(
            "chunk table declares {chunks} chunks, more than the {point_count} points of the file"
        ));
    }
    if let Some(size) = chunk_size {
        let room = chunks.saturating_mul(u64::from(size));
        if point_count > room {
            return Err(format!(
                "the header's number of point records ({point_count}) is more than the file's chunk table holds \
                 ({chunks} chunks of {size} points): a wrong point count or a truncated file"
            ));
        }
    }
    Ok(())
}

/// # Safety
/// `vlr` must point to `vlr_len` readable bytes; `read` must be callable with `user` until the
/// decoder is closed.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_open(
    vlr: *const u8,
    vlr_len: usize,
    point_data_offset: u64,
    point_count: u64,
    file_size: u64,
    read: Option<ReadFn>,
    user: *mut c_void,
) -> *mut Decoder {
    let Some(read) = read else {
        set_error("no read callback");
        return std::ptr::null_mut();
    };
    if vlr.is_null() {
        set_error("no LASzip VLR");
        return std::ptr::null_mut();
    }
    let vlr_bytes = std::slice::from_raw_parts(vlr, vlr_len).to_vec();
    let opened = guarded(move || -> Result<Decoder, String> {
        // The VLR's first field (u16) is the compressor: 1 = one pointwise stream without
        // chunks, 2 and 3 = chunked (the only kinds with a chunk table).
        let chunked = vlr_bytes.len() >= 2 && u16::from_le_bytes([vlr_bytes[0], vlr_bytes[1]]) != 1;
        let vlr = LazVlr::from_buffer(&vlr_bytes).map_err(|e| format!("bad LASzip VLR: {e}"))?;
        let record_size = vlr.items_size() as usize;
        if record_size == 0 {
            return Err("LASzip VLR describes an empty point record".to_string());
        }
        // LAS point records are at most 65535 bytes (a u16 in the header); the decoders allocate
        // per item, so a VLR claiming more must be refused before they are made.
        if record_size > usize::from(u16::MAX) {
            return Err(format!("LASzip VLR items add up to {record_size}-byte point records; LAS allows at most 65535"));
        }
        let chunk_size = if !chunked || vlr.uses_variable_size_chunks() {
            None
        } else if vlr.chunk_size() == 0 {
            return Err("LASzip VLR declares chunks of 0 points".to_string());
        } else {
            Some(vlr.chunk_size())
        };
        let mut src = CallbackSource { user, read, size: file_size, pos: 0 };
        check_chunk_table(&mut src, point_data_offset, point_count, chunk_size)?;
        src.seek(SeekFrom::Start(point_data_offset)).map_err(|e| e.to_string())?;
        let reader = BufReader::with_capacity(1 << 16, src);
        let inner = LasZipDecompressor::new(reader, vlr).map_err(|e| format!("cannot start LAZ decoding: {e}"))?;
        Ok(Decoder { inner, record_size, remaining: point_count })
    });
    match opened {
        Some(Ok(d)) => Box::into_raw(Box::new(d)),
        Some(Err(e)) => {
            set_error(&e);
            std::ptr::null_mut()
        }
        None => std::ptr::null_mut(),
    }
}

/// # Safety
/// `decoder` must come from `gnssray_laz_open` and not be closed.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_record_size(decoder: *const Decoder) -> u32 {
    match decoder.as_ref() {
        Some(d) => d.record_size as u32,
        None => 0,
    }
}

/// # Safety
/// `decoder` must come from `gnssray_laz_open`; `out` must point to `out_len` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_decompress(decoder: *mut Decoder, out: *mut u8, out_len: usize, count: u64) -> c_int {
    let Some(d) = decoder.as_mut() else {
        set_error("no decoder");
        return -1;
    };
    if count > d.remaining {
        set_error(&format!("asked for {count} points, only {} remain of those the header declares", d.remaining));
        return -1;
    }
    let Some(bytes) = (count as usize).checked_mul(d.record_size).filter(|&b| b <= out_len) else {
        set_error("output buffer too small");
        return -1;
    };
    if bytes == 0 {
        return 0;
    }
    if out.is_null() {
        set_error("no output buffer");
        return -1;
    }
    let buffer = std::slice::from_raw_parts_mut(out, bytes);
    match guarded(|| d.inner.decompress_many(buffer)) {
        Some(Ok(())) => {
            d.remaining -= count;
            0
        }
        Some(Err(e)) => {
            let what = if e.kind() == io::ErrorKind::UnexpectedEof {
                "compressed data ends early (truncated LAZ file)".to_string()
            } else {
                format!("corrupt LAZ data: {e}")
            };
            set_error(&what);
            -1
        }
        None => -1,
    }
}

/// # Safety
/// `decoder` must come from `gnssray_laz_open` (or be NULL) and not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_close(decoder: *mut Decoder) {
    if !decoder.is_null() {
        let d = Box::from_raw(decoder);
        let _ = guarded(move || drop(d));
    }
}

#[no_mangle]
pub extern "C" fn gnssray_laz_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}
