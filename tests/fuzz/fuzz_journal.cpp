// Fuzzes resuming a JournaledMeasurement (core/io/capture_journal.h) from a session directory
// built from the input: up to six parts cut at "\n@@@@\n" (tests/fuzz/fuzz_util.h) become
// session.json, journal.jsonl and the value and variance EXR frames 0 and 1 (an empty or missing
// part: no such file), over the 2 x 2 dense measurement of journal_session.h. The target opens
// the session and asks for its three captures. The documented refusals are std::runtime_error
// and its subclasses (SessionMismatch, SessionInUse, MeasurementError); anything else is a
// finding, and so is a capture (or its saturation flags) of the wrong size, a non-finite or
// negative-variance capture, or replayed + captured frames that do not add up to the captures
// asked for.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "core/io/capture_journal.h"
#include "tests/fuzz/fuzz_util.h"
#include "tests/fuzz/journal_session.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  using namespace sp;
  const std::vector<std::string_view> parts =
      fuzz::SplitParts(data, size, std::size(fuzz::kJournalFiles));
  const std::string dir = fuzz::ScratchDir("journal") + "/session";
  fs::remove_all(dir);
  fs::create_directories(dir + "/frames");
  for (size_t k = 0; k < parts.size(); ++k)
    if (!parts[k].empty()) fuzz::WriteBytes(dir + "/" + fuzz::kJournalFiles[k], parts[k]);

  core::DenseMeasurement inner(fuzz::JournalTransport(), fuzz::JournalNoise());
  try {
    core::JournaledMeasurement journal(inner, dir, fuzz::JournalIdentityOfFuzz());
    for (int k = 0; k < fuzz::kJournalCaptures; ++k) {
      const core::Capture c = journal.Acquire(fuzz::JournalPattern(k));
      if (c.value.rows() != 4 || c.value.cols() != 1 || c.variance.rows() != 4 ||
          c.variance.cols() != 1 || !c.value.allFinite() || !c.variance.allFinite() ||
          (c.variance.array() < 0).any() || !std::isfinite(c.simulated_s) ||
          (c.saturated.size() != 0 && (c.saturated.rows() != 4 || c.saturated.cols() != 1)))
        __builtin_trap();
    }
    if (journal.replayed() + journal.captured() != fuzz::kJournalCaptures) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
