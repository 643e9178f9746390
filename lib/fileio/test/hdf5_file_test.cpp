#include "fileio/hdf5_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "ridesense-test";
constexpr std::int64_t kVersion = 3;

// A unique folder per test under the system temp folder, removed afterwards.
class Hdf5FileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() /
              ("ridesense_hdf5_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(folder_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(folder_, ec);
  }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }
  /// The names of the *.tmp files anywhere below the test folder.
  std::vector<std::string> temp_files() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::recursive_directory_iterator(folder_)) {
      if (entry.path().extension() == ".tmp") found.push_back(entry.path().filename().string());
    }
    return found;
  }

  fs::path folder_;
};

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

// [rows, 3] table: a smooth signal, a noisy-looking one and a time column.
Table sample_table(std::size_t rows) {
  Table t;
  t.rows = rows;
  t.cols = 3;
  t.columns = {"time", "z_CG", "phi"};
  t.units = {"s", "m", "rad"};
  for (std::size_t r = 0; r < rows; ++r) {
    const double time = 0.001 * static_cast<double>(r);
    t.data.push_back(time);
    t.data.push_back(0.05 * std::sin(7.0 * time));
    t.data.push_back(std::cos(1e3 * time) * 1e-3 + 1.0 / 3.0);
  }
  return t;
}

// A committed file with a table, a text and root format attributes.
void write_valid_file(const std::string& path, std::size_t rows = 200) {
  Hdf5Writer out(path);
  out.set_format(kFormat, kVersion);
  out.write_table("/truth/z", sample_table(rows));
  out.write_text("/config/vehicle", "name: test\nmass_kg: 1200\n");
  out.commit();
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// The message of the Hdf5Error thrown by f (fails the test if none is thrown).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Hdf5Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected Hdf5Error, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected an Hdf5Error";
  return {};
}

// Raw C-API edit of the root attribute "status" of a committed file (to fake broken files).
void edit_status(const std::string& path, const char* new_status /* nullptr = delete */) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t root = H5Oopen(file, "/", H5P_DEFAULT);
  ASSERT_GE(root, 0);
  if (H5Aexists(root, "status") > 0) {
    ASSERT_GE(H5Adelete(root, "status"), 0);
  }
  if (new_status) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(root, "status", type, space, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(attribute, 0);
    ASSERT_GE(H5Awrite(attribute, type, &new_status), 0);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
  }
  H5Oclose(root);
  ASSERT_GE(H5Fclose(file), 0);
}

// ---------------------------------------------------------------------------------------------

TEST_F(Hdf5FileTest, TableRoundTripIsBitwiseExact) {
  Table table = sample_table(1001);
  // Values that a lossy or converting path would change.
  table.data[4] = std::numeric_limits<double>::quiet_NaN();
  table.data[5] = -0.0;
  table.data[7] = std::numeric_limits<double>::infinity();
  table.data[8] = std::numeric_limits<double>::denorm_min();
  table.data[10] = 0.1;
  const std::string file = path("table.h5");
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.write_table("/truth/signals", table);
    out.write_table("/truth/one_unit", 2, 2, std::vector<double>{1, 2, 3, 4}.data(), {"FL", "FR"},
                    {"m", "m"});
    out.commit();
  }
  const Hdf5Reader in(file);
  in.require_format(kFormat, kVersion);
  const Table back = in.read_table("/truth/signals");
  EXPECT_EQ(back.rows, table.rows);
  EXPECT_EQ(back.cols, table.cols);
  ASSERT_EQ(back.data.size(), table.data.size());
  for (std::size_t i = 0; i < table.data.size(); ++i) {
    ASSERT_TRUE(same_bits(back.data[i], table.data[i])) << "value " << i;
  }
  EXPECT_EQ(back.columns, table.columns);
  EXPECT_EQ(back.units, table.units);
  EXPECT_TRUE(same_bits(back.at(333, 1), table.data[333 * 3 + 1]));
  EXPECT_EQ(back.column_index("phi"), 2u);
  EXPECT_THROW(back.at(1001, 0), std::out_of_range);
  EXPECT_THROW(back.column_index("theta"), std::out_of_range);
  // Mixed units: no single "unit"; equal units: "unit" too.
  EXPECT_FALSE(in.has_attribute("/truth/signals", "unit"));
  EXPECT_EQ(in.string_attribute("/truth/one_unit", "unit"), "m");
  EXPECT_EQ(in.read_table("/truth/one_unit").column(1), (std::vector<double>{2, 4}));
}

