#include "tools/app/peak_memory.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace handrig::app {

double TakePeakRssMb() {
  double kb = 0;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f)) {
      if (std::strncmp(line, "VmHWM:", 6) == 0) {
        kb = std::strtod(line + 6, nullptr);
        break;
      }
    }
    std::fclose(f);
  }
  if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);  // resets VmHWM to the current RSS
    std::fclose(f);
  }
  return kb / 1024.0;
}

}  // namespace handrig::app
