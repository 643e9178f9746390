// Helper of the HDF5 fuzz targets (fuzz_hdf5_reader, fuzz_reference_file).
#pragma once

#include <hdf5.h>

#include <mutex>
#include <string>

#include "fileio/hdf5_file.h"
#include "fuzz_support.h"

namespace ridesense::fuzz {

/// The number of open HDF5 objects of every kind that belongs to a file (files, groups,
/// datasets, named datatypes, attributes; H5Fget_obj_count over all files), as text. Transient
/// ids (dataspaces, datatypes, property lists) have no public count in HDF5 1.10; every such
/// handle of lib/fileio is an RAII Handle, as are the file-object ones counted here.
inline std::string hdf5_id_counts() {
  const std::lock_guard<std::mutex> lock(io::hdf5_mutex());
  (void)H5open();
  (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // this helper's own calls print nothing
  struct Kind {
    unsigned type;
    const char* name;
  };
  static const Kind kinds[] = {{H5F_OBJ_FILE, "files"},        {H5F_OBJ_GROUP, "groups"},
                               {H5F_OBJ_DATASET, "datasets"},  {H5F_OBJ_DATATYPE, "datatypes"},
                               {H5F_OBJ_ATTR, "attributes"}};
  std::string counts;
  for (const Kind& kind : kinds) {
    const ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, kind.type);
    counts += std::to_string(n) + " " + kind.name + " ";
  }
  return counts;
}

/// Checks that an input leaves no HDF5 object open (file, group, dataset, named datatype,
/// attribute): a handle our code forgot to close stays reachable from HDF5's id tables, so
/// LeakSanitizer cannot see it, but the counts can. Declare one first thing in
/// the target: it compares the counts when it goes out of scope, after everything else closed.
class Hdf5IdCheck {
 public:
  Hdf5IdCheck() : before_(hdf5_id_counts()) {}
  ~Hdf5IdCheck() {
    const std::string after = hdf5_id_counts();
    if (after != before_) {
      contract_violation("HDF5 ids left open by the input: before " + before_ + "| after " +
                         after);
    }
  }
  Hdf5IdCheck(const Hdf5IdCheck&) = delete;
  Hdf5IdCheck& operator=(const Hdf5IdCheck&) = delete;

 private:
  std::string before_;
};

}  // namespace ridesense::fuzz
