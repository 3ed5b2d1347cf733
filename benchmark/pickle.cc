#include "benchmark/pickle.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace mjbench::benchmark::pickle {
namespace {

static_assert(std::endian::native == std::endian::little, "arrays are written as little-endian raw bytes");

// Opcodes (Python's Lib/pickle.py names).
constexpr char kMark = '(';
constexpr char kStop = '.';
constexpr char kNone = 'N';
constexpr char kNewTrue = '\x88';
constexpr char kNewFalse = '\x89';
constexpr char kBinInt = 'J';
constexpr char kBinInt1 = 'K';
constexpr char kBinInt2 = 'M';
constexpr char kLong1 = '\x8a';
constexpr char kBinFloat = 'G';
constexpr char kBinUnicode = 'X';
constexpr char kShortBinBytes = 'C';
constexpr char kBinBytes = 'B';
constexpr char kEmptyList = ']';
constexpr char kAppend = 'a';
constexpr char kAppends = 'e';
constexpr char kEmptyDict = '}';
constexpr char kSetItem = 's';
constexpr char kSetItems = 'u';
constexpr char kEmptyTuple = ')';
constexpr char kTuple = 't';
constexpr char kTuple1 = '\x85';
constexpr char kTuple2 = '\x86';
constexpr char kTuple3 = '\x87';
constexpr char kGlobal = 'c';
constexpr char kReduce = 'R';
constexpr char kBuild = 'b';
constexpr char kNewObj = '\x81';
constexpr char kProto = '\x80';

// CPython's pickler writes APPENDS and SETITEMS in batches of this many items.
constexpr size_t kBatchSize = 1000;

void Put32(uint32_t v, std::string* out) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// An int as CPython writes it (save_long): BININT1, BININT2, BININT, else LONG1 with the shortest
// little-endian two's complement bytes.
void EncodeInteger(__int128 v, std::string* out) {
  if (v >= 0 && v <= 0xff) {
    out->push_back(kBinInt1);
    out->push_back(static_cast<char>(v));
    return;
  }
  if (v >= 0 && v <= 0xffff) {
    out->push_back(kBinInt2);
    out->push_back(static_cast<char>(v & 0xff));
    out->push_back(static_cast<char>(v >> 8));
    return;
  }
  if (v >= INT32_MIN && v <= INT32_MAX) {
    out->push_back(kBinInt);
    Put32(static_cast<uint32_t>(static_cast<int32_t>(v)), out);
    return;
  }
  std::string bytes;
  // Bytes until the rest is all sign and the last byte's top bit is the sign.
  __int128 rest = v;
  do {
    bytes.push_back(static_cast<char>(static_cast<uint8_t>(rest & 0xff)));
    rest >>= 8;  // arithmetic shift
  } while (!((rest == 0 && (bytes.back() & 0x80) == 0) || (rest == -1 && (bytes.back() & 0x80) != 0)));
  out->push_back(kLong1);
  out->push_back(static_cast<char>(bytes.size()));
  out->append(bytes);
}

void EncodeString(const std::string& s, std::string* out) {
  out->push_back(kBinUnicode);
  Put32(static_cast<uint32_t>(s.size()), out);
  out->append(s);
}

void EncodeBytes(const std::string& b, std::string* out) {
  if (b.size() < 256) {
    out->push_back(kShortBinBytes);
    out->push_back(static_cast<char>(b.size()));
  } else {
    out->push_back(kBinBytes);
    Put32(static_cast<uint32_t>(b.size()), out);
  }
  out->append(b);
}

void EncodeGlobal(const std::string& module, const std::string& name, std::string* out) {
  out->push_back(kGlobal);
  out->append(module).push_back('\n');
  out->append(name).push_back('\n');
}

// A tuple of ints (an array's shape, numpy's (0,)).
void EncodeIntTuple(const std::vector<int64_t>& items, std::string* out) {
  if (items.empty()) {
    out->push_back(kEmptyTuple);
    return;
  }
  if (items.size() > 3) out->push_back(kMark);
  for (int64_t i : items) EncodeInteger(i, out);
  static constexpr char kSmall[] = {kTuple1, kTuple2, kTuple3};
  out->push_back(items.size() > 3 ? kTuple : kSmall[items.size() - 1]);
}

// numpy.dtype(type_code, False, True) with its __setstate__ tuple (version 3, byte order, no
// subarray, names or fields, elsize and alignment -1: a plain type, flags 0).
void EncodeDtype(const std::string& dtype, std::string* out) {
  EncodeGlobal("numpy", "dtype", out);
  EncodeString(dtype.substr(1), out);
  out->push_back(kNewFalse);
  out->push_back(kNewTrue);
  out->push_back(kTuple3);
  out->push_back(kReduce);
  out->push_back(kMark);
  EncodeInteger(3, out);
  EncodeString(dtype.substr(0, 1), out);
  for (int i = 0; i < 3; ++i) out->push_back(kNone);
  EncodeInteger(-1, out);
  EncodeInteger(-1, out);
  EncodeInteger(0, out);
  out->push_back(kTuple);
  out->push_back(kBuild);
}

}  // namespace