TEST_F(Hdf5FileTest, EmptyAndUncompressedTablesRoundTrip) {
  const std::string file = path("plain.h5");
  const Table table = sample_table(50);
  Hdf5WriteOptions plain;
  plain.deflate_level = 0;
  plain.sync_to_disk = false;
  {
    Hdf5Writer out(file, plain);
    out.set_format(kFormat, kVersion);
    out.write_table("/plain", table);
    out.write_table("/empty", 0, 2, nullptr, {"a", "b"}, {"N", "N"});
    out.commit();
  }
  const Hdf5Reader in(file);
  EXPECT_EQ(in.read_table("/plain").data, table.data);  // no NaN here: == is bitwise enough
  const Table empty = in.read_table("/empty", 2, 0, {"a", "b"});
  EXPECT_EQ(empty.rows, 0u);
  EXPECT_TRUE(empty.data.empty());
}

TEST_F(Hdf5FileTest, AttributesRoundTrip) {
  const std::string file = path("attributes.h5");
  const std::string utf8 = "\xce\xb4l [m] \xe2\x80\x93 F\xc3\xbc\x68rung";  // "δl [m] – Führung"
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.create_group("/truth");
    out.set_attribute("/", "scenario", std::string("bump_v7.5_h0.10_l1.25_left"));
    out.set_attribute("/", "label", utf8);
    out.set_attribute("/", "empty", "");
    out.set_attribute("/", "seed", std::numeric_limits<std::uint64_t>::max());
    out.set_attribute("/", "offset", std::numeric_limits<std::int64_t>::min());
    out.set_attribute("/", "count", 42);             // int -> int64
    out.set_attribute("/", "size", std::size_t{7});  // size_t -> uint64
    out.set_attribute("/truth", "rate_hz", 1000.0);
    out.set_attribute("/truth", "tenth", 0.1);
    out.set_attribute("/truth", "corners", std::vector<std::string>{"FL", "FR", "RL", "RR"});
    out.set_attribute("/truth", "none", std::vector<std::string>{});
    out.set_attribute("/truth", "rate_hz", 250.0);  // replaces
    out.commit();
  }
  const Hdf5Reader in(file);
  EXPECT_EQ(in.string_attribute("/", "scenario"), "bump_v7.5_h0.10_l1.25_left");
  EXPECT_EQ(in.string_attribute("/", "label"), utf8);
  EXPECT_EQ(in.string_attribute("/", "empty"), "");
  EXPECT_EQ(in.uint_attribute("/", "seed"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(in.int_attribute("/", "offset"), std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(in.int_attribute("/", "count"), 42);
  EXPECT_EQ(in.uint_attribute("/", "count"), 42u);  // non-negative signed reads as unsigned
  EXPECT_EQ(in.uint_attribute("/", "size"), 7u);
  EXPECT_EQ(in.int_attribute("/", kFormatVersionAttribute), kVersion);
  EXPECT_EQ(in.double_attribute("/truth", "rate_hz"), 250.0);
  EXPECT_TRUE(same_bits(in.double_attribute("/truth", "tenth"), 0.1));
  EXPECT_EQ(in.string_array_attribute("/truth", "corners"),
            (std::vector<std::string>{"FL", "FR", "RL", "RR"}));
  EXPECT_TRUE(in.string_array_attribute("/truth", "none").empty());
  EXPECT_EQ(in.string_attribute("/", kStatusAttribute), kStatusComplete);

  // Checked reading: wrong type, out of range, missing.
  EXPECT_NE(error_of([&] { in.double_attribute("/", "count"); }).find("expected float"),
            std::string::npos);
  EXPECT_NE(error_of([&] { in.int_attribute("/", "seed"); }).find("does not fit int64"),
            std::string::npos);
  EXPECT_NE(error_of([&] { in.uint_attribute("/", "offset"); }).find("negative"),
            std::string::npos);
  EXPECT_NE(error_of([&] { in.string_attribute("/truth", "corners"); }).find("4 values"),
            std::string::npos);
  const std::string missing = error_of([&] { in.string_attribute("/truth", "driver"); });
  EXPECT_NE(missing.find("/truth"), std::string::npos) << missing;
  EXPECT_NE(missing.find("\"driver\""), std::string::npos) << missing;
  EXPECT_NE(missing.find(file), std::string::npos) << missing;
  EXPECT_NE(error_of([&] { in.string_attribute("/sensors", "x"); }).find("no such object"),
            std::string::npos);
}

TEST_F(Hdf5FileTest, TextRoundTrip) {
  const std::string file = path("text.h5");
  const std::string yaml = "vehicle:\n  name: \"paper \xe2\x80\x94 Table 2\"\n  mass_kg: 1200.5\n";
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.write_text("/config/vehicle", yaml);
    out.write_text("/config/empty", "");
    out.commit();
  }
  const Hdf5Reader in(file);
  EXPECT_EQ(in.read_text("/config/vehicle"), yaml);
  EXPECT_EQ(in.read_text("/config/empty"), "");
  EXPECT_TRUE(in.has("/config"));
  EXPECT_FALSE(in.has("/config/sensors"));
  EXPECT_FALSE(in.has("/nothing/deeper"));
  EXPECT_NE(error_of([&] { in.read_text("/config"); }).find("expected a dataset"),
            std::string::npos);
}

TEST_F(Hdf5FileTest, FinalFileAppearsOnlyAtCommit) {
  const std::string file = path("sub/folder/run.h5");  // missing folders are created
  Hdf5Writer out(file);
  EXPECT_EQ(out.final_path(), file);
  // "<stem>.<pid>.<n><ext>.tmp" beside the final file (docs/hdf5.md, "Temporary file names").
  const std::string prefix = path("sub/folder/run.") + std::to_string(::getpid()) + ".";
  EXPECT_EQ(out.temp_path().rfind(prefix, 0), 0u) << out.temp_path();
  EXPECT_EQ(out.temp_path().substr(out.temp_path().size() - 7), ".h5.tmp") << out.temp_path();
  out.set_format(kFormat, kVersion);
  out.write_table("/truth/z", sample_table(10));
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::exists(out.temp_path()));
  out.commit();
  EXPECT_TRUE(out.committed());
  EXPECT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(out.temp_path()));
  Hdf5Reader(file).require_format(kFormat, kVersion);
  // A committed writer takes no more calls.
  EXPECT_NE(error_of([&] { out.write_text("/late", "x"); }).find("already committed"),
            std::string::npos);
}

