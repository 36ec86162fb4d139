#pragma once
// Settable configuration fields (key, parser, printer) and the per-method option blocks built from them: a method
// file declares its `<method>.*` keys here, and the config layer sets, prints and validates them without knowing
// the method.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vild::config {

// One settable field: its name, a parser from text and a printer.
struct Field {
  std::string name;
  std::function<void(const std::string&)> set;  // throws std::invalid_argument naming the field and the text
  std::function<std::string()> get;
};

Field Bind(const std::string& name, double& v);
Field Bind(const std::string& name, bool& v);
Field Bind(const std::string& name, std::string& v);
Field Bind(const std::string& name, std::vector<int64_t>& v);  // "[100, 100]"
Field BindInt(const std::string& name, int64_t& v);  // integers, also written as 1e6
Field BindInt(const std::string& name, int& v);

// A method's own keys (names without the "<method>." prefix) and their check.
class MethodOptions {
 public:
  virtual ~MethodOptions() = default;
  virtual std::vector<Field> Fields() = 0;
  virtual void Validate() const = 0;  // throws std::invalid_argument naming "<method>.<key>" and the value
  virtual std::unique_ptr<MethodOptions> Clone() const = 0;
};

// A value-semantics holder (copies deep-copy), so run configs copy as plain structs.
class OptionsPtr {
 public:
  OptionsPtr() = default;
  OptionsPtr(std::unique_ptr<MethodOptions> p) : p_(std::move(p)) {}  // NOLINT: implicit by design
  OptionsPtr(const OptionsPtr& o) : p_(o.p_ ? o.p_->Clone() : nullptr) {}
  OptionsPtr& operator=(const OptionsPtr& o) {
    p_ = o.p_ ? o.p_->Clone() : nullptr;
    return *this;
  }
  OptionsPtr(OptionsPtr&&) = default;
  OptionsPtr& operator=(OptionsPtr&&) = default;
  explicit operator bool() const { return p_ != nullptr; }
  MethodOptions* operator->() const { return p_.get(); }
  // The block as the method's own type (the method that made it knows it).
  template <typename T>
  const T& as() const {
    return dynamic_cast<const T&>(*p_);
  }

 private:
  std::unique_ptr<MethodOptions> p_;
};

// A MethodOptions for a plain struct T with `std::vector<Field> Fields()` and `void Validate() const`.
template <typename T>
class OptionsOf final : public MethodOptions, public T {
 public:
  std::vector<Field> Fields() override { return T::Fields(); }
  void Validate() const override { T::Validate(); }
  std::unique_ptr<MethodOptions> Clone() const override { return std::make_unique<OptionsOf<T>>(*this); }
};

}  // namespace vild::config
