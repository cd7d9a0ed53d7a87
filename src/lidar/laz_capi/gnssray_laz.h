#pragma once
// C ABI of the LAZ decoder and encoder built from src/lidar/laz_capi (Rust crate `laz`). Private
// to gnssray: only the lidar module's LAS reader and writer include it.

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/// Positional read of the LAZ file: copies up to `len` bytes at byte `offset` into `buf`.
/// Returns the number of bytes copied (0 at the end of the file), or -1 on an I/O error.
typedef int64_t (*gnssray_laz_read_fn)(void* user, uint64_t offset, uint8_t* buf, size_t len);

typedef struct gnssray_laz_decoder gnssray_laz_decoder;

/// Fields of point formats 6-10 to decompress (the crate's DecompressionSelection bits); x, y and
/// the return numbers always are. Others are skipped and left as zeros in the records.
#define GNSSRAY_LAZ_Z (1u << 0)
#define GNSSRAY_LAZ_CLASSIFICATION (1u << 1)
#define GNSSRAY_LAZ_INTENSITY (1u << 3)
#define GNSSRAY_LAZ_ALL 0xFFFFFFFFu

/// Opens a decoder. `vlr` is the payload of the "laszip encoded" VLR (record id 22204);
/// `pointDataOffset` the header's offset to point data; `pointCount` the header's number of point
/// records; `fileSize` the file length in bytes; `fields` what to decompress (above). Returns NULL
/// on error (see gnssray_laz_last_error).
gnssray_laz_decoder* gnssray_laz_open(const uint8_t* vlr, size_t vlrLen, uint64_t pointDataOffset, uint64_t pointCount,
                                      uint64_t fileSize, gnssray_laz_read_fn read, void* user, uint32_t fields);

/// Size in bytes of one decompressed point record (the LAS point record length).
uint32_t gnssray_laz_record_size(const gnssray_laz_decoder* decoder);

/// Decompresses the next `count` points into `out` (`outLen` >= count * record size), as raw LAS
/// point records. Returns 0, or -1 on error (corrupt or truncated data, more points than declared).
int gnssray_laz_decompress(gnssray_laz_decoder* decoder, uint8_t* out, size_t outLen, uint64_t count);

/// Moves the decoder to point `point` (0-based) of the `pointCount` the header declares, through
/// the chunk table (a decoder per thread can so decode its own share of a file). Returns 0, or -1.
int gnssray_laz_seek(gnssray_laz_decoder* decoder, uint64_t point, uint64_t pointCount);

/// Frees a decoder (NULL is allowed).
void gnssray_laz_close(gnssray_laz_decoder* decoder);

/// Bytes made by the encoder functions below; read with gnssray_laz_buffer_data/size, freed with
/// gnssray_laz_buffer_free.
typedef struct gnssray_laz_buffer gnssray_laz_buffer;
const uint8_t* gnssray_laz_buffer_data(const gnssray_laz_buffer* buffer);
size_t gnssray_laz_buffer_size(const gnssray_laz_buffer* buffer);
void gnssray_laz_buffer_free(gnssray_laz_buffer* buffer);

/// The payload of the LASzip VLR for records of LAS point format `pointFormat` (0-10) followed by
/// `extraBytes` bytes, in fixed chunks of `chunkSize` points. NULL on error.
gnssray_laz_buffer* gnssray_laz_encoder_vlr(uint8_t pointFormat, uint16_t extraBytes, uint32_t chunkSize);

/// Compresses `count` raw point records (`recordsLen` bytes, at most the VLR's chunk size) as one
/// chunk, independent of every other: several threads may compress chunks at once. NULL on error.
gnssray_laz_buffer* gnssray_laz_compress_chunk(const uint8_t* vlr, size_t vlrLen, const uint8_t* records,
                                               size_t recordsLen, uint64_t count);

/// The chunk table to write after the last chunk (its offset goes in the 8 bytes before the first
/// chunk). NULL on error.
gnssray_laz_buffer* gnssray_laz_chunk_table(const uint8_t* vlr, size_t vlrLen, const uint64_t* pointCounts,
                                            const uint64_t* byteCounts, size_t chunks);

/// Message of the last error on this thread; valid until the next call on this thread.
const char* gnssray_laz_last_error(void);

#ifdef __cplusplus
}
#endif
