#pragma once
// Clean shutdown on SIGINT/SIGTERM: services run until shutdown_requested() or wait_for_shutdown() returns.
#include <chrono>

namespace tactile {

/// Installs the SIGINT/SIGTERM handlers (idempotent). Call once, early in main().
void install_shutdown_handlers();
/// True once a signal arrived or request_shutdown() was called.
bool shutdown_requested();
/// Ask every waiter to stop (tests, or a service that decides to end).
void request_shutdown();
/// Blocks until shutdown is requested or the timeout passes; returns shutdown_requested().
bool wait_for_shutdown(std::chrono::milliseconds timeout);
/// Blocks until shutdown is requested.
void wait_for_shutdown();
/// Forget an earlier request (tests that run several services in one process).
void reset_shutdown();

}  // namespace tactile
