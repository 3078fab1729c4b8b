# Sourced, without arguments, by the bench scripts that run the shared KITTI drive with the usage
# `SCRIPT OUT [FRAMES=0:51] [extra lvba run arguments]`: moves to the repository root, sets out,
# frames, drive (KITTI raw 0009 under LVBA_DATA_DIR, default ../shared/data) and lvba, creates OUT
# and shifts OUT and FRAMES off the caller's arguments, leaving the extra ones in "$@".
cd "$(dirname "$0")/.."
out=${1:?usage: $0 OUT [FRAMES] [run args]}
frames=${2:-0:51}
shift $(( $# >= 2 ? 2 : 1 ))
drive="${LVBA_DATA_DIR:-$(cd .. && pwd)/shared/data}/kitti_raw/2011_09_26/2011_09_26_drive_0009_sync"
lvba=./build/lvba
mkdir -p "$out"
