#include "h5.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <type_traits>

namespace vild::data::h5 {

namespace {

// Rows per chunk are chosen so that a chunk holds about this many bytes.
constexpr size_t kChunkBytes = size_t{1} << 18;
// Datasets with fewer rows are stored uncompressed (in one chunk, for the checksum).
constexpr hsize_t kMinRowsToCompress = 1024;
constexpr unsigned kDeflateLevel = 4;

herr_t CollectMessage(unsigned n, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (n == 0 && err->desc != nullptr) *out = err->desc;  // walking upward: the first is the most specific
  return 0;
}

herr_t CollectLink(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

std::string ParentOf(const std::string& object) { return object.empty() ? "/" : object; }

// Converts one integer of `size` bytes and signedness `sign` at `p` (native byte order) to T.
template <typename T>
T IntegerAt(const unsigned char* p, size_t size, H5T_sign_t sign) {
  if (sign == H5T_SGN_2) {
    switch (size) {
      case 1: { int8_t v; std::memcpy(&v, p, 1); return static_cast<T>(v); }
      case 2: { int16_t v; std::memcpy(&v, p, 2); return static_cast<T>(v); }
      case 4: { int32_t v; std::memcpy(&v, p, 4); return static_cast<T>(v); }
      default: { int64_t v; std::memcpy(&v, p, 8); return static_cast<T>(v); }
    }
  }
  switch (size) {
    case 1: { uint8_t v; std::memcpy(&v, p, 1); return static_cast<T>(v); }
    case 2: { uint16_t v; std::memcpy(&v, p, 2); return static_cast<T>(v); }
    case 4: { uint32_t v; std::memcpy(&v, p, 4); return static_cast<T>(v); }
    default: { uint64_t v; std::memcpy(&v, p, 8); return static_cast<T>(v); }
  }
}

std::string ShapeString(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

// "[i]" or "[row, col]" of the flat index `i` in a dataset of shape `dims`.
std::string IndexString(const std::vector<hsize_t>& dims, size_t i) {
  std::vector<hsize_t> at(dims.size(), 0);
  for (size_t d = dims.size(); d-- > 0;) {
    const hsize_t n = std::max<hsize_t>(dims[d], 1);
    at[d] = i % n;
    i /= n;
  }
  std::string s = "[";
  for (size_t d = 0; d < at.size(); ++d) s += (d ? ", " : "") + std::to_string(at[d]);
  return s + "]";
}

std::string NumberText(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

uint64_t PhysicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) : uint64_t{1} << 40;
}

}  // namespace

void SilenceHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string TakeHdf5Error() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, CollectMessage, &message);
  H5Eclear2(H5E_DEFAULT);
  return message;
}

std::string TypeClassName(TypeClass c) {
  switch (c) {
    case TypeClass::kInteger: return "integer";
    case TypeClass::kFloat: return "float";
    case TypeClass::kEnum: return "enum";
    case TypeClass::kString: return "string";
    case TypeClass::kCompound: return "compound";
    case TypeClass::kOther: break;
  }
  return "other (not numeric)";
}

// --- Handle ---

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    Reset();
    id_ = other.id_;
    closer_ = other.closer_;
    other.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::Reset() {
  if (id_ >= 0 && closer_ != nullptr) closer_(id_);
  id_ = H5I_INVALID_HID;
}

bool Handle::Close() {
  if (id_ < 0) return true;
  const herr_t status = closer_ != nullptr ? closer_(id_) : 0;
  id_ = H5I_INVALID_HID;
  return status >= 0;
}

// --- File ---

File File::Open(const std::string& path) {
  SilenceHdf5Errors();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw DatasetError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw DatasetError(path + ": is a directory, not an HDF5 file");
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (fapl.valid()) H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.valid() ? fapl.get() : H5P_DEFAULT), H5Fclose);
  if (!file.valid()) {
    const std::string reason = TakeHdf5Error();
    throw DatasetError(path + ": cannot open as HDF5 (truncated, corrupt or not an HDF5 file)" +
                       (reason.empty() ? "" : ": " + reason));
  }
  return File(path, std::move(file));
}

