#pragma once
// The exit statuses every eq-* tool uses (conventions section 6, man eq(7)).

namespace eq {

enum ExitStatus : int {
  kExitSuccess = 0,    // the job was done; for eq-check, no violation was found
  kExitViolation = 1,  // eq-check's "no": a property was violated beyond its tolerance
  kExitTrouble = 2,    // bad usage, bad input or an I/O failure
};

}  // namespace eq
