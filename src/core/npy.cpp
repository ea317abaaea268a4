#include "maskctl/core/npy.hpp"

#include <cstring>
#include <sstream>

#include "maskctl/core/atomic_file.hpp"
#include "maskctl/core/error.hpp"

namespace maskctl {

int64_t NpyArray::size() const {
  int64_t n = 1;
  for (auto s : shape) n *= s;
  return n;
}

namespace {
// Finds the value text after 'key': in the header dict.
std::string dict_value(const std::string& h, const std::string& key, const std::string& name) {
  auto k = h.find("'" + key + "'");
  if (k == std::string::npos) throw Error({name}, "npy header has no '" + key + "' entry");
  auto c = h.find(':', k);
  if (c == std::string::npos) throw Error({name}, "npy header: ':' expected after '" + key + "'");
  return h.substr(c + 1);
}
}  // namespace

NpyArray parse_npy(const std::string& b, const std::string& name, const NpyLimits& limits) {
  if (b.size() < 10 || std::memcmp(b.data(), "\x93NUMPY", 6) != 0)
    throw Error({name}, "not a .npy file (magic \\x93NUMPY expected)");
  int major = static_cast<unsigned char>(b[6]);
  size_t hlen = 0, off = 0;
  if (major == 1) {
    hlen = static_cast<unsigned char>(b[8]) | (static_cast<unsigned char>(b[9]) << 8);
    off = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) throw Error({name}, "truncated .npy header");
    hlen = 0;
    for (int i = 0; i < 4; ++i) hlen |= size_t(static_cast<unsigned char>(b[8 + i])) << (8 * i);
    off = 12;
  } else {
    throw Error({name}, "unsupported .npy version " + std::to_string(major) + " (1, 2 or 3 expected)");
  }
  if (hlen > 65536 || off + hlen > b.size()) throw Error({name}, "truncated or oversized .npy header");
  std::string h = b.substr(off, hlen);
  std::string descr = dict_value(h, "descr", name);
  bool f32 = descr.find("<f4") != std::string::npos && descr.find("<f4") < descr.find(',');
  bool f64 = descr.find("<f8") != std::string::npos && descr.find("<f8") < descr.find(',');
  if (!f32 && !f64)
    throw Error({name, 0, 0, "descr"}, "dtype must be little-endian float32 '<f4' or float64 '<f8'");
  std::string fo = dict_value(h, "fortran_order", name);
  auto fpos = fo.find_first_not_of(' ');
  if (fpos == std::string::npos || fo.compare(fpos, 5, "False") != 0)
    throw Error({name, 0, 0, "fortran_order"}, "Fortran order is not supported (C order expected)");
  std::string sh = dict_value(h, "shape", name);
  auto lp = sh.find('('), rp = sh.find(')');
  if (lp == std::string::npos || rp == std::string::npos || rp < lp)
    throw Error({name, 0, 0, "shape"}, "shape tuple expected");
  NpyArray a;
  std::string inner = sh.substr(lp + 1, rp - lp - 1);
  std::stringstream ss(inner);
  std::string tok;
  int64_t n = 1;
  while (std::getline(ss, tok, ',')) {
    auto p = tok.find_first_not_of(" \t");
    if (p == std::string::npos) continue;
    char* end = nullptr;
    long long v = std::strtoll(tok.c_str() + p, &end, 10);
    if (end == tok.c_str() + p || v < 0)
      throw Error({name, 0, 0, "shape"}, "non-negative integer dimension expected, found '" + tok + "'");
    if (v > 0 && n > limits.max_elements / v)
      throw Error({name, 0, 0, "shape"}, "array has more than the limit of " +
                                             std::to_string(limits.max_elements) + " elements");
    n *= v;
    a.shape.push_back(v);
  }
  if (n > limits.max_elements)
    throw Error({name, 0, 0, "shape"}, "array of " + std::to_string(n) + " elements exceeds limit " +
                                           std::to_string(limits.max_elements));
  size_t esz = f32 ? 4 : 8;
  size_t data_off = off + hlen;
  if (b.size() - data_off < size_t(n) * esz)
    throw Error({name}, "file holds " + std::to_string((b.size() - data_off) / esz) + " elements, shape needs " +
                            std::to_string(n) + " (truncated?)");
  a.data.resize(size_t(n));
  if (f32) {
    // An empty array has no buffer: memcpy with a null pointer is undefined even for 0 bytes.
    if (n > 0) std::memcpy(a.data.data(), b.data() + data_off, size_t(n) * 4);
  } else {
    for (int64_t i = 0; i < n; ++i) {
      double d;
      std::memcpy(&d, b.data() + data_off + size_t(i) * 8, 8);
      a.data[size_t(i)] = static_cast<float>(d);
    }
  }
  return a;
}

NpyArray read_npy(const std::filesystem::path& path, const NpyLimits& limits) {
  return parse_npy(read_text_file(path), path.string(), limits);
}

std::string encode_npy(const std::vector<int64_t>& shape, const float* data) {
  std::string sh = "(";
  int64_t n = 1;
  for (size_t i = 0; i < shape.size(); ++i) {
    sh += std::to_string(shape[i]) + (shape.size() == 1 ? "," : (i + 1 < shape.size() ? ", " : ""));
    n *= shape[i];
  }
  sh += ")";
  std::string h = "{'descr': '<f4', 'fortran_order': False, 'shape': " + sh + ", }";
  size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h += '\n';
  std::string out = "\x93NUMPY";
  out += char(1);
  out += char(0);
  out += char(h.size() & 0xff);
  out += char((h.size() >> 8) & 0xff);
  out += h;
  out.append(reinterpret_cast<const char*>(data), size_t(n) * 4);
  return out;
}

void write_npy(const std::filesystem::path& path, const std::vector<int64_t>& shape, const float* data) {
  std::string bytes = encode_npy(shape, data);
  write_file_atomically(path, [&](std::ostream& o) { o.write(bytes.data(), std::streamsize(bytes.size())); });
}

}  // namespace maskctl