File File::Create(const std::string& path) {
  SilenceHdf5Errors();
  // Built in memory (core driver, no backing store) and written out by Close: a full disk or a file-size limit
  // then fails our own write, never HDF5's, whose half-closed files crash the library's exit handler.
  if (std::FILE* probe = std::fopen(path.c_str(), "wb")) {  // fail early when the file cannot be created
    std::fclose(probe);
  } else {
    throw DatasetError(path + ": cannot create HDF5 file: " + std::strerror(errno));
  }
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (fapl.valid()) {
    H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG);
    H5Pset_fapl_core(fapl.get(), 1 << 20, /*backing_store=*/0);
  }
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.valid() ? fapl.get() : H5P_DEFAULT),
              H5Fclose);
  if (!file.valid()) {
    const std::string reason = TakeHdf5Error();
    throw DatasetError(path + ": cannot create HDF5 file" + (reason.empty() ? "" : ": " + reason));
  }
  return File(path, std::move(file));
}

void File::Close() {
  if (!file_.valid()) return;
  unsigned intent = 0;
  const bool writable = H5Fget_intent(file_.get(), &intent) >= 0 && (intent & H5F_ACC_RDWR) != 0;
  std::vector<char> image;
  if (writable) {  // a created file lives in memory until here
    H5Fflush(file_.get(), H5F_SCOPE_LOCAL);
    const ssize_t size = H5Fget_file_image(file_.get(), nullptr, 0);
    if (size > 0) {
      image.resize(static_cast<size_t>(size));
      if (H5Fget_file_image(file_.get(), image.data(), image.size()) != size) image.clear();
    }
    if (image.empty()) {
      const std::string reason = TakeHdf5Error();
      file_.Close();
      throw DatasetError(path_ + ": cannot finish writing the file" + (reason.empty() ? "" : ": " + reason));
    }
  }
  if (!file_.Close()) {
    const std::string reason = TakeHdf5Error();
    throw DatasetError(path_ + ": cannot finish writing the file" + (reason.empty() ? "" : ": " + reason));
  }
  H5Eclear2(H5E_DEFAULT);
  if (writable) {
    std::FILE* out = std::fopen(path_.c_str(), "wb");
    if (out == nullptr) throw DatasetError(path_ + ": cannot create the file: " + std::strerror(errno));
    const size_t written = std::fwrite(image.data(), 1, image.size(), out);
    const int err = errno;
    const bool closed = std::fclose(out) == 0;
    if (written != image.size() || !closed) {
      throw DatasetError(path_ + ": cannot finish writing the file: " + std::strerror(written != image.size() ? err : errno));
    }
  }
}

void File::Fail(const std::string& object, const std::string& what) const {
  const std::string reason = TakeHdf5Error();
  throw DatasetError(path_ + ": " + object + ": " + what + (reason.empty() ? "" : " (HDF5: " + reason + ")"));
}

