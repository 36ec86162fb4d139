#pragma once
// A small RAII layer over the HDF5 C API for the demonstration files (internal to vild_data).
// HDF5's automatic error printing is off; every failure becomes a DatasetError naming the file, the
// object and, when HDF5 gives one, its most specific reason.

#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vild/data/dataset.h"

namespace vild::data::h5 {

// One HDF5 identifier, closed with the matching H5*close when the handle goes away.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { Reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void Reset();
  // Closes now and reports whether HDF5 succeeded (a file's close flushes: it can fail).
  bool Close();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// The storage class of a dataset, for messages and for choosing how to read it.
enum class TypeClass { kInteger, kFloat, kEnum, kString, kCompound, kOther };
std::string TypeClassName(TypeClass c);

class File {
 public:
  // Read-only; throws DatasetError "<path>: cannot open as HDF5: <reason>" (missing, truncated, not HDF5).
  static File Open(const std::string& path);
  // Creates or truncates.
  static File Create(const std::string& path);

  File(File&&) = default;
  File& operator=(File&&) = default;

  const std::string& path() const { return path_; }
  hid_t id() const { return file_.get(); }
  // Flushes and closes; throws DatasetError when HDF5 cannot finish writing the file.
  void Close();

  // Whether `name` ("a/b/c", relative to the root) exists; walks the path link by link (H5Lexists).
  bool Exists(const std::string& name) const;
  bool IsGroup(const std::string& name) const;
  bool IsDataset(const std::string& name) const;
  // Names of the links in a group, sorted ("" or "/" for the root).
  std::vector<std::string> List(const std::string& group) const;

  std::vector<hsize_t> Dims(const std::string& dataset) const;
  TypeClass Class(const std::string& dataset) const;

  // Reads a numeric dataset (integer, float or integer-based enum such as h5py's bool) with HDF5's
  // conversion into the requested type; rejects strings, compounds and others naming the dataset and
  // its type class. `dims` (optional) receives the shape.
  std::vector<float> ReadFloat(const std::string& dataset, std::vector<hsize_t>* dims = nullptr) const;
  std::vector<double> ReadDouble(const std::string& dataset, std::vector<hsize_t>* dims = nullptr) const;
  std::vector<int32_t> ReadInt32(const std::string& dataset, std::vector<hsize_t>* dims = nullptr) const;
  // A dataset of strings (fixed or variable length), flattened; a scalar gives one element.
  std::vector<std::string> ReadStrings(const std::string& dataset) const;

  // Attributes of an object ("" or "/" for the root). Absent: nullopt. Wrong type: DatasetError.
  bool HasAttribute(const std::string& object, const std::string& attr) const;
  std::optional<std::string> ReadStringAttribute(const std::string& object, const std::string& attr) const;
  std::optional<int64_t> ReadIntAttribute(const std::string& object, const std::string& attr) const;

  // Writes a dataset of shape `dims` (product = data size); chunked and deflated (level 4) when the
  // first dimension is large enough for it to pay off.
  void WriteFloat(const std::string& dataset, const std::vector<float>& data, const std::vector<hsize_t>& dims);
  void WriteDouble(const std::string& dataset, const std::vector<double>& data, const std::vector<hsize_t>& dims);
  void WriteInt32(const std::string& dataset, const std::vector<int32_t>& data, const std::vector<hsize_t>& dims);
  void WriteUInt8(const std::string& dataset, const std::vector<uint8_t>& data, const std::vector<hsize_t>& dims);
  void WriteStringAttribute(const std::string& object, const std::string& attr, const std::string& value);
  void WriteIntAttribute(const std::string& object, const std::string& attr, int64_t value);

 private:
  File(std::string path, Handle file) : path_(std::move(path)), file_(std::move(file)) {}
  Handle OpenDataset(const std::string& dataset) const;
  Handle OpenObject(const std::string& object) const;
  template <typename T>
  std::vector<T> ReadNumeric(const std::string& dataset, hid_t mem_type, std::vector<hsize_t>* dims) const;
  void Write(const std::string& dataset, hid_t mem_type, hid_t file_type, const void* data, size_t count,
             const std::vector<hsize_t>& dims);
  [[noreturn]] void Fail(const std::string& object, const std::string& what) const;
  // Opens a single-valued attribute of the given type class (`kind` names it in errors, e.g. "string");
  // `type` receives its file type, `where` the name errors use.
  Handle OpenScalarAttribute(const std::string& object, const std::string& attr, H5T_class_t type_class,
                             const char* kind, Handle* type, std::string* where) const;

  std::string path_;
  Handle file_;
};

// Turns off HDF5's automatic error printing (idempotent; File does it on first use).
void SilenceHdf5Errors();
// The most specific message on HDF5's error stack ("" if none), clearing the stack.
std::string TakeHdf5Error();

}  // namespace vild::data::h5