TEST_F(Hdf5FileTest, AbandonedWriterLeavesOldFileByteIdentical) {
  const std::string file = path("run.h5");
  write_valid_file(file);
  const std::string before = file_bytes(file);
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion + 1);
    out.write_table("/truth/z", sample_table(5000));
    EXPECT_TRUE(fs::exists(out.temp_path()));
    // Destroyed without commit, as when a simulation throws.
  }
  EXPECT_EQ(temp_files(), std::vector<std::string>{});
  EXPECT_EQ(file_bytes(file), before);
  Hdf5Reader(file).require_format(kFormat, kVersion);
}

TEST_F(Hdf5FileTest, CommitReplacesOlderFile) {
  const std::string file = path("run.h5");
  write_valid_file(file, 10);
  write_valid_file(file, 20);
  EXPECT_EQ(Hdf5Reader(file).read_table("/truth/z").rows, 20u);
  EXPECT_EQ(temp_files(), std::vector<std::string>{});
}

TEST_F(Hdf5FileTest, SameContentGivesSameBytes) {
  write_valid_file(path("a.h5"));
  write_valid_file(path("b.h5"));
  EXPECT_EQ(file_bytes(path("a.h5")), file_bytes(path("b.h5")));
}

TEST_F(Hdf5FileTest, MovedWriterOwnsTheFile) {
  const std::string file = path("moved.h5");
  Hdf5Writer first(file);
  first.set_format(kFormat, kVersion);
  Hdf5Writer second(std::move(first));
  second.write_text("/note", "moved");
  second.commit();
  EXPECT_EQ(Hdf5Reader(file).read_text("/note"), "moved");
  EXPECT_THROW(first.commit(), Hdf5Error);  // NOLINT(bugprone-use-after-move): the point
}