Value Value::Bool(bool b) {
  Value v;
  v.kind_ = Kind::kBool;
  v.bool_ = b;
  return v;
}
Value Value::Int(int64_t i) {
  Value v;
  v.kind_ = Kind::kInt;
  v.int_ = i;
  return v;
}
Value Value::Unsigned(uint64_t u) {
  Value v;
  v.kind_ = Kind::kUnsigned;
  v.unsigned_ = u;
  return v;
}
Value Value::Float(double d) {
  Value v;
  v.kind_ = Kind::kFloat;
  v.float_ = d;
  return v;
}
Value Value::String(std::string s) {
  Value v;
  v.kind_ = Kind::kString;
  v.text_ = std::move(s);
  return v;
}
Value Value::List(std::vector<Value> items) {
  Value v;
  v.kind_ = Kind::kList;
  v.items_ = std::move(items);
  return v;
}
Value Value::Dict() {
  Value v;
  v.kind_ = Kind::kDict;
  return v;
}
Value Value::Object(std::string module, std::string name, Value state) {
  if (state.kind_ != Kind::kDict) throw std::invalid_argument("an object's state must be a dict");
  Value v;
  v.kind_ = Kind::kObject;
  v.text_ = std::move(module);
  v.name_ = std::move(name);
  v.items_.push_back(std::move(state));
  return v;
}

Value& Value::Set(const std::string& key, Value value) {
  if (kind_ != Kind::kDict) throw std::logic_error("Set on a value that is not a dict");
  for (size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) {
      items_[i] = std::move(value);
      return *this;
    }
  }
  keys_.push_back(key);
  items_.push_back(std::move(value));
  return *this;
}

template <class T>
Value Value::ArrayOf(const std::vector<T>& values, const std::vector<int64_t>& shape, const char* dtype) {
  int64_t count = 1;
  for (int64_t d : shape) {
    if (d < 0) throw std::invalid_argument("array dimension " + std::to_string(d) + " is negative");
    count *= d;
  }
  if (static_cast<size_t>(count) != values.size()) {
    throw std::invalid_argument(std::to_string(values.size()) + " values for an array of " + std::to_string(count));
  }
  Value v;
  v.kind_ = Kind::kArray;
  v.text_ = dtype;
  v.shape_ = shape;
  v.bytes_.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(v.bytes_.data(), values.data(), v.bytes_.size());
  return v;
}

Value Value::Array(const std::vector<double>& values, const std::vector<int64_t>& shape) {
  return ArrayOf(values, shape, "<f8");
}
Value Value::Array(const std::vector<float>& values, const std::vector<int64_t>& shape) {
  return ArrayOf(values, shape, "<f4");
}
Value Value::Array(const std::vector<int32_t>& values, const std::vector<int64_t>& shape) {
  return ArrayOf(values, shape, "<i4");
}
Value Value::Array(const std::vector<uint8_t>& values, const std::vector<int64_t>& shape) {
  return ArrayOf(values, shape, "|u1");
}

void Encode(const Value& value, std::string* out) {
  using Kind = Value::Kind;
  switch (value.kind_) {
    case Kind::kNone:
      out->push_back(kNone);
      return;
    case Kind::kBool:
      out->push_back(value.bool_ ? kNewTrue : kNewFalse);
      return;
    case Kind::kInt:
      EncodeInteger(value.int_, out);
      return;
    case Kind::kUnsigned:
      EncodeInteger(value.unsigned_, out);
      return;
    case Kind::kFloat: {
      out->push_back(kBinFloat);
      const uint64_t bits = std::bit_cast<uint64_t>(value.float_);
      for (int i = 7; i >= 0; --i) out->push_back(static_cast<char>((bits >> (8 * i)) & 0xff));  // big-endian
      return;
    }
    case Kind::kString:
      EncodeString(value.text_, out);
      return;
    case Kind::kList:
    case Kind::kDict: {
      const bool dict = value.kind_ == Kind::kDict;
      out->push_back(dict ? kEmptyDict : kEmptyList);
      // One item: APPEND / SETITEM; more: batches of MARK ... APPENDS / SETITEMS (a last batch of
      // one item too), as _pickle.c's batch_list_exact and batch_dict_exact write them.
      const size_t n = value.items_.size();
      const auto item = [&](size_t i) {
        if (dict) EncodeString(value.keys_[i], out);
        Encode(value.items_[i], out);
      };
      if (n == 1) {
        item(0);
        out->push_back(dict ? kSetItem : kAppend);
        return;
      }
      for (size_t from = 0; from < n; from += kBatchSize) {
        out->push_back(kMark);
        for (size_t i = from; i < std::min(n, from + kBatchSize); ++i) item(i);
        out->push_back(dict ? kSetItems : kAppends);
      }
      return;
    }
    case Kind::kArray:
      // numpy's ndarray.__reduce__: _reconstruct(ndarray, (0,), b'b'), then __setstate__ with
      // (version 1, shape, dtype, Fortran order False, raw data).
      EncodeGlobal("numpy.core.multiarray", "_reconstruct", out);
      EncodeGlobal("numpy", "ndarray", out);
      EncodeIntTuple({0}, out);
      EncodeBytes("b", out);
      out->push_back(kTuple3);
      out->push_back(kReduce);
      out->push_back(kMark);
      EncodeInteger(1, out);
      EncodeIntTuple(value.shape_, out);
      EncodeDtype(value.text_, out);
      out->push_back(kNewFalse);
      EncodeBytes(value.bytes_, out);
      out->push_back(kTuple);
      out->push_back(kBuild);
      return;
    case Kind::kObject:
      EncodeGlobal(value.text_, value.name_, out);
      out->push_back(kEmptyTuple);
      out->push_back(kNewObj);
      Encode(value.items_[0], out);
      out->push_back(kBuild);
      return;
  }
}

std::string Dumps(const Value& value) {
  std::string out = {kProto, '\x03'};
  Encode(value, &out);
  out.push_back(kStop);
  return out;
}

}  // namespace mjbench::benchmark::pickle
