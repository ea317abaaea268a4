#include "maskctl/core/npy.hpp"

#include <algorithm>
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
  // The dtype string, '<f4' say: byte order, kind, size. numpy writes '<' on little-endian machines
  // and '>' for arrays it was handed big-endian; '=' (native) does not reach files but is read as '<'.
  const std::string dv = dict_value(h, "descr", name);
  const auto q0 = dv.find_first_of("'\""), q1 = q0 == std::string::npos ? q0 : dv.find(dv[q0], q0 + 1);
  const std::string dtype = q1 == std::string::npos ? std::string() : dv.substr(q0 + 1, q1 - q0 - 1);
  const bool f32 = dtype.size() == 3 && dtype.substr(1) == "f4", f64 = dtype.size() == 3 && dtype.substr(1) == "f8";
  if ((!f32 && !f64) || (dtype[0] != '<' && dtype[0] != '>' && dtype[0] != '='))
    throw Error({name, 0, 0, "descr"}, "dtype must be float32 or float64 ('<f4', '<f8', '>f4', '>f8'), found '" + dtype + "'");
  const bool big_endian = dtype[0] == '>';
  std::string fo = dict_value(h, "fortran_order", name);
  auto fpos = fo.find_first_not_of(' ');
  const bool fortran = fpos != std::string::npos && fo.compare(fpos, 4, "True") == 0;
  if (!fortran && (fpos == std::string::npos || fo.compare(fpos, 5, "False") != 0))
    throw Error({name, 0, 0, "fortran_order"}, "True or False expected");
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
  auto element = [&](int64_t i) {
    unsigned char bytes[8];
    std::memcpy(bytes, b.data() + data_off + size_t(i) * esz, esz);
    if (big_endian) std::reverse(bytes, bytes + esz);
    if (f32) {
      float f;
      std::memcpy(&f, bytes, 4);
      return f;
    }
    double d;
    std::memcpy(&d, bytes, 8);
    return static_cast<float>(d);
  };
  if (!fortran) {
    if (f32 && !big_endian) {
      // An empty array has no buffer: memcpy with a null pointer is undefined even for 0 bytes.
      if (n > 0) std::memcpy(a.data.data(), b.data() + data_off, size_t(n) * 4);
    } else {
      for (int64_t i = 0; i < n; ++i) a.data[size_t(i)] = element(i);
    }
    return a;
  }
  // Fortran order (numpy writes it for a transposed array): the first index runs fastest. Walk
  // the C-order indices and read each from its column-major offset.
  std::vector<int64_t> index(a.shape.size(), 0), stride(a.shape.size(), 1);
  for (size_t d = 1; d < a.shape.size(); ++d) stride[d] = stride[d - 1] * a.shape[d - 1];
  for (int64_t i = 0; i < n; ++i) {
    int64_t offset = 0;
    for (size_t d = 0; d < index.size(); ++d) offset += index[d] * stride[d];
    a.data[size_t(i)] = element(offset);
    for (size_t d = index.size(); d-- > 0;) {
      if (++index[d] < a.shape[d]) break;
      index[d] = 0;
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
