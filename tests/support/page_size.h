// The page size of an SQLite file, from its header (bytes 16-17, big-endian; 1 means 65536):
// the tests that count or overwrite pages use the file's, not SQLite's default of 4096.
#pragma once

#include <cstddef>
#include <fstream>
#include <stdexcept>
#include <string>

namespace unisat::test {

inline std::size_t sqlite_page_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char h[18] = {};
  if (!f.read(h, sizeof h)) throw std::runtime_error(path + ": shorter than an SQLite header");
  const std::size_t v = static_cast<std::size_t>(static_cast<unsigned char>(h[16])) << 8 | static_cast<unsigned char>(h[17]);
  return v == 1 ? 65536 : v;
}

}  // namespace unisat::test
