#pragma once
// C ABI of the LAZ decoder built from src/lidar/laz_capi (Rust crate `laz`). Private to gnssray:
// only src/lidar/laz_reader.cpp includes it.

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Positional read of the LAZ file: copies up to `len` bytes at byte `offset` into `buf`.
/// Returns the number of bytes copied (0 at the end of the file), or -1 on an I/O error.
typedef int64_t (*gnssray_laz_read_fn)(void* user, uint64_t offset, uint8_t* buf, size_t len);

typedef struct gnssray_laz_decoder gnssray_laz_decoder;

/// Opens a decoder. `vlr` is the payload of the "laszip encoded" VLR (record id 22204);
/// `pointDataOffset` the header's offset to point data; `pointCount` the header's number of point
/// records; `fileSize` the file length in bytes. Returns NULL on error (see gnssray_laz_last_error).
gnssray_laz_decoder* gnssray_laz_open(const uint8_t* vlr, size_t vlrLen, uint64_t pointDataOffset, uint64_t pointCount,
                                      uint64_t fileSize, gnssray_laz_read_fn read, void* user);

/// Size in bytes of one decompressed point record (the LAS point record length).
uint32_t gnssray_laz_record_size(const gnssray_laz_decoder* decoder);

/// Decompresses the next `count` points into `out` (`outLen` >= count * record size), as raw LAS
/// point records. Returns 0, or -1 on error (corrupt or truncated data, more points than declared).
int gnssray_laz_decompress(gnssray_laz_decoder* decoder, uint8_t* out, size_t outLen, uint64_t count);

/// Frees a decoder (NULL is allowed).
void gnssray_laz_close(gnssray_laz_decoder* decoder);

/// Message of the last error on this thread; valid until the next call on this thread.
const char* gnssray_laz_last_error(void);

#ifdef __cplusplus
}
#endif
