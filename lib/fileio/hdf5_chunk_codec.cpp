// HDF5's chunk filters, byte for byte (fileio/hdf5_chunk_codec.h).
#include "fileio/hdf5_chunk_codec.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ridesense::io::detail {

void shuffle_bytes(const unsigned char* in, std::size_t nbytes, std::size_t element_size,
                   unsigned char* out) {
  const std::size_t count = element_size > 0 ? nbytes / element_size : 0;
  // HDF5 leaves a buffer of fewer than two elements (or of 1-byte elements) as it is.
  if (element_size <= 1 || count <= 1) {
    std::memcpy(out, in, nbytes);
    return;
  }
  if (element_size == 8) {  // float64: the tables of this toolchain
    for (std::size_t i = 0; i < count; ++i) {
      const unsigned char* e = in + 8 * i;
      for (std::size_t j = 0; j < 8; ++j) out[j * count + i] = e[j];
    }
  } else {
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t j = 0; j < element_size; ++j) out[j * count + i] = in[i * element_size + j];
  }
  const std::size_t done = count * element_size;
  std::memcpy(out + done, in + done, nbytes - done);
}

std::uint32_t fletcher32(const unsigned char* data, std::size_t nbytes) {
  std::size_t words = nbytes / 2;
  std::uint32_t sum1 = 0, sum2 = 0;
  // 360 words per block keep the sums within 32 bits before each reduction (as HDF5 does).
  while (words > 0) {
    std::size_t block = words > 360 ? 360 : words;
    words -= block;
    do {
      sum1 += static_cast<std::uint32_t>((static_cast<std::uint32_t>(data[0]) << 8) | data[1]);
      data += 2;
      sum2 += sum1;
    } while (--block);
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (nbytes % 2) {
    sum1 += static_cast<std::uint32_t>(*data) << 8;
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return (sum2 << 16) | sum1;
}

void encode_chunk(const unsigned char* raw, std::size_t nbytes, std::size_t element_size,
                  const ChunkFilters& filters, EncodedChunk* out) {
  out->deflate_overflow = false;
  std::vector<unsigned char>& bytes = out->bytes;
  std::vector<unsigned char> shuffled;
  const unsigned char* stage = raw;
  std::size_t size = nbytes;
  if (filters.shuffle) {
    shuffled.resize(nbytes);
    shuffle_bytes(raw, nbytes, element_size, shuffled.data());
    stage = shuffled.data();
  }
  if (filters.deflate_level > 0) {
    // The output buffer of HDF5 1.10's deflate filter (H5Z_DEFLATE_SIZE_ADJUST); zlib's output
    // does not depend on the buffer's size as long as it fits.
    uLongf capacity = static_cast<uLongf>(std::ceil(static_cast<double>(size) * 1.001) + 12.0);
    bytes.resize(static_cast<std::size_t>(capacity) + (filters.fletcher32 ? 4 : 0));
    const int status = compress2(bytes.data(), &capacity, stage, static_cast<uLong>(size),
                                 filters.deflate_level);
    if (status == Z_BUF_ERROR) {
      out->deflate_overflow = true;
      return;
    }
    if (status != Z_OK) throw std::runtime_error("zlib compress2 failed (status " + std::to_string(status) + ")");
    size = static_cast<std::size_t>(capacity);
  } else {
    bytes.resize(size + (filters.fletcher32 ? 4 : 0));
    std::memcpy(bytes.data(), stage, size);
  }
  if (filters.fletcher32) {
    const std::uint32_t sum = fletcher32(bytes.data(), size);
    for (int b = 0; b < 4; ++b) bytes[size + b] = static_cast<unsigned char>(sum >> (8 * b));
    size += 4;
  }
  bytes.resize(size);
}

}  // namespace ridesense::io::detail
