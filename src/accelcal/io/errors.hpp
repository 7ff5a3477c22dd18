// SPDX-License-Identifier: MIT
// accelcal::io: the codes of its Errors, and how files are named in their
// messages ("FILE:LINE: problem", "FILE: cannot <action>: <strerror>"), the
// whole text a person reads after "error: ". See docs/development.md,
// "Conventions" (Host errors), and docs/contract.md, "Exit codes".
#pragma once

#include <cstddef>
#include <string>

namespace accelcal::io {

// Every public function of accelcal::io returns an Expected (only
// std::bad_alloc and a broken precondition, std::invalid_argument, are
// thrown). The Error's code says what kind of failure it is:
//   kInvalidArgument    malformed content ("FILE:LINE: problem", or
//                       "FILE: problem" when no single line is to blame;
//                       lines count from 1, header and comments included),
//                       or read options / an output name that cannot be used;
//   kUnavailable        a file that cannot be opened, read, created,
//                       written, synced, closed or renamed;
//   kResourceExhausted  the same, when errno is ENOSPC, EDQUOT or EFBIG
//                       (a full disk, a quota, a file size limit);
//   kFailedPrecondition a write to an output already committed.

/// The name shown for `path` in messages: "<stdin>" for "-" on input.
std::string input_display_name(const std::string& path);
/// "<stdout>" for "-" on output.
std::string output_display_name(const std::string& path);

/// `text` cut to at most `max` bytes with "..." appended when cut, so a
/// message quoting a huge field stays readable.
std::string quote_excerpt(const char* begin, std::size_t size, std::size_t max = 40);

}  // namespace accelcal::io
