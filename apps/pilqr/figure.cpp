// SPDX-License-Identifier: BSD-3-Clause
#include "figure.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

extern char** environ;

#ifndef PILQR_BINDIR_TO_PYTHON
#define PILQR_BINDIR_TO_PYTHON "../lib/python3/dist-packages"
#endif

namespace pilqr::cli {
namespace {

#if defined(PILQR_PYTHON_EXECUTABLE)  // a build without Python draws nothing, and needs no package
// The pilqr package that belongs to this CLI, found from the CLI's own file (no build-tree path is compiled in):
// BUILD/python next to BUILD/pilqr, or the installed PREFIX/lib/python3/dist-packages from PREFIX/bin. Empty
// when neither holds it (the interpreter's own path may still find an installed one).
std::string packageDirectoryNextToCli() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  for (const char* relative : {"python", PILQR_BINDIR_TO_PYTHON}) {
    const fs::path dir = (exe.parent_path() / relative).lexically_normal();
    if (fs::is_regular_file(dir / "pilqr/__init__.py", ec)) return dir.string();
  }
  return {};
}
#endif

}  // namespace

std::string drawFigure(const std::string& kind, const std::string& csv, const std::string& png) {
#if defined(PILQR_PYTHON_EXECUTABLE)
  // The plotter runs in the build's own Python (Debian's, which has
  // matplotlib) with this CLI's package first on its path.
  std::vector<std::string> env_strings;
  const char* existing = std::getenv("PYTHONPATH");
  const std::string package_dir = packageDirectoryNextToCli();
  if (!package_dir.empty())
    env_strings.push_back(std::string("PYTHONPATH=") + package_dir +
                          (existing && *existing ? std::string(":") + existing : std::string()));
  for (char** e = environ; *e != nullptr; ++e)
    if (package_dir.empty() || std::string(*e).rfind("PYTHONPATH=", 0) != 0) env_strings.emplace_back(*e);
  std::vector<char*> env;
  for (auto& s : env_strings) env.push_back(s.data());
  env.push_back(nullptr);

  std::vector<std::string> arg_strings = {PILQR_PYTHON_EXECUTABLE, "-m", "pilqr.plot", kind, csv, "-o", png};
  std::vector<char*> argv;
  for (auto& s : arg_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  // The plotter names the file it wrote on stdout; the caller reports it.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, PILQR_PYTHON_EXECUTABLE, &actions, nullptr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return std::string("could not start ") + PILQR_PYTHON_EXECUTABLE;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return "lost the plotter process";
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "the plotter failed (its message is above)";
  return {};
#else
  (void)kind;
  (void)csv;
  (void)png;
  return "this build has no Python package (PILQR_BUILD_PYTHON=OFF)";
#endif
}

}  // namespace pilqr::cli
