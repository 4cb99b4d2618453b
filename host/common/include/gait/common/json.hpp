#pragma once
/// \file
/// A small streaming JSON writer for the command line's machine-readable output: objects, arrays, strings,
/// numbers, booleans and null, pretty-printed. Numbers are written in the shortest form that reads back
/// to the same double (std::to_chars), so a consumer sees exactly the values gaitc computed, unless the
/// writer is given a number of significant digits (a report read by people); a non-finite number, which
/// JSON cannot spell, is written as null. The writer does not validate call order beyond
/// what it needs to place commas: a key outside an object, or an unbalanced end, is a programming error.

#include <array>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace gait {

class JsonWriter {
 public:
  /// How a container is laid out: one member per line, or all on the line it starts on (short arrays of
  /// numbers read better that way). Everything inside an inline container is inline too.
  enum class Layout { kBlock, kInline };

  /// \param[in] indent_spaces spaces per nesting level of block containers.
  /// \param[in] significant_digits numbers rounded to this many significant digits (printf's "%.*g");
  ///            0: the shortest form that reads back exactly.
  explicit JsonWriter(int indent_spaces = 2, int significant_digits = 0)
      : indent_spaces_(indent_spaces), significant_digits_(significant_digits) {}

  JsonWriter& begin_object(Layout layout = Layout::kBlock) { return open('{', layout); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array(Layout layout = Layout::kBlock) { return open('[', layout); }
  JsonWriter& end_array() { return close(']'); }

  /// The name of the next member of the enclosing object.
  JsonWriter& key(std::string_view name) {
    assert(!stack_.empty() && stack_.back().is_object && !after_key_);
    separate();
    write_string(name);
    out_ += ": ";
    after_key_ = true;
    return *this;
  }

  JsonWriter& value(std::string_view text) {
    separate();
    write_string(text);
    return *this;
  }
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(bool flag) {
    separate();
    out_ += flag ? "true" : "false";
    return *this;
  }
  JsonWriter& value(double number) {
    separate();
    if (!std::isfinite(number)) {
      out_ += "null";
      return *this;
    }
    // 32 characters hold any double's shortest round-trip form, and "%.17g".
    std::array<char, 32> buffer{};
    if (significant_digits_ > 0) {
      std::snprintf(buffer.data(), buffer.size(), "%.*g", significant_digits_, number);
      out_ += buffer.data();
      return *this;
    }
    const std::to_chars_result written = std::to_chars(buffer.data(), buffer.data() + buffer.size(), number);
    out_.append(buffer.data(), written.ptr);
    return *this;
  }
  JsonWriter& value(int number) { return value(static_cast<long long>(number)); }
  JsonWriter& value(long long number) {
    separate();
    out_ += std::to_string(number);
    return *this;
  }
  JsonWriter& null() {
    separate();
    out_ += "null";
    return *this;
  }

  /// `"name": value`, the common case.
  template <typename T> JsonWriter& member(std::string_view name, const T& v) { return key(name).value(v); }

  /// The document so far, with a final line break once every container is closed.
  std::string str() const { return stack_.empty() && !out_.empty() ? out_ + "\n" : out_; }

 private:
  struct Level {
    bool is_object;
    bool is_inline;
    std::size_t members = 0;
  };

  JsonWriter& open(char bracket, Layout layout) {
    separate();
    const bool is_inline = layout == Layout::kInline || (!stack_.empty() && stack_.back().is_inline);
    stack_.push_back(Level{bracket == '{', is_inline});
    out_ += bracket;
    return *this;
  }

  JsonWriter& close(char bracket) {
    assert(!stack_.empty() && stack_.back().is_object == (bracket == '}') && !after_key_);
    const Level level = stack_.back();
    stack_.pop_back();
    if (level.members > 0 && !level.is_inline) new_line();
    out_ += bracket;
    return *this;
  }

  // Before a value, a key or a container: the comma and line break (or space) that precede it. A value
  // right after its key goes on the key's line.
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (stack_.empty()) return;
    Level& level = stack_.back();
    if (level.members > 0) out_ += level.is_inline ? ", " : ",";
    if (!level.is_inline) new_line();
    ++level.members;
  }

  void new_line() {
    out_ += '\n';
    out_.append(stack_.size() * static_cast<std::size_t>(indent_spaces_), ' ');
  }

  void write_string(std::string_view text) {
    out_ += '"';
    for (const char c : text) {
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            // Other control characters have no short escape.
            std::array<char, 8> escaped{};
            std::snprintf(escaped.data(), escaped.size(), "\\u%04x", static_cast<unsigned>(c));
            out_ += escaped.data();
          } else {
            out_ += c;  // UTF-8 passes through
          }
      }
    }
    out_ += '"';
  }

  int indent_spaces_;
  int significant_digits_;
  std::vector<Level> stack_;
  bool after_key_ = false;
  std::string out_;
};

}  // namespace gait
