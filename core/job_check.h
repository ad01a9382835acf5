// What every job's Validate() returns (the ozz-animation shape, with the reason kept): whether
// the job may run and, when not, why, as one phrase naming the input at fault, so the caller's
// error message says what is wrong instead of "invalid job".
#pragma once

#include <string>

namespace handrig {

struct JobCheck {
  std::string why;  // empty: the job may run; else the first input found wrong ("positions: ...")

  explicit operator bool() const { return why.empty(); }
};

}  // namespace handrig
