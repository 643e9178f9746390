// Internal to lib/fileio (hdf5_writer.cpp): the filter pipeline of a table's chunks (shuffle,
// deflate, Fletcher-32, in this order) done by this layer instead of by HDF5, so that the chunks
// can be encoded on several threads and stored with H5Dwrite_chunk (direct chunk write). The
// bytes are exactly those of HDF5's own filters (H5Zshuffle.c, H5Zdeflate.c, H5Zfletcher32.c of
// HDF5 1.10), so that a file is byte for byte the one H5Dwrite would write (tested against it,
// lib/fileio/test/hdf5_chunk_codec_test.cpp; docs/hdf5.md, "Direct chunk writes").
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ridesense::io::detail {

/// Which filters a chunked table has, in HDF5's order (each applied only if set).
struct ChunkFilters {
  bool shuffle = false;    ///< byte shuffle of elements of `element_size` bytes
  int deflate_level = 0;   ///< zlib level 1..9, 0 = no deflate
  bool fletcher32 = false; ///< 4-byte Fletcher-32 checksum appended (little-endian)
};

/// One chunk as stored in the file.
struct EncodedChunk {
  std::vector<unsigned char> bytes;
  /// Set if deflate's output would not fit the buffer HDF5 1.10 gives it (ceil(1.001 n) + 12
  /// bytes): HDF5 then skips the optional filter and marks the chunk, and versions that size the
  /// buffer with compressBound() do not; the caller then lets HDF5 write the table itself.
  bool deflate_overflow = false;
};

/// Encodes the `nbytes` bytes at `raw` (a whole chunk, padded with zeros past the dataset's
/// edge, elements of `element_size` bytes) through `filters` into `out` (its buffer reused).
/// Throws std::runtime_error if zlib fails for another reason than overflow (out of memory).
void encode_chunk(const unsigned char* raw, std::size_t nbytes, std::size_t element_size,
                  const ChunkFilters& filters, EncodedChunk* out);

/// HDF5's Fletcher-32 (H5_checksum_fletcher32): 16-bit big-endian words, an odd last byte as
/// the high byte of a word.
std::uint32_t fletcher32(const unsigned char* data, std::size_t nbytes);

/// HDF5's byte shuffle (H5Z_filter_shuffle): byte j of element i goes to j * count + i
/// (count = nbytes / element_size); a remainder of nbytes % element_size bytes is copied as is.
/// `out` holds nbytes bytes and does not overlap `in`.
void shuffle_bytes(const unsigned char* in, std::size_t nbytes, std::size_t element_size,
                   unsigned char* out);

}  // namespace ridesense::io::detail
