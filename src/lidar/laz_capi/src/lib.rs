//! C ABI over the `laz` crate for gnssray's LAS reader and writer (see ../gnssray_laz.h).
//!
//! The C++ side owns the file and hands us a positional read callback; we keep the stream
//! position here, decompress whole point records, and never let a panic or an error cross the
//! ABI: every entry point returns an error code and leaves a message for
//! `gnssray_laz_last_error`.

use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_int, c_void, CString};
use std::io::{self, BufReader, Cursor, Read, Seek, SeekFrom};
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

use laz::laszip::{ChunkTable, ChunkTableEntry};
use laz::{DecompressionSelection, LasZipCompressor, LasZipDecompressor, LazVlr, LazVlrBuilder};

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
    fields: u32,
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
        // Point formats 6-10 store their fields in separate layers; those not asked for are
        // skipped (left as zeros in the records). Formats 0-5 decode everything.
        let inner = LasZipDecompressor::selective(reader, vlr, DecompressionSelection(fields))
            .map_err(|e| format!("cannot start LAZ decoding: {e}"))?;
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

/// # Safety
/// `decoder` must come from `gnssray_laz_open` and not be closed.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_seek(decoder: *mut Decoder, point: u64, point_count: u64) -> c_int {
    let Some(d) = decoder.as_mut() else {
        set_error("no decoder");
        return -1;
    };
    if point > point_count {
        set_error(&format!("seek to point {point} of {point_count}"));
        return -1;
    }
    match guarded(|| d.inner.seek(point)) {
        Some(Ok(())) => {
            d.remaining = point_count - point;
            0
        }
        Some(Err(e)) => {
            set_error(&format!("cannot seek in the LAZ data: {e}"));
            -1
        }
        None => -1,
    }
}

/// Bytes made here and handed to the caller (a compressed chunk, a chunk table, a VLR).
pub struct Buffer {
    data: Vec<u8>,
}

fn boxed(result: Option<Result<Vec<u8>, String>>) -> *mut Buffer {
    match result {
        Some(Ok(data)) => Box::into_raw(Box::new(Buffer { data })),
        Some(Err(e)) => {
            set_error(&e);
            std::ptr::null_mut()
        }
        None => std::ptr::null_mut(),
    }
}

unsafe fn vlr_of(vlr: *const u8, vlr_len: usize) -> Result<LazVlr, String> {
    if vlr.is_null() {
        return Err("no LASzip VLR".to_string());
    }
    LazVlr::from_buffer(std::slice::from_raw_parts(vlr, vlr_len)).map_err(|e| format!("bad LASzip VLR: {e}"))
}

/// The payload of the LASzip VLR ("laszip encoded", record 22204) that compresses records of
/// `point_format` (0-10) with `extra_bytes` bytes after the format's fields, in fixed chunks of
/// `chunk_size` points (the crate's default item versions: layered chunks for formats 6-10).
#[no_mangle]
pub extern "C" fn gnssray_laz_encoder_vlr(point_format: u8, extra_bytes: u16, chunk_size: u32) -> *mut Buffer {
    boxed(guarded(|| {
        if chunk_size == 0 {
            return Err("chunks of 0 points".to_string());
        }
        let vlr = LazVlrBuilder::default()
            .with_point_format(point_format, extra_bytes)
            .map_err(|e| format!("point format {point_format}: {e}"))?
            .with_fixed_chunk_size(chunk_size)
            .build();
        let mut data = Vec::new();
        vlr.write_to(&mut data).map_err(|e| e.to_string())?;
        Ok(data)
    }))
}

/// Compresses `count` raw LAS point records (`records_len` bytes) as one chunk. The chunks of a
/// file are independent, so they may be compressed on several threads at once.
///
/// # Safety
/// `vlr` must point to `vlr_len` bytes and `records` to `records_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_compress_chunk(
    vlr: *const u8,
    vlr_len: usize,
    records: *const u8,
    records_len: usize,
    count: u64,
) -> *mut Buffer {
    let vlr = match vlr_of(vlr, vlr_len) {
        Ok(v) => v,
        Err(e) => {
            set_error(&e);
            return std::ptr::null_mut();
        }
    };
    let size = vlr.items_size();
    if records.is_null() || count == 0 || (count as u128) * u128::from(size) != records_len as u128 {
        set_error(&format!("{records_len} bytes are not {count} records of {size} bytes"));
        return std::ptr::null_mut();
    }
    if count > u64::from(vlr.chunk_size()) {
        set_error(&format!("{count} points do not fit a chunk of {}", vlr.chunk_size()));
        return std::ptr::null_mut();
    }
    let input = std::slice::from_raw_parts(records, records_len);
    boxed(guarded(|| {
        // A one-chunk stream: the table offset (8 bytes), the chunk, the table. Keep the chunk.
        let mut compressor = LasZipCompressor::new(Cursor::new(Vec::new()), vlr).map_err(|e| e.to_string())?;
        compressor.compress_many(input).map_err(|e| e.to_string())?;
        compressor.done().map_err(|e| e.to_string())?;
        let data = compressor.into_inner().into_inner();
        let table = i64::from_le_bytes(data[0..8].try_into().map_err(|_| "short chunk".to_string())?);
        if table < 8 || table as usize > data.len() {
            return Err(format!("chunk table offset {table} outside the compressed chunk"));
        }
        Ok(data[8..table as usize].to_vec())
    }))
}

/// The chunk table (LASzip's compressed form) of `chunks` chunks with these point and byte
/// counts, to be written after the last chunk.
///
/// # Safety
/// `vlr` must point to `vlr_len` bytes; `point_counts` and `byte_counts` to `chunks` values each.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_chunk_table(
    vlr: *const u8,
    vlr_len: usize,
    point_counts: *const u64,
    byte_counts: *const u64,
    chunks: usize,
) -> *mut Buffer {
    let vlr = match vlr_of(vlr, vlr_len) {
        Ok(v) => v,
        Err(e) => {
            set_error(&e);
            return std::ptr::null_mut();
        }
    };
    if chunks > 0 && (point_counts.is_null() || byte_counts.is_null()) {
        set_error("no chunk counts");
        return std::ptr::null_mut();
    }
    let (points, bytes) = if chunks == 0 {
        (&[][..], &[][..])
    } else {
        (std::slice::from_raw_parts(point_counts, chunks), std::slice::from_raw_parts(byte_counts, chunks))
    };
    boxed(guarded(|| {
        let mut table = ChunkTable::with_capacity(chunks);
        for (&point_count, &byte_count) in points.iter().zip(bytes) {
            table.push(ChunkTableEntry { point_count, byte_count });
        }
        let mut data = Vec::new();
        table.write_to(&mut data, &vlr).map_err(|e| e.to_string())?;
        Ok(data)
    }))
}

/// # Safety
/// `buffer` must come from this library and not be freed.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_buffer_data(buffer: *const Buffer) -> *const u8 {
    buffer.as_ref().map_or(std::ptr::null(), |b| b.data.as_ptr())
}

/// # Safety
/// `buffer` must come from this library and not be freed.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_buffer_size(buffer: *const Buffer) -> usize {
    buffer.as_ref().map_or(0, |b| b.data.len())
}

/// # Safety
/// `buffer` must come from this library (or be NULL) and not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn gnssray_laz_buffer_free(buffer: *mut Buffer) {
    if !buffer.is_null() {
        drop(Box::from_raw(buffer));
    }
}

#[no_mangle]
pub extern "C" fn gnssray_laz_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}
