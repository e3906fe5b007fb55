// SPDX-License-Identifier: BSD-3-Clause
#pragma once
// Ctrl-C during a C++ solve: the solvers ask this hook where they check
// their deadline. Two paths, because Python runs its signal handlers only on
// the main thread and only when something polls them:
//  - while a SignalStop made on Python's main thread is alive (and SIGINT's
//    Python handler is the default one), a C handler chained in front of
//    Python's counts SIGINTs, so any solving thread sees Ctrl-C at once,
//    however long the main thread goes without polling;
//  - on the main thread it also polls Python's handlers (at most once a
//    millisecond, taking the GIL), so a handler that raises stops the solve too.
#include <pybind11/pybind11.h>

#include <atomic>
#include <thread>

#include "pilqr/solver/deadline.hpp"

namespace pilqr::python {

class SignalStop final : public StopRequest {
 public:
  // With the GIL held.
  SignalStop();
  ~SignalStop() override;
  SignalStop(const SignalStop&) = delete;
  SignalStop& operator=(const SignalStop&) = delete;

  bool stopRequested() noexcept override;
  // Ctrl-C (or a handler's KeyboardInterrupt) ended the solve early.
  bool interrupted() const { return stopped_.load(std::memory_order_relaxed); }
  // With the GIL held, after the solve: the KeyboardInterrupt that Python's
  // own handler still holds for a Ctrl-C the solve answered is dropped (the
  // caller raises pilqr.Interrupted instead); an exception other than
  // KeyboardInterrupt that a handler raised is raised again (py::error_already_set).
  void rethrowOther();

 private:
  bool pollPython() noexcept;

  std::thread::id main_;
  bool counting_ = false;     // the chained SIGINT counter is installed for this stop
  unsigned sigints_at_start_ = 0;
  std::atomic<bool> stopped_{false};
  double last_poll_ = 0.0;
  PyObject *type_ = nullptr, *value_ = nullptr, *traceback_ = nullptr;  // a handler's other exception
};

}  // namespace pilqr::python
