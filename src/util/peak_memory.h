#pragma once
// Peak resident set size of this process (VmHWM), for reports and benchmarks. 0 when unknown.

namespace lvba {

double PeakResidentMiB();

}  // namespace lvba
