#pragma once
/// \file
/// Binary archives of simulation state, for checkpoints.
///
/// A class makes its state archivable with one member template that names its members in order,
/// used for writing and for reading alike, so the two can never disagree:
///
///     template <class Archive>
///     void visit_state(Archive& archive) { archive(positions_, clock_, counts_); }
///
/// The archive knows arithmetic and enumeration values, `std::string`, `std::optional`,
/// `std::vector`, `std::array`, built-in arrays, `std::complex`, Eigen matrices, `Random`, empty classes (nothing to store) and
/// classes with `visit_state`. Values are stored as their bytes: a checkpoint is read back on a
/// machine of the same byte order and floating-point format, which the file header checks.
/// Members are written one by one, never as whole structs, so no padding byte reaches the file
/// and equal states give identical bytes.

#include <array>
#include <complex>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "granlayer/core/error.hpp"
#include "granlayer/core/random.hpp"

namespace granlayer {

namespace detail {

template <class T>
struct is_std_vector : std::false_type {};
template <class T, class A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};

template <class T>
struct is_std_array : std::false_type {};
template <class T, std::size_t N>
struct is_std_array<std::array<T, N>> : std::true_type {};

template <class T>
struct is_std_optional : std::false_type {};
template <class T>
struct is_std_optional<std::optional<T>> : std::true_type {};

template <class T>
struct is_std_complex : std::false_type {};
template <class T>
struct is_std_complex<std::complex<T>> : std::true_type {};

template <class T>
inline constexpr bool is_eigen_plain = std::is_base_of_v<Eigen::PlainObjectBase<T>, T>;

template <class T>
inline constexpr bool is_raw_value = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

}  // namespace detail

/// Collects a state's bytes (see the file comment).
class StateWriter {
 public:
  static constexpr bool reading = false;

  template <class... T>
  StateWriter& operator()(const T&... values) {
    (put(values), ...);
    return *this;
  }

  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  void raw(const void* data, std::size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }
  void count(std::size_t n) {
    const auto value = static_cast<std::uint64_t>(n);
    raw(&value, sizeof value);
  }

  template <class T>
  void put(const T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      const std::uint8_t byte = value ? 1 : 0;
      raw(&byte, 1);
    } else if constexpr (detail::is_raw_value<T>) {
      raw(&value, sizeof value);
    } else if constexpr (std::is_enum_v<T>) {
      put(static_cast<std::underlying_type_t<T>>(value));
    } else if constexpr (std::is_same_v<T, std::string>) {
      count(value.size());
      raw(value.data(), value.size());
    } else if constexpr (detail::is_std_complex<T>::value) {
      put(value.real());
      put(value.imag());
    } else if constexpr (detail::is_std_optional<T>::value) {
      put(value.has_value());
      if (value) put(*value);
    } else if constexpr (detail::is_std_vector<T>::value) {
      count(value.size());
      using U = typename T::value_type;
      if constexpr (detail::is_raw_value<U>) {
        raw(value.data(), value.size() * sizeof(U));
      } else {
        for (const U& item : value) put(item);
      }
    } else if constexpr (detail::is_std_array<T>::value || std::is_array_v<T>) {
      for (const auto& item : value) put(item);
    } else if constexpr (detail::is_eigen_plain<T>) {
      count(std::size_t(value.rows()));
      count(std::size_t(value.cols()));
      raw(value.data(), std::size_t(value.size()) * sizeof(typename T::Scalar));
    } else if constexpr (std::is_same_v<T, Random>) {
      put(value.state());
    } else if constexpr (requires(T& t) { t.visit_state(*this); }) {
      // visit_state serves reading too, hence not const; writing changes nothing.
      const_cast<T&>(value).visit_state(*this);
    } else {
      static_assert(std::is_empty_v<T>, "StateWriter: give this type a visit_state member");
    }
  }

  std::string bytes_;
};

/// Reads a state written by StateWriter, checking every length against what is left. A
/// truncated or inconsistent state throws RuntimeError.
class StateReader {
 public:
  static constexpr bool reading = true;

  explicit StateReader(std::string_view bytes) : bytes_(bytes) {}