bool File::Exists(const std::string& name) const {
  if (name.empty() || name == "/") return true;
  size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string prefix = name.substr(0, pos);
    const htri_t r = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
    if (r <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (pos == std::string::npos) break;
  }
  // The link may dangle (a soft link to nothing): the object itself must open.
  const htri_t r = H5Oexists_by_name(file_.get(), name.c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

bool File::IsGroup(const std::string& name) const {
  if (!Exists(name)) return false;
  Handle obj(H5Oopen(file_.get(), ParentOf(name).c_str(), H5P_DEFAULT), H5Oclose);
  const bool is = obj.valid() && H5Iget_type(obj.get()) == H5I_GROUP;
  H5Eclear2(H5E_DEFAULT);
  return is;
}

bool File::IsDataset(const std::string& name) const {
  if (name.empty() || !Exists(name)) return false;
  Handle obj(H5Oopen(file_.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
  const bool is = obj.valid() && H5Iget_type(obj.get()) == H5I_DATASET;
  H5Eclear2(H5E_DEFAULT);
  return is;
}

std::vector<std::string> File::List(const std::string& group) const {
  const std::string name = ParentOf(group);
  if (!IsGroup(name)) Fail(name, "no such group");
  Handle g(H5Gopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail(name, "cannot open the group");
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, CollectLink, &names) < 0) {
    Fail(name, "cannot list the group");
  }
  std::sort(names.begin(), names.end());
  return names;
}

Handle File::OpenDataset(const std::string& dataset) const {
  if (!Exists(dataset)) Fail(dataset, "missing dataset");
  if (!IsDataset(dataset)) Fail(dataset, "is not a dataset (a group?)");
  Handle d(H5Dopen2(file_.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) Fail(dataset, "cannot open the dataset");
  return d;
}

Handle File::OpenObject(const std::string& object) const {
  const std::string name = ParentOf(object);
  if (!Exists(name)) Fail(name, "missing object");
  Handle o(H5Oopen(file_.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) Fail(name, "cannot open the object");
  return o;
}

std::vector<hsize_t> File::Dims(const std::string& dataset) const {
  Handle d = OpenDataset(dataset);
  Handle space(H5Dget_space(d.get()), H5Sclose);
  if (!space.valid()) Fail(dataset, "cannot read the shape");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) Fail(dataset, "cannot read the shape");
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) {
    Fail(dataset, "cannot read the shape");
  }
  return dims;
}

TypeClass File::Class(const std::string& dataset) const {
  Handle d = OpenDataset(dataset);
  Handle type(H5Dget_type(d.get()), H5Tclose);
  if (!type.valid()) Fail(dataset, "cannot read the dtype");
  switch (H5Tget_class(type.get())) {
    case H5T_INTEGER: return TypeClass::kInteger;
    case H5T_FLOAT: return TypeClass::kFloat;
    case H5T_ENUM: return TypeClass::kEnum;
    case H5T_STRING: return TypeClass::kString;
    case H5T_COMPOUND: return TypeClass::kCompound;
    default: return TypeClass::kOther;
  }
}

template <typename T>
std::vector<T> File::ReadNumeric(const std::string& dataset, hid_t mem_type, std::vector<hsize_t>* dims) const {
  const std::vector<hsize_t> shape = Dims(dataset);
  if (dims != nullptr) *dims = shape;
  const TypeClass cls = Class(dataset);
  const bool want_integer = std::is_integral<T>::value;
  const bool ok = cls == TypeClass::kInteger || cls == TypeClass::kEnum || (cls == TypeClass::kFloat && !want_integer);
  if (!ok) {
    Fail(dataset, "has dtype class " + TypeClassName(cls) + "; expected " +
                      (want_integer ? "an integer dataset" : "a numeric (integer or float) dataset"));
  }
  Handle d = OpenDataset(dataset);
  hsize_t count = 1;
  bool overflow = false;
  for (hsize_t n : shape) {
    overflow = overflow || (n != 0 && count > std::numeric_limits<hsize_t>::max() / n);
    count *= n;
  }
  if (count == 0) return {};
  // The declared shape against what the file holds, before anything is allocated: a shape that a damaged or
  // hand-made file declares would otherwise end in std::bad_alloc (or read fill values as data).
  H5D_space_status_t status = H5D_SPACE_STATUS_ERROR;
  if (H5Dget_space_status(d.get(), &status) >= 0 && status == H5D_SPACE_STATUS_NOT_ALLOCATED) {
    Fail(dataset, "declares shape " + ShapeString(shape) + " but the file stores none of its data (a truncated file "
                  "or a wrong shape)");
  }
  const Handle dcpl(H5Dget_create_plist(d.get()), H5Pclose);
  if (dcpl.valid() && H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {  // every chunk of the shape must be stored
    std::vector<hsize_t> chunk(shape.size(), 1);
    hsize_t expected = 1, present = 0;
    if (H5Pget_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) == static_cast<int>(chunk.size())) {
      for (size_t i = 0; i < shape.size(); ++i) expected *= (shape[i] + chunk[i] - 1) / std::max<hsize_t>(chunk[i], 1);
      const Handle space(H5Dget_space(d.get()), H5Sclose);
      if (space.valid() && H5Dget_num_chunks(d.get(), space.get(), &present) >= 0 && present < expected) {
        Fail(dataset, "declares shape " + ShapeString(shape) + " but the file stores only " + std::to_string(present) +
                          " of its " + std::to_string(expected) + " chunks (a truncated file or a wrong shape)");
      }
    }
  }
  const hsize_t stored = H5Dget_storage_size(d.get());
  const hsize_t file_size = [&] {
    hsize_t size = 0;
    return H5Fget_filesize(file_.get(), &size) >= 0 ? size : std::numeric_limits<hsize_t>::max();
  }();
  if (stored > file_size) {
    Fail(dataset, "declares shape " + ShapeString(shape) + " (" + std::to_string(stored) + " bytes stored) in a file of " +
                      std::to_string(file_size) + " bytes (a truncated file or a wrong shape)");
  }
  const uint64_t memory = PhysicalMemoryBytes();
  if (overflow || count > memory / sizeof(T)) {
    Fail(dataset, "declares shape " + ShapeString(shape) + ", which needs more memory than this machine has (" +
                      std::to_string(memory >> 20) + " MiB)");
  }
  std::vector<T> out;
  try {
    out.resize(static_cast<size_t>(count));
  } catch (const std::bad_alloc&) {
    Fail(dataset, "declares shape " + ShapeString(shape) + ": cannot allocate " +
                      std::to_string(count * sizeof(T) >> 20) + " MiB for it");
  }
  if (cls != TypeClass::kEnum) {
    if (H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
      Fail(dataset, "cannot read " + ShapeString(shape) + " values");
    }
    return out;
  }
  // Enums (h5py stores numpy bool as an int8 enum): HDF5 converts enum only to enum, so read the values
  // in the enum's native form and interpret them as its base integer type.
  Handle file_type(H5Dget_type(d.get()), H5Tclose);
  Handle native(H5Tget_native_type(file_type.get(), H5T_DIR_ASCEND), H5Tclose);
  Handle base(H5Tget_super(native.get()), H5Tclose);
  if (!native.valid() || !base.valid() || H5Tget_class(base.get()) != H5T_INTEGER) {
    Fail(dataset, "has an enum dtype that is not based on an integer");
  }
  const size_t size = H5Tget_size(base.get());
  const H5T_sign_t sign = H5Tget_sign(base.get());
  if (size != 1 && size != 2 && size != 4 && size != 8) Fail(dataset, "has an enum dtype of unusual size");
  std::vector<unsigned char> raw(static_cast<size_t>(count) * size);
  if (H5Dread(d.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) {
    Fail(dataset, "cannot read " + ShapeString(shape) + " values");
  }
  for (size_t i = 0; i < out.size(); ++i) out[i] = IntegerAt<T>(raw.data() + i * size, size, sign);
  return out;
}

// Read wide, then narrowed here: HDF5's own conversion would turn a finite 1e300 into inf and an id of 2^40 into
// 2147483647, and messages would show those instead of the file's values.
std::vector<float> File::ReadFloat(const std::string& dataset, std::vector<hsize_t>* dims) const {
  std::vector<hsize_t> shape;
  const std::vector<double> wide = ReadNumeric<double>(dataset, H5T_NATIVE_DOUBLE, &shape);
  if (dims != nullptr) *dims = shape;
  std::vector<float> out(wide.size());
  for (size_t i = 0; i < wide.size(); ++i) {
    if (std::isfinite(wide[i]) && std::fabs(wide[i]) > std::numeric_limits<float>::max()) {
      Fail(dataset, IndexString(shape, i) + " = " + NumberText(wide[i]) + " is outside the float32 range (|x| <= 3.4e38)");
    }
    out[i] = static_cast<float>(wide[i]);
  }
  return out;
}
std::vector<double> File::ReadDouble(const std::string& dataset, std::vector<hsize_t>* dims) const {
  return ReadNumeric<double>(dataset, H5T_NATIVE_DOUBLE, dims);
}
std::vector<int32_t> File::ReadInt32(const std::string& dataset, std::vector<hsize_t>* dims) const {
  std::vector<hsize_t> shape;
  const std::vector<int64_t> wide = ReadNumeric<int64_t>(dataset, H5T_NATIVE_INT64, &shape);
  if (dims != nullptr) *dims = shape;
  std::vector<int32_t> out(wide.size());
  for (size_t i = 0; i < wide.size(); ++i) {
    if (wide[i] < std::numeric_limits<int32_t>::min() || wide[i] > std::numeric_limits<int32_t>::max()) {
      Fail(dataset, IndexString(shape, i) + " = " + std::to_string(wide[i]) + " is outside the 32-bit integer range");
    }
    out[i] = static_cast<int32_t>(wide[i]);
  }
  return out;
}

std::vector<std::string> File::ReadStrings(const std::string& dataset) const {
  const TypeClass cls = Class(dataset);
  if (cls != TypeClass::kString) Fail(dataset, "has dtype class " + TypeClassName(cls) + "; expected strings");
  Handle d = OpenDataset(dataset);
  Handle file_type(H5Dget_type(d.get()), H5Tclose);
  Handle space(H5Dget_space(d.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) Fail(dataset, "cannot read the shape");
  std::vector<std::string> out;
  if (n == 0) return out;
  if (H5Tis_variable_str(file_type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(file_type.get()));
    std::vector<char*> ptrs(static_cast<size_t>(n), nullptr);
    if (H5Dread(d.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
      Fail(dataset, "cannot read the strings");
    }
    for (char* p : ptrs) out.emplace_back(p != nullptr ? p : "");
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptrs.data());
    return out;
  }
  const size_t size = H5Tget_size(file_type.get());
  Handle mem(H5Tcopy(file_type.get()), H5Tclose);
  std::vector<char> raw(static_cast<size_t>(n) * size);
  if (size == 0 || H5Dread(d.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) {
    Fail(dataset, "cannot read the strings");
  }
  const bool space_pad = H5Tget_strpad(file_type.get()) == H5T_STR_SPACEPAD;
  for (hssize_t i = 0; i < n; ++i) {
    const char* p = raw.data() + static_cast<size_t>(i) * size;
    std::string s(p, strnlen(p, size));
    if (space_pad) s.erase(s.find_last_not_of(' ') + 1);
    out.push_back(std::move(s));
  }
  return out;
}

bool File::HasAttribute(const std::string& object, const std::string& attr) const {
  const std::string name = ParentOf(object);
  if (!Exists(name)) return false;
  const htri_t r = H5Aexists_by_name(file_.get(), name.c_str(), attr.c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

Handle File::OpenScalarAttribute(const std::string& object, const std::string& attr, H5T_class_t type_class,
                                 const char* kind, Handle* type, std::string* where) const {
  *where = "attribute '" + attr + "'" + (ParentOf(object) == "/" ? "" : " of " + object);
  Handle a(H5Aopen_by_name(file_.get(), ParentOf(object).c_str(), attr.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) Fail(*where, "cannot open");
  *type = Handle(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  const std::string article = kind[0] == 'i' ? "an " : "a ";
  if (H5Tget_class(type->get()) != type_class) Fail(*where, "is not " + article + kind);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) Fail(*where, std::string("is not a single ") + kind);
  return a;
}

std::optional<std::string> File::ReadStringAttribute(const std::string& object, const std::string& attr) const {
  if (!HasAttribute(object, attr)) return std::nullopt;
  Handle type;
  std::string where;
  const Handle a = OpenScalarAttribute(object, attr, H5T_STRING, "string", &type, &where);
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* p = nullptr;
    if (H5Aread(a.get(), mem.get(), &p) < 0) Fail(where, "cannot read");
    std::string s = p != nullptr ? p : "";
    if (p != nullptr) H5free_memory(p);
    return s;
  }
  const size_t size = H5Tget_size(type.get());
  std::vector<char> raw(size + 1, '\0');
  if (size == 0 || H5Aread(a.get(), type.get(), raw.data()) < 0) Fail(where, "cannot read");
  std::string s(raw.data(), strnlen(raw.data(), size));
  if (H5Tget_strpad(type.get()) == H5T_STR_SPACEPAD) s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

std::optional<int64_t> File::ReadIntAttribute(const std::string& object, const std::string& attr) const {
  if (!HasAttribute(object, attr)) return std::nullopt;
  Handle type;
  std::string where;
  const Handle a = OpenScalarAttribute(object, attr, H5T_INTEGER, "integer", &type, &where);
  int64_t v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0) Fail(where, "cannot read");
  return v;
}

void File::Write(const std::string& dataset, hid_t mem_type, hid_t file_type, const void* data, size_t count,
                 const std::vector<hsize_t>& dims) {
  hsize_t expected = 1;
  for (hsize_t n : dims) expected *= n;
  if (expected != count) {
    throw DatasetError(path_ + ": " + dataset + ": " + std::to_string(count) + " values do not fill shape " +
                       ShapeString(dims));
  }
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!space.valid()) Fail(dataset, "cannot create the dataspace");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  // Every non-empty array is chunked so that HDF5's Fletcher-32 filter can checksum it: a damaged chunk then fails
  // its read instead of loading as other numbers. Large ones are also deflated.
  if (!dims.empty() && count > 0) {
    std::vector<hsize_t> chunk = dims;
    const size_t row_bytes = H5Tget_size(file_type) * static_cast<size_t>(count / dims[0]);
    chunk[0] = std::clamp<hsize_t>(static_cast<hsize_t>(kChunkBytes / std::max<size_t>(row_bytes, 1)), 1, dims[0]);
    if (H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0) Fail(dataset, "cannot chunk");
    if (dims[0] >= kMinRowsToCompress && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
      H5Pset_deflate(dcpl.get(), kDeflateLevel);
    }
    if (H5Zfilter_avail(H5Z_FILTER_FLETCHER32) <= 0 || H5Pset_fletcher32(dcpl.get()) < 0) {
      Fail(dataset, "cannot add the Fletcher-32 checksum filter");
    }
  }
  Handle d(H5Dcreate2(file_.get(), dataset.c_str(), file_type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) Fail(dataset, "cannot create the dataset");
  if (count > 0 && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    Fail(dataset, "cannot write " + ShapeString(dims) + " values");
  }
  if (!d.Close()) Fail(dataset, "cannot finish the dataset");
}

void File::WriteFloat(const std::string& dataset, const std::vector<float>& data, const std::vector<hsize_t>& dims) {
  Write(dataset, H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, data.data(), data.size(), dims);
}
void File::WriteDouble(const std::string& dataset, const std::vector<double>& data,
                       const std::vector<hsize_t>& dims) {
  Write(dataset, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, data.data(), data.size(), dims);
}
void File::WriteInt32(const std::string& dataset, const std::vector<int32_t>& data,
                      const std::vector<hsize_t>& dims) {
  Write(dataset, H5T_NATIVE_INT32, H5T_STD_I32LE, data.data(), data.size(), dims);
}
void File::WriteUInt8(const std::string& dataset, const std::vector<uint8_t>& data,
                      const std::vector<hsize_t>& dims) {
  Write(dataset, H5T_NATIVE_UINT8, H5T_STD_U8LE, data.data(), data.size(), dims);
}

void File::WriteStringAttribute(const std::string& object, const std::string& attr, const std::string& value) {
  const std::string where = "attribute '" + attr + "'";
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate_by_name(file_.get(), ParentOf(object).c_str(), attr.c_str(), type.get(), space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid()) Fail(where, "cannot create");
  const char* p = value.c_str();
  if (H5Awrite(a.get(), type.get(), &p) < 0) Fail(where, "cannot write");
}

void File::WriteIntAttribute(const std::string& object, const std::string& attr, int64_t value) {
  const std::string where = "attribute '" + attr + "'";
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate_by_name(file_.get(), ParentOf(object).c_str(), attr.c_str(), H5T_STD_I64LE, space.get(),
                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid()) Fail(where, "cannot create");
  if (H5Awrite(a.get(), H5T_NATIVE_INT64, &value) < 0) Fail(where, "cannot write");
}

}  // namespace vild::data::h5
