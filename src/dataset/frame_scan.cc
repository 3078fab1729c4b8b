#include "dataset/frame_scan.h"

namespace lvba {

ScanReadResult ReadFrameScan(const LidarFrame& frame) {
  ScanReadResult read = ReadScan(frame.scan_path);
  if (frame.sweep) read.points = DeskewSweep(read.points, *frame.sweep);
  return read;
}

}  // namespace lvba
