// For tests that edit a checkpoint through HDF5: the edit no longer matches the checksum in the
// file's first 512 bytes (solver/io/checkpoint.cpp); restamp() writes the one it would have had, so
// that the checks behind it are reached.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

inline void restamp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a of everything after the user block
  for (std::size_t i = 512; i < bytes.size(); ++i) h = (h ^ static_cast<unsigned char>(bytes[i])) * 1099511628211ull;
  char header[512] = {};
  std::snprintf(header, sizeof header, "rbcflow checkpoint v2\nfnv1a64 %016llx bytes %zu\n",
                static_cast<unsigned long long>(h), bytes.size() - 512);
  std::fstream out(file, std::ios::binary | std::ios::in | std::ios::out);
  out.write(header, 512);
}
