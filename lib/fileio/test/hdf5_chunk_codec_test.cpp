// The chunk filters of fileio/hdf5_chunk_codec.h against HDF5's own: the checksum against the
// library's Fletcher-32, and whole files written with direct chunk writes against the same
// files written through H5Dwrite's filter pipeline, byte for byte.
#include "fileio/hdf5_chunk_codec.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fileio/hdf5_file.h"

// Exported by libhdf5 (H5checksum.c), used by its Fletcher-32 filter; not in a public header.
extern "C" std::uint32_t H5_checksum_fletcher32(const void* data, std::size_t len);

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;
using detail::ChunkFilters;
using detail::EncodedChunk;

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

class Hdf5ChunkCodecTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() / ("ridesense_codec_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }
  fs::path folder_;
};

// [rows, cols]: smooth signals, a noisy one and (column 0) a time, like an estimate table.
std::vector<double> signals(std::size_t rows, std::size_t cols, unsigned seed) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> noise(0.0, 1e-3);
  std::vector<double> v(rows * cols);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      v[r * cols + c] = c == 0 ? 1e-3 * static_cast<double>(r)
                               : std::sin(0.01 * static_cast<double>(r) * static_cast<double>(c)) + noise(random);
  return v;
}

std::vector<std::string> names(std::size_t cols, const char* stem) {
  std::vector<std::string> n;
  for (std::size_t c = 0; c < cols; ++c) n.push_back(stem + std::to_string(c));
  return n;
}

// One file of several tables (shapes of the estimate files, a partial last chunk, one chunk,
// exactly two chunks, an uncompressible one), written with `options`.
void write_tables(const std::string& file, const Hdf5WriteOptions& options) {
  Hdf5Writer out(file, options);
  out.set_format("ridesense-test", 1);
  struct Shape {
    std::size_t rows, cols;
  };
  const Shape shapes[] = {{5001, 30}, {5001, 1}, {1250, 13}, {20001, 30}, {2184, 30}, {1100, 3}};
  unsigned seed = 1;
  for (const Shape& s : shapes) {
    const std::vector<double> v = signals(s.rows, s.cols, seed);
    out.write_table("/t" + std::to_string(seed++) + "/values", s.rows, s.cols, v.data(), names(s.cols, "c"),
                    std::vector<std::string>(s.cols, "m"));
  }
  // Random bits: deflate cannot shrink them.
  std::mt19937_64 random(7);
  std::vector<double> bits(4000);
  for (double& b : bits) {
    const std::uint64_t u = random();
    std::memcpy(&b, &u, sizeof b);
    if (!std::isfinite(b)) b = 0.5;
  }
  out.write_table("/random", 1000, 4, bits.data(), names(4, "r"), std::vector<std::string>(4, "-"));
  out.commit();
}

TEST(Hdf5ChunkCodec, Fletcher32IsTheLibrarys) {
  std::mt19937 random(3);
  for (const std::size_t n : {0u, 1u, 2u, 3u, 719u, 720u, 721u, 1441u, 100000u, 240244u}) {
    std::vector<unsigned char> data(n);
    for (unsigned char& b : data) b = static_cast<unsigned char>(random());
    EXPECT_EQ(detail::fletcher32(data.data(), n), H5_checksum_fletcher32(data.data(), n)) << n << " bytes";
  }
  // All bytes 0xff: the largest sums, where a missing reduction would overflow.
  const std::vector<unsigned char> ones(100001, 0xff);
  EXPECT_EQ(detail::fletcher32(ones.data(), ones.size()), H5_checksum_fletcher32(ones.data(), ones.size()));
}