TEST_F(Hdf5FileTest, WriterRejectsBadInput) {
  const std::string file = path("bad.h5");
  Hdf5Writer out(file);
  const std::vector<double> values(6, 1.0);
  const std::string count = error_of([&] {
    out.write_table("/t", 2, 3, values.data(), {"a", "b"}, {"m", "m", "m"});
  });
  EXPECT_NE(count.find("2 column names for 3 columns"), std::string::npos) << count;
  EXPECT_NE(error_of([&] {
              out.write_table("/t", 2, 3, values.data(), {"a", "a", "b"}, {"m", "m", "m"});
            }).find("duplicate column name \"a\""),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              out.write_table("t", 2, 3, values.data(), {}, {});
            }).find("not an absolute HDF5 path"),
            std::string::npos);
  EXPECT_NE(error_of([&] { out.set_attribute("/", "status", "complete"); }).find("reserved"),
            std::string::npos);
  EXPECT_NE(error_of([&] { out.set_attribute("/missing", "x", 1.0); }).find("no such object"),
            std::string::npos);
  EXPECT_NE(error_of([&] { out.write_text("/text", std::string("a\0b", 3)); }).find("'\\0'"),
            std::string::npos);
  out.write_text("/text", "first");
  EXPECT_NE(error_of([&] { out.write_text("/text", "again"); }).find("already exists"),
            std::string::npos);
  EXPECT_NE(error_of([&] { out.create_group("/text"); }).find("not a group"), std::string::npos);
  EXPECT_NE(error_of([&] { out.write_text("/text/below", "x"); }).find("is not a group"),
            std::string::npos);
  out.create_group("/g/h");
  out.create_group("/g/h");  // existing group: fine
  // A second writer on the same temporary path in this process.
  EXPECT_NE(error_of([&] { Hdf5Writer clash(file); }).find("already writing"), std::string::npos);
  // commit() without set_format(): refused, and nothing appears.
  const std::string no_format = error_of([&] { out.commit(); });
  EXPECT_NE(no_format.find("set_format()"), std::string::npos) << no_format;
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(Hdf5FileTest, OptionsAreValidated) {
  Hdf5WriteOptions options;
  options.deflate_level = 12;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  EXPECT_NE(error_of([&] { Hdf5Writer out(path("x.h5"), options); }).find("deflate_level"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(path("x.h5.tmp")));
}

TEST_F(Hdf5FileTest, MissingStatusIsRejected) {
  const std::string file = path("incomplete.h5");
  write_valid_file(file);
  edit_status(file, nullptr);
  const std::string missing = error_of([&] { Hdf5Reader(file).require_format(kFormat, kVersion); });
  EXPECT_NE(missing.find("\"status\""), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing"), std::string::npos) << missing;

  edit_status(file, "writing");
  const std::string wrong = error_of([&] { Hdf5Reader(file).require_format(kFormat, kVersion); });
  EXPECT_NE(wrong.find("\"status\" is \"writing\", expected \"complete\""), std::string::npos)
      << wrong;
}

TEST_F(Hdf5FileTest, WrongFormatOrVersionIsRejected) {
  const std::string file = path("run.h5");
  write_valid_file(file);
  const Hdf5Reader in(file);
  const std::string format = error_of([&] { in.require_format("ridesense-estimate", kVersion); });
  EXPECT_NE(format.find("\"format\" is \"ridesense-test\", expected \"ridesense-estimate\""),
            std::string::npos)
      << format;
  const std::string version = error_of([&] { in.require_format(kFormat, 4); });
  EXPECT_NE(version.find("\"format_version\" is 3, expected 4"), std::string::npos) << version;
  EXPECT_NE(version.find(file + ": /: "), std::string::npos) << version;
}

TEST_F(Hdf5FileTest, TruncatedFileGivesError) {
  const std::string file = path("run.h5");
  write_valid_file(file, 5000);
  const std::string cut = path("cut.h5");
  fs::copy_file(file, cut);
  fs::resize_file(cut, fs::file_size(file) / 2);
  const std::string message = error_of([&] {
    const Hdf5Reader in(cut);
    in.require_format(kFormat, kVersion);
    in.read_table("/truth/z");
  });
  EXPECT_NE(message.find(cut), std::string::npos) << message;
}

TEST_F(Hdf5FileTest, DamagedDataFailsTheChecksum) {
  const std::string file = path("run.h5");
  write_valid_file(file, 20000);  // 480 kB of table data: the middle of the file is data
  const std::size_t middle = static_cast<std::size_t>(fs::file_size(file) / 2);
  std::string bytes = file_bytes(file);
  for (std::size_t i = middle; i < middle + 64; ++i) bytes[i] = static_cast<char>(~bytes[i]);
  write_bytes(path("damaged.h5"), bytes);
  const Hdf5Reader in(path("damaged.h5"));
  const std::string message = error_of([&] { in.read_table("/truth/z"); });
  EXPECT_NE(message.find("/truth/z: cannot read the data"), std::string::npos) << message;
}

TEST_F(Hdf5FileTest, NonHdf5AndMissingFilesGiveErrors) {
  const std::string text = path("notes.h5");
  write_bytes(text, "this is not HDF5, only some text that is long enough to be read\n");
  const std::string not_hdf5 = error_of([&] { Hdf5Reader in(text); });
  EXPECT_NE(not_hdf5.find(text + ": not an HDF5 file"), std::string::npos) << not_hdf5;

  write_bytes(path("empty.h5"), "");
  EXPECT_NE(error_of([&] { Hdf5Reader in(path("empty.h5")); }).find("empty file"),
            std::string::npos);
  EXPECT_NE(error_of([&] { Hdf5Reader in(path("absent.h5")); }).find("no such file"),
            std::string::npos);
  EXPECT_NE(error_of([&] { Hdf5Reader in(folder_.string()); }).find("is a folder"),
            std::string::npos);
}

TEST_F(Hdf5FileTest, ShapeMismatchNamesExpectedAndFound) {
  const std::string file = path("run.h5");
  write_valid_file(file, 200);
  const Hdf5Reader in(file);
  EXPECT_EQ(in.read_table("/truth/z", 3, 200, {"time", "z_CG", "phi"}).rows, 200u);
  EXPECT_EQ(in.read_table("/truth/z", 3, 0).rows, 200u);
  const std::string cols = error_of([&] { in.read_table("/truth/z", 7, 0); });
  EXPECT_NE(cols.find("/truth/z: shape [200, 3], expected [any, 7]"), std::string::npos) << cols;
  const std::string rows = error_of([&] { in.read_table("/truth/z", 3, 5001); });
  EXPECT_NE(rows.find("shape [200, 3], expected [5001, 3]"), std::string::npos) << rows;
  const std::string names = error_of([&] { in.read_table("/truth/z", 3, 0, {"t", "z", "p"}); });
  EXPECT_NE(names.find("columns [\"time\", \"z_CG\", \"phi\"], expected [\"t\", \"z\", \"p\"]"),
            std::string::npos)
      << names;
  const std::string text = error_of([&] { in.read_table("/config/vehicle"); });
  EXPECT_NE(text.find("expected float64"), std::string::npos) << text;
}

TEST_F(Hdf5FileTest, NonFiniteSampleIsNamedByTheShapeCheckedRead) {
  // A damaged or foreign file must not feed NaN into an RMSE (docs/bad_inputs.md, G7).
  const std::string file = path("run.h5");
  Table t = sample_table(20);
  t.data[10 * 3 + 2] = std::numeric_limits<double>::quiet_NaN();
  t.data[12 * 3 + 1] = std::numeric_limits<double>::infinity();
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.write_table("/truth/z", t);
    out.commit();
  }
  const Hdf5Reader in(file);
  EXPECT_TRUE(std::isnan(in.read_table("/truth/z").at(10, 2)));  // the raw read keeps the value
  const std::string message = error_of([&] { in.read_table("/truth/z", 3, 0); });
  EXPECT_EQ(message, file + ": /truth/z: sample [10, 2] (phi) is nan, expected a finite number");
  t.data[10 * 3 + 2] = 0.0;
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.write_table("/truth/z", t);
    out.commit();
  }
  EXPECT_EQ(error_of([&] { Hdf5Reader(file).read_table("/truth/z", 3, 20); }),
            file + ": /truth/z: sample [12, 1] (z_CG) is inf, expected a finite number");
}

