// Errors raised at vapr's boundaries: user-written names, configuration files, traces.
//
// Each message names where the problem is (file, line, key), the value found and what was
// expected, so that `vapr` can print it as one line and exit non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace vapr {

/// Base of every error a user can cause.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad format name, precision configuration, device profile or other setting.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A malformed, truncated or inconsistent trace file.
class TraceError : public Error {
 public:
  using Error::Error;
};

}  // namespace vapr
