// Peak resident memory per stage, for the report's "peak_rss_mb" (issue 17: memory per stage).
#pragma once

namespace handrig::app {

// The process's peak resident set since the previous call (since start on the first), in MB,
// from /proc/self/status VmHWM; the mark is then reset (/proc/self/clear_refs "5") so the next
// call sees the next stage alone. 0 where the kernel does not tell. The whole process's: in a
// pipelined batch, stages of different scans overlap.
double TakePeakRssMb();

}  // namespace handrig::app
