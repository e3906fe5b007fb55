// SPDX-License-Identifier: BSD-3-Clause
#include "signal_stop.hpp"

#include <signal.h>

#include <mutex>

namespace pilqr::python {

namespace py = pybind11;

namespace {

// SIGINTs seen while a counter is installed (lock-free: async-signal-safe).
std::atomic<unsigned> sigint_count{0};
std::mutex counter_mutex;
int counter_users = 0;             // live SignalStops that installed it (nested or concurrent solves)
struct sigaction chained_handler;  // Python's, called after counting

extern "C" void countSigint(int signal_number, siginfo_t* info, void* context) {
  sigint_count.fetch_add(1, std::memory_order_relaxed);
  if (chained_handler.sa_flags & SA_SIGINFO) {
    if (chained_handler.sa_sigaction) chained_handler.sa_sigaction(signal_number, info, context);
  } else if (chained_handler.sa_handler != SIG_DFL && chained_handler.sa_handler != SIG_IGN) {
    chained_handler.sa_handler(signal_number);
  }
}

// Python's SIGINT handler is its default one (raise KeyboardInterrupt), on its main thread: only then
// does Ctrl-C mean "stop the solve" without asking Python (a custom handler may choose otherwise).
bool defaultInterruptOnMainThread() {
  try {
    py::module_ threading = py::module_::import("threading");
    if (!threading.attr("current_thread")().is(threading.attr("main_thread")())) return false;
    py::module_ signal_module = py::module_::import("signal");
    return signal_module.attr("getsignal")(static_cast<int>(SIGINT)).is(signal_module.attr("default_int_handler"));
  } catch (const py::error_already_set&) {
    return false;
  }
}

bool installCounter() {
  std::lock_guard<std::mutex> lock(counter_mutex);
  if (counter_users > 0) {
    ++counter_users;
    return true;
  }
  // Read Python's handler before installing ours, so the chain is complete before a SIGINT can use it.
  if (sigaction(SIGINT, nullptr, &chained_handler) != 0) return false;
  struct sigaction counting = {};
  counting.sa_sigaction = countSigint;
  counting.sa_flags = SA_SIGINFO | (chained_handler.sa_flags & SA_ONSTACK);
  sigemptyset(&counting.sa_mask);
  if (sigaction(SIGINT, &counting, nullptr) != 0) return false;
  counter_users = 1;
  return true;
}

void removeCounter() {
  std::lock_guard<std::mutex> lock(counter_mutex);
  if (--counter_users == 0) sigaction(SIGINT, &chained_handler, nullptr);
}

}  // namespace

SignalStop::SignalStop() : main_(std::this_thread::get_id()) {
  if (defaultInterruptOnMainThread() && installCounter()) {
    counting_ = true;
    sigints_at_start_ = sigint_count.load(std::memory_order_relaxed);
  }
}

SignalStop::~SignalStop() {
  if (counting_) removeCounter();
  if (!type_ && !value_ && !traceback_) return;
  py::gil_scoped_acquire gil;
  Py_XDECREF(type_);
  Py_XDECREF(value_);
  Py_XDECREF(traceback_);
}

bool SignalStop::stopRequested() noexcept {
  if (stopped_.load(std::memory_order_relaxed)) return true;
  if (counting_ && sigint_count.load(std::memory_order_relaxed) != sigints_at_start_) {
    stopped_.store(true, std::memory_order_relaxed);
    return true;
  }
  // Python runs signal handlers on the main thread only.
  if (std::this_thread::get_id() != main_) return false;
  return pollPython();
}

bool SignalStop::pollPython() noexcept {
  const double now = monotonicSeconds();
  if (now - last_poll_ < 1e-3) return false;
  last_poll_ = now;
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() == 0) return false;
  // Keep the exception off the thread state until the solve has returned.
  if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) {
    PyErr_Clear();
  } else {
    PyErr_Fetch(&type_, &value_, &traceback_);
  }
  stopped_.store(true, std::memory_order_relaxed);
  return true;
}

void SignalStop::rethrowOther() {
  // A Ctrl-C counted but not yet handled by Python: handle it now, so that its KeyboardInterrupt does not
  // surface later as a second, stray interrupt.
  if (interrupted() && !type_ && PyErr_CheckSignals() != 0) {
    if (PyErr_ExceptionMatches(PyExc_KeyboardInterrupt))
      PyErr_Clear();
    else
      PyErr_Fetch(&type_, &value_, &traceback_);
  }
  if (!type_) return;
  PyErr_Restore(type_, value_, traceback_);
  type_ = value_ = traceback_ = nullptr;
  throw py::error_already_set();
}

}  // namespace pilqr::python
