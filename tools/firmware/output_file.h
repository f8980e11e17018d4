// The firmware tools' output files (momenta-firmware-inputs, momenta-firmware-budget) are never
// half-written: each is written to PATH.tmp and renamed onto PATH once complete. Host tools.
#pragma once

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

namespace momenta::firmware_tools {

// PATH.tmp opened for writing, or nullptr with the reason in `error`.
inline std::FILE* open_output(const std::string& tmp, std::string& error) {
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) error = "cannot write '" + tmp + "': " + std::strerror(errno);
  return f;
}

// Closes f (written to tmp) and renames tmp onto path; on a write, close or rename failure
// tmp is removed and false returned with the reason in `error`.
inline bool commit_output(std::FILE* f, const std::string& tmp, const std::string& path, std::string& error) {
  const bool write_ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !write_ok) {
    std::remove(tmp.c_str());
    error = "writing '" + tmp + "' failed";
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace momenta::firmware_tools
