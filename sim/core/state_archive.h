// StateArchive: the state a run carries from one step to the next, written to bytes and
// read back from them (a checkpoint, from which a run resumes with the same bits as if it
// had not stopped). One function per class lists its fields for both directions, so what
// is read is what was written.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "sim/core/types.h"

namespace drape {

class StateArchive {
 public:
  /// An archive that records what io() is given.
  static StateArchive writer() { return StateArchive(std::string(), false); }
  /// An archive that sets what io() is given from `bytes`, as a writer() recorded it.
  static StateArchive reader(std::string bytes) { return StateArchive(std::move(bytes), true); }

  bool loading() const { return loading_; }
  /// The bytes recorded so far (writer()).
  const std::string& bytes() const { return bytes_; }
  /// Whether a reader() has read every byte.
  bool finished() const { return at_ == bytes_.size(); }

  /// A value of a trivially copyable type (numbers, flags, enums, fixed-size records).
  template <class T, std::enable_if_t<std::is_trivially_copyable_v<T>, int> = 0>
  void io(const char* name, T& value) {
    field(name, sizeof(T), 1);
    raw(&value, sizeof(T));
  }
  /// A vector of trivially copyable elements; a reader resizes it.
  template <class T, std::enable_if_t<std::is_trivially_copyable_v<T>, int> = 0>
  void io(const char* name, std::vector<T>& values) {
    const std::uint64_t n = field(name, sizeof(T), values.size());
    if (loading_) values.resize(static_cast<std::size_t>(n));
    raw(values.data(), sizeof(T) * static_cast<std::size_t>(n));
  }
  /// Text (a name, a document).
  void io(const char* name, std::string& text) {
    std::vector<char> chars(text.begin(), text.end());
    io(name, chars);
    if (loading_) text.assign(chars.begin(), chars.end());
  }
  /// A dense Eigen matrix of Real (Matrix3X, VectorX, Vec3, Mat3); a reader resizes a
  /// dynamic one and checks a fixed one's shape.
  template <int R, int C, int O, int MR, int MC>
  void io(const char* name, Eigen::Matrix<Real, R, C, O, MR, MC>& m) {
    std::uint64_t rows = static_cast<std::uint64_t>(m.rows()), cols = static_cast<std::uint64_t>(m.cols());
    io((std::string(name) + ".rows").c_str(), rows);
    io((std::string(name) + ".cols").c_str(), cols);
    if (loading_) {
      if ((R != Eigen::Dynamic && rows != static_cast<std::uint64_t>(R)) ||
          (C != Eigen::Dynamic && cols != static_cast<std::uint64_t>(C)))
        fail(name, "a matrix of another shape");
      m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    }
    const std::uint64_t n = field(name, sizeof(Real), static_cast<std::uint64_t>(m.size()));
    if (n != rows * cols) fail(name, "a matrix whose size does not match its shape");
    raw(m.data(), sizeof(Real) * static_cast<std::size_t>(n));
  }
  /// A vector of fixed-size Eigen matrices (3 x 3 blocks).
  template <int R, int C>
  void io(const char* name, std::vector<Eigen::Matrix<Real, R, C>>& values) {
    const std::uint64_t n = field(name, sizeof(Real) * R * C, values.size());
    if (loading_) values.resize(static_cast<std::size_t>(n));
    for (auto& v : values) raw(v.data(), sizeof(Real) * R * C);
  }

 private:
  StateArchive(std::string bytes, bool loading) : bytes_(std::move(bytes)), loading_(loading) {}

  // a field's header: its name, element size and count; a reader checks the name and the
  // element size and returns the count it finds
  std::uint64_t field(const char* name, std::size_t element, std::uint64_t count) {
    std::uint64_t len = std::strlen(name);
    std::uint64_t size = element;
    if (!loading_) {
      raw(&len, sizeof len);
      bytes_.append(name, static_cast<std::size_t>(len));
      raw(&size, sizeof size);
      raw(&count, sizeof count);
      return count;
    }
    std::uint64_t found = 0;
    raw(&found, sizeof found);
    if (found > 256 || at_ + found > bytes_.size()) fail(name, "a damaged field name");
    const std::string got = bytes_.substr(at_, static_cast<std::size_t>(found));
    at_ += static_cast<std::size_t>(found);
    if (got != name) fail(name, "the field '" + got + "'");
    raw(&size, sizeof size);
    if (size != element) fail(name, "elements of " + std::to_string(size) + " bytes");
    raw(&count, sizeof count);
    if (count > (bytes_.size() - at_) / std::max<std::uint64_t>(1, element)) fail(name, "more values than the file holds");
    return count;
  }
  void raw(void* data, std::size_t n) {
    if (!loading_) {
      bytes_.append(static_cast<const char*>(data), n);
      return;
    }
    if (n > bytes_.size() - at_) throw std::runtime_error("checkpoint: the state ends early");
    if (n > 0) std::memcpy(data, bytes_.data() + at_, n);
    at_ += n;
  }
  [[noreturn]] static void fail(const char* name, const std::string& found) {
    throw std::runtime_error(std::string("checkpoint: expected the field '") + name + "', found " + found);
  }

  std::string bytes_;
  std::size_t at_ = 0;
  bool loading_;
};

}  // namespace drape
