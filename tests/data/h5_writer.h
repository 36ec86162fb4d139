#pragma once
// Test-only HDF5 writer on the raw C API, independent of vild_data's own wrapper, so the tests can lay out
// other projects' files (and deliberately broken ones) exactly as those projects write them.

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace vild::testing_util {

class H5Writer {
 public:
  // Creates (truncates) `path`; `append`: opens an existing file read-write instead.
  explicit H5Writer(const std::string& path, bool append = false) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id_ = append ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                 : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id_ < 0) throw std::runtime_error("H5Writer: cannot open " + path);
  }
  ~H5Writer() { H5Fclose(id_); }
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  void F64(const std::string& name, const std::vector<double>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size(), dims);
  }
  void F32(const std::string& name, const std::vector<float>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, v.data(), v.size(), dims);
  }
  void I32(const std::string& name, const std::vector<int32_t>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_STD_I32LE, H5T_NATIVE_INT32, v.data(), v.size(), dims);
  }
  void I64(const std::string& name, const std::vector<int64_t>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_STD_I64LE, H5T_NATIVE_INT64, v.data(), v.size(), dims);
  }
  void U8(const std::string& name, const std::vector<uint8_t>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_STD_U8LE, H5T_NATIVE_UINT8, v.data(), v.size(), dims);
  }
  // numpy bool as h5py stores it: an int8 enum {FALSE = 0, TRUE = 1}.
  void Bool(const std::string& name, const std::vector<uint8_t>& v) {
    hid_t type = H5Tenum_create(H5T_NATIVE_INT8);
    int8_t f = 0, t = 1;
    H5Tenum_insert(type, "FALSE", &f);
    H5Tenum_insert(type, "TRUE", &t);
    std::vector<int8_t> raw(v.begin(), v.end());
    Write(name, type, type, raw.data(), raw.size(), {static_cast<hsize_t>(v.size())});
    H5Tclose(type);
  }
  // Fixed-length byte strings (h5py's dtype "S").
  void FixedStrings(const std::string& name, const std::vector<std::string>& v) {
    size_t len = 1;
    for (const auto& s : v) len = std::max(len, s.size());
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, len);
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    std::vector<char> raw(len * v.size(), '\0');
    for (size_t i = 0; i < v.size(); ++i) std::copy(v[i].begin(), v[i].end(), raw.begin() + static_cast<long>(i * len));
    Write(name, type, type, raw.data(), v.size(), {static_cast<hsize_t>(v.size())});
    H5Tclose(type);
  }
  // A variable-length string dataset of the given shape (one string repeated).
  void VlenStrings(const std::string& name, const std::string& s, std::vector<hsize_t> dims) {
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    size_t n = 1;
    for (hsize_t d : dims) n *= d;
    std::vector<const char*> ptrs(n, s.c_str());
    Write(name, type, type, ptrs.data(), n, dims);
    H5Tclose(type);
  }
  void Group(const std::string& name) {
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t g = H5Gcreate2(id_, name.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
    H5Pclose(lcpl);
    if (g < 0) throw std::runtime_error("H5Writer: cannot create group " + name);
    H5Gclose(g);
  }
  void Delete(const std::string& name) {
    if (H5Ldelete(id_, name.c_str(), H5P_DEFAULT) < 0) throw std::runtime_error("H5Writer: cannot delete " + name);
  }
  void AttrString(const std::string& object, const std::string& name, const std::string& value, bool vlen = true) {
    DeleteAttr(object, name);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, vlen ? H5T_VARIABLE : std::max<size_t>(value.size(), 1));
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(id_, object.c_str(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char* p = value.c_str();
    std::vector<char> fixed(std::max<size_t>(value.size(), 1), '\0');
    std::copy(value.begin(), value.end(), fixed.begin());
    const herr_t status = vlen ? H5Awrite(a, type, &p) : H5Awrite(a, type, fixed.data());
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    if (status < 0) throw std::runtime_error("H5Writer: cannot write attribute " + name);
  }
  void AttrInt(const std::string& object, const std::string& name, int64_t value) {
    DeleteAttr(object, name);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate_by_name(id_, object.c_str(), name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                                H5P_DEFAULT);
    const herr_t status = H5Awrite(a, H5T_NATIVE_INT64, &value);
    H5Aclose(a);
    H5Sclose(space);
    if (status < 0) throw std::runtime_error("H5Writer: cannot write attribute " + name);
  }
  void DeleteAttr(const std::string& object, const std::string& name) {
    if (H5Aexists_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0) {
      H5Adelete_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT);
    }
  }

 private:
  void Write(const std::string& name, hid_t file_type, hid_t mem_type, const void* data, size_t count,
             const std::vector<hsize_t>& dims) {
    size_t expected = 1;
    for (hsize_t d : dims) expected *= d;
    if (expected != count) throw std::runtime_error("H5Writer: " + name + ": data do not fill the shape");
    if (H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(id_, name.c_str(), H5P_DEFAULT);
    H5Eclear2(H5E_DEFAULT);
    hid_t space = dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
    H5Pset_create_intermediate_group(lcpl, 1);
    hid_t d = H5Dcreate2(id_, name.c_str(), file_type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
    herr_t status = d < 0 ? -1 : (count > 0 ? H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0);
    if (d >= 0) H5Dclose(d);
    H5Pclose(lcpl);
    H5Sclose(space);
    if (status < 0) throw std::runtime_error("H5Writer: cannot write " + name);
  }

  hid_t id_ = -1;
};

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("vild_data_test_" + tag + "_" + std::to_string(static_cast<long long>(::getpid())));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace vild::testing_util