  template <class... T>
  StateReader& operator()(T&... values) {
    (get(values), ...);
    return *this;
  }

  /// Throws unless every byte was read: a state longer than its reader expects was written by
  /// another program or another version.
  void expect_end() const {
    if (position_ != bytes_.size()) {
      fail(std::to_string(bytes_.size() - position_) + " bytes are left over");
    }
  }

 private:
  [[noreturn]] static void fail(const std::string& why) {
    throw RuntimeError("granlayer: the checkpoint's state does not fit what reads it (written by "
                       "another version of the program?): " + why);
  }
  void raw(void* data, std::size_t size) {
    if (size > bytes_.size() - position_) fail("it ends early");
    // An empty matrix has no storage: memcpy must not be handed its null pointer, even for 0.
    if (size > 0) std::memcpy(data, bytes_.data() + position_, size);
    position_ += size;
  }
  // A count read back is checked against the bytes left, so a damaged one cannot make a vector
  // allocate without bound.
  std::size_t count(std::size_t smallest_item) {
    std::uint64_t value = 0;
    raw(&value, sizeof value);
    if (smallest_item > 0 && value > (bytes_.size() - position_) / smallest_item) {
      fail("a length of " + std::to_string(value) + " exceeds what is left");
    }
    return std::size_t(value);
  }

  template <class T>
  void get(T& value) {
    if constexpr (std::is_same_v<T, bool>) {
      std::uint8_t byte = 0;
      raw(&byte, 1);
      if (byte > 1) fail("a flag is neither 0 nor 1");
      value = byte == 1;
    } else if constexpr (detail::is_raw_value<T>) {
      raw(&value, sizeof value);
    } else if constexpr (std::is_enum_v<T>) {
      std::underlying_type_t<T> underlying{};
      get(underlying);
      value = static_cast<T>(underlying);
    } else if constexpr (std::is_same_v<T, std::string>) {
      value.resize(count(1));
      raw(value.data(), value.size());
    } else if constexpr (detail::is_std_complex<T>::value) {
      typename T::value_type real{}, imag{};
      get(real);
      get(imag);
      value = T(real, imag);
    } else if constexpr (detail::is_std_optional<T>::value) {
      bool present = false;
      get(present);
      if (present) {
        typename T::value_type inner{};
        get(inner);
        value = std::move(inner);
      } else {
        value.reset();
      }
    } else if constexpr (detail::is_std_vector<T>::value) {
      using U = typename T::value_type;
      if constexpr (detail::is_raw_value<U>) {
        value.resize(count(sizeof(U)));
        raw(value.data(), value.size() * sizeof(U));
      } else {
        value.resize(count(1));
        for (U& item : value) get(item);
      }
    } else if constexpr (detail::is_std_array<T>::value || std::is_array_v<T>) {
      for (auto& item : value) get(item);
    } else if constexpr (detail::is_eigen_plain<T>) {
      const std::size_t rows = count(0);
      const std::size_t cols = count(0);
      using Scalar = typename T::Scalar;
      if ((T::RowsAtCompileTime != Eigen::Dynamic && rows != std::size_t(T::RowsAtCompileTime)) ||
          (T::ColsAtCompileTime != Eigen::Dynamic && cols != std::size_t(T::ColsAtCompileTime))) {
        fail("a matrix has the wrong shape");
      }
      if (rows != 0 && cols > (bytes_.size() - position_) / (rows * sizeof(Scalar))) {
        fail("a matrix is larger than what is left");
      }
      value.resize(Eigen::Index(rows), Eigen::Index(cols));
      raw(value.data(), rows * cols * sizeof(Scalar));
    } else if constexpr (std::is_same_v<T, Random>) {
      std::string text;
      get(text);
      value.set_state(text);
    } else if constexpr (requires(T& t) { t.visit_state(*this); }) {
      value.visit_state(*this);
    } else {
      static_assert(std::is_empty_v<T>, "StateReader: give this type a visit_state member");
    }
  }

  std::string_view bytes_;
  std::size_t position_ = 0;
};

}  // namespace granlayer