TEST(Hdf5ChunkCodec, ShuffleGroupsBytesOfEqualSignificance) {
  // Two 4-byte elements and a remainder of 2 bytes.
  const unsigned char in[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  unsigned char out[10] = {};
  detail::shuffle_bytes(in, 10, 4, out);
  const unsigned char expected[10] = {1, 5, 2, 6, 3, 7, 4, 8, 9, 10};
  for (int i = 0; i < 10; ++i) EXPECT_EQ(out[i], expected[i]) << i;
  // One element: left as it is (HDF5 does not shuffle fewer than two).
  detail::shuffle_bytes(in, 4, 8, out);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(out[i], in[i]) << i;
}

TEST(Hdf5ChunkCodec, ChecksumIsAppendedLittleEndian) {
  const std::vector<unsigned char> raw = {10, 20, 30, 40, 50, 60, 70, 80};
  ChunkFilters only_checksum;
  only_checksum.fletcher32 = true;
  EncodedChunk chunk;
  detail::encode_chunk(raw.data(), raw.size(), 8, only_checksum, &chunk);
  ASSERT_EQ(chunk.bytes.size(), raw.size() + 4);
  EXPECT_TRUE(std::equal(raw.begin(), raw.end(), chunk.bytes.begin()));
  const std::uint32_t sum = H5_checksum_fletcher32(raw.data(), raw.size());
  for (int b = 0; b < 4; ++b) EXPECT_EQ(chunk.bytes[8 + b], static_cast<unsigned char>(sum >> (8 * b)));
  EXPECT_FALSE(chunk.deflate_overflow);
}

TEST_F(Hdf5ChunkCodecTest, DirectChunkWritesGiveTheFilterPipelinesBytes) {
  for (const int level : {1, 0, 6}) {
    for (const bool checksum : {true, false}) {
      Hdf5WriteOptions pipeline;
      pipeline.deflate_level = level;
      pipeline.checksum = checksum;
      pipeline.direct_chunk_write = false;
      Hdf5WriteOptions direct = pipeline;
      direct.direct_chunk_write = true;
      Hdf5WriteOptions one_thread = direct;
      one_thread.encode_threads = 1;
      Hdf5WriteOptions many_threads = direct;
      many_threads.encode_threads = 5;
      const std::string tag = "_" + std::to_string(level) + (checksum ? "c" : "") + ".h5";
      write_tables(path("pipeline" + tag), pipeline);
      write_tables(path("direct" + tag), direct);
      write_tables(path("one" + tag), one_thread);
      write_tables(path("many" + tag), many_threads);
      const std::string expected = file_bytes(path("pipeline" + tag));
      ASSERT_GT(expected.size(), 1000u);
      EXPECT_TRUE(file_bytes(path("direct" + tag)) == expected) << "deflate " << level << ", checksum " << checksum;
      EXPECT_TRUE(file_bytes(path("one" + tag)) == expected) << "deflate " << level << ", checksum " << checksum;
      EXPECT_TRUE(file_bytes(path("many" + tag)) == expected) << "deflate " << level << ", checksum " << checksum;
    }
  }
}

TEST_F(Hdf5ChunkCodecTest, EncodedChunksAreTheChunksHdf5Stores) {
  // The stored chunks of a table HDF5 filtered itself (H5Dread_chunk: the bytes on disk).
  Hdf5WriteOptions pipeline;
  pipeline.direct_chunk_write = false;
  write_tables(path("pipeline.h5"), pipeline);
  const std::size_t rows = 5001, cols = 30, chunk_rows = 1001;  // 5 chunks, the last partial
  const std::vector<double> v = signals(rows, cols, 1);
  const hid_t file = H5Fopen(path("pipeline.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t dataset = H5Dopen2(file, "/t1/values", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  ChunkFilters filters;
  filters.shuffle = true;
  filters.deflate_level = 1;
  filters.fletcher32 = true;
  for (std::size_t c = 0; c * chunk_rows < rows; ++c) {
    const hsize_t offset[2] = {c * chunk_rows, 0};
    hsize_t stored_size = 0;
    ASSERT_GE(H5Dget_chunk_storage_size(dataset, offset, &stored_size), 0);
    std::vector<unsigned char> stored(stored_size);
    std::uint32_t mask = 99;
    ASSERT_GE(H5Dread_chunk(dataset, H5P_DEFAULT, offset, &mask, stored.data()), 0);
    EXPECT_EQ(mask, 0u) << "every filter applied";
    std::vector<double> chunk(chunk_rows * cols, 0.0);  // zeros past the end: HDF5's fill value
    const std::size_t n = std::min(chunk_rows, rows - c * chunk_rows) * cols;
    std::copy(v.begin() + static_cast<long>(c * chunk_rows * cols), v.begin() + static_cast<long>(c * chunk_rows * cols + n),
              chunk.begin());
    EncodedChunk ours;
    detail::encode_chunk(reinterpret_cast<const unsigned char*>(chunk.data()), chunk.size() * sizeof(double),
                         sizeof(double), filters, &ours);
    EXPECT_FALSE(ours.deflate_overflow);
    EXPECT_TRUE(ours.bytes == stored) << "chunk " << c;  // (no diff of 200 kB printed)
  }
  H5Dclose(dataset);
  H5Fclose(file);
}

TEST_F(Hdf5ChunkCodecTest, DirectlyWrittenTablesReadBackBitForBit) {
  write_tables(path("direct.h5"), Hdf5WriteOptions{});
  const Hdf5Reader in(path("direct.h5"));
  const Table t = in.read_table("/t1/values", 30, 5001);  // checks the Fletcher-32 of every chunk
  const std::vector<double> v = signals(5001, 30, 1);
  ASSERT_EQ(t.data.size(), v.size());
  EXPECT_EQ(std::memcmp(t.data.data(), v.data(), v.size() * sizeof(double)), 0);
}

}  // namespace
}  // namespace ridesense::io
