#pragma once
// Checks an output path before the work starts, so a long solve does not end
// in "cannot write" (exit 3) after minutes. The write itself still reports
// what goes wrong later (a full disk).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "pilqr/io/io_error.hpp"

namespace pilqr::cli {

inline void requireWritableLocation(const std::string& path) {
  if (path.empty() || path == "-") return;
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(path, error)) throw IoError(path, "is a directory");
  const fs::path parent = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
  if (!fs::is_directory(parent, error)) throw IoError(path, "no such directory '" + parent.string() + "'");
  if (::access(parent.c_str(), W_OK) != 0) throw IoError(path, std::strerror(errno));
}

}  // namespace pilqr::cli