TEST_F(Hdf5FileTest, MissingDatasetIsNamed) {
  const std::string file = path("run.h5");
  write_valid_file(file);
  const Hdf5Reader in(file);
  const std::string message = error_of([&] { in.read_table("/sensors/accelerometer"); });
  EXPECT_EQ(message, file + ": /sensors/accelerometer: no such dataset");
  EXPECT_NE(error_of([&] { in.read_text("/config/sensors"); }).find("/config/sensors"),
            std::string::npos);
}

TEST_F(Hdf5FileTest, ReadOnlyFolderGivesClearError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const fs::path locked = folder_ / "locked";
  fs::create_directories(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string file = (locked / "run.h5").string();
  const std::string message = error_of([&] { Hdf5Writer out(file); });
  EXPECT_NE(message.find((locked / "run.").string()), std::string::npos) << message;
  EXPECT_NE(message.find("cannot create the temporary file"), std::string::npos) << message;
  EXPECT_NE(message.find("Permission denied"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(Hdf5FileTest, ThreadsWriteTheirOwnFilesConcurrently) {
  constexpr int kThreads = 6;
  std::vector<std::thread> threads;
  std::vector<std::string> errors(kThreads);
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      try {
        Hdf5Writer out(path("thread_" + std::to_string(i) + ".h5"));
        out.set_format(kFormat, kVersion);
        out.set_attribute("/", "thread", i);
        for (int k = 0; k < 5; ++k) {
          out.write_table("/truth/t" + std::to_string(k), sample_table(2000 + 100 * i));
        }
        out.commit();
        // Errors on a fresh thread must be silent and thrown, not printed.
        const Hdf5Reader in(path("thread_" + std::to_string(i) + ".h5"));
        (void)error_of([&] { in.read_table("/absent"); });
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(i)] = e.what();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kThreads; ++i) {
    EXPECT_EQ(errors[static_cast<std::size_t>(i)], "");
    const Hdf5Reader in(path("thread_" + std::to_string(i) + ".h5"));
    in.require_format(kFormat, kVersion);
    EXPECT_EQ(in.int_attribute("/", "thread"), i);
    EXPECT_EQ(in.read_table("/truth/t4").data, sample_table(2000 + 100 * i).data);
  }
}

TEST_F(Hdf5FileTest, H5pyReadsTablesAsRowsBySignals) {
  const char* python = "/usr/bin/python3";
  if (!fs::exists(python) ||
      std::system("/usr/bin/python3 -c 'import h5py, numpy' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no /usr/bin/python3 with h5py";
  }
  const std::string file = path("numpy.h5");
  write_valid_file(file, 1234);  // 29.6 kB of values: chunked and compressed
  const std::string script = path("check.py");
  // h5py (Debian's, no plugins) reads shuffle + deflate + Fletcher-32 transparently.
  write_bytes(script,
              "import sys, h5py, numpy as np\n"
              "f = h5py.File(sys.argv[1], 'r')\n"
              "d = f['truth/z']\n"
              "assert d.shape == (1234, 3), d.shape\n"
              "assert d.dtype == np.float64, d.dtype\n"
              "assert d.compression == 'gzip' and d.shuffle and d.fletcher32, d.compression\n"
              "assert d.chunks[1] == 3, d.chunks\n"
              "cols = [c.decode() if isinstance(c, bytes) else c for c in d.attrs['columns']]\n"
              "assert cols == ['time', 'z_CG', 'phi'], cols\n"
              "units = [u.decode() if isinstance(u, bytes) else u for u in d.attrs['units']]\n"
              "assert units == ['s', 'm', 'rad'], units\n"
              "a = d[()]\n"
              "assert a[100, 0] == 0.001 * 100, a[100, 0]\n"
              "assert np.all(np.diff(a[:, 0]) > 0)\n"
              "assert f.attrs['status'] == 'complete', f.attrs['status']\n"
              "assert f.attrs['format_version'] == 3\n"
              "assert f['config/vehicle'][()].decode().startswith('name: test')\n");
  const std::string log = path("check.log");
  const std::string command =
      std::string(python) + " " + script + " " + file + " >" + log + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << file_bytes(log);
}

// The dataset creation properties of a table, read back through the C API.
struct StoredLayout {
  H5D_layout_t layout = H5D_LAYOUT_ERROR;
  std::vector<hsize_t> chunk;            // empty unless chunked
  std::vector<H5Z_filter_t> filters;     // in pipeline order
  std::vector<unsigned> deflate_values;  // cd_values of the deflate filter
  hsize_t storage_bytes = 0;
};

StoredLayout stored_layout(const std::string& file_path, const std::string& dataset_path) {
  StoredLayout out;
  const hid_t file = H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  const hid_t dataset = H5Dopen2(file, dataset_path.c_str(), H5P_DEFAULT);
  EXPECT_GE(dataset, 0);
  const hid_t dcpl = H5Dget_create_plist(dataset);
  out.layout = H5Pget_layout(dcpl);
  if (out.layout == H5D_CHUNKED) {
    hsize_t dims[2] = {0, 0};
    const int rank = H5Pget_chunk(dcpl, 2, dims);
    out.chunk.assign(dims, dims + std::max(rank, 0));
  }
  for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
    unsigned flags = 0, values[8] = {};
    std::size_t count = 8;
    char name[64];
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &count, values,
                                           sizeof name, name, nullptr);
    out.filters.push_back(id);
    if (id == H5Z_FILTER_DEFLATE) out.deflate_values.assign(values, values + count);
  }
  out.storage_bytes = H5Dget_storage_size(dataset);
  H5Pclose(dcpl);
  H5Dclose(dataset);
  H5Fclose(file);
  return out;
}

TEST_F(Hdf5FileTest, TablesAreChunkedInWholeRowsWithShuffleDeflateAndChecksum) {
  const std::string file = path("compressed.h5");
  const std::size_t rows = 20000;  // 480 kB of values: two chunks of 256 KiB at most
  write_valid_file(file, rows);
  const StoredLayout z = stored_layout(file, "/truth/z");
  EXPECT_EQ(z.layout, H5D_CHUNKED);
  ASSERT_EQ(z.chunk.size(), 2u);
  EXPECT_EQ(z.chunk[1], 3u) << "a chunk holds whole rows";
  EXPECT_EQ(z.chunk[0], 10000u) << "20000 rows split evenly into two chunks";
  EXPECT_LE(z.chunk[0] * z.chunk[1] * sizeof(double), Hdf5WriteOptions{}.chunk_bytes);
  // Shuffle before deflate, the checksum last (over the stored bytes).
  EXPECT_EQ(z.filters,
            (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32}));
  ASSERT_FALSE(z.deflate_values.empty());
  EXPECT_EQ(z.deflate_values[0], static_cast<unsigned>(Hdf5WriteOptions{}.deflate_level));
  EXPECT_EQ(Hdf5WriteOptions{}.deflate_level, 1);
  // The smooth columns compress: stored in less than the raw bytes.
  EXPECT_LT(z.storage_bytes, rows * 3 * sizeof(double) * 9 / 10);
  // And the values come back bit for bit.
  const Table back = Hdf5Reader(file).read_table("/truth/z", 3, rows);
  const Table table = sample_table(rows);
  ASSERT_EQ(back.data.size(), table.data.size());
  for (std::size_t i = 0; i < table.data.size(); ++i) {
    ASSERT_TRUE(same_bits(back.data[i], table.data[i])) << "value " << i;
  }
}

TEST_F(Hdf5FileTest, SmallTablesAreContiguousAndUnfiltered) {
  const std::string file = path("small.h5");
  const Hdf5WriteOptions defaults;
  const std::size_t small_rows = defaults.contiguous_max_bytes / (3 * sizeof(double));
  {
    Hdf5Writer out(file);
    out.set_format(kFormat, kVersion);
    out.write_table("/small", sample_table(small_rows));
    out.write_table("/just_over", sample_table(small_rows + 1));
    out.commit();
  }
  const StoredLayout small = stored_layout(file, "/small");
  EXPECT_EQ(small.layout, H5D_CONTIGUOUS);
  EXPECT_TRUE(small.filters.empty());
  EXPECT_EQ(stored_layout(file, "/just_over").layout, H5D_CHUNKED);
  EXPECT_EQ(Hdf5Reader(file).read_table("/small").data, sample_table(small_rows).data);
}

TEST_F(Hdf5FileTest, UncompressedLayoutOfEarlierFilesIsStillRead) {
  // deflate_level = 0 writes what every file before compression was: chunked, Fletcher-32 only.
  const std::string file = path("old_layout.h5");
  Hdf5WriteOptions old_layout;
  old_layout.deflate_level = 0;
  const Table table = sample_table(5000);
  {
    Hdf5Writer out(file, old_layout);
    out.set_format(kFormat, kVersion);
    out.write_table("/truth/z", table);
    out.commit();
  }
  const StoredLayout z = stored_layout(file, "/truth/z");
  EXPECT_EQ(z.layout, H5D_CHUNKED);
  EXPECT_EQ(z.filters, (std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32}));
  // Every byte stored as is, plus the 4-byte checksum of its one chunk (120 kB < 256 KiB).
  EXPECT_EQ(z.storage_bytes, table.data.size() * sizeof(double) + 4);
  const Table back = Hdf5Reader(file).read_table("/truth/z", 3, 5000);
  for (std::size_t i = 0; i < table.data.size(); ++i) {
    ASSERT_TRUE(same_bits(back.data[i], table.data[i])) << "value " << i;
  }
}

