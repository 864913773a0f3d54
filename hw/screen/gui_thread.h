#pragma once

#include <functional>
#include <string>

namespace sp::hw {

// Helpers for the devices that live on the GUI thread (the projector window, the screen grab):
// their blocking calls come from worker threads and hand work to the GUI thread's event loop.

// True when a QGuiApplication exists and the caller runs on its thread.
bool OnGuiThread();

// Throws std::logic_error unless a QGuiApplication exists; `who` names the device.
void RequireGuiApplication(const std::string& who);

// Runs `fn` on the GUI thread and waits for it (directly when called there): rethrows what `fn`
// throws; throws DeviceError naming `who` if the GUI thread does not run it within timeout_ms
// (its event loop is blocked or not running). After a timeout `fn` may still run later, so it
// must only touch state it co-owns (capture shared pointers, not references).
void RunOnGuiThread(const std::function<void()>& fn, int timeout_ms, const std::string& who);

// The other way round: runs `fn` on a worker thread while the calling (GUI) thread runs an
// event loop, so that the devices living on the GUI thread keep answering the worker's calls;
// returns when `fn` has, rethrowing what it throws.
void RunOffGuiThread(const std::function<void()>& fn);

}  // namespace sp::hw
