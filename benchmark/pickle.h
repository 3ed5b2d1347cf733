// Python pickles written from C++, for files that Python programs read with pickle.load (the
// RLBench export, benchmark/rlbench_export.h): a small value tree (None, bools, ints, floats, str,
// lists, dicts with string keys, numpy arrays, instances of Python classes) and its encoding.
//
// The encoding is pickle protocol 3: protocol 2's opcodes plus BINBYTES, which Python 3 uses for
// bytes (protocol 2 writes them as a call to _codecs.encode on latin-1 text). Every Python 3 reads
// it. Each value is written with the opcodes CPython's pickler chooses for it, without the memo
// (nothing is shared), so a value's bytes equal pickletools.optimize(pickle.dumps(value, 3)):
//   - a numpy array as numpy's own ndarray.__reduce__ gives it: numpy.core.multiarray._reconstruct
//     (ndarray, (0,), b'b'), then BUILD with (1, shape, numpy.dtype(...) with its state, False,
//     the raw little-endian bytes);
//   - an instance as copyreg's protocol-2 form: its class as a GLOBAL, NEWOBJ with no arguments,
//     BUILD with its __dict__ (so loading calls cls.__new__ and sets the attributes, never __init__).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mjbench::benchmark::pickle {

class Value {
 public:
  enum class Kind { kNone, kBool, kInt, kUnsigned, kFloat, kString, kList, kDict, kArray, kObject };

  Value() = default;  // None
  static Value Bool(bool b);
  static Value Int(int64_t i);
  static Value Unsigned(uint64_t u);  // a Python int up to 2^64-1 (seeds)
  static Value Float(double d);
  static Value String(std::string s);  // str (UTF-8)
  static Value List(std::vector<Value> items);
  static Value Dict();  // empty; fill with Set
  // A numpy array of float64 ("f8"), float32 ("f4"), int32 ("i4") or uint8 ("u1") with `shape`,
  // from its C-order elements; throws std::invalid_argument when the count does not fill it.
  static Value Array(const std::vector<double>& values, const std::vector<int64_t>& shape);
  static Value Array(const std::vector<float>& values, const std::vector<int64_t>& shape);
  static Value Array(const std::vector<int32_t>& values, const std::vector<int64_t>& shape);
  static Value Array(const std::vector<uint8_t>& values, const std::vector<int64_t>& shape);
  // An instance of module.name whose __dict__ is `state` (a Dict).
  static Value Object(std::string module, std::string name, Value state);

  // A dict's entry (appended in order; a key set twice keeps its first place and the last value).
  Value& Set(const std::string& key, Value value);

  Kind kind() const { return kind_; }

 private:
  friend void Encode(const Value& value, std::string* out);
  template <class T>
  static Value ArrayOf(const std::vector<T>& values, const std::vector<int64_t>& shape, const char* dtype);

  Kind kind_ = Kind::kNone;
  bool bool_ = false;
  int64_t int_ = 0;
  uint64_t unsigned_ = 0;
  double float_ = 0;
  std::string text_;   // str; an array's dtype ("<f8", "|u1"); an object's module
  std::string name_;   // an object's class name
  std::string bytes_;  // an array's raw data
  std::vector<int64_t> shape_;
  std::vector<std::string> keys_;  // a dict's keys, in order
  std::vector<Value> items_;       // a list's items, a dict's values, an object's state (one Dict)
};

// The value's opcodes, without the PROTO header and the STOP.
void Encode(const Value& value, std::string* out);
// A whole pickle: PROTO 3, the value, STOP.
std::string Dumps(const Value& value);

}  // namespace mjbench::benchmark::pickle