TEST_F(Hdf5FileTest, CompressedFilesOfTheSameContentAreByteIdentical) {
  // Two writes of one path (different temporary names, a second apart) and one elsewhere.
  const std::string first = path("run.h5"), copy = path("first.h5"), other = path("sub/run.h5");
  write_valid_file(first, 20000);
  fs::copy_file(first, copy);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  write_valid_file(first, 20000);
  write_valid_file(other, 20000);
  EXPECT_EQ(stored_layout(first, "/truth/z").filters.size(), 3u);
  EXPECT_EQ(file_bytes(first), file_bytes(copy));
  EXPECT_EQ(file_bytes(first), file_bytes(other));
}

TEST_F(Hdf5FileTest, BatchOfUnsyncedFilesIsSyncedAtOnce) {
  Hdf5WriteOptions unsynced;
  unsynced.sync_to_disk = false;
  std::vector<std::string> files;
  for (const char* name : {"a/run1.h5", "a/run2.h5", "b/run1.h5"}) {
    files.push_back(path(name));
    Hdf5Writer out(files.back(), unsynced);
    out.set_format(kFormat, kVersion);
    out.write_table("/truth/z", sample_table(2000));
    out.commit();
  }
  files.push_back(path("a/never_written.h5"));  // skipped, not an error
  EXPECT_NO_THROW(sync_committed_files(files));
  EXPECT_NO_THROW(sync_committed_files({}));
  for (std::size_t k = 0; k < 3; ++k) {
    const Hdf5Reader in(files[k]);
    in.require_format(kFormat, kVersion);
    EXPECT_EQ(in.read_table("/truth/z", 3, 2000).data, sample_table(2000).data);
  }
  EXPECT_EQ(temp_files(), std::vector<std::string>{});
}

TEST(Hdf5Library, ThreadSafetyIsReported) {
  // The layer serialises either way (see hdf5_file.h); this only pins the report.
  hbool_t threadsafe = 0;
  ASSERT_GE(H5is_library_threadsafe(&threadsafe), 0);
  EXPECT_EQ(hdf5_library_is_threadsafe(), threadsafe != 0);
}

}  // namespace
}  // namespace ridesense::io
