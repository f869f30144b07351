#pragma once

/// @file
/// The exception types Reflex throws at set-up time. The control tick itself never throws; it
/// reports through status values instead.
///
/// The one file whose namespace is not its folder's: these are the project-wide error types
/// (target reflex::errors, which every layer links), so they live in namespace `reflex` itself
/// rather than reflex::ik (tests/setup/namespace_check.cmake states the exception).

#include <stdexcept>
#include <string>

namespace reflex {

/// A robot model (URDF file or chain description) that Reflex cannot use. The message names the
/// file, the element and the fix.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Caller input that violates a documented precondition (a wrong size, a non-finite value, an
/// impossible parameter). The message says which argument and what is expected.
class InputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace reflex
