// Every thread entry point of the daemon runs its body through runGuarded: an
// exception never crosses the thread boundary (DESIGN.md, errors) and never
// ends in std::terminate; it becomes fail("<thread> thread failed: <what>").
#pragma once

#include <exception>
#include <string>

namespace stewart::daemon {

template <class Body, class Fail>
void runGuarded(const char* thread, Body&& body, Fail&& fail) {
  try {
    body();
  } catch (const std::exception& e) {
    fail(std::string(thread) + " thread failed: " + e.what());
  } catch (...) {
    fail(std::string(thread) + " thread failed: unknown exception");
  }
}

}  // namespace stewart::daemon
